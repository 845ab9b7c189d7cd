add_executable(cmtm-benchmarks bench_main.cpp bench_reference_dynamics.cpp bench_cmtm.cpp bench_dgc.cpp bench_micro.cpp)
target_link_libraries(cmtm-benchmarks PRIVATE cmtm cmtm_warnings benchmark::benchmark)
