// The only translation unit that includes CasADi (with Pinocchio's casadi::SX scalar). Links libcasadi and
// libpinocchio_default.
#include "casadi_peer.hpp"

#include <casadi/casadi.hpp>
#include <pinocchio/autodiff/casadi.hpp>
// The scalar type must be declared before Pinocchio's algorithms.
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/rnea.hpp>

#include <algorithm>
#include <array>
#include <chrono>

#include <fmt/core.h>

#include "bench_case.hpp"
#include "cmtm/core/error.hpp"
#include "cmtm/io/json_model.hpp"
#include "compiled_code.hpp"
#include "pinocchio_model.hpp"

namespace cmtm::peer {

namespace {

using SX = casadi::SX;
using CFunction = int (*)(const double** arg, double** res, long long* iw, double* w, int mem);
using CWork = int (*)(long long* sz_arg, long long* sz_res, long long* sz_iw, long long* sz_w);

// Bump when the functions or their generation change: part of the cache key.
constexpr int kGeneratorVersion = 1;
// The full Jacobian's expression graph grows as nv^2 along a chain (serial:20: 3.8 MB of generated C, serial:80:
// 67 MB and 7 s to generate); past this nv it is not built at all, for the virtual machine either.
constexpr int kMaxFullNv = 100;

// One function with its buffers for both backends: the SX virtual machine (casadi::Function's memory-less
// numeric call) and the generated code (its C entry point, sized by its _work function).
struct Evaluator {
  casadi::Function function;
  std::string unavailable;  // why the function was not built ("" when it was)
  long rows = 0, cols = 0;
  Eigen::MatrixXd out;  // column-major, dense: CasADi's layout of a dense output
  // Virtual machine.
  std::vector<const double*> vm_arg;
  std::vector<double*> vm_res;
  std::vector<casadi_int> vm_iw;
  std::vector<double> vm_w;
  // Generated code.
  CompiledCode code;
  CFunction entry = nullptr;
  std::vector<const double*> gen_arg;
  std::vector<double*> gen_res;
  std::vector<long long> gen_iw;
  std::vector<double> gen_w;

