#include "reports/scaling.hpp"

#include <benchmark/benchmark.h>
#include <fmt/core.h>

#include <algorithm>
#include <ctime>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <unistd.h>

#include "cmtm/dynamics/inverse_dynamics.hpp"
#include "cmtm/gradient/dgc.hpp"
#include "cmtm/gradient/jacobian_route.hpp"
#include "cmtm/reference/autodiff.hpp"
#include "cmtm/reference/finite_difference.hpp"
#include "cmtm/core/error.hpp"
#include "cmtm/multibody/generators.hpp"
#include "cmtm/io/model_source.hpp"
#include "cmtm/core/parse.hpp"
#include "cmtm/derivatives/quantity.hpp"
#include "cmtm/derivatives/suleiman.hpp"
#include "commands/commands.hpp"
#include "output/build_info.hpp"
#include "output/output_file.hpp"
#include "output/progress.hpp"
#ifdef CMTM_HAVE_PINOCCHIO
#include "pinocchio_peer.hpp"
#endif
#ifdef CMTM_HAVE_MUJOCO
#include "mujoco_peer.hpp"
#endif

namespace cmtm::cli {
namespace {

// Everything one benchmark needs, built before timing so that the timed loop only evaluates.
struct Bench {
  Bench(Model m, std::uint64_t state_seed)
      : model(std::move(m)), state(randomState(model, state_seed)), data(model), cmtm(model), dgc(model), route(model) {
    // The row of Fig. 3 and the cost of Fig. 4 are those of one scalar torque: the first 1-DOF joint (the base
    // joint of an arm, a hip or wheel joint of a floating robot); the first moving joint if there is none.
    for (int i = 0; i < model.numLinks() && first < 0; ++i)
      if (model.link(i).nv == 1) first = i;
    for (int i = 0; i < model.numLinks() && first < 0; ++i)
      if (model.link(i).nv > 0) first = i;
    if (first < 0) throw Error("model '" + model.name() + "' has no moving joint");
    row_quantity = parseQuantity(model, "torque-row:" + model.link(first).joint_name);
    row.resize(model.link(first).nv, 3 * model.nv());
    full.resize(model.nv(), 3 * model.nv());
    cost_one = parseCost(model, "torque:" + model.link(first).joint_name);
    cost_all = parseCost(model, "torque");
    try {
      suleiman = std::make_unique<SuleimanData>(model);
    } catch (const Error&) {
    }
#ifdef CMTM_HAVE_PINOCCHIO
    try {
      pinocchio = std::make_unique<peer::PinocchioPeer>(model);
      pinocchio->prepare(state);
    } catch (const Error&) {
    }
#endif
#ifdef CMTM_HAVE_MUJOCO
    try {
      mujoco = std::make_unique<peer::MujocoPeer>(model);
      mujoco->prepare(state);
      const int c = static_cast<int>(mujoco->comparableCoordinates().size());
      mujoco_block.resize(c, 3 * c);
    } catch (const Error& e) {
      mujoco_refused = e.what();
    }
#endif
  }
  Model model;
  State state;
  RneaData<double> data;
  CmtmData cmtm;
  DgcData dgc;
  JacobianRouteData route;
  std::unique_ptr<SuleimanData> suleiman;
#ifdef CMTM_HAVE_PINOCCHIO
  std::unique_ptr<peer::PinocchioPeer> pinocchio;
#endif
#ifdef CMTM_HAVE_MUJOCO
  std::unique_ptr<peer::MujocoPeer> mujoco;
#endif
  std::string mujoco_refused;    // MuJoCo's reason when it refuses the model
  Eigen::MatrixXd mujoco_block;  // mjd_inverseFD on the coordinates whose conventions agree (c x 3c)
  int first = -1;
  Quantity row_quantity;
  Cost cost_one, cost_all;
  Eigen::MatrixXd row, full;
  VectorXd grad;
};

// One evaluation of a method, the timed unit: it leaves its result in the bench's buffers (b.row, b.full, b.grad,
// b.dgc.gradient, b.route.gradient) and returns one entry so that the work cannot be optimized away. Resolved
// from (figure, name) once, before registration, so the timed loop makes no string comparison.
using TimedMethod = double (*)(Bench&);

// mjd_inverseFD's steps: 1e-6, the value of MuJoCo's own tests and examples (the C API has no default), and the
// forward-difference optimum sqrt(machine epsilon) for quantities of order one.
[[maybe_unused]] constexpr double kMujocoStep = 1e-6, kMujocoTunedStep = 1.5e-8;

double cmtmRow(Bench& b) {
  computeCmtmDerivatives(b.model, b.state, b.cmtm);
  torqueRowJacobian(b.model, b.cmtm, b.first, b.row);
  return b.row(0, 0);
}

// One torque row by reverse mode: the light pass and one DGC reduction with the seed e_first.
double cmtmRowAdjoint(Bench& b) {
  torqueRowAdjoint(b.model, b.state, b.first, b.cmtm, b.dgc, b.row);
  return b.row(0, 0);
}

double cmtmFull(Bench& b) {
  computeCmtmDerivatives(b.model, b.state, b.cmtm);
  torqueJacobian(b.model, b.cmtm, b.full);
  b.row = b.full.middleRows(b.model.link(b.first).v_index, b.model.link(b.first).nv);
  return b.full(0, 0);
}

// Figs. 4 and 5 differ only in the cost: the first joint's torque or all torques.
template <int Figure>
const Cost& figureCost(const Bench& b) {
  return Figure == 4 ? b.cost_one : b.cost_all;
}

template <int Figure>
TimedMethod gradientMethod(const std::string& m) {
  if (m == "dgc") return [](Bench& b) { return dgcGradient(b.model, b.state, figureCost<Figure>(b), b.cmtm, b.dgc); };
  if (m == "jacobian-route")
    return [](Bench& b) { return jacobianRouteGradient(b.model, b.state, figureCost<Figure>(b), b.cmtm, b.route); };
  if (m == "autodiff-grad") return [](Bench& b) { return autodiffGradient(b.model, b.state, figureCost<Figure>(b), b.grad); };
  if (m == "fd-grad") return [](Bench& b) { return finiteDifferenceGradient(b.model, b.state, figureCost<Figure>(b), b.grad); };
  return nullptr;
}

TimedMethod timedMethod(int figure, const std::string& m) {
  if (m == "rnea") return [](Bench& b) { return inverseDynamics(b.model, b.state, b.data)[0]; };
#ifdef CMTM_HAVE_PINOCCHIO
  if (m == "pinocchio-rnea") return [](Bench& b) { return b.pinocchio->timedRnea(); };
  if (m == "pinocchio-full") return [](Bench& b) { return b.pinocchio->timedRneaDerivatives(); };
  if (m == "pinocchio-route") return [](Bench& b) { return b.pinocchio->timedAllTorqueCostGradient(); };
#endif
#ifdef CMTM_HAVE_MUJOCO
  if (m == "mujoco-rnea") return [](Bench& b) { return b.mujoco->timedInverse(); };
  if (m == "mujoco-fd") return [](Bench& b) { return b.mujoco->timedInverseFD(kMujocoStep); };
  if (m == "mujoco-fd-centred")
    return [](Bench& b) { return b.mujoco->timedInverseFD(kMujocoStep) + b.mujoco->timedInverseFD(-kMujocoStep); };
  if (m == "mujoco-fd-tuned") return [](Bench& b) { return b.mujoco->timedInverseFD(kMujocoTunedStep); };
  if (m == "mujoco-fd-route") return [](Bench& b) { return b.mujoco->timedAllTorqueCostGradient(kMujocoStep); };
#endif
  TimedMethod f = nullptr;
  if (figure == 3) {
    if (m == "cmtm-row") f = cmtmRow;
    if (m == "cmtm-row-adjoint") f = cmtmRowAdjoint;
    if (m == "cmtm-full") f = cmtmFull;
    if (m == "suleiman-row")
      f = [](Bench& b) {
        suleimanTorqueRow(b.model, b.state, b.first, *b.suleiman, b.row);
        return b.row(0, 0);
      };
    if (m == "autodiff-row")  // the allocations are part of these references
      f = [](Bench& b) {
        b.row = autodiffJacobian(b.model, b.state, b.row_quantity).jacobian;
        return b.row(0, 0);
      };
    if (m == "fd-row")
      f = [](Bench& b) {
        b.row = finiteDifferenceJacobian(b.model, b.state, b.row_quantity).jacobian;
        return b.row(0, 0);
      };
  } else {
    f = figure == 4 ? gradientMethod<4>(m) : gradientMethod<5>(m);
  }
  if (!f) throw Error("unknown method '" + m + "' for figure " + std::to_string(figure));
  return f;
}

// The result compared across methods (a torque row or a gradient, in our joint order), after one run().
Eigen::MatrixXd evaluate(Bench& b, int figure, const std::string& m) {
#ifdef CMTM_HAVE_PINOCCHIO
  if (m == "pinocchio-rnea") return b.pinocchio->rnea(b.state);
  if (m == "pinocchio-full") {  // mapped from Pinocchio's joint order
    b.pinocchio->rneaDerivatives(b.state, b.full);
    return b.full.middleRows(b.model.link(b.first).v_index, b.model.link(b.first).nv);
  }
  if (m == "pinocchio-route") {
    b.pinocchio->allTorqueCostGradient(b.state, b.grad);
    return b.grad;
  }
#endif
#ifdef CMTM_HAVE_MUJOCO
  if (m == "mujoco-rnea") return b.mujoco->inverse(b.state);
  if (m == "mujoco-fd-route") {
    b.mujoco->allTorqueCostGradient(b.state, kMujocoStep, b.grad);
    return b.grad;
  }
  if (m.rfind("mujoco-fd", 0) == 0) {  // the block of coordinates whose conventions agree
    b.mujoco->inverseDerivativesFD(b.state, m == "mujoco-fd-tuned" ? kMujocoTunedStep : kMujocoStep,
                                   m == "mujoco-fd-centred", b.mujoco_block);
    return b.mujoco_block;
  }
#endif
  timedMethod(figure, m)(b);
  if (m == "rnea") return b.data.tau;
  if (figure == 3) return b.row;
  if (m == "jacobian-route") return b.route.gradient;
  return m == "dgc" ? b.dgc.gradient : b.grad;
}

// Collects the per-repetition CPU times of every run; Google Benchmark writes its own JSON file beside it.
class CaptureReporter : public benchmark::BenchmarkReporter {
 public:
  explicit CaptureReporter(size_t total) : total_(total) {}
  bool ReportContext(const Context&) override { return true; }
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs) {
      if (r.run_type != Run::RT_Iteration) continue;
      if (r.error_occurred) throw Error("benchmark " + r.benchmark_name() + " failed: " + r.error_message);
      Samples& s = samples[r.run_name.function_name];
      s.cpu_ns.push_back(r.GetAdjustedCPUTime());
      s.iterations += r.iterations;
      if (s.cpu_ns.size() == 1) ++done_;
      progress("scale: {}/{} {}", done_, total_, r.run_name.function_name);
    }
  }
  struct Samples {
    std::vector<double> cpu_ns;
    long long iterations = 0;
  };
  std::map<std::string, Samples> samples;

