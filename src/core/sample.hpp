#pragma once
/// The state of a sample: particles (structure of arrays), the box and its planes, time.
#include <Eigen/Core>
#include <algorithm>
#include <cstdint>
#include <vector>

namespace sinter {

/// A 3-vector of doubles (positions in m, velocities in m/s).
using Vec3 = Eigen::Vector3d;

/// Spherical particles as a structure of arrays; index = position in the arrays, `id` = global id.
struct Particles {
  std::vector<std::int64_t> id;  ///< global particle id, unique in a run, stable across stages
  std::vector<Vec3> x;           ///< centre position, m
  std::vector<double> radius;    ///< radius, m
  std::vector<int> material;     ///< index into the run's MaterialTable
  std::vector<int> species;      ///< index into the case's species list
  std::vector<int> layer;        ///< index of the layer the particle was packed in

  std::size_t size() const { return x.size(); }
  void add(std::int64_t pid, const Vec3& pos, double r, int mat, int spec, int lay) {
    id.push_back(pid);
    x.push_back(pos);
    radius.push_back(r);
    material.push_back(mat);
    species.push_back(spec);
    layer.push_back(lay);
  }
  /// Keeps only the particles with keep[i] true, preserving order.
  void filter(const std::vector<bool>& keep);
  /// Keeps the first n particles (n <= size), or adds default ones up to n.
  void resize(std::size_t n) {
    id.resize(n);
    x.resize(n);
    radius.resize(n);
    material.resize(n);
    species.resize(n);
    layer.resize(n);
  }
  /// Renumbers the particles: new index k holds the particle at old index order[k] (ids move along).
  void reorder(const std::vector<std::size_t>& order);
};

/// What bounds the sample at the top during sintering.
enum class TopMode { Plate, Free };

/// Simulation box: lateral size (periodic in packing), bottom plane z = 0, top plane z = top_z.
struct Box {
  double lx = 0.0;           ///< lateral period in x, m
  double ly = 0.0;           ///< lateral period in y, m
  double top_z = 0.0;        ///< height of the top plane/plate, m
  bool periodic_xy = true;   ///< true in packing, false (free lateral surfaces) in sintering
  TopMode top = TopMode::Plate;
  bool bottom_free = false;  ///< no bottom plane (reduction): measuring regions keep a margin from the bottom surface too
};

/// One rank's part of a sample in a distributed run (parallel/partition.hpp): the particles
/// [0, n_owned) of Particles are this rank's own, the global nodes [owned_begin, owned_begin +
/// n_owned) of the whole sample's spatial numbering; the rest are ghosts, copies of other ranks'
/// particles near these, in ascending global node. Inactive: the particles are the whole sample.
struct Share {
  bool active = false;
  int n_global = 0;              ///< particles in the whole sample (the plate is node n_global)
  int owned_begin = 0;           ///< global node of local particle 0
  int n_owned = 0;               ///< particles owned here (local 0 .. n_owned − 1)
  std::vector<int> ghost_node;   ///< global node of local particle n_owned + k, ascending
  double mean_radius = 0.0;      ///< of the whole sample, m
  double max_radius = 0.0;       ///< of the whole sample, m
  /// Global node of local particle a (a = the local particle count: the plate).
  int global_node(int a, int n_local) const {
    if (a < n_owned) return owned_begin + a;
    return a == n_local ? n_global : ghost_node[std::size_t(a - n_owned)];
  }
  /// Local particle of global node g (n_local for the plate node), or −1 if it is not held here.
  int local_of(int g, int n_local) const {
    if (g >= n_global) return n_local;
    if (g >= owned_begin && g < owned_begin + n_owned) return g - owned_begin;
    const auto it = std::lower_bound(ghost_node.begin(), ghost_node.end(), g);
    return it != ghost_node.end() && *it == g ? n_owned + int(it - ghost_node.begin()) : -1;
  }
};

/// A sample: particles plus box plus the clock of the process.
struct Sample {
  Particles p;
  Box box;
  double time = 0.0;  ///< physical sintering time, s
  long step = 0;      ///< sintering step counter
  Share share;        ///< inactive unless this is one rank's part of a distributed sample
  /// Mean and largest radius (m) of the whole sample (also when this is one rank's share).
  double mean_radius() const;
  double max_radius() const;
  double solid_volume() const;  ///< sum of particle volumes (overlaps counted twice), m^3
};

/// How spatial_order numbers the cells of one mean diameter: along a Morton (Z-order) curve through
/// the whole sample, or slab by slab in z with a 2-D Morton curve within each slab (so the
/// neighbours of a particle lie within about one slab of it in memory).
enum class SpatialOrder { Morton, Slabs };

/// Particle indices sorted along that curve, so that particles close in space are close in memory
/// (cache-friendly assembly and K·x): by spatial_key with the cell 2 × mean radius and lo the lowest
/// corner of the centres, ties by id (the same order whatever the particles' numbering before).
std::vector<std::size_t> spatial_order(const Sample& s, SpatialOrder kind = SpatialOrder::Morton);

/// The position of the cell of centre x (cubic cells of `cell` m from the corner lo) along that curve.
std::uint64_t spatial_key(const Vec3& x, const Vec3& lo, double cell, SpatialOrder kind = SpatialOrder::Morton);

}  // namespace sinter
