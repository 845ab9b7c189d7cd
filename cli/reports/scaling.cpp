#include "output/csv.hpp"
#include "reports/scaling.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <ctime>
#include <map>
#include <memory>
#include <sstream>

#include "agreement.hpp"
#include "bench_case.hpp"
#include "cmtm/core/error.hpp"
#include "cmtm/core/parse.hpp"
#include "cmtm/io/model_source.hpp"
#include "cmtm/multibody/generators.hpp"
#include "output/build_info.hpp"
#include "output/output_file.hpp"
#include "registration.hpp"
#include "reports/benchmark_timing.hpp"
#include "reports/methods_table.hpp"
#include "reports/slope_fit.hpp"

namespace cmtm::cli {

using methods::BenchCase;
using methods::BenchMethod;
using methods::methodRegistry;

std::vector<int> parseSizes(const std::string& text) {
  std::vector<int> out;
  const auto number = [&](const std::string& s) {
    const std::optional<long> v = parseInteger(s);
    if (!v || *v < 1) throw Error("--n: '" + s + "' is not a positive integer");
    if (*v > 100000) throw Error("--n: " + s + " links; at most 100000 are measured");
    return static_cast<int>(*v);
  };
  if (text.find(':') != std::string::npos) {
    const size_t a = text.find(':'), b = text.find(":x");
    if (b == std::string::npos || b <= a) throw Error("--n: expected A:B:xK, e.g. 5:160:x2");
    const int lo = number(text.substr(0, a)), hi = number(text.substr(a + 1, b - a - 1)), k = number(text.substr(b + 2));
    if (k < 2 || hi < lo) throw Error("--n: need B >= A and K >= 2 in A:B:xK");
    for (long n = lo; n <= hi; n *= k) out.push_back(static_cast<int>(n));
    return out;
  }
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) out.push_back(number(item));
  if (out.empty()) throw Error("--n: no sizes given");
  return out;
}