 private:
  size_t total_, done_ = 0;
};

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

std::vector<std::string> figureMethods(int figure) {
  std::vector<std::string> m;
  if (figure == 3)
    m = {"rnea", "cmtm-row", "cmtm-row-adjoint", "cmtm-full", "suleiman-row", "autodiff-row", "fd-row"};
  else
    m = {"rnea", "dgc", "jacobian-route", "autodiff-grad", "fd-grad"};
  if (havePinocchio() && figure == 3) m.insert(m.end(), {"pinocchio-rnea", "pinocchio-full"});
  if (havePinocchio() && figure == 5) m.push_back("pinocchio-route");
  if (haveMujoco() && figure == 3) m.insert(m.end(), {"mujoco-rnea", "mujoco-fd", "mujoco-fd-centred", "mujoco-fd-tuned"});
  if (haveMujoco() && figure == 5) m.push_back("mujoco-fd-route");
  return m;
}

int expectedOrder(int figure, const std::string& m) {
  if (m == "rnea" || m == "cmtm-row" || m == "cmtm-row-adjoint" || m == "dgc" || m == "pinocchio-rnea" ||
      m == "mujoco-rnea")
    return 1;
  if (m == "jacobian-route") return figure == 4 ? 1 : 2;
  return 2;
}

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

