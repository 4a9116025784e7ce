// The memory estimate that refuses a run up front: particle counts known before packing (against
// the packing itself), the per-step model against the measured peaks of bench/RESULTS.md, and the
// refusal with its message.
#include <gtest/gtest.h>

#include <cmath>

#include "app/pipeline.hpp"
#include "app/huge_pages.hpp"
#include "app/resources.hpp"
#include "core/error.hpp"
#include "solvers/green_packing.hpp"
#include "test_support.hpp"

using namespace sinter;

// A bilayer given by green thicknesses (its count is known only through its solid volume) and a
// case with pore formers: the counts before packing are those the packing places and keeps.
TEST(Resources, ParticleCountsBeforePackingMatchThePacking) {
  for (const char* name : {"lsm-ysz-pf-small", "nio-ysz-pf-small"}) {
    const CaseSettings cs = load_case(test::case_path(name));
    const MemoryEstimate e = estimate_run_memory(cs);
    Sample s = pack_stage(cs, nullptr);
    EXPECT_EQ(e.particles_packed, long(s.p.size())) << name;
    remove_fugitive(s, cs.materials);
    EXPECT_EQ(e.particles_sintered, long(s.p.size())) << name;
    EXPECT_LT(e.particles_sintered, e.particles_packed) << name;  // both have pore formers
  }
}

// One step of the model (half the whole-run estimate) reproduces the measured single-step peaks
// (bench/RESULTS.md, scaling.sh): CHOLMOD 106 MB, 1,273 MB, 5,184 MB at 10k, 100k, 300k particles;
// PETSc CG + GAMG 440 MB, 1,248 MB and 4,128 MB at 100k, 300k and 1M.
TEST(Resources, ModelReproducesTheMeasuredPeaks) {
  CaseSettings cs = load_case(test::case_path("nio-ysz"));
  const auto step_mb = [&](long n) { return 0.5 * estimate_memory(cs, n, n).bytes / 1e6; };
  EXPECT_NEAR(step_mb(10000), 106, 0.1 * 106);
  EXPECT_NEAR(step_mb(100000), 1273, 0.1 * 1273);
  EXPECT_NEAR(step_mb(300000), 5184, 0.1 * 5184);
  cs.solver.backend = "petsc";
  EXPECT_NEAR(step_mb(100000), 440, 0.1 * 440);
  EXPECT_NEAR(step_mb(300000), 1248, 0.1 * 1248);
  EXPECT_NEAR(step_mb(1000000), 4128, 0.1 * 4128);
  // The whole reference run of cases/nio-ysz peaked at 176 MB (README); nio-ysz-pf at 1.84 GB.
  cs.solver.backend = "cholmod";
  EXPECT_NEAR(estimate_memory(cs, 10000, 10000).bytes / 1e6, 176, 0.2 * 176);
  EXPECT_NEAR(estimate_memory(cs, 72467, 72467).bytes / 1e6, 1840, 0.2 * 1840);
}

TEST(Resources, RunThatDoesNotFitIsRefusedWithTheEstimate) {
  const CaseSettings cs = load_case(test::case_path("nio-ysz"));
  const MemoryEstimate e = estimate_run_memory(cs);
  EXPECT_EQ(e.particles_sintered, 10000);
  EXPECT_NO_THROW(check_memory(cs, e, 1.01 * e.bytes));
  EXPECT_NO_THROW(check_memory(cs, e, 0.0));  // 0: no check
  try {
    check_memory(cs, e, 0.5 * e.bytes);
    FAIL() << "not refused";
  } catch (const ResourceError& err) {
    const std::string m = err.what();
    EXPECT_NE(m.find(cs.file + ": this case needs about 0.202 GB of memory (10000 particles"), std::string::npos) << m;
    EXPECT_NE(m.find("--memory-limit of 0.101 GB"), std::string::npos) << m;
  }
  EXPECT_GT(available_memory_bytes(), 0.0);
}

// The restart for transparent huge pages happens only in THP mode "madvise", once (the restarted
// process finds the tunable set), keeps the tunables already set, and can be switched off.
TEST(HugePages, RestartsOnlyInMadviseModeOnceAndKeepsOtherTunables) {
  const std::string madvise = "always [madvise] never\n", always = "[always] madvise never\n",
                    never = "always madvise [never]\n";
  EXPECT_EQ(huge_page_tunables(madvise, nullptr, nullptr), "glibc.malloc.hugetlb=1");
  EXPECT_EQ(huge_page_tunables(madvise, "", nullptr), "glibc.malloc.hugetlb=1");
  EXPECT_EQ(huge_page_tunables(madvise, "glibc.malloc.arena_max=2", nullptr),
            "glibc.malloc.arena_max=2:glibc.malloc.hugetlb=1");
  EXPECT_EQ(huge_page_tunables(madvise, "glibc.malloc.hugetlb=1", nullptr), "");  // the restarted process
  EXPECT_EQ(huge_page_tunables(madvise, "glibc.malloc.hugetlb=0", nullptr), "");  // the user's choice
  EXPECT_EQ(huge_page_tunables(always, nullptr, nullptr), "");
  EXPECT_EQ(huge_page_tunables(never, nullptr, nullptr), "");
  EXPECT_EQ(huge_page_tunables("", nullptr, nullptr), "");  // no THP in this kernel
  EXPECT_EQ(huge_page_tunables(madvise, nullptr, "0"), "");
  EXPECT_EQ(huge_page_tunables(madvise, nullptr, "1"), "glibc.malloc.hugetlb=1");
}
