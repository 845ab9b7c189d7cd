// CasADi's methods in the registry: Pinocchio's RNEA differentiated by CasADi, evaluated as generated code compiled
// per model (casadi-*) and on CasADi's SX virtual machine (casadi-vm-*). casadi_peer.hpp says what each computes.
#include "bench_case.hpp"
#include "casadi_peer.hpp"
#include "peer_methods.hpp"
#include "pinocchio_peer.hpp"

namespace cmtm::peer {
namespace {

using methods::BenchCase;
using methods::BenchMethod;
using Backend = CasadiPeer::Backend;
using Function = CasadiPeer::Function;

CasadiPeer& casadi(Peer* p) { return *static_cast<CasadiPeer*>(p); }

template <Function F, Backend B>
double timed(BenchCase&, Peer* p) {
  return casadi(p).timed(F, B);
}
// Figs. 4 and 5: the gradient of the figure's cost (one joint's torque, all torques).
template <Backend B>
double timedGradient4(BenchCase&, Peer* p) {
  return casadi(p).timed(Function::GradientOne, B);
}
template <Backend B>
double timedGradient5(BenchCase&, Peer* p) {
  return casadi(p).timed(Function::GradientAll, B);
}

Eigen::MatrixXd rneaValue(BenchCase& b, Peer* p, int) { return casadi(p).value(Function::Rnea, Backend::GeneratedCode, b.state); }
template <Backend B>
Eigen::MatrixXd rowValue(BenchCase& b, Peer* p, int) {
  return casadi(p).value(Function::Row, B, b.state);
}
// The full Jacobian is compared on the figure's row.
template <Backend B>
Eigen::MatrixXd fullValue(BenchCase& b, Peer* p, int) {
  return casadi(p).value(Function::Full, B, b.state).middleRows(b.model.link(b.first).v_index, b.model.link(b.first).nv);
}
template <Backend B>
Eigen::MatrixXd gradientValue(BenchCase& b, Peer* p, int figure) {
  return casadi(p).value(figure == 4 ? Function::GradientOne : Function::GradientAll, B, b.state);
}

// Generated-code methods run where their function compiled within the budget.
template <Function F>
std::string generatedRefusal(const BenchCase&, Peer* p) {
  return casadi(p).generatedCodeRefusal(F);
}
std::string fullVmRefusal(const BenchCase&, Peer* p) { return casadi(p).virtualMachineRefusal(Function::Full); }
std::string gradientRefusal(const BenchCase&, Peer* p) {
  const std::string one = casadi(p).generatedCodeRefusal(Function::GradientOne);
  return one.empty() ? casadi(p).generatedCodeRefusal(Function::GradientAll) : one;
}

// eval and validate: the virtual machine (the same expressions as the generated code, no compiler needed).
JacobianResult quantityJacobian(const Model& model, const State& state, const Quantity& q, double) {
  if (q.kind != QuantityKind::Torque && q.kind != QuantityKind::TorqueRow) return torqueQuantity(model, q, {}, {}, "casadi");
  CasadiPeer peer(model, false);
  Eigen::MatrixXd full = peer.value(Function::Full, Backend::VirtualMachine, state);
  return torqueQuantity(model, q, peer.value(Function::Rnea, Backend::VirtualMachine, state).col(0), full, "casadi");
}
std::string modelRefusal(const Model& model) { return pinocchioModelRefusal(model); }

}  // namespace

void addCasadiMethods(methods::MethodRegistry& r) {
  using methods::Compared;
  using methods::Computes;
  using methods::Tolerance;
  r.addPeer(casadiPeerInfo());
  constexpr Backend G = Backend::GeneratedCode, V = Backend::VirtualMachine;

  BenchMethod m("casadi-rnea", Computes::Rnea, "casadi", "Pinocchio's rnea on casadi::SX, CasADi's generated C code",
                {"CasADi codegen rnea", "tab:pink", "o"});
  m.tolerance = Tolerance::Unchecked;
  m.timed = {timed<Function::Rnea, G>, nullptr, nullptr};
  m.order = {1, 0, 0};
  m.value = rneaValue;
  m.refusal = generatedRefusal<Function::Rnea>;
  r.add(m);

  m = BenchMethod("casadi-full", Computes::TorqueJacobian, "casadi",
                  "CasADi's jacobian of Pinocchio's RNEA on casadi::SX, generated C code (eval and validate: the SX "
                  "virtual machine; torque and torque-row; tangent joints only)",
                  {"CasADi codegen full Jacobian", "tab:pink", "P"});
  m.tolerance = Tolerance::Rounding;
  m.timed = {timed<Function::Full, G>, nullptr, nullptr};
  m.order = {2, 0, 0};
  m.value = fullValue<G>;
  m.compared = Compared::FigureReference;
  m.refusal = generatedRefusal<Function::Full>;
  m.jacobian = quantityJacobian;
  m.jacobian_refusal = modelRefusal;
  m.validation_pair = "cmtm-casadi";
  m.handles_quantity = isTorqueQuantity;
  m.aliases = {"casadi"};
  r.add(m);

  m = BenchMethod("casadi-row", Computes::TorqueRow, "casadi",
                  "one torque row by CasADi's reverse mode (jtimes) through Pinocchio's RNEA, generated C code",
                  {"CasADi codegen row (reverse mode)", "deeppink", "*"});
  m.tolerance = Tolerance::Rounding;
  m.timed = {timed<Function::Row, G>, nullptr, nullptr};
  m.order = {1, 0, 0};
  m.value = rowValue<G>;
  m.compared = Compared::FigureReference;
  m.refusal = generatedRefusal<Function::Row>;
  r.add(m);

  m = BenchMethod("casadi-grad", Computes::CostGradient, "casadi",
                  "the figure cost's gradient by CasADi's reverse mode through Pinocchio's RNEA, generated C code",
                  {"CasADi codegen gradient (reverse mode)", "deeppink", "*"});
  m.tolerance = Tolerance::Rounding;
  m.timed = {nullptr, timedGradient4<G>, timedGradient5<G>};
  m.order = {0, 1, 1};
  m.value = gradientValue<G>;
  m.compared = Compared::FigureReference;
  m.refusal = gradientRefusal;
  r.add(m);

  m = BenchMethod("casadi-vm-full", Computes::TorqueJacobian, "casadi",
                  "CasADi's jacobian of Pinocchio's RNEA on casadi::SX, CasADi's SX virtual machine",
                  {"CasADi SX VM full Jacobian", "plum", "P"});
  m.tolerance = Tolerance::Rounding;
  m.timed = {timed<Function::Full, V>, nullptr, nullptr};
  m.order = {2, 0, 0};
  m.value = fullValue<V>;
  m.compared = Compared::FigureReference;
  m.refusal = fullVmRefusal;
  r.add(m);

  m = BenchMethod("casadi-vm-row", Computes::TorqueRow, "casadi",
                  "one torque row by CasADi's reverse mode, CasADi's SX virtual machine",
                  {"CasADi SX VM row (reverse mode)", "plum", "*"});
  m.tolerance = Tolerance::Rounding;
  m.timed = {timed<Function::Row, V>, nullptr, nullptr};
  m.order = {1, 0, 0};
  m.value = rowValue<V>;
  m.compared = Compared::FigureReference;
  r.add(m);

  m = BenchMethod("casadi-vm-grad", Computes::CostGradient, "casadi",
                  "the figure cost's gradient by CasADi's reverse mode, CasADi's SX virtual machine",
                  {"CasADi SX VM gradient (reverse mode)", "plum", "*"});
  m.tolerance = Tolerance::Rounding;
  m.timed = {nullptr, timedGradient4<V>, timedGradient5<V>};
  m.order = {0, 1, 1};
  m.value = gradientValue<V>;
  m.compared = Compared::FigureReference;
  r.add(m);
}

}  // namespace cmtm::peer