// One benchmark to register: a method of a figure on one model, resolved to its callable.
struct Entry {
  int figure;
  std::string method;
  TimedMethod timed;
  std::shared_ptr<Bench> bench;
  double max_rel_err = -1;
};

// CMTM's full torque Jacobian (nv x 3 nv) at the bench's state.
Eigen::MatrixXd evaluateFullJacobian(Bench& b) {
  cmtmFull(b);
  return b.full;
}

// Rows and columns of `full` (nv x 3 nv) on MuJoCo's comparable coordinates (c x 3c); empty without the peer.
Eigen::MatrixXd comparableBlock([[maybe_unused]] const Bench& b, [[maybe_unused]] const Eigen::MatrixXd& full) {
#ifdef CMTM_HAVE_MUJOCO
  const std::vector<int>& c = b.mujoco->comparableCoordinates();
  const int n = static_cast<int>(c.size()), nv = b.model.nv();
  Eigen::MatrixXd out(n, 3 * n);
  for (int p = 0; p < 3; ++p)
    for (int col = 0; col < n; ++col)
      for (int row = 0; row < n; ++row) out(row, p * n + col) = full(c[static_cast<size_t>(row)], p * nv + c[static_cast<size_t>(col)]);
  return out;
#else
  return Eigen::MatrixXd();
#endif
}

