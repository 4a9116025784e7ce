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
# Debian's CHOLMOD runs OpenMP loops; the CHOLMOD backend sets their thread count (cholmod_solver.cpp).
find_package(OpenMP REQUIRED COMPONENTS CXX)

add_library(sinter_core
  src/core/sample.cpp
  src/core/storage.cpp
  src/models/materials.cpp
  src/models/sintering_law.cpp
  src/models/elastic_bond.cpp
  src/solvers/reduction.cpp
  src/assembly/contact_network.cpp
  src/assembly/cell_list.cpp
  src/assembly/block_system.cpp
  src/assembly/contact_assembly.cpp
  src/assembly/contact_operator.cpp
  src/assembly/contact_detection.cpp
  src/assembly/null_space.cpp
  src/solvers/linear_solver.cpp
  src/solvers/cholmod_solver.cpp
  src/solvers/eigen_cg_solver.cpp
  src/solvers/petsc_solver.cpp
  src/solvers/quasi_static_sintering.cpp
  src/solvers/step_control.cpp
  src/solvers/state_check.cpp
  src/solvers/explicit_sintering.cpp
  src/solvers/green_packing.cpp
  src/models/powder.cpp
  src/analysis/porosity.cpp
  src/analysis/bonds.cpp
  src/analysis/percolation.cpp
  src/analysis/microstructure.cpp
  src/analysis/voxel_image.cpp
  src/analysis/section.cpp
  src/io/toml_reader.cpp
  src/io/case_file.cpp
  src/io/snapshot.cpp
  src/io/history.cpp
  src/io/analysis_record.cpp
  src/io/voxel_io.cpp
  src/app/pipeline.cpp
  src/app/runner.cpp
  src/app/run_folder.cpp
  src/app/stage.cpp
  src/app/stop_criteria.cpp
  src/app/packing_stage.cpp
  src/app/burn_out_stage.cpp
  src/app/sintering_stage.cpp
  src/app/sintering_history.cpp
  src/app/reduction_stage.cpp
  src/app/reduction_history.cpp
  src/app/progress.cpp
  src/app/analyze.cpp
  src/app/resources.cpp
  src/app/huge_pages.cpp
  src/parallel/process_group.cpp
  src/parallel/partition.cpp
  src/parallel/null_space_share.cpp
  src/parallel/share_clusters.cpp
)
target_include_directories(sinter_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src ${CHOLMOD_INCLUDE_DIR})
# The C interface of MPI only (Open MPI would otherwise pull in its C++ bindings and libmpi_cxx).
target_compile_definitions(sinter_core PUBLIC OMPI_SKIP_MPICXX=1 MPICH_SKIP_MPICXX=1)
target_compile_definitions(sinter_core PRIVATE SINTER_TOOLS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/tools")
target_link_libraries(sinter_core PUBLIC Eigen3::Eigen tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json PkgConfig::PETSC
  PkgConfig::HDF5 ${CHOLMOD_LIBRARY} ${SUITESPARSECONFIG_LIBRARY})
target_compile_options(sinter_core PRIVATE -Wall -Wextra)
set_source_files_properties(src/solvers/cholmod_solver.cpp PROPERTIES COMPILE_OPTIONS "${OpenMP_CXX_FLAGS}")
target_link_libraries(sinter_core PRIVATE ${OpenMP_CXX_LIBRARIES})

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
