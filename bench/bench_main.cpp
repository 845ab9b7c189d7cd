// Entry point of the cmtm-benchmarks executable (all suites link into one binary).
#include <benchmark/benchmark.h>

BENCHMARK_MAIN();
