// The backend registry: unknown names are refused with the registered ones, every registered
// backend solves a small SPD system as a dense Cholesky factorization does, serial backends are
// refused on several processes, the [solver] keys parse to the documented defaults, and each
// backend offers the capabilities its options switch on.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <map>
#include <random>
#include <set>

#include "core/error.hpp"
#include "solvers/backend_registry.hpp"
#include "solvers/petsc_solver.hpp"

using namespace sinter;

namespace {
bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

/// A [solver] table held in maps, for the option parsers: absent keys give the default.
class MapKeys final : public SolverKeys {
 public:
  std::map<std::string, std::string> strings;
  std::map<std::string, double> numbers;
  std::set<std::string> read;
  bool has(const std::string& key) const override { return strings.count(key) || numbers.count(key); }
  double number(const std::string& key, double def) override {
    read.insert(key);
    return numbers.count(key) ? numbers.at(key) : def;
  }
  long integer(const std::string& key, long def) override { return long(number(key, double(def))); }
  std::string string(const std::string& key, const std::string& def) override {
    read.insert(key);
    return strings.count(key) ? strings.at(key) : def;
  }
  bool boolean(const std::string& key, bool def) override { return number(key, def ? 1.0 : 0.0) != 0.0; }
  std::string choice(const std::string& key, const std::string& def, const std::vector<std::string>& allowed) override {
    const std::string v = string(key, def);
    if (std::find(allowed.begin(), allowed.end(), v) == allowed.end()) fail(key, "\"" + v + "\" is not allowed");
    return v;
  }
  [[noreturn]] void fail(const std::string& key, const std::string& msg) const override {
    throw InputError("key 'solver." + key + "': " + msg);
  }
};

/// A random SPD matrix of `nodes` 3×3-block rows: springs k u uᵀ + 0.1 k I between the nodes of a
/// ring and of chords (a, a + 7), and 0.5 I on every node; full blocks in the pattern, both
/// triangles, sorted columns (as the assembler writes K). Dense: the same matrix.
CsrMatrix random_spd(int nodes, Eigen::MatrixXd& dense) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0), stiffness(0.5, 2.0);
  const int n = 3 * nodes;
  dense = 0.5 * Eigen::MatrixXd::Identity(n, n);
  std::vector<std::set<int>> adj(static_cast<std::size_t>(nodes));
  auto spring = [&](int a, int b) {
    Eigen::Vector3d d(u(rng), u(rng), u(rng));
    d.normalize();
    const double k = stiffness(rng);
    const Eigen::Matrix3d S = k * d * d.transpose() + 0.1 * k * Eigen::Matrix3d::Identity();
    dense.block<3, 3>(3 * a, 3 * a) += S;
    dense.block<3, 3>(3 * b, 3 * b) += S;
    dense.block<3, 3>(3 * a, 3 * b) -= S;
    dense.block<3, 3>(3 * b, 3 * a) -= S;
    adj[std::size_t(a)].insert(b);
    adj[std::size_t(b)].insert(a);
  };
  for (int a = 0; a < nodes; ++a) {
    spring(a, (a + 1) % nodes);
    if (a % 2 == 0) spring(a, (a + 7) % nodes);
  }
  CsrMatrix K;
  K.n = n;
  K.rowptr.push_back(0);
  for (int r = 0; r < n; ++r) {
    std::set<int> cols = adj[std::size_t(r / 3)];
    cols.insert(r / 3);
    for (int J : cols)
      for (int c = 0; c < 3; ++c) {
        K.col.push_back(3 * J + c);
        K.val.push_back(dense(r, 3 * J + c));
      }
    K.rowptr.push_back(int(K.col.size()));
  }
  K.pattern_version = 1;
  return K;
}
}  // namespace

TEST(BackendRegistry, UnknownNameListsTheRegisteredOnes) {
  const std::vector<std::string> names = backend_names();
  ASSERT_GE(names.size(), 3u);
  EXPECT_EQ(names.front(), SolverOptions{}.backend);  // the table's first row is the default
  EXPECT_EQ(std::set<std::string>(names.begin(), names.end()).size(), names.size());  // no name twice
  EXPECT_EQ(backend_name_list(), "cholmod, petsc or eigen-cg");
  SolverOptions so;
  so.backend = "mumps";
  try {
    make_linear_solver(so);
    FAIL() << "an unknown backend was built";
  } catch (const InputError& e) {
    EXPECT_TRUE(contains(e.what(), "\"mumps\"")) << e.what();
    for (const std::string& n : names) EXPECT_TRUE(contains(e.what(), n)) << e.what();
  }
  EXPECT_EQ(lookup_backend("mumps"), nullptr);
  for (const BackendEntry& e : backend_registry()) {
    EXPECT_EQ(&find_backend(e.name), &e);
    EXPECT_GT(std::string(e.description).size(), 10u) << e.name;
  }
}

