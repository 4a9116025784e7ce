#pragma once
/// Reproducible random numbers: a seeded 64-bit Mersenne twister with distributions written out here,
/// so that the same seed gives the same packing with any standard library.
#include <cmath>
#include <cstdint>
#include <random>

namespace sinter {

/// Seeded generator; draws are identical on every platform for a given seed.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : g_(seed) {}
  /// Uniform on [0, 1) with 53 random bits.
  double uniform() { return double(g_() >> 11) * 0x1.0p-53; }
  double uniform(double a, double b) { return a + (b - a) * uniform(); }
  /// Uniform integer in [0, n).
  std::uint64_t below(std::uint64_t n) { return std::uint64_t(uniform() * double(n)) % n; }
  /// Standard normal (Box–Muller).
  double normal() {
    double u1 = uniform();
    while (u1 <= 0.0) u1 = uniform();
    const double u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
  }

 private:
  std::mt19937_64 g_;
};

}  // namespace sinter
