// libFuzzer target: the case-file reader (TOML parsing and validation) on arbitrary bytes. Expected
// outcomes are a CaseSettings or an InputError/IoError; anything else (a crash, a sanitizer report,
// another exception) is a finding. Run through tools/fuzz.sh.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "core/error.hpp"
#include "io/case_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("sinter_fuzz_case_" + std::to_string(::getpid()));
  static const bool made = std::filesystem::create_directories(dir) || true;
  (void)made;
  {
    std::ofstream out(dir / "case.toml", std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), std::streamsize(size));
  }
  try {
    const sinter::CaseSettings cs = sinter::load_case(dir.string());
    (void)cs;
  } catch (const sinter::InputError&) {
  } catch (const sinter::IoError&) {
  }
  return 0;
}
