#include "generated_cmtm.hpp"

#include <algorithm>
#include <chrono>
#include <fstream>

#include "cmtm/core/error.hpp"
#include "cmtm/core/version.hpp"
#include "cmtm/derivatives/cmtm_derivatives.hpp"
#include "bench_case.hpp"

namespace cmtm::peer {

std::string GeneratedCmtm::generatorVersion() {
  // Bump the number when the generated functions change: with the library's version, part of the cache key.
  return std::string("cmtm ") + version() + ", generator 2";
}

namespace {

using Call3 = void (*)(const double*, const double*, const double*, double*);
using Cost3 = double (*)(const double*, const double*, const double*, double*);
using Call4 = void (*)(const double*, const double*, const double*, const double*, double*);
using Call5 = void (*)(const double*, const double*, const double*, double*, double*);
using Call6 = void (*)(const double*, const double*, const double*, const double*, const double*, double*);
using Call9 = void (*)(const double*, const double*, const double*, const double*, const double*, const double*,
                       const double*, const double*, double*);
using Abi = int (*)();

CodegenFunction functionAt(int k) { return static_cast<CodegenFunction>(k); }

}  // namespace

std::vector<CodegenFunction> GeneratedCmtm::benchFunctions() {
  return {CodegenFunction::Rnea,        CodegenFunction::Row,       CodegenFunction::GradientAll,
          CodegenFunction::GradientOne, CodegenFunction::TorqueVjp, CodegenFunction::Full};
}

GeneratedCmtm::GeneratedCmtm(const Model& model, int row_link, const CompileSettings& settings,
                             const std::vector<CodegenFunction>& functions)
    : model_(model), row_link_(row_link) {
  // generateCmtmFunction refuses what it cannot specialize (and a row link without a joint) on the first function.
  const int nv = model.nv();
  q_ = VectorXd::Zero(model.nq());
  dq_ = ddq_ = tau_ = VectorXd::Zero(nv);
  grad_ = VectorXd::Zero(3 * nv);
  for (int k = 0; k < nv; ++k) all_coordinates_.push_back(k);
  for (int k = 0; k < kCodegenFunctions; ++k) {
    const CodegenFunction f = functionAt(k);
    Entry& e = entries_[static_cast<size_t>(k)];
    if (std::find(functions.begin(), functions.end(), f) == functions.end()) {
      e.refusal = "not requested";
      continue;
    }
    e.requested = true;
    if (f == CodegenFunction::Full && nv > kMaxFullNv) {
      e.refusal = "the full Jacobian is generated up to nv " + std::to_string(kMaxFullNv) + " (its code grows as nv^2)";
      continue;
    }
    // Keyed by the generated source itself (the model's constants are in it): a changed model or generator never
    // meets a stale library, whether or not the generator's version was bumped. Generating costs milliseconds to a
    // few seconds; it is this run's time, reported as generate_s.
    const auto start = std::chrono::steady_clock::now();
    const GeneratedFunction g = generateCmtmFunction(model, f, row_link);
    const double generate_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    e.operations = g.operations;
    // gcc's time grows with the operations, not the bytes, and in parts of kPartOperations (expression_graph.hpp)
    // about linearly (Talos' gradient, 20743 operations: 3.3 s at -O3 here; serial:20's full Jacobian, 135410
    // operations: 30 s): a function over kOperationsPerMb per MB of the cap is refused before the compiler runs, and
    // the cap on bytes, calibrated on CasADi's code in one function, does not apply to ours.
    const double max_operations = kOperationsPerMb * settings.max_code_mb;
    if (g.operations > max_operations) {
      e.refusal = std::to_string(g.operations) + " operations of generated code, over the cap of " +
                  std::to_string(static_cast<long long>(max_operations)) +
                  " that compiles within the budget (CMTM_CODEGEN_MAX_MB scales it)";
      continue;
    }
    CompileSettings parted = settings;
    parted.max_code_mb = kUncappedMb;
    e.code = compileCached(generatorVersion() + "\nfunction: " + codegenSymbol(f) + "\n" + g.source,
                           [&](const std::string& path) {
                             std::ofstream out(path, std::ios::binary);
                             out << g.source;
                             if (!out) throw Error("cmtm-gen: cannot write " + path);
                           },
                           parted);
    e.code.generate_s = generate_s;
    if (!e.code.library) {
      e.refusal = e.code.refusal;
      continue;
    }
    const Abi abi = reinterpret_cast<Abi>(e.code.library->symbol("cmtm_gen_abi"));
    if (abi() != kCmtmCodegenAbi)
      throw Error("cmtm-gen: " + e.code.directory + " has ABI " + std::to_string(abi()) + ", expected " +
                  std::to_string(kCmtmCodegenAbi));
    e.symbol = e.code.library->symbol(codegenSymbol(f));
  }
}

void GeneratedCmtm::prepare(const State& state) {
  validateState(model_, state);
  q_ = state.q;
  dq_ = state.dq;
  ddq_ = state.ddq;
}

std::string GeneratedCmtm::refusal(CodegenFunction f) const { return entry(f).refusal; }

void* GeneratedCmtm::require(CodegenFunction f) const {
  const Entry& e = entry(f);
  if (!e.symbol) throw Error("cmtm-gen: no compiled " + std::string(toString(f)) + ": " + e.refusal);
  return e.symbol;
}

double GeneratedCmtm::timed(CodegenFunction f) {
  void* s = require(f);
  const double *q = q_.data(), *dq = dq_.data(), *ddq = ddq_.data();
  const int nv = model_.nv();
  switch (f) {
    case CodegenFunction::Rnea:
      reinterpret_cast<Call3>(s)(q, dq, ddq, tau_.data());
      return tau_[0];
    case CodegenFunction::Row:
      out_.resize(model_.link(row_link_).nv, 3 * nv);
      reinterpret_cast<Call3>(s)(q, dq, ddq, out_.data());
      return out_(0, 0);
    case CodegenFunction::Full:
      out_.resize(nv, 3 * nv);
      reinterpret_cast<Call3>(s)(q, dq, ddq, out_.data());
      return out_(0, 0);
    case CodegenFunction::GradientAll:
    case CodegenFunction::GradientOne: return reinterpret_cast<Cost3>(s)(q, dq, ddq, grad_.data());
    case CodegenFunction::TorqueVjp:
      torqueVjp(tau_, grad_);
      return grad_[0];
    case CodegenFunction::PosesTorques:
      out_.resize(12, model_.numLinks());
      posesTorques(q, dq, ddq, tau_.data(), out_.data());
      return tau_[0];
    case CodegenFunction::SeedVjp:
      out_ = Eigen::MatrixXd::Zero(6, model_.numLinks());
      seedVjp(q, dq, ddq, tau_.data(), out_.data(), grad_.data());
      return grad_[0];
    case CodegenFunction::JetSeedVjp: {
      out_ = Eigen::MatrixXd::Zero(6, 3 * model_.numLinks() + 1);
      const double* g = out_.data();
      const int links = model_.numLinks();
      jetSeedVjp(q, dq, ddq, tau_.data(), g, g + 6 * links, g + 12 * links, g + 18 * links, grad_.data());
      return grad_[0];
    }
  }
  return 0;
}

void GeneratedCmtm::posesTorques(const double* q, const double* dq, const double* ddq, double* tau,
                                 double* poses) const {
  reinterpret_cast<Call5>(require(CodegenFunction::PosesTorques))(q, dq, ddq, tau, poses);
}

void GeneratedCmtm::seedVjp(const double* q, const double* dq, const double* ddq, const double* lambda,
                            const double* gx, double* grad) const {
  reinterpret_cast<Call6>(require(CodegenFunction::SeedVjp))(q, dq, ddq, lambda, gx, grad);
}

void GeneratedCmtm::jetSeedVjp(const double* q, const double* dq, const double* ddq, const double* lambda,
                               const double* gx, const double* gv, const double* ga, const double* gw,
                               double* grad) const {
  reinterpret_cast<Call9>(require(CodegenFunction::JetSeedVjp))(q, dq, ddq, lambda, gx, gv, ga, gw, grad);
}

void GeneratedCmtm::torqueVjp(const VectorXd& lambda, VectorXd& grad) {
  void* s = require(CodegenFunction::TorqueVjp);
  if (lambda.size() != model_.nv()) throw Error("cmtm-gen: lambda must have nv entries");
  grad.resize(3 * model_.nv());
  reinterpret_cast<Call4>(s)(q_.data(), dq_.data(), ddq_.data(), lambda.data(), grad.data());
}

Eigen::MatrixXd GeneratedCmtm::value(CodegenFunction f, const State& state) {
  prepare(state);
  timed(f);
  switch (f) {
    case CodegenFunction::Rnea: return tau_;
    case CodegenFunction::Row:
    case CodegenFunction::Full: return out_;
    case CodegenFunction::PosesTorques: return tau_;
    default: return grad_;
  }
}

const VectorXd& GeneratedCmtm::rnea(const State& state) {
  value(CodegenFunction::Rnea, state);
  return tau_;
}

void GeneratedCmtm::torqueDerivatives(const State& state, Eigen::Ref<Eigen::MatrixXd> out) {
  out = value(CodegenFunction::Full, state);
}

std::vector<PeerSetupCost> GeneratedCmtm::setupCosts() const {
  std::vector<PeerSetupCost> out;
  for (int k = 0; k < kCodegenFunctions; ++k) {
    const Entry& e = entries_[static_cast<size_t>(k)];
    if (!e.requested) continue;
    out.push_back({toString(functionAt(k)), e.code.generate_s, e.code.compile_s, e.code.cached, e.code.code_bytes,
                   e.refusal});
  }
  return out;
}

namespace {

// Whether any of `seeds` is nonzero.
bool anySeed(const std::vector<Vector6d>& seeds) {
  for (const Vector6d& g : seeds)
    if (g.any()) return true;
  return false;
}

}  // namespace

std::vector<CodegenFunction> GeneratedSamplePass::functionsOf(Scope scope) {
  if (scope == Scope::PosesTorques) return {CodegenFunction::PosesTorques, CodegenFunction::SeedVjp};
  return {CodegenFunction::JetSeedVjp};
}

// The functions have no row; the generator still wants a moving joint's link for it (the figures' one).
GeneratedSamplePass::GeneratedSamplePass(const Model& model, Scope scope, const CompileSettings& settings)
    : scope_(scope),
      code_(model, methods::figureLink(model), settings, functionsOf(scope)),
      links_(model.numLinks()) {}

std::string GeneratedSamplePass::refusal() const {
  for (CodegenFunction f : functionsOf(scope_))
    if (!code_.refusal(f).empty()) return std::string(toString(f)) + ": " + code_.refusal(f);
  return "";
}

void GeneratedSamplePass::prepare(const State& state, CmtmData& data) const {
  if (scope_ == Scope::JetsAndWrench) {
    computeCmtmDynamics(code_.model(), state, data);
    return;
  }
  thread_local std::vector<double> poses;
  poses.resize(static_cast<size_t>(12 * links_));
  code_.posesTorques(state.q.data(), state.dq.data(), state.ddq.data(), data.tau.data(), poses.data());
  for (int j = 0; j < links_; ++j) {
    const double* p = poses.data() + 12 * j;
    Pose3d& T = data.oXi[static_cast<size_t>(j)].T;
    T.R = Eigen::Map<const Matrix3d>(p);
    T.p = Eigen::Map<const Vector3d>(p + 9);
  }
}

void GeneratedSamplePass::gradient(const State& state, const CostSeeds& seeds, VectorXd& gradient) const {
  // The seeds outside the scope must be zero (a cost that set them would otherwise get a wrong gradient): O(N)
  // tests, against the O(N) generated pass.
  const bool jets = scope_ == Scope::JetsAndWrench;
  if (seeds.any_joint_force || anySeed(seeds.g_f) || anySeed(seeds.g_J) ||
      (!jets && (seeds.any_wrench || seeds.g_w.any() || anySeed(seeds.g_v) || anySeed(seeds.g_a))))
    throw Error(std::string("cmtm-gen: a cost seeded ") +
                (jets ? "joint or inertial forces" : "more than torques and link poses") + ", which the generated " +
                (jets ? "jet-seed-vjp" : "seed-vjp") + " does not read");
  // The per-link seeds are contiguous arrays of Vector6d (no padding): the 6 links doubles the functions read.
  static_assert(sizeof(Vector6d) == 6 * sizeof(double), "Vector6d must be 6 packed doubles");
  const double *q = state.q.data(), *dq = state.dq.data(), *ddq = state.ddq.data();
  if (jets)
    code_.jetSeedVjp(q, dq, ddq, seeds.g_tau.data(), seeds.g_x.data()->data(), seeds.g_v.data()->data(),
                     seeds.g_a.data()->data(), seeds.g_w.data(), gradient.data());
  else
    code_.seedVjp(q, dq, ddq, seeds.g_tau.data(), seeds.g_x.data()->data(), gradient.data());
}

}  // namespace cmtm::peer