// Every registered factory builds a solver whose solution of a 120-unknown SPD system matches a
// dense Cholesky solve (Eigen's LLT) to 1e-9, from a zero and from a nonzero initial guess.
TEST(BackendRegistry, EveryBackendSolvesASmallSpdSystemAsDenseCholesky) {
  Eigen::MatrixXd dense;
  const CsrMatrix K = random_spd(40, dense);
  Eigen::LLT<Eigen::MatrixXd> llt(dense);
  ASSERT_EQ(llt.info(), Eigen::Success);  // SPD indeed
  Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(K.n, -1.0, 2.0);
  const Eigen::VectorXd x_ref = llt.solve(b);
  for (const BackendEntry& e : backend_registry()) {
    SolverOptions so;
    so.backend = e.name;
    so.rtol = 1e-13;
    so.max_iterations = 5000;
    auto solver = make_linear_solver(so);
    ASSERT_TRUE(solver) << e.name;
    solver->set_matrix(K);
    Eigen::VectorXd x;
    const SolveReport r = solver->solve(b, x);
    EXPECT_LT((x - x_ref).norm(), 1e-9 * x_ref.norm()) << e.name;
    EXPECT_LT(r.residual, 1e-12) << e.name;
    Eigen::VectorXd guess = Eigen::VectorXd::Ones(K.n);
    solver->solve(b, guess);
    EXPECT_LT((guess - x_ref).norm(), 1e-9 * x_ref.norm()) << e.name << " from a nonzero guess";
  }
}

// On several processes only a distributed backend may run: the others are refused with a message
// that names the backends that can (as main and make_linear_solver ask).
TEST(BackendRegistry, SerialBackendsAreRefusedOnSeveralProcesses) {
  int distributed = 0;
  for (const BackendEntry& e : backend_registry()) {
    EXPECT_NO_THROW(verify_backend_runs_on(e.name, 1)) << e.name;
    if (e.distributed) {
      ++distributed;
      EXPECT_NO_THROW(verify_backend_runs_on(e.name, 3)) << e.name;
      continue;
    }
    try {
      verify_backend_runs_on(e.name, 2);
      FAIL() << e.name << " accepted on 2 processes";
    } catch (const InputError& err) {
      EXPECT_TRUE(contains(err.what(), "runs on one process; a run on 2 processes")) << err.what();
      EXPECT_TRUE(contains(err.what(), "needs --backend " + distributed_backend_list())) << err.what();
    }
  }
  EXPECT_EQ(distributed, 1);
  EXPECT_EQ(distributed_backend_list(), "petsc");
  EXPECT_FALSE(find_backend("cholmod").distributed);
  EXPECT_FALSE(find_backend("eigen-cg").distributed);
}