namespace {

// One benchmark to register: a method of a figure on one bench case, resolved to its callable and its peer.
struct Entry {
  int figure;
  const BenchMethod* method;
  std::shared_ptr<BenchCase> bench;
  peer::Peer* peer = nullptr;
  double max_rel_err = -1;
};

std::string benchmarkName(const Entry& e) { return fmt::format("fig{}/{}/{}", e.figure, e.method->name, e.bench->model.name()); }

// Step 1: a bench case per model size and an entry per (figure, method), each checked against its reference
// outside timing; methods that cannot run on a model are skipped with a note.
std::vector<Entry> prepareEntries(const ScaleConfig& cfg, std::vector<std::string>& notes,
                                  std::vector<PeerSetup>& setups) {
  const methods::MethodRegistry& registry = methodRegistry();
  std::vector<Entry> entries;
  std::map<std::string, std::string> refused;  // method -> its first refusal
  const std::vector<int> sizes = cfg.model.empty() ? cfg.sizes : std::vector<int>{0};
  for (int n : sizes) {
    ModelOptions mo;
    mo.seed = cfg.model_seed;
    mo.floating_base = cfg.floating_base;
    auto bench = std::make_shared<BenchCase>(cfg.model.empty() ? makeSerialArm(n, cfg.model_seed) : loadModel(cfg.model, mo),
                                             cfg.state_seed, registry);
    for (int fig : cfg.figures) {
      for (const BenchMethod* m : registry.figureMethods(fig)) {
        const bool unit = m->computes == methods::Computes::Rnea && !m->isPeer();  // every figure's time unit
        if (!cfg.methods.empty() && !unit &&
            std::find(cfg.methods.begin(), cfg.methods.end(), m->name) == cfg.methods.end())
          continue;
        const std::string refusal = bench->refusal(*m, registry);
        if (!refusal.empty()) {
          notes.push_back(m->name + " skipped on " + bench->model.name() + ": " + refusal);
          refused.emplace(m->name, notes.back());
          continue;
        }
        Entry e{fig, m, bench, bench->peerFor(*m, registry)};
        if (m->compared == methods::Compared::OwnReference) {
          const Eigen::MatrixXd value = m->reference(*bench, e.peer, fig), mine = m->value(*bench, e.peer, fig);
          e.max_rel_err = methods::maxRelativeDifference(mine, value, benchmarkName(e));
        } else if (m->compared == methods::Compared::FigureReference) {
          const BenchMethod* ref = registry.find(methods::figureReference(fig));
          const Eigen::MatrixXd value = ref->value(*bench, nullptr, fig), mine = m->value(*bench, e.peer, fig);
          e.max_rel_err = methods::maxRelativeDifference(mine, value, benchmarkName(e));
        }
        entries.push_back(e);
      }
    }
    for (size_t k = 0; k < bench->peers.size(); ++k)
      if (bench->peers[k] && !bench->peers[k]->setupCosts().empty())
        setups.push_back({bench->model.name(), registry.peers()[k].name, bench->model.nv(), bench->peers[k]->setupCosts()});
  }
  // A method the user asked for that could run nowhere is an input error, as eval's is, not an empty row.
  if (cfg.require_methods)
    for (const std::string& name : cfg.methods) {
      const bool measured = std::any_of(entries.begin(), entries.end(), [&](const Entry& e) { return e.method->name == name; });
      if (!measured && refused.count(name)) throw Error("--methods: " + refused.at(name));
    }
  return entries;
}

// Step 2: every entry timed in one interleaved run.
TimingResult timeEntries(const std::vector<Entry>& entries, const ScaleConfig& cfg) {
  std::vector<TimedBenchmark> benchmarks;
  for (const Entry& e : entries)
    benchmarks.push_back({benchmarkName(e), e.method->timed[static_cast<size_t>(e.figure - methods::kFirstFigure)],
                          e.bench.get(), e.peer,
                          {{"n", static_cast<double>(e.bench->model.nv())}, {"figure", static_cast<double>(e.figure)}}});
  return timeBenchmarks(benchmarks, cfg.repetitions, cfg.min_time);
}

// Step 3: one row per entry (median, min, max, standard deviation of the repetitions), in figure/method/N order.
std::vector<ScaleRow> collectRows(const std::vector<Entry>& entries, const TimingResult& timing) {
  std::vector<ScaleRow> rows;
  for (const Entry& e : entries) {
    const std::string name = benchmarkName(e);
    const auto it = timing.samples.find(name);
    if (it == timing.samples.end()) throw Error("scale: no result for " + name);
    const std::vector<double>& t = it->second.cpu_ns;
    ScaleRow row;
    row.figure = e.figure;
    row.method = e.method->name;
    row.model = e.bench->model.name();
    row.n = e.bench->model.nv();
    row.median_ns = median(t);
    row.min_ns = *std::min_element(t.begin(), t.end());
    row.max_ns = *std::max_element(t.begin(), t.end());
    double mean = 0, var = 0;
    for (double x : t) mean += x / static_cast<double>(t.size());
    for (double x : t) var += (x - mean) * (x - mean) / std::max<double>(1.0, static_cast<double>(t.size()) - 1.0);
    row.stddev_ns = std::sqrt(var);
    row.iterations = it->second.iterations;
    row.repetitions = static_cast<int>(t.size());
    row.max_rel_err = e.max_rel_err;
    rows.push_back(row);
  }
  // In figure order, then the registry's display order (a method's place in the table), then N.
  std::map<std::string, size_t> place;
  for (const BenchMethod& m : methodRegistry().methods()) place.emplace(m.name, place.size());
  std::sort(rows.begin(), rows.end(), [&place](const ScaleRow& a, const ScaleRow& b) {
    if (a.figure != b.figure) return a.figure < b.figure;
    const size_t ia = place.at(a.method), ib = place.at(b.method);
    if (ia != ib) return ia < ib;
    return a.n < b.n;
  });
  return rows;
}

// Step 4: log-log slopes of time against N over the fit range, per figure and method.
std::vector<SlopeFit> fitSlopes(const ScaleConfig& cfg, const std::vector<ScaleRow>& rows) {
  std::vector<SlopeFit> fits;
  for (int fig : cfg.figures)
    for (const BenchMethod* m : methodRegistry().figureMethods(fig)) {
      std::vector<double> n, t;
      for (const ScaleRow& r : rows)
        if (r.figure == fig && r.method == m->name && r.n >= cfg.fit_min_n && r.n <= cfg.fit_max_n) {
          n.push_back(r.n);
          t.push_back(cfg.fit_on_min ? r.min_ns : r.median_ns);
        }
      if (n.size() < 2) continue;
      const LogLogFit line = fitLogLog(n, t);
      SlopeFit f;
      f.figure = fig;
      f.method = m->name;
      f.slope = line.slope;
      f.r2 = line.r2;
      f.expected_order = m->order[static_cast<size_t>(fig - methods::kFirstFigure)];
      f.points = static_cast<int>(n.size());
      fits.push_back(f);
    }
  return fits;
}

}  // namespace

