#include "solvers/petsc_environment.hpp"

#include <petscsys.h>

#include <cstdlib>
#include <sstream>

#include "core/error.hpp"

namespace sinter {

namespace {
void check(PetscErrorCode ierr, const char* what) {
  SINTER_VERIFY(ierr == 0, NumericalError, "PETSc call failed: " << what << " (error " << int(ierr) << ")");
}
}  // namespace

void ensure_petsc_initialized() {
  PetscBool init = PETSC_FALSE;
  PetscInitialized(&init);
  if (!init) {
    check(PetscInitializeNoArguments(), "PetscInitializeNoArguments");
    // Library use without PetscEnvironment (tests): finalize at exit.
    std::atexit([] { PetscFinalize(); });
  }
}

PetscEnvironment::PetscEnvironment(const std::vector<std::string>& args) {
  std::vector<char*> argv;
  static char prog[] = "sinter";
  argv.push_back(prog);
  std::vector<std::string> copy = args;
  for (auto& a : copy) argv.push_back(a.data());
  argv.push_back(nullptr);
  int argc = int(argv.size()) - 1;
  char** pargv = argv.data();
  PetscBool init = PETSC_FALSE;
  PetscInitialized(&init);
  SINTER_VERIFY(!init, NumericalError, "PETSc is already initialized");
  check(PetscInitialize(&argc, &pargv, nullptr, nullptr), "PetscInitialize");
}

PetscEnvironment::~PetscEnvironment() { PetscFinalize(); }

void insert_default_petsc_options(const std::string& options) {
  ensure_petsc_initialized();
  std::istringstream in(options);
  std::vector<std::string> tok;
  for (std::string t; in >> t;) tok.push_back(t);
  for (std::size_t k = 0; k < tok.size(); ++k) {
    const std::string& name = tok[k];
    SINTER_VERIFY(is_petsc_option_token(name), InputError,
                  "PETSc option string: expected an option starting with '-', got \"" << name << "\"");
    std::string value;
    if (k + 1 < tok.size() && !is_petsc_option_token(tok[k + 1])) value = tok[++k];
    PetscBool set = PETSC_FALSE;
    PetscOptionsHasName(nullptr, nullptr, name.c_str(), &set);
    if (!set)
      check(PetscOptionsSetValue(nullptr, name.c_str(), value.empty() ? nullptr : value.c_str()),
            "PetscOptionsSetValue");
  }
}

std::vector<std::string> unused_petsc_options() {
  std::vector<std::string> out;
  PetscInt n = 0;
  char** names = nullptr;
  char** values = nullptr;
  if (PetscOptionsLeftGet(nullptr, &n, &names, &values) != 0) return out;
  for (PetscInt k = 0; k < n; ++k) out.push_back(std::string("-") + names[k]);
  PetscOptionsLeftRestore(nullptr, &n, &names, &values);
  return out;
}

}  // namespace sinter
