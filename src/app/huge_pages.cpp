#include "app/huge_pages.hpp"

#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

namespace sinter {

std::string huge_page_tunables(const std::string& thp_mode, const char* tunables, const char* opt_out) {
  if (opt_out && std::strcmp(opt_out, "0") == 0) return "";
  if (thp_mode.find("[madvise]") == std::string::npos) return "";
  if (tunables && std::strstr(tunables, "glibc.malloc.hugetlb")) return "";
  const std::string set = "glibc.malloc.hugetlb=1";
  return tunables && *tunables ? std::string(tunables) + ":" + set : set;
}

void restart_with_huge_pages(char** argv) {
  std::ifstream f("/sys/kernel/mm/transparent_hugepage/enabled");
  std::stringstream mode;
  mode << f.rdbuf();
  const std::string t = huge_page_tunables(mode.str(), std::getenv("GLIBC_TUNABLES"), std::getenv("SINTER_HUGE_PAGES"));
  if (t.empty()) return;
  if (setenv("GLIBC_TUNABLES", t.c_str(), 1) != 0) return;
  execv("/proc/self/exe", argv);
  // Only reached if the restart failed: go on without huge pages (the same results, with 4 kB pages).
}

}  // namespace sinter