// An empty [solver] table parses to SolverOptions' defaults (docs/case-file.md), every backend's
// keys are read whatever the backend, and a bad value names its key.
TEST(BackendRegistry, OptionParsersReadTheDocumentedKeysAndDefaults) {
  MapKeys keys;
  SolverOptions so;
  so.rtol = 1e-5;  // an absent key keeps the value it had (the case file starts from the defaults)
  parse_solver_options(keys, so);
  const SolverOptions d;
  EXPECT_EQ(so.backend, "cholmod");
  EXPECT_EQ(so.rtol, 1e-5);
  EXPECT_EQ(so.max_iterations, d.max_iterations);
  EXPECT_EQ(so.blas_threads, d.blas_threads);
  EXPECT_EQ(so.lag_max_iterations, 0);
  EXPECT_EQ(so.cholmod_ordering, "node-metis");
  EXPECT_EQ(so.cholmod_reorder_growth, d.cholmod_reorder_growth);
  EXPECT_EQ(so.petsc_options, "");
  EXPECT_EQ(so.petsc_lagged, true);
  EXPECT_EQ(so.pc_setup_iterations, d.pc_setup_iterations);
  EXPECT_EQ(so.near_null_space, "translations");
  EXPECT_EQ(so.matrix_free, true);
  EXPECT_EQ(so.petsc_split_plate, true);
  EXPECT_EQ(so.eigen_preconditioner, "ic");
  for (const char* k : {"backend", "rtol", "max_iterations", "blas_threads", "cholmod_reuse", "cholmod_ordering",
                        "cholmod_reorder_growth", "petsc_options", "petsc_reuse", "pc_setup_iterations",
                        "near_null_space", "matrix_free", "petsc_split_plate", "eigen_preconditioner"})
    EXPECT_TRUE(keys.read.count(k)) << k;
  EXPECT_FALSE(keys.read.count("lag_max_iterations"));  // only with cholmod_reuse = "lagged"
  MapKeys lagged;
  lagged.strings["backend"] = "eigen-cg";
  lagged.strings["cholmod_reuse"] = "lagged";
  lagged.strings["petsc_options"] = "-ksp_type cg -pc_type gamg -ksp_rtol 1e-8";
  lagged.strings["eigen_preconditioner"] = "jacobi";
  parse_solver_options(lagged, so);
  EXPECT_EQ(so.backend, "eigen-cg");
  EXPECT_EQ(so.lag_max_iterations, 30);
  EXPECT_EQ(so.eigen_preconditioner, "jacobi");
  MapKeys bad;
  bad.strings["petsc_options"] = "ksp_type cg";
  try {
    parse_solver_options(bad, so);
    FAIL() << "a PETSc option string without '-' was accepted";
  } catch (const InputError& e) {
    EXPECT_TRUE(contains(e.what(), "solver.petsc_options")) << e.what();
  }
  MapKeys unknown;
  unknown.strings["backend"] = "mumps";
  EXPECT_THROW(parse_solver_options(unknown, so), InputError);
}

// The reduction's factor reuse reaches the backend that factorizes and leaves the others alone.
TEST(BackendRegistry, FactorReuseIsTheFactorizingBackendsQuestion) {
  SolverOptions so;
  so.backend = "cholmod";
  set_factor_reuse(so, true);
  EXPECT_EQ(so.lag_max_iterations, 30);
  set_factor_reuse(so, false);
  EXPECT_EQ(so.lag_max_iterations, 0);
  for (const char* b : {"petsc", "eigen-cg"}) {
    so.backend = b;
    so.lag_max_iterations = 7;
    set_factor_reuse(so, true);
    EXPECT_EQ(so.lag_max_iterations, 7) << b;
  }
}

// Capabilities: CHOLMOD takes the ordering hint only; PETSc takes coordinates and a pattern skin,
// the operator only with matrix_free, and the border correction only with the operator, the
// split plate and an iterative method.
TEST(BackendRegistry, CapabilitiesFollowTheBackendAndItsOptions) {
  SolverOptions so;
  so.backend = "cholmod";
  auto ch = make_linear_solver(so);
  EXPECT_TRUE(ch->capability<OrderingHint>());
  EXPECT_FALSE(ch->capability<CoordinateHint>());
  EXPECT_FALSE(ch->capability<OperatorInput>());
  EXPECT_FALSE(ch->capability<BorderCorrection>());
  EXPECT_FALSE(ch->capability<PatternPreference>());
  so.backend = "eigen-cg";
  auto eg = make_linear_solver(so);
  EXPECT_FALSE(eg->capability<OrderingHint>());
  EXPECT_FALSE(eg->capability<OperatorInput>());
  so.backend = "petsc";
  so.petsc_options = "-ksp_type cg -pc_type gamg";
  auto mf = make_linear_solver(so);
  EXPECT_FALSE(mf->capability<OrderingHint>());
  EXPECT_TRUE(mf->capability<CoordinateHint>());
  EXPECT_TRUE(mf->capability<OperatorInput>());
  EXPECT_TRUE(mf->capability<BorderCorrection>());
  ASSERT_TRUE(mf->capability<PatternPreference>());
  EXPECT_EQ(mf->capability<PatternPreference>()->preferred_pattern_skin(), 0.1);
  so.petsc_split_plate = false;
  EXPECT_FALSE(make_linear_solver(so)->capability<BorderCorrection>());
  so.matrix_free = false;
  so.petsc_split_plate = true;
  so.petsc_lagged = false;
  auto assembled = make_linear_solver(so);
  EXPECT_FALSE(assembled->capability<OperatorInput>());
  EXPECT_FALSE(assembled->capability<BorderCorrection>());
  EXPECT_EQ(assembled->capability<PatternPreference>()->preferred_pattern_skin(), 0.0);
}
