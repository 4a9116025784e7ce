#pragma once
/// PETSc as the program sees it: its initialization and its options database (the case file's
/// petsc_options, PETSC_OPTIONS and the flags after "--").
#include <cctype>
#include <string>
#include <vector>

namespace sinter {

/// Owns PetscInitialize/PetscFinalize for the program; args are PETSc options ("-ksp_type", "cg", ...).
class PetscEnvironment {
 public:
  explicit PetscEnvironment(const std::vector<std::string>& args);
  ~PetscEnvironment();
  PetscEnvironment(const PetscEnvironment&) = delete;
  PetscEnvironment& operator=(const PetscEnvironment&) = delete;
};

/// Initializes PETSc without arguments if nothing did (library use without PetscEnvironment, as
/// in the tests), finalizing it at exit.
void ensure_petsc_initialized();

/// True if a token of an option string names an option ("-" followed by a letter; "-1" is a value).
inline bool is_petsc_option_token(const std::string& t) {
  return t.size() > 1 && t[0] == '-' && std::isalpha(static_cast<unsigned char>(t[1]));
}

/// Inserts the options of a case-file string that are not already set (command line and env win).
/// Throws InputError if the string is not a sequence of "-name [value]".
void insert_default_petsc_options(const std::string& options);

/// Lists options in the PETSc database that no object has used (typos, options of another solver).
std::vector<std::string> unused_petsc_options();

}  // namespace sinter
