// snapshot_io_bench SNAPSHOT OUT_DIR [REPEAT]: reads a snapshot, then writes it REPEAT times to
// OUT_DIR and reports the mean wall time of one write and the file size. Under mpirun the writes
// are the collective parallel-HDF5 writes of a distributed run (each rank its own particles);
// without, the serial in-memory-image write. Also times the analysis of the state on the same
// processes. Prints one JSON object (rank 0).
#include <mpi.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "analysis/microstructure.hpp"
#include "io/snapshot.hpp"
#include "core/process_group.hpp"

using namespace sinter;

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: snapshot_io_bench SNAPSHOT OUT_DIR [REPEAT]\n");
    return 2;
  }
  const bool launched = std::getenv("OMPI_COMM_WORLD_SIZE") || std::getenv("PMI_SIZE");
  if (launched) MPI_Init(&argc, &argv);
  {
    const ProcessGroup g = launched ? ProcessGroup(MPI_COMM_WORLD) : ProcessGroup();
    const int repeat = argc > 3 ? std::atoi(argv[3]) : 3;
    Sample s;
    ContactNetwork net;
    MaterialTable mats;
    SnapshotMeta meta;
    read_snapshot(argv[1], s, net, mats, meta);
    const std::string out = (std::filesystem::path(argv[2]) / "bench_write.h5").string();
    if (g.writer()) std::filesystem::create_directories(argv[2]);
    g.barrier();
    auto now = [] { return std::chrono::steady_clock::now(); };
    double write_s = 0.0;
    for (int k = 0; k < repeat; ++k) {
      g.barrier();
      const auto t0 = now();
      write_snapshot(out, s, net, mats, meta, g);
      g.barrier();
      write_s += std::chrono::duration<double>(now() - t0).count();
    }
    AnalysisSettings set;
    g.barrier();
    const auto t0 = now();
    const MicrostructureReport rep = analyze_microstructure(s, net, mats, set, nullptr, g);
    g.barrier();
    const double analysis_s = std::chrono::duration<double>(now() - t0).count();
    if (g.writer())
      std::printf("{\"processes\": %d, \"particles\": %zu, \"contacts\": %zu, \"write_s\": %.4f, \"file_mb\": %.2f, "
                  "\"analysis_s\": %.4f, \"porosity\": %.10f, \"tpb_total\": %.10g}\n",
                  g.size(), s.p.size(), net.size(), write_s / repeat,
                  double(std::filesystem::file_size(out)) / 1e6, analysis_s, rep.porosity, rep.tpb_total);
  }
  if (launched) MPI_Finalize();
  return 0;
}
