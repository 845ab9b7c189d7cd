#include "method_registry.hpp"

#include "cmtm/core/error.hpp"

namespace cmtm::methods {

const char* toString(Computes c) {
  switch (c) {
    case Computes::Rnea: return "rnea";
    case Computes::TorqueRow: return "torque-row";
    case Computes::TorqueJacobian: return "torque-jacobian";
    case Computes::CostGradient: return "cost-gradient";
    case Computes::AllTorqueCostGradient: return "all-torque-cost-gradient";
    case Computes::AnyQuantity: return "any-quantity";
    case Computes::ForwardDynamics: return "forward-dynamics";
    case Computes::ForwardDynamicsRow: return "forward-dynamics-row";
    case Computes::ForwardDynamicsJacobian: return "forward-dynamics-jacobian";
    case Computes::AccelerationCostGradient: return "acceleration-cost-gradient";
    case Computes::StepJacobians: return "step-jacobians";
    case Computes::TorqueHessianVector: return "torque-hessian-vector";
    case Computes::TorqueHessian: return "torque-hessian";
  }
  return "unknown";
}

double toleranceValue(Tolerance t) {
  switch (t) {
    case Tolerance::Rounding: return 1e-12;
    case Tolerance::Analytic: return 1e-9;
    case Tolerance::FiniteDifference: return 1e-5;
    case Tolerance::Unchecked: return -1.0;
  }
  return -1.0;
}

const char* toString(Tolerance t) {
  switch (t) {
    case Tolerance::Rounding: return "rounding";
    case Tolerance::Analytic: return "analytic";
    case Tolerance::FiniteDifference: return "finite-difference";
    case Tolerance::Unchecked: return "unchecked";
  }
  return "unknown";
}

const char* figureReference(int figure) {
  return figure == 3   ? "cmtm-row"
         : figure == 6 ? "cmtm-fd-row"
         : figure == 7 ? "cmtm-step"
         : figure == 8 ? "cmtm-torque-hessian"
                       : "dgc";
}

void BenchMethod::requireWithinSize(const Model& model) const {
  if (max_nv > 0 && model.nv() > max_nv)
    throw Error("method " + name + ": model '" + model.name() + "' has nv = " + std::to_string(model.nv()) +
                ", over this reference's bound of " + std::to_string(max_nv) +
                " (its cost grows as nv^2: about 15 s at nv = 2000); the cmtm methods have no bound");
}

bool BenchMethod::inFigure(int figure) const {
  const int k = figure - kFirstFigure;
  return k >= 0 && k < kFigures && timed[static_cast<size_t>(k)] != nullptr;
}

void MethodRegistry::add(BenchMethod method) {
  if (find(method.name)) throw Error("method registry: '" + method.name + "' registered twice");
  for (const std::string& a : method.aliases)
    if (find(a)) throw Error("method registry: alias '" + a + "' of '" + method.name + "' is taken");
  if (method.isPeer() && !hasPeer(method.provider))
    throw Error("method registry: '" + method.name + "' of unregistered peer '" + method.provider + "'");
  methods_.push_back(std::move(method));
}

void MethodRegistry::addPeer(peer::PeerInfo info) { peers_.push_back(std::move(info)); }

void MethodRegistry::addUnavailablePeer(const std::string& name, const std::string& how) {
  unavailable_.push_back(name + ": not in this build (" + how + ")");
}

int MethodRegistry::peerIndex(const std::string& name) const {
  for (size_t k = 0; k < peers_.size(); ++k)
    if (peers_[k].name == name) return static_cast<int>(k);
  return -1;
}

const BenchMethod* MethodRegistry::find(const std::string& name) const {
  for (const BenchMethod& m : methods_) {
    if (m.name == name) return &m;
    for (const std::string& a : m.aliases)
      if (a == name) return &m;
  }
  return nullptr;
}

std::string MethodRegistry::names(bool (*usable)(const BenchMethod&)) const {
  std::string s;
  for (const BenchMethod& m : methods_)
    if (usable(m)) s += (s.empty() ? "" : ", ") + m.name;
  return s;
}

const BenchMethod& MethodRegistry::get(const std::string& name, bool (*usable)(const BenchMethod&),
                                       const std::string& what) const {
  const BenchMethod* m = find(name);
  if (m && usable(*m)) return *m;
  std::string msg = what + ": unknown method '" + name + "' (expected one of: " + names(usable) + ")";
  for (const std::string& u : unavailable_) msg += "; " + u;
  throw Error(msg);
}

std::vector<const BenchMethod*> MethodRegistry::figureMethods(int figure) const {
  std::vector<const BenchMethod*> out;
  for (const BenchMethod& m : methods_)
    if (m.inFigure(figure)) out.push_back(&m);
  return out;
}

bool isTimed(const BenchMethod& m) {
  for (int f = kFirstFigure; f < kFirstFigure + kFigures; ++f)
    if (m.inFigure(f)) return true;
  return false;
}
bool givesJacobians(const BenchMethod& m) { return m.jacobian != nullptr; }
bool givesGradients(const BenchMethod& m) { return m.gradient != nullptr; }
bool givesHessians(const BenchMethod& m) { return m.hessian != nullptr; }

}  // namespace cmtm::methods