  void bindVm(const double* q, const double* v, const double* a) {
    size_t sz_arg = 0, sz_res = 0, sz_iw = 0, sz_w = 0;
    function.sz_work(sz_arg, sz_res, sz_iw, sz_w);
    vm_arg.assign(std::max<size_t>(sz_arg, 3), nullptr);
    vm_res.assign(std::max<size_t>(sz_res, 1), nullptr);
    vm_iw.assign(sz_iw, 0);
    vm_w.assign(sz_w, 0.0);
    vm_arg[0] = q;
    vm_arg[1] = v;
    vm_arg[2] = a;
    vm_res[0] = out.data();
  }
  void bindGenerated(const std::string& symbol, const double* q, const double* v, const double* a) {
    entry = reinterpret_cast<CFunction>(code.library->symbol(symbol));
    const CWork work = reinterpret_cast<CWork>(code.library->symbol(symbol + "_work"));
    long long sz_arg = 0, sz_res = 0, sz_iw = 0, sz_w = 0;
    if (work(&sz_arg, &sz_res, &sz_iw, &sz_w) != 0) throw Error("casadi peer: " + symbol + "_work failed");
    gen_arg.assign(static_cast<size_t>(std::max(sz_arg, 3LL)), nullptr);
    gen_res.assign(static_cast<size_t>(std::max(sz_res, 1LL)), nullptr);
    gen_iw.assign(static_cast<size_t>(sz_iw), 0);
    gen_w.assign(static_cast<size_t>(sz_w), 0.0);
    gen_arg[0] = q;
    gen_arg[1] = v;
    gen_arg[2] = a;
    gen_res[0] = out.data();
  }
  void run(CasadiPeer::Backend b) {
    const int status = b == CasadiPeer::Backend::GeneratedCode
                           ? entry(gen_arg.data(), gen_res.data(), gen_iw.data(), gen_w.data(), 0)
                           : function(vm_arg.data(), vm_res.data(), vm_iw.data(), vm_w.data(), 0);
    if (status != 0) throw Error("casadi peer: evaluation of " + function.name() + " failed");
  }
};

SX column(const Eigen::Matrix<SX, Eigen::Dynamic, 1>& v) {
  SX out = SX::zeros(v.size());
  for (Eigen::Index i = 0; i < v.size(); ++i) out(static_cast<casadi_int>(i)) = v[i];
  return out;
}

}  // namespace

struct CasadiPeer::Impl {
  PinocchioModelOf built;
  int figure_v = 0, figure_nv = 0;  // Pinocchio's velocity index and size of the figure joint
  Eigen::VectorXd q, v, a;          // the prepared state, Pinocchio's order
  std::array<Evaluator, kFunctions> eval;
  VectorXd tau;
  bool generate_code = false;
  explicit Impl(PinocchioModelOf b) : built(std::move(b)) {}
  Backend best(Function f) const {
    return eval[static_cast<size_t>(f)].entry ? Backend::GeneratedCode : Backend::VirtualMachine;
  }
};

const char* CasadiPeer::name(Function f) {
  switch (f) {
    case Function::Rnea: return "rnea";
    case Function::Full: return "full";
    case Function::Row: return "row";
    case Function::GradientAll: return "gradient-all";
    case Function::GradientOne: return "gradient-one";
  }
  return "";
}

CasadiPeer::CasadiPeer(const Model& m, bool generate_code)
    : impl_(std::make_unique<Impl>(buildPinocchioModel(m, "casadi peer"))) {
  Impl& p = *impl_;
  const pinocchio::Model& pm = p.built.model;
  const int first = methods::figureLink(m);
  if (first < 0) throw Error("casadi peer: model '" + m.name() + "' has no moving joint");
  p.figure_v = p.built.v_of_ours[static_cast<size_t>(m.link(first).v_index)];
  p.figure_nv = m.link(first).nv;

  // The symbolic RNEA, once at q and once at q (+) dq for the derivatives.
  using VectorSX = Eigen::Matrix<SX, Eigen::Dynamic, 1>;
  const pinocchio::ModelTpl<SX> cm = pm.cast<SX>();
  pinocchio::DataTpl<SX> cd(cm);
  const SX q = SX::sym("q", pm.nq), dq = SX::sym("dq", pm.nv), v = SX::sym("v", pm.nv), a = SX::sym("a", pm.nv);
  VectorSX qe(pm.nq), dqe(pm.nv), ve(pm.nv), ae(pm.nv), q_plus(pm.nq);
  for (int i = 0; i < pm.nq; ++i) qe[i] = q(i);
  for (int i = 0; i < pm.nv; ++i) dqe[i] = dq(i), ve[i] = v(i), ae[i] = a(i);
  const SX tau = column(pinocchio::rnea(cm, cd, qe, ve, ae));
  pinocchio::integrate(cm, qe, dqe, q_plus);
  const SX tau_d = column(pinocchio::rnea(cm, cd, q_plus, ve, ae));
  const SX x = SX::vertcat({dq, v, a});
  const SX tau_j = tau_d(casadi::Slice(p.figure_v, p.figure_v + p.figure_nv));
  SX row = SX::zeros(p.figure_nv, 3 * pm.nv);
  for (int k = 0; k < p.figure_nv; ++k) row(k, casadi::Slice()) = SX::jtimes(tau_j(k), x, SX(1.0), true).T();
  const SX one(1.0);
  const bool with_full = pm.nv <= kMaxFullNv;
  std::array<SX, kFunctions> outputs = {
      tau,
      with_full ? SX::jacobian(tau_d, x) : SX(),
      row,
      SX::jtimes(0.5 * SX::dot(tau_d, tau_d), x, one, true),
      SX::jtimes(0.5 * SX::dot(tau_j, tau_j), x, one, true),
  };
  const SX zero = SX::zeros(pm.nv);
  p.q.setZero(pm.nq);
  p.v.setZero(pm.nv);
  p.a.setZero(pm.nv);
  for (int f = 0; f < kFunctions; ++f) {
    Evaluator& e = p.eval[static_cast<size_t>(f)];
    if (f == static_cast<int>(Function::Full) && !with_full) {
      e.unavailable = fmt::format("the full Jacobian's expression graph grows as nv^2; it is built up to nv {} (this "
                                  "model: {})",
                                  kMaxFullNv, pm.nv);
      continue;
    }
    // At dq = 0: the derivatives in the tangent space at q, with the zeros folded by CasADi's simplification.
    SX out = SX::densify(f == 0 ? outputs[0] : SX::substitute(outputs[static_cast<size_t>(f)], dq, zero));
    std::string fname = std::string("cmtm_casadi_") + name(static_cast<Function>(f));
    std::replace(fname.begin(), fname.end(), '-', '_');  // a C identifier: the generated entry point
    e.function = casadi::Function(fname, {q, v, a}, {out}, {"q", "v", "a"}, {"out"});
    e.rows = static_cast<long>(out.size1());
    e.cols = static_cast<long>(out.size2());
    e.out.setZero(e.rows, e.cols);
    e.bindVm(p.q.data(), p.v.data(), p.a.data());
  }
  for (int k = 0; k < m.nv(); ++k) all_coordinates_.push_back(k);
  if (!generate_code) return;
  p.generate_code = true;

  // Generated code, one library per function, keyed by the model's full content and the generator.
  const CompileSettings settings = compileSettings();
  const std::string model_key = modelToJson(m).dump() +
                                fmt::format("\ncasadi {}, pinocchio {}, cmtm generator {}\n", casadi::CasadiMeta::version(),
                                            PINOCCHIO_VERSION, kGeneratorVersion);
  for (int f = 0; f < kFunctions; ++f) {
    Evaluator& e = p.eval[static_cast<size_t>(f)];
    if (!e.unavailable.empty()) continue;
    const std::string symbol = e.function.name();
    e.code = compileCached(model_key + "function: " + symbol + "\n",
                           [&](const std::string& c_path) {
                             const size_t slash = c_path.find_last_of('/');
                             casadi::CodeGenerator gen(c_path.substr(slash + 1), casadi::Dict{{"with_header", false}});
                             gen.add(e.function);
                             gen.generate(c_path.substr(0, slash + 1));
                           },
                           settings);
    if (e.code.library) e.bindGenerated(symbol, p.q.data(), p.v.data(), p.a.data());
  }
}

CasadiPeer::~CasadiPeer() = default;

void CasadiPeer::prepare(const State& s) {
  Impl& p = *impl_;
  Eigen::VectorXd q, v, a;
  p.built.toPinocchio(s, q, v, a);
  // Copied into the bound buffers: the evaluators hold their addresses.
  p.q = q;
  p.v = v;
  p.a = a;
}

std::string CasadiPeer::virtualMachineRefusal(Function f) const { return impl_->eval[static_cast<size_t>(f)].unavailable; }

std::string CasadiPeer::generatedCodeRefusal(Function f) const {
  const Evaluator& e = impl_->eval[static_cast<size_t>(f)];
  if (e.entry) return "";
  if (!e.unavailable.empty()) return e.unavailable;
  return e.code.refusal.empty() ? "this session has no generated code" : e.code.refusal;
}

double CasadiPeer::timed(Function f, Backend b) {
  Evaluator& e = impl_->eval[static_cast<size_t>(f)];
  e.run(b);
  return e.out(0, 0);
}

Eigen::MatrixXd CasadiPeer::value(Function f, Backend b, const State& state) {
  Impl& p = *impl_;
  prepare(state);
  if (b == Backend::GeneratedCode && !p.eval[static_cast<size_t>(f)].entry)
    throw Error("casadi peer: no generated code for " + std::string(name(f)) + ": " + generatedCodeRefusal(f));
  if (!virtualMachineRefusal(f).empty())
    throw Error("casadi peer: no " + std::string(name(f)) + " function: " + virtualMachineRefusal(f));
  timed(f, b);
  const Eigen::MatrixXd& r = p.eval[static_cast<size_t>(f)].out;
  const std::vector<int>& pv = p.built.v_of_ours;
  const long nv = static_cast<long>(pv.size()), pnv = p.built.model.nv;
  const auto col = [&](long ours) { return (ours / nv) * pnv + pv[static_cast<size_t>(ours % nv)]; };
  switch (f) {
    case Function::Rnea: {
      Eigen::MatrixXd out(nv, 1);
      for (long k = 0; k < nv; ++k) out(k, 0) = r(pv[static_cast<size_t>(k)], 0);
      return out;
    }
    case Function::GradientAll:
    case Function::GradientOne: {
      Eigen::MatrixXd out(3 * nv, 1);
      for (long k = 0; k < 3 * nv; ++k) out(k, 0) = r(col(k), 0);
      return out;
    }
    case Function::Row: {
      Eigen::MatrixXd out(r.rows(), 3 * nv);
      for (long c = 0; c < 3 * nv; ++c) out.col(c) = r.col(col(c));
      return out;
    }
    case Function::Full: {
      Eigen::MatrixXd out(nv, 3 * nv);
      for (long row = 0; row < nv; ++row)
        for (long c = 0; c < 3 * nv; ++c) out(row, c) = r(pv[static_cast<size_t>(row)], col(c));
      return out;
    }
  }
  return {};
}

const VectorXd& CasadiPeer::rnea(const State& state) {
  Impl& p = *impl_;
  p.tau = value(Function::Rnea, p.best(Function::Rnea), state).col(0);
  return p.tau;
}

void CasadiPeer::torqueDerivatives(const State& state, Eigen::Ref<Eigen::MatrixXd> out) {
  out = value(Function::Full, impl_->best(Function::Full), state);
}

std::vector<PeerSetupCost> CasadiPeer::setupCosts() const {
  std::vector<PeerSetupCost> out;
  for (int f = 0; f < kFunctions; ++f) {
    const Evaluator& e = impl_->eval[static_cast<size_t>(f)];
    if (!impl_->generate_code) continue;
    if (!e.unavailable.empty()) {
      out.push_back({name(static_cast<Function>(f)), 0, 0, false, 0, e.unavailable});
      continue;
    }
    out.push_back({name(static_cast<Function>(f)), e.code.generate_s, e.code.compile_s, e.code.cached, e.code.code_bytes,
                   e.code.refusal});
  }
  return out;
}

JacobianResult casadiJacobian(const Model& model, const State& state, const Quantity& q) {
  if (q.kind != QuantityKind::Torque && q.kind != QuantityKind::TorqueRow) return torqueQuantity(model, q, {}, {}, "casadi");
  CasadiPeer peer(model);
  Eigen::MatrixXd full(model.nv(), 3 * model.nv());
  peer.torqueDerivatives(state, full);
  return torqueQuantity(model, q, peer.rnea(state), full, "casadi");
}

PeerInfo casadiPeerInfo() {
  return {"casadi", casadi::CasadiMeta::version(), [](const Model& model) -> std::unique_ptr<Peer> {
            return std::make_unique<CasadiPeer>(model);
          }};
}

}  // namespace cmtm::peer