ScaleResult measureScaling(const ScaleConfig& cfg) {
  ScaleResult result;
  std::vector<Entry> entries = prepareEntries(cfg, result.notes, result.peer_setups);
  const TimingResult timing = timeEntries(entries, cfg);
  result.benchmark_json = timing.json;
  result.rows = collectRows(entries, timing);
  if (cfg.model.empty()) result.fits = fitSlopes(cfg, result.rows);
  for (const std::string& u : methodRegistry().unavailable()) result.notes.push_back(u);
  result.model_seed = cfg.model_seed;
  result.state_seed = cfg.state_seed;
  result.repetitions = cfg.repetitions;
  result.min_time = cfg.min_time;
  return result;
}

const ScaleRow* findRow(const ScaleResult& r, int figure, const std::string& method, int n) {
  for (const ScaleRow& row : r.rows)
    if (row.figure == figure && row.method == method && row.n == n) return &row;
  return nullptr;
}

std::string scaleCsv(const ScaleResult& r) {
  std::string s = "figure,method,model,n,median_ns,min_ns,max_ns,stddev_ns,iterations,repetitions,max_rel_err\n";
  for (const ScaleRow& x : r.rows)
    s += fmt::format("{},{},{},{},{:.1f},{:.1f},{:.1f},{:.1f},{},{},{}\n", x.figure, csvField(x.method), csvField(x.model), x.n, x.median_ns,
                     x.min_ns, x.max_ns, x.stddev_ns, x.iterations, x.repetitions,
                     x.max_rel_err < 0 ? std::string() : fmt::format("{:.3e}", x.max_rel_err));
  return s;
}

std::string codegenCsv(const ScaleResult& r) {
  std::string s = "model,n,peer,function,generate_s,compile_s,cached,code_bytes,refusal\n";
  for (const PeerSetup& p : r.peer_setups)
    for (const peer::PeerSetupCost& c : p.costs)
      s += fmt::format("{},{},{},{},{:.3f},{:.3f},{},{},{}\n", csvField(p.model), p.n, csvField(p.peer), csvField(c.function),
                       c.generate_s, c.compile_s, c.cached ? 1 : 0, c.code_bytes, csvField(c.refusal));
  return s;
}

