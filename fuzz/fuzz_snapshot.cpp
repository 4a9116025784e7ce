// libFuzzer target: the snapshot reader on arbitrary bytes written to an .h5 file. Expected outcomes
// are a state or an InputError/IoError (not a snapshot, wrong version, missing or inconsistent
// data); anything else is a finding. Run through tools/fuzz.sh.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "core/error.hpp"
#include "io/snapshot.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path =
      (std::filesystem::temp_directory_path() / ("sinter_fuzz_snapshot_" + std::to_string(::getpid()) + ".h5")).string();
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), std::streamsize(size));
  }
  sinter::Sample s;
  sinter::ContactNetwork net;
  sinter::MaterialTable mats;
  sinter::SnapshotMeta meta;
  try {
    sinter::read_snapshot(path, s, net, mats, meta);
  } catch (const sinter::InputError&) {
  } catch (const sinter::IoError&) {
  }
  return 0;
}
