add_executable(cmtm-benchmarks bench_reference_dynamics.cpp)
target_link_libraries(cmtm-benchmarks PRIVATE cmtm cmtm_warnings benchmark::benchmark)
