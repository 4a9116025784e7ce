cmake_minimum_required(VERSION 3.20)
project(sinter VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O2 -DNDEBUG")
option(SINTER_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SINTER_TESTS "Build the test suite" ON)
if(SINTER_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
# libFuzzer targets (fuzz/, tools/fuzz.sh): clang, every source instrumented for coverage + ASan/UBSan.
option(SINTER_FUZZ "Build the libFuzzer targets in fuzz/ (configure with CXX=clang++)" OFF)
if(SINTER_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(PETSC REQUIRED IMPORTED_TARGET petsc)
pkg_check_modules(HDF5 REQUIRED IMPORTED_TARGET hdf5-openmpi)
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
find_library(SUITESPARSECONFIG_LIBRARY suitesparseconfig REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)

pkg_check_modules(MPI REQUIRED IMPORTED_TARGET mpi-c)

# Each folder of src/ is a static library that links only the layers below it:
#   core < models, assembly < parallel < solvers, analysis < io < app
# and sees only their headers. Every library has its own include root, build/layers/<folder>,
# holding one link <folder> -> src/<folder>; "folder/file.hpp" resolves only through the roots
# of the library itself and of the libraries it links, so an include of a layer above (or of a
# layer not linked) fails to build with "No such file or directory" (tests/layering/).
set(SINTER_LAYER_ROOTS ${CMAKE_CURRENT_BINARY_DIR}/layers)
function(sinter_layer folder)
  cmake_parse_arguments(L "" "" "PUBLIC;PRIVATE" ${ARGN})
  file(MAKE_DIRECTORY ${SINTER_LAYER_ROOTS}/${folder})
  file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR}/src/${folder} ${SINTER_LAYER_ROOTS}/${folder}/${folder} SYMBOLIC)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/${folder}/*.cpp)
  list(REMOVE_ITEM sources ${CMAKE_CURRENT_SOURCE_DIR}/src/app/main.cpp)
  add_library(sinter_${folder}_lib STATIC ${sources})
  target_include_directories(sinter_${folder}_lib PUBLIC ${SINTER_LAYER_ROOTS}/${folder})
  target_link_libraries(sinter_${folder}_lib PUBLIC ${L_PUBLIC} PRIVATE ${L_PRIVATE})
  target_compile_options(sinter_${folder}_lib PRIVATE -Wall -Wextra)
endfunction()

sinter_layer(core PUBLIC Eigen3::Eigen PkgConfig::MPI)
# The C interface of MPI only (Open MPI would otherwise pull in its C++ bindings and libmpi_cxx).
target_compile_definitions(sinter_core_lib PUBLIC OMPI_SKIP_MPICXX=1 MPICH_SKIP_MPICXX=1)
sinter_layer(models PUBLIC sinter_core_lib)
sinter_layer(assembly PUBLIC sinter_core_lib)
# The decomposition of a sample over processes (partition, ghosts, clusters across ranks) works
# on assembly's contact network and operator, and the solvers and analyses run on its shares.
sinter_layer(parallel PUBLIC sinter_assembly_lib)
# The linear-solver backends keep PETSc and CHOLMOD to themselves: their headers name neither.
sinter_layer(solvers PUBLIC sinter_assembly_lib sinter_models_lib sinter_parallel_lib
  PRIVATE PkgConfig::PETSC ${CHOLMOD_LIBRARY} ${SUITESPARSECONFIG_LIBRARY} ${OpenMP_CXX_LIBRARIES})
target_include_directories(sinter_solvers_lib PRIVATE ${CHOLMOD_INCLUDE_DIR})
# Debian's CHOLMOD runs OpenMP loops; the CHOLMOD backend sets their thread count (cholmod_solver.cpp).
set_source_files_properties(src/solvers/cholmod_solver.cpp PROPERTIES COMPILE_OPTIONS "${OpenMP_CXX_FLAGS}")
sinter_layer(analysis PUBLIC sinter_assembly_lib sinter_models_lib sinter_parallel_lib)
sinter_layer(io PUBLIC sinter_analysis_lib sinter_solvers_lib tomlplusplus::tomlplusplus
  PRIVATE PkgConfig::HDF5 nlohmann_json::nlohmann_json)
sinter_layer(app PUBLIC sinter_io_lib)
target_compile_definitions(sinter_app_lib PRIVATE SINTER_TOOLS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/tools")
# The version and git commit the program reports (sinter --version, the head of every log.txt):
# written at every build into build/generated/sinter_version.hpp, included by src/app/version.cpp alone.
set(SINTER_VERSION_HEADER ${CMAKE_CURRENT_BINARY_DIR}/generated/sinter_version.hpp)
add_custom_target(sinter_version_header
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR} -DVERSION=${PROJECT_VERSION}
          -DIN=${CMAKE_CURRENT_SOURCE_DIR}/cmake/sinter_version.hpp.in -DOUT=${SINTER_VERSION_HEADER}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/sinter_version.cmake
  BYPRODUCTS ${SINTER_VERSION_HEADER} VERBATIM)
add_dependencies(sinter_app_lib sinter_version_header)
target_include_directories(sinter_app_lib PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)

# Every layer at once, for the program, the tests, the benchmarks and the fuzz targets (which
# also call PETSc, HDF5 and JSON themselves).
add_library(sinter_core INTERFACE)
target_link_libraries(sinter_core INTERFACE sinter_app_lib PkgConfig::PETSC PkgConfig::HDF5
  nlohmann_json::nlohmann_json)

add_executable(sinter src/app/main.cpp)
target_link_libraries(sinter PRIVATE sinter_core CLI11::CLI11)
install(TARGETS sinter)

if(SINTER_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

if(SINTER_FUZZ)
  foreach(target fuzz_case_file fuzz_snapshot)
    add_executable(${target} fuzz/${target}.cpp)
    target_link_libraries(${target} PRIVATE sinter_core)
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  endforeach()
endif()

# Benchmarks (bench/README.md): not part of ctest's pass/fail (the sanitizer pass leaves them out).
option(SINTER_BENCH "Build the benchmark programs (sinter_bench, snapshot_io_bench)" ON)
if(SINTER_BENCH)
  add_executable(sinter_bench bench/solver_bench.cpp)
  target_link_libraries(sinter_bench PRIVATE sinter_core CLI11::CLI11)
  add_executable(snapshot_io_bench bench/snapshot_io_bench.cpp)
  target_link_libraries(snapshot_io_bench PRIVATE sinter_core)
endif()