// Step 1: a bench per model size and an entry per (figure, method), each checked against the figure's reference
// method outside timing; methods that cannot run on a model are skipped with a note.
std::vector<Entry> prepareEntries(const ScaleConfig& cfg, std::vector<std::string>& notes) {
  std::vector<Entry> entries;
  const std::vector<int> sizes = cfg.model.empty() ? cfg.sizes : std::vector<int>{0};
  for (int n : sizes) {
    ModelOptions mo;
    mo.seed = cfg.model_seed;
    mo.floating_base = cfg.floating_base;
    auto bench = std::make_shared<Bench>(cfg.model.empty() ? makeSerialArm(n, cfg.model_seed) : loadModel(cfg.model, mo),
                                         cfg.state_seed);
    for (int fig : cfg.figures) {
      for (const std::string& m : figureMethods(fig)) {
        if (!cfg.methods.empty() && m != "rnea" && std::find(cfg.methods.begin(), cfg.methods.end(), m) == cfg.methods.end())
          continue;
        if (m == "suleiman-row" && !bench->suleiman) {
          notes.push_back("suleiman-row skipped on " + bench->model.name() + ": it has spherical or free joints");
          continue;
        }
#ifdef CMTM_HAVE_PINOCCHIO
        if (m.rfind("pinocchio-", 0) == 0 && !bench->pinocchio) {
          notes.push_back(m + " skipped on " + bench->model.name() + ": rotation-vector joints (use :tangent)");
          continue;
        }
#endif
#ifdef CMTM_HAVE_MUJOCO
        if (m.rfind("mujoco-", 0) == 0 && !bench->mujoco) {
          notes.push_back(m + " skipped on " + bench->model.name() + ": " + bench->mujoco_refused);
          continue;
        }
        if (m == "mujoco-fd-route" && static_cast<int>(bench->mujoco->comparableCoordinates().size()) != bench->model.nv()) {
          notes.push_back(m + " skipped on " + bench->model.name() + ": a free joint (MuJoCo's gradient is in other coordinates)");
          continue;
        }
#endif
        Entry e{fig, m, timedMethod(fig, m), bench};
        const std::string reference_method = fig == 3 ? "cmtm-row" : "dgc";
        if (m == "mujoco-rnea") {
          const Eigen::MatrixXd value = evaluate(*bench, fig, "rnea"), mine = evaluate(*bench, fig, m);
          e.max_rel_err = (mine - value).cwiseAbs().maxCoeff() / std::max(1.0, value.cwiseAbs().maxCoeff());
        } else if (m.rfind("mujoco-fd", 0) == 0 && m != "mujoco-fd-route") {  // against CMTM's full Jacobian on MuJoCo's comparable block
          const Eigen::MatrixXd mine = evaluate(*bench, fig, m);
          const Eigen::MatrixXd value = comparableBlock(*bench, evaluateFullJacobian(*bench));
          e.max_rel_err = (mine - value).cwiseAbs().maxCoeff() / std::max(1.0, value.cwiseAbs().maxCoeff());
        } else if (m != "rnea" && m != "pinocchio-rnea" && m != reference_method) {
          const Eigen::MatrixXd value = evaluate(*bench, fig, reference_method);
          const Eigen::MatrixXd mine = evaluate(*bench, fig, m);
          e.max_rel_err = (mine - value).cwiseAbs().maxCoeff() / std::max(1.0, value.cwiseAbs().maxCoeff());
        }
        entries.push_back(e);
      }
    }
  }
  return entries;
}