std::string scaleTable(const ScaleResult& r) {
  std::string s;
  int fig = -1;
  for (const ScaleRow& x : r.rows) {
    if (x.figure != fig) {
      fig = x.figure;
      s += fmt::format("\nFig. {}  {:<15} {:<18} {:>5} {:>14} {:>10} {:>10} {:>11}\n", fig, "method", "model", "n",
                       "median [ns]", "x rnea", "x cmtm-row", "max rel err");
    }
    const ScaleRow* rnea = findRow(r, x.figure, "rnea", x.n);
    const ScaleRow* ref = findRow(r, x.figure, methods::figureReference(x.figure), x.n);
    const ScaleRow* row = findRow(r, 3, methods::figureReference(3), x.n);
    if (!row) row = ref;
    s += fmt::format("        {:<15} {:<18} {:>5} {:>14.0f} {:>10.2f} {:>10.2f} {:>11}\n", x.method, x.model, x.n,
                     x.median_ns, rnea ? x.median_ns / rnea->median_ns : NAN, row ? x.median_ns / row->median_ns : NAN,
                     x.max_rel_err < 0 ? "-" : fmt::format("{:.2e}", x.max_rel_err));
  }
  if (!r.fits.empty()) {
    s += fmt::format("\nlog-log slopes          {:<15} {:>6} {:>6} {:>9} {:>7}\n", "method", "slope", "R^2", "expected", "points");
    for (const SlopeFit& f : r.fits)
      s += fmt::format("        Fig. {}          {:<15} {:>6.2f} {:>6.3f} {:>9} {:>7}\n", f.figure, f.method, f.slope, f.r2,
                       fmt::format("O(N^{})", f.expected_order), f.points);
  }
  for (const std::string& n : r.notes) s += "note: " + n + "\n";
  return s;
}

ScaleConfig scaleConfig(const std::string& figure, const std::string& model, const std::string& sizes,
                        const std::vector<std::string>& method_names, int repetitions, double min_time, bool quick) {
  ScaleConfig c;
  if (figure == "all")
    c.figures = {3, 4, 5, 6, 7};
  else if (figure == "3" || figure == "4" || figure == "5" || figure == "6" || figure == "7" || figure == "8")
    c.figures = {std::stoi(figure)};
  else
    throw Error("--figure: expected 3, 4, 5, 6, 7, 8 or all (3-7), got '" + figure + "'");
  c.model = model;
  if (quick) {
    c.sizes = {10, 20, 40, 80, 160};
    c.repetitions = 3;
    c.min_time = 0.01;
  }
  if (!sizes.empty()) c.sizes = parseSizes(sizes);
  if (!quick || repetitions != 3) c.repetitions = repetitions;
  if (!quick || min_time != 0.05) c.min_time = min_time;
  c.methods = method_names;
  c.require_methods = true;
  for (const std::string& m : method_names) methodRegistry().get(m, methods::isTimed, "--methods");
  if (c.repetitions < 1) throw Error("--repetitions must be at least 1");
  if (!(c.min_time > 0)) throw Error("--min-time must be positive");
  return c;
}

void writeScaleOutputs(OutputBatch& files, const std::string& dir, const ScaleResult& r, const std::string& command_line) {
  files.add(dir + "/scale.json", r.benchmark_json);
  std::vector<const BenchMethod*> measured;
  for (const BenchMethod& m : methodRegistry().methods())
    for (const ScaleRow& x : r.rows)
      if (x.method == m.name) {
        measured.push_back(&m);
        break;
      }
  files.add(dir + "/methods.json", methodsJson(measured));
  files.add(dir + "/scale.csv", scaleCsv(r));
  files.add(dir + "/codegen.csv", codegenCsv(r));
  const std::time_t now = std::time(nullptr);
  char date[64];
  std::strftime(date, sizeof date, "%Y-%m-%d %H:%M:%S UTC", std::gmtime(&now));
  files.add(dir + "/summary.md",
              fmt::format("# cmtm-bench scale\n\n{}  \n`{}`  \n{}  \nmodel seed {}, state seed {}, {} repetitions of at "
                          "least {} s (CPU time, median)\n\n```\n{}\n```\n",
                          date, command_line, buildInfoLine(), r.model_seed, r.state_seed, r.repetitions, r.min_time,
                          scaleTable(r)));
}

}  // namespace cmtm::cli
