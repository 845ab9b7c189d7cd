// Google Benchmark used as a library: registers the timed units of registry methods under names, runs them
// interleaved at random, and returns each name's per-repetition CPU times and Google Benchmark's own JSON of the run.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "method_registry.hpp"

namespace cmtm::cli {

// One timed unit on its bench case: the loop calls `timed(*bench, peer)` through a plain function pointer, so that
// the timing holds the unit's own work and one indirect call, the same for every method.
struct TimedBenchmark {
  std::string name;
  methods::TimedFn timed = nullptr;
  methods::BenchCase* bench = nullptr;
  peer::Peer* peer = nullptr;
  std::map<std::string, double> counters;
};

struct TimingSamples {
  std::vector<double> cpu_ns;  // per repetition, CPU time per iteration
  long long iterations = 0;
};

struct TimingResult {
  std::map<std::string, TimingSamples> samples;  // by benchmark name
  std::string json;                              // Google Benchmark's JSON output
};

// `repetitions` repetitions of at least `min_time` s each (and a warm-up of half that) per benchmark, all of them
// interleaved at random; progress on stderr. Throws cmtm::Error when a benchmark fails.
TimingResult timeBenchmarks(const std::vector<TimedBenchmark>& benchmarks, int repetitions, double min_time);

}  // namespace cmtm::cli
