include(GoogleTest)
function(sinter_test name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE sinter_core GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE SINTER_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             SINTER_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}/tmp")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
    PROPERTIES ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_plm=isolated;OMPI_MCA_btl=self")
endfunction()
sinter_test(test_two_particle)
sinter_test(test_contact_laws)
sinter_test(test_null_space)
sinter_test(test_storage)
sinter_test(test_equilibrium)
sinter_test(test_backends)
sinter_test(test_backend_registry)
sinter_test(test_convergence)
sinter_test(test_explicit)
sinter_test(test_packing)
sinter_test(test_porosity)
sinter_test(test_case_file)
sinter_test(test_resume)
sinter_test(test_runner)
sinter_test(test_snapshot)
sinter_test(test_analysis)
add_test(NAME cli_analyze COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_analyze.sh $<TARGET_FILE:sinter> ${PROJECT_SOURCE_DIR}
         ${CMAKE_CURRENT_BINARY_DIR}/tmp/cli_analyze)
set_tests_properties(cli_analyze PROPERTIES ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")
sinter_test(test_layers)
sinter_test(test_reference_cases)
sinter_test(test_elastic_bond)
sinter_test(test_reduction)
sinter_test(test_faults)
sinter_test(test_resources)
sinter_test(test_folder_claim)
add_test(NAME folder_rules COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/folder_rules.sh $<TARGET_FILE:sinter> ${PROJECT_SOURCE_DIR}
         ${CMAKE_CURRENT_BINARY_DIR}/tmp/folder_rules)
set_tests_properties(folder_rules PROPERTIES ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")
add_executable(snapshot_equal snapshot_equal.cpp)
target_link_libraries(snapshot_equal PRIVATE sinter_core)
add_test(NAME kill_resume COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/kill_resume.sh $<TARGET_FILE:sinter>
         $<TARGET_FILE:snapshot_equal> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/tmp/kill_resume)
set_tests_properties(kill_resume PROPERTIES ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")
add_test(NAME fault_injection COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/fault_injection.sh $<TARGET_FILE:sinter>
         $<TARGET_FILE:snapshot_equal> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/tmp/fault_injection)
set_tests_properties(fault_injection PROPERTIES ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")
add_test(NAME bad_io COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/bad_io.sh $<TARGET_FILE:sinter>
         $<TARGET_FILE:snapshot_equal> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/tmp/bad_io)
set_tests_properties(bad_io PROPERTIES ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")
add_test(NAME blas_threads COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/blas_threads.sh $<TARGET_FILE:sinter>
         $<TARGET_FILE:snapshot_equal> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/tmp/blas_threads)
set_tests_properties(blas_threads PROPERTIES SKIP_RETURN_CODE 77
                     ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")
# Distributed runs: the same tests under mpirun on 2 and on 3 processes (3 oversubscribes
# a 2-core machine; the tests are small).
find_program(MPIRUN NAMES mpirun mpiexec REQUIRED)
add_executable(test_distributed test_distributed.cpp)
target_link_libraries(test_distributed PRIVATE sinter_core GTest::gtest)
target_compile_definitions(test_distributed PRIVATE SINTER_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           SINTER_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}/tmp")
set(SINTER_MPI_ENV "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1;OMPI_MCA_btl_vader_single_copy_mechanism=none;OMPI_MCA_mpi_yield_when_idle=1")
foreach(np 2 3)
  add_test(NAME distributed_np${np} COMMAND ${MPIRUN} -n ${np} $<TARGET_FILE:test_distributed>)
  set_tests_properties(distributed_np${np} PROPERTIES ENVIRONMENT "${SINTER_MPI_ENV}" TIMEOUT 300 PROCESSORS 2)
endforeach()
add_test(NAME distributed_run COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/distributed_run.sh $<TARGET_FILE:sinter>
         $<TARGET_FILE:snapshot_equal> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/tmp/distributed_run)
set_tests_properties(distributed_run PROPERTIES ENVIRONMENT "${SINTER_MPI_ENV}" TIMEOUT 600 PROCESSORS 2)
# The layering is the build's: a layer that includes a header of a layer it does not link fails to
# compile. Each probe is one source in a layer (linking that layer's library, as the layer's own
# sources do) that includes one forbidden header; its test builds it and passes only on the
# preprocessor's "No such file" for exactly that header.
set(SINTER_LAYER_PROBES
  "core:assembly/block_system.hpp" "models:assembly/contact_network.hpp"
  "assembly:models/sintering_law.hpp" "assembly:parallel/partition.hpp"
  "parallel:solvers/linear_solver.hpp" "analysis:solvers/linear_solver.hpp"
  "solvers:analysis/porosity.hpp" "solvers:io/snapshot.hpp" "io:app/pipeline.hpp")
foreach(probe ${SINTER_LAYER_PROBES})
  string(REPLACE ":" ";" probe "${probe}")
  list(GET probe 0 layer)
  list(GET probe 1 header)
  string(REGEX REPLACE "/.*" "" above "${header}")
  set(target layering_${layer}_sees_no_${above})
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/layering/${target}.cpp "#include \"${header}\"\n")
  add_library(${target} OBJECT EXCLUDE_FROM_ALL ${CMAKE_CURRENT_BINARY_DIR}/layering/${target}.cpp)
  target_link_libraries(${target} PRIVATE sinter_${layer}_lib)
  add_test(NAME ${target} COMMAND ${CMAKE_COMMAND} --build ${CMAKE_BINARY_DIR} --target ${target})
  string(REPLACE "." "\\." pattern "${header}: No such file")
  set_tests_properties(${target} PROPERTIES PASS_REGULAR_EXPRESSION "${pattern}" RESOURCE_LOCK build_tree)
endforeach()
# House rules the build cannot see (tools/check_layout.py): files under 600 lines, functions under
# 120, no include cycle between src/ folders, backend names in the registry only.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME layout COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/check_layout.py ${PROJECT_SOURCE_DIR})
# Provenance and integrity of the outputs: --version, the log's header and warnings; snapshots
# written and corrupted by h5py (skipped without python3-h5py).
add_test(NAME provenance COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/provenance.sh $<TARGET_FILE:sinter> ${PROJECT_SOURCE_DIR}
         ${CMAKE_CURRENT_BINARY_DIR}/tmp/provenance ${PROJECT_VERSION})
set_tests_properties(provenance PROPERTIES ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")
add_test(NAME h5py_snapshot COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/h5py_snapshot.py
         $<TARGET_FILE:sinter> $<TARGET_FILE:snapshot_equal> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/tmp/h5py_snapshot)
set_tests_properties(h5py_snapshot PROPERTIES SKIP_RETURN_CODE 77
                     ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")
