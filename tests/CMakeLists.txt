find_package(GTest REQUIRED)
include(GoogleTest)
set(CMTM_FIXTURES_DIR ${CMAKE_SOURCE_DIR}/fixtures)

function(cmtm_add_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE cmtm cmtm_warnings GTest::gtest_main)
  # White-box tests read a few private headers (reference dynamics templates, JSON readers).
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/lib/src ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE CMTM_FIXTURES_DIR="${CMTM_FIXTURES_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

cmtm_add_test(test_so3 spatial/test_so3.cpp)
cmtm_add_test(test_reference_dynamics dynamics/test_reference_dynamics.cpp)
cmtm_add_test(test_forward_dynamics dynamics/test_forward_dynamics.cpp)
cmtm_add_test(test_simulation_step dynamics/test_simulation_step.cpp)
cmtm_add_test(test_batch batch/test_batch.cpp)
cmtm_add_test(test_model_io multibody/test_model_io.cpp)
cmtm_add_test(test_tangent_state multibody/test_tangent_state.cpp)
cmtm_add_test(test_joint_model multibody/test_joint_model.cpp)

# End-to-end checks of the command line (exit codes, errors, outputs).
add_test(NAME cli.end_to_end COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/cli_test.sh $<TARGET_FILE:cmtm-bench> ${CMTM_FIXTURES_DIR})
# The hostile-input corpus fixtures/bad/cases.tsv: exit code, message, no leftovers, no crash or hang per case.
add_test(NAME cli.gates COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/gates_test.sh $<TARGET_FILE:cmtm-bench> ${CMTM_FIXTURES_DIR})
add_test(NAME cli.fuzz COMMAND bash ${CMAKE_SOURCE_DIR}/fuzz/cli_fuzz_ci.sh $<TARGET_FILE:cmtm-bench> ${CMTM_FIXTURES_DIR})
add_test(NAME cli.bad_inputs COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/bad_input_test.sh $<TARGET_FILE:cmtm-bench> ${CMTM_FIXTURES_DIR})

# The instruction-count gate fails on a planted 10 % slowdown (valgrind runs the normal build only: it cannot run
# a sanitizer build's binaries; the driver is built with the benchmarks).
if(NOT CMTM_SANITIZE AND CMTM_BUILD_BENCH)
  add_test(NAME bench.instruction_gate COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bench/instruction_gate_test.sh
           $<TARGET_FILE:cmtm-profile> ${CMAKE_SOURCE_DIR}/scripts/instruction_gate.py)
endif()

cmtm_add_test(test_reference_jet reference/test_reference_jet.cpp)
target_include_directories(test_reference_jet PRIVATE $<TARGET_PROPERTY:Ceres::ceres,INTERFACE_INCLUDE_DIRECTORIES>)
cmtm_add_test(test_cmtm_jacobians derivatives/test_cmtm_jacobians.cpp)
cmtm_add_test(test_cmtm_algebra spatial/test_cmtm_algebra.cpp)
if(NOT CMTM_SANITIZE)
  cmtm_add_test(test_no_allocation derivatives/test_no_allocation.cpp)
else()
  # It interposes malloc to count allocations, which AddressSanitizer owns: reported as skipped, with the reason.
  add_test(NAME NoAllocation.skipped_under_sanitizers
           COMMAND sh -c "echo 'test_no_allocation replaces malloc, which the sanitizer runtime owns; it runs in the normal build'; exit 77")
  set_tests_properties(NoAllocation.skipped_under_sanitizers PROPERTIES SKIP_RETURN_CODE 77)
endif()
cmtm_add_test(test_dgc gradient/test_dgc.cpp)
cmtm_add_test(test_hessian gradient/test_hessian.cpp)

# Agreement with the Pinocchio peer (only when it is built in); ctest -L peer runs these alone.
if(TARGET cmtm_pinocchio)
  add_executable(test_pinocchio_peer peer/test_pinocchio_peer.cpp)
  target_link_libraries(test_pinocchio_peer PRIVATE cmtm_pinocchio cmtm_warnings GTest::gtest_main)
  target_include_directories(test_pinocchio_peer PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(test_pinocchio_peer PRIVATE CMTM_FIXTURES_DIR="${CMTM_FIXTURES_DIR}")
  gtest_discover_tests(test_pinocchio_peer DISCOVERY_TIMEOUT 60 PROPERTIES LABELS peer)
endif()
# The CMTM code generator compiled and loaded, against the generic library (needs a C compiler only).
add_executable(test_generated_cmtm codegen/test_generated_cmtm.cpp)
target_link_libraries(test_generated_cmtm PRIVATE cmtm_generated cmtm_warnings GTest::gtest_main)
target_include_directories(test_generated_cmtm PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(test_generated_cmtm PRIVATE CMTM_FIXTURES_DIR="${CMTM_FIXTURES_DIR}")
gtest_discover_tests(test_generated_cmtm DISCOVERY_TIMEOUT 60)

# Agreement with the CasADi peer (only when it is built in); label `peer` too.
if(TARGET cmtm_casadi)
  add_executable(test_casadi_peer peer/test_casadi_peer.cpp)
  target_link_libraries(test_casadi_peer PRIVATE cmtm_casadi cmtm_warnings GTest::gtest_main)
  target_include_directories(test_casadi_peer PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(test_casadi_peer PRIVATE CMTM_FIXTURES_DIR="${CMTM_FIXTURES_DIR}")
  gtest_discover_tests(test_casadi_peer DISCOVERY_TIMEOUT 60 PROPERTIES LABELS peer)
endif()
# Agreement with the MuJoCo peer (only when it is built in); label `peer` too. Pinocchio's target carries the
# example-robot-data path, so the real robots join when both peers are there.
if(TARGET cmtm_mujoco)
  add_executable(test_mujoco_peer peer/test_mujoco_peer.cpp)
  target_link_libraries(test_mujoco_peer PRIVATE cmtm_mujoco cmtm_warnings GTest::gtest_main)
  if(TARGET cmtm_pinocchio)
    target_link_libraries(test_mujoco_peer PRIVATE cmtm_pinocchio)
  endif()
  target_include_directories(test_mujoco_peer PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(test_mujoco_peer PRIVATE CMTM_FIXTURES_DIR="${CMTM_FIXTURES_DIR}")
  gtest_discover_tests(test_mujoco_peer DISCOVERY_TIMEOUT 60 PROPERTIES LABELS peer)
endif()
# The docs say what the code does: docs/theory.md sections that exist, no issue numbers, includes that follow the
# layer table of docs/architecture.md (scripts/check_docs.py); and the checker catches each planted defect.
find_package(Python3 COMPONENTS Interpreter REQUIRED)
add_test(NAME docs.check COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/scripts/check_docs.py ${CMAKE_SOURCE_DIR})
add_test(NAME docs.check_catches_planted_defects COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/docs/check_docs_test.sh ${CMAKE_SOURCE_DIR} ${Python3_EXECUTABLE})

cmtm_add_test(test_trajectory motion/test_trajectory.cpp)
cmtm_add_test(test_geometry motion/test_geometry.cpp)
cmtm_add_test(test_motion_problem motion/test_motion_problem.cpp)
cmtm_add_test(test_identification_problem motion/test_identification_problem.cpp)
cmtm_add_test(test_regressor identification/test_regressor.cpp)
cmtm_add_test(test_excitation identification/test_excitation.cpp)

# find_package(cmtm) from an installed prefix, as an external project: cmtm::cmtm_core alone and cmtm::cmtm.
if(CMTM_BUILD_INSTALL_TEST)
  add_test(NAME install.external_consumer
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/consumer_test.sh ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR})
endif()
