#include "reports/benchmark_timing.hpp"

#include <benchmark/benchmark.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include "cmtm/core/error.hpp"
#include "output/progress.hpp"

namespace cmtm::cli {
namespace {

// Collects the per-repetition CPU times of every run; Google Benchmark writes its own JSON file beside it.
class CaptureReporter : public benchmark::BenchmarkReporter {
 public:
  explicit CaptureReporter(size_t total) : total_(total) {}
  bool ReportContext(const Context&) override { return true; }
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs) {
      if (r.run_type != Run::RT_Iteration) continue;
      if (r.error_occurred) throw Error("benchmark " + r.benchmark_name() + " failed: " + r.error_message);
      TimingSamples& s = samples[r.run_name.function_name];
      s.cpu_ns.push_back(r.GetAdjustedCPUTime());
      s.iterations += r.iterations;
      if (s.cpu_ns.size() == 1) ++done_;
      progress("scale: {}/{} {}", done_, total_, r.run_name.function_name);
    }
  }
  std::map<std::string, TimingSamples> samples;

 private:
  size_t total_, done_ = 0;
};

}  // namespace

TimingResult timeBenchmarks(const std::vector<TimedBenchmark>& benchmarks, int repetitions, double min_time) {
  char tmpl[] = "/tmp/cmtm-scale-XXXXXX";
  const int fd = mkstemp(tmpl);
  if (fd < 0) throw Error("scale: cannot create a temporary file");
  ::close(fd);
  const std::string gb_out = tmpl;
  // Random interleaving spreads each benchmark's repetitions over the whole run, so that a burst of load on a shared
  // machine lands on one repetition of several methods instead of every repetition of one (whose median it would
  // then move); the ratios of methods measured in the same run stay like for like.
  std::vector<std::string> args = {"cmtm-bench", "--benchmark_out=" + gb_out, "--benchmark_out_format=json",
                                   "--benchmark_enable_random_interleaving=true"};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  int argc = static_cast<int>(argv.size());
  benchmark::Initialize(&argc, argv.data());
  for (const TimedBenchmark& t : benchmarks) {
    benchmark::RegisterBenchmark(t.name.c_str(),
                                 [&t](benchmark::State& st) {
                                   const methods::TimedFn timed = t.timed;
                                   methods::BenchCase& b = *t.bench;
                                   peer::Peer* p = t.peer;
                                   for (auto _ : st) benchmark::DoNotOptimize(timed(b, p));
                                   for (const auto& [name, value] : t.counters) st.counters[name] = value;
                                 })
        ->Unit(benchmark::kNanosecond)
        ->Repetitions(repetitions)
        ->MinTime(min_time)
        ->MinWarmUpTime(min_time / 2);
  }
  CaptureReporter reporter(benchmarks.size());
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::ClearRegisteredBenchmarks();
  progressDone();
  TimingResult result;
  result.samples = std::move(reporter.samples);
  std::ifstream in(gb_out);
  std::stringstream ss;
  ss << in.rdbuf();
  std::remove(gb_out.c_str());
  result.json = ss.str();
  return result;
}

}  // namespace cmtm::cli