std::string benchmarkName(const Entry& e) { return fmt::format("fig{}/{}/{}", e.figure, e.method, e.bench->model.name()); }

// Step 2: Google Benchmark as a library (flags through a synthetic command line, its JSON into a temporary file):
// registers every entry, runs them, returns Google Benchmark's JSON; the per-repetition times go to `reporter`.
std::string timeEntries(std::vector<Entry>& entries, const ScaleConfig& cfg, CaptureReporter& reporter) {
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
  for (Entry& e : entries) {
    const int nv = e.bench->model.nv();
    benchmark::RegisterBenchmark(benchmarkName(e).c_str(),
                                 [&e, nv](benchmark::State& st) {
                                   const TimedMethod timed = e.timed;
                                   Bench& b = *e.bench;
                                   for (auto _ : st) benchmark::DoNotOptimize(timed(b));
                                   st.counters["n"] = nv;
                                   st.counters["figure"] = e.figure;
                                 })
        ->Unit(benchmark::kNanosecond)
        ->Repetitions(cfg.repetitions)
        ->MinTime(cfg.min_time)
        ->MinWarmUpTime(cfg.min_time / 2);
  }
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::ClearRegisteredBenchmarks();
  progressDone();
  std::ifstream in(gb_out);
  std::stringstream ss;
  ss << in.rdbuf();
  std::remove(gb_out.c_str());
  return ss.str();
}

// Step 3: one row per entry (median, min, max, standard deviation of the repetitions), in figure/method/N order.
std::vector<ScaleRow> collectRows(const std::vector<Entry>& entries, const CaptureReporter& reporter) {
  std::vector<ScaleRow> rows;
  for (const Entry& e : entries) {
    const std::string name = benchmarkName(e);
    const auto it = reporter.samples.find(name);
    if (it == reporter.samples.end()) throw Error("scale: no result for " + name);
    const std::vector<double>& t = it->second.cpu_ns;
    ScaleRow row;
    row.figure = e.figure;
    row.method = e.method;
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
  std::sort(rows.begin(), rows.end(), [](const ScaleRow& a, const ScaleRow& b) {
    if (a.figure != b.figure) return a.figure < b.figure;
    const auto ms = figureMethods(a.figure);
    const auto ia = std::find(ms.begin(), ms.end(), a.method), ib = std::find(ms.begin(), ms.end(), b.method);
    if (ia != ib) return ia < ib;
    return a.n < b.n;
  });
  return rows;
}

// Step 4: log-log least-squares slopes of time against N over the fit range, per figure and method.
std::vector<SlopeFit> fitSlopes(const ScaleConfig& cfg, const std::vector<ScaleRow>& rows) {
  std::vector<SlopeFit> fits;
  for (int fig : cfg.figures)
    for (const std::string& m : figureMethods(fig)) {
      std::vector<double> x, y;
      for (const ScaleRow& r : rows)
        if (r.figure == fig && r.method == m && r.n >= cfg.fit_min_n && r.n <= cfg.fit_max_n) {
          x.push_back(std::log(r.n));
          y.push_back(std::log(cfg.fit_on_min ? r.min_ns : r.median_ns));
        }
      if (x.size() < 2) continue;
      const double k = static_cast<double>(x.size());
      double mx = 0, my = 0;
      for (size_t i = 0; i < x.size(); ++i) mx += x[i] / k, my += y[i] / k;
      double sxx = 0, sxy = 0, syy = 0;
      for (size_t i = 0; i < x.size(); ++i) {
        sxx += (x[i] - mx) * (x[i] - mx);
        sxy += (x[i] - mx) * (y[i] - my);
        syy += (y[i] - my) * (y[i] - my);
      }
      SlopeFit f;
      f.figure = fig;
      f.method = m;
      f.slope = sxy / sxx;
      f.r2 = syy > 0 ? sxy * sxy / (sxx * syy) : 1.0;
      f.expected_order = expectedOrder(fig, m);
      f.points = static_cast<int>(x.size());
      fits.push_back(f);
    }
  return fits;
}

}  // namespace

