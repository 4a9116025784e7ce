#pragma once
/// Transparent huge pages for a run's large arrays (K, the contacts' blocks, PETSc's multigrid
/// hierarchy): with the kernel's THP mode "madvise", glibc's malloc asks for them only when the
/// tunable glibc.malloc.hugetlb=1 is set, and glibc reads tunables at start-up only. So the
/// executable restarts itself once, at the top of main, with the tunable added to GLIBC_TUNABLES.
/// 2 MB pages cut the page faults of a new sparsity pattern and the TLB misses of the solve
/// (bench/RESULTS.md, "Transparent huge pages").
#include <string>

namespace sinter {

/// The GLIBC_TUNABLES value to restart with, or "" to go on as started: given the kernel's THP
/// mode line (the contents of /sys/kernel/mm/transparent_hugepage/enabled, "" if unreadable), the
/// current GLIBC_TUNABLES (nullptr if unset) and SINTER_HUGE_PAGES (nullptr if unset; "0" opts
/// out). Restarts only in THP mode "madvise" ("always" has huge pages already, "never" none to give)
/// and when the tunables do not set glibc.malloc.hugetlb yet (the restarted process sees it set).
std::string huge_page_tunables(const std::string& thp_mode, const char* tunables, const char* opt_out);

/// Restarts this process (execv of /proc/self/exe with the same arguments) with the tunable when
/// huge_page_tunables() asks for it; returns if it does not, or if the restart fails.
void restart_with_huge_pages(char** argv);

}  // namespace sinter
