add_executable(cmtm-benchmarks bench_main.cpp bench_reference_dynamics.cpp bench_cmtm.cpp bench_dgc.cpp bench_micro.cpp
                               bench_identification.cpp)
target_compile_definitions(cmtm-benchmarks PRIVATE CMTM_FIXTURES_DIR="${PROJECT_SOURCE_DIR}/fixtures")
target_link_libraries(cmtm-benchmarks PRIVATE cmtm cmtm_warnings benchmark::benchmark)
# Instruction-count profiles of one pass at a time (run under valgrind --tool=callgrind; docs/derivations.md).
add_executable(cmtm-profile profile_passes.cpp)
target_link_libraries(cmtm-profile PRIVATE cmtm_core cmtm_io cmtm_warnings)
# Batch derivatives against the single calls, per state and per thread count (batch/batch_derivatives.hpp).
add_executable(cmtm-batch-bench batch_speedup.cpp)
target_link_libraries(cmtm-batch-bench PRIVATE cmtm_core cmtm_io cmtm_warnings)
# One simulation step's Jacobians, ours against MuJoCo's mjd_transitionFD (docs/theory.md §14), when MuJoCo is built.
if(TARGET cmtm_mujoco)
  add_executable(cmtm-step-bench step_vs_mujoco.cpp)
  target_link_libraries(cmtm-step-bench PRIVATE cmtm_mujoco cmtm_warnings)
endif()
# Second-order derivatives against their units and Pinocchio's ComputeRNEASecondOrderDerivatives (docs/theory.md §15).
add_executable(cmtm-hessian-bench hessian_bench.cpp)
target_link_libraries(cmtm-hessian-bench PRIVATE cmtm cmtm_warnings)
if(TARGET cmtm_pinocchio)
  target_link_libraries(cmtm-hessian-bench PRIVATE cmtm_pinocchio)
endif()