ScaleResult measureScaling(const ScaleConfig& cfg) {
  ScaleResult result;
  std::vector<Entry> entries = prepareEntries(cfg, result.notes);
  CaptureReporter reporter(entries.size());
  result.benchmark_json = timeEntries(entries, cfg, reporter);
  result.rows = collectRows(entries, reporter);
  if (cfg.model.empty()) result.fits = fitSlopes(cfg, result.rows);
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
    s += fmt::format("{},{},{},{},{:.1f},{:.1f},{:.1f},{:.1f},{},{},{}\n", x.figure, x.method, x.model, x.n, x.median_ns,
                     x.min_ns, x.max_ns, x.stddev_ns, x.iterations, x.repetitions,
                     x.max_rel_err < 0 ? std::string() : fmt::format("{:.3e}", x.max_rel_err));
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
    const ScaleRow* ref = findRow(r, x.figure, x.figure == 3 ? "cmtm-row" : "dgc", x.n);
    const ScaleRow* row = findRow(r, 3, "cmtm-row", x.n);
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
                        const std::vector<std::string>& methods, int repetitions, double min_time, bool quick) {
  ScaleConfig c;
  if (figure == "all")
    c.figures = {3, 4, 5};
  else if (figure == "3" || figure == "4" || figure == "5")
    c.figures = {std::stoi(figure)};
  else
    throw Error("--figure: expected 3, 4, 5 or all, got '" + figure + "'");
  c.model = model;
  if (quick) {
    c.sizes = {10, 20, 40, 80, 160};
    c.repetitions = 3;
    c.min_time = 0.01;
  }
  if (!sizes.empty()) c.sizes = parseSizes(sizes);
  if (!quick || repetitions != 3) c.repetitions = repetitions;
  if (!quick || min_time != 0.05) c.min_time = min_time;
  c.methods = methods;
  for (const std::string& m : methods) {
    bool known = false;
    for (int f : {3, 4, 5})
      for (const std::string& k : figureMethods(f)) known = known || k == m;
    if (!known)
      throw Error("--methods: unknown method '" + m +
                  "' (rnea, cmtm-row, cmtm-row-adjoint, cmtm-full, suleiman-row, autodiff-row, fd-row, dgc, jacobian-route, "
                  "autodiff-grad, fd-grad)");
  }
  if (c.repetitions < 1) throw Error("--repetitions must be at least 1");
  if (!(c.min_time > 0)) throw Error("--min-time must be positive");
  return c;
}

void writeScaleOutputs(OutputBatch& files, const std::string& dir, const ScaleResult& r, const std::string& command_line) {
  files.add(dir + "/scale.json", r.benchmark_json);
  files.add(dir + "/scale.csv", scaleCsv(r));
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
