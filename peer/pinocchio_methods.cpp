// Pinocchio's methods in the registry: rnea, computeRNEADerivatives, and the route a Pinocchio user has to the
// gradient of 1/2 |tau|^2 (the derivatives, then their transpose times tau).
#include "bench_case.hpp"
#include "peer_methods.hpp"
#include "pinocchio_peer.hpp"

namespace cmtm::peer {
namespace {

using methods::BenchCase;
using methods::BenchMethod;

PinocchioPeer& pinocchio(Peer* p) { return *static_cast<PinocchioPeer*>(p); }

double timedRnea(BenchCase&, Peer* p) { return pinocchio(p).timedRnea(); }
double timedFull(BenchCase&, Peer* p) { return pinocchio(p).timedRneaDerivatives(); }
double timedRoute(BenchCase&, Peer* p) { return pinocchio(p).timedAllTorqueCostGradient(); }
double timedAba(BenchCase&, Peer* p) { return pinocchio(p).timedAba(); }
double timedAbaDerivatives(BenchCase&, Peer* p) { return pinocchio(p).timedAbaDerivatives(); }
double timedSecondOrder(BenchCase&, Peer* p) { return pinocchio(p).timedRneaSecondOrder(); }

Eigen::MatrixXd rneaValue(BenchCase& b, Peer* p, int) { return p->rnea(b.state); }
// Mapped from Pinocchio's joint order; compared on the figure's row.
Eigen::MatrixXd fullValue(BenchCase& b, Peer* p, int) {
  p->torqueDerivatives(b.state, b.full);
  return b.full.middleRows(b.model.link(b.first).v_index, b.model.link(b.first).nv);
}
Eigen::MatrixXd routeValue(BenchCase& b, Peer* p, int) {
  pinocchio(p).allTorqueCostGradient(b.state, b.grad);
  return b.grad;
}

// Fig. 6 at our operating point tau = RNEA(state) (ours; Pinocchio's own agrees to rounding), in our order.
Eigen::MatrixXd abaValue(BenchCase& b, Peer* p, int) { return pinocchio(p).forwardDynamics(b.state.q, b.state.dq, b.tau); }
Eigen::MatrixXd abaDerivativesValue(BenchCase& b, Peer* p, int) {
  Eigen::MatrixXd full(b.model.nv(), 3 * b.model.nv());
  pinocchio(p).forwardDynamicsDerivatives(b.state.q, b.state.dq, b.tau, full);
  return full.middleRows(b.model.link(b.first).v_index, b.model.link(b.first).nv);
}

// Fig. 8: ComputeRNEASecondOrderDerivatives contracted with the bench's lambda, moved from Pinocchio's local frame
// to the fixed chart of ours (plus the chart term, toLocalFrameHessian with the gradient's sign flipped: the term is
// linear in the gradient of lambda^T tau, which our product's value part gives).
Eigen::MatrixXd secondOrderValue(BenchCase& b, Peer* p, int) {
  methods::BenchCase::SecondOrder& s = b.secondOrder();
  Eigen::MatrixXd H(3 * b.model.nv(), 3 * b.model.nv());
  pinocchio(p).contractedTorqueHessian(b.state, s.lambda, H);
  torqueHessianVector(b.model, b.state, s.lambda, s.direction, s.data);
  toLocalFrameHessian(b.model, -s.data.gradient, H);
  return H;
}

JacobianResult quantityJacobian(const Model& model, const State& state, const Quantity& q, double) {
  return pinocchioJacobian(model, state, q);
}
std::string modelRefusal(const Model& model) { return pinocchioModelRefusal(model); }

}  // namespace

void addPinocchioMethods(methods::MethodRegistry& r) {
  using methods::Compared;
  using methods::Computes;
  r.addPeer(pinocchioPeerInfo());
  BenchMethod m("pinocchio-rnea", Computes::Rnea, "pinocchio",
                  "Pinocchio's rnea",
                  {"Pinocchio rnea", "tab:olive", "o"});
  m.tolerance = methods::Tolerance::Unchecked;
  m.timed = {timedRnea, nullptr, nullptr};
  m.order = {1, 0, 0};
  m.value = rneaValue;
  r.add(m);

  m = BenchMethod("pinocchio-full", Computes::TorqueJacobian, "pinocchio",
                  "Pinocchio's computeRNEADerivatives (eval and validate: torque and torque-row; forward-dynamics and forward-dynamics-row by computeABADerivatives; tangent joints only)",
                  {"Pinocchio computeRNEADerivatives", "tab:green", "P"});
  m.timed = {timedFull, nullptr, nullptr};
  m.order = {2, 0, 0};
  m.value = fullValue;
  m.compared = Compared::FigureReference;
  m.jacobian = quantityJacobian;
  m.jacobian_refusal = modelRefusal;
  m.validation_pair = "cmtm-pinocchio";
  m.handles_quantity = [](QuantityKind k) { return isTorqueQuantity(k) || isForwardDynamicsQuantity(k); };
  m.aliases = {"pinocchio"};
  r.add(m);

  m = BenchMethod("pinocchio-second-order", Computes::TorqueHessian, "pinocchio",
                  "Pinocchio's ComputeRNEASecondOrderDerivatives (its four nv x nv x nv tensors), compared contracted "
                  "with lambda in the fixed chart",
                  {"Pinocchio ComputeRNEASecondOrderDerivatives", "tab:green", "P"});
  m.timed = {nullptr, nullptr, nullptr, nullptr, nullptr, timedSecondOrder};
  m.order = {0, 0, 0, 0, 0, 3};
  m.value = secondOrderValue;
  m.compared = Compared::FigureReference;
  r.add(m);

  m = BenchMethod("pinocchio-aba", Computes::ForwardDynamics, "pinocchio", "Pinocchio's aba (forward dynamics)",
                  {"Pinocchio aba", "tab:olive", "o"});
  m.tolerance = methods::Tolerance::Unchecked;
  m.timed = {nullptr, nullptr, nullptr, timedAba};
  m.refusal = methods::forwardDynamicsRefusal;
  m.order = {0, 0, 0, 1};
  m.value = abaValue;
  r.add(m);

  m = BenchMethod("pinocchio-fd-full", Computes::ForwardDynamicsJacobian, "pinocchio",
                  "Pinocchio's computeABADerivatives: d ddq/dq, d ddq/dv and M^-1 (compared on the first joint's row)",
                  {"Pinocchio computeABADerivatives", "tab:green", "P"});
  m.timed = {nullptr, nullptr, nullptr, timedAbaDerivatives};
  m.refusal = methods::forwardDynamicsRefusal;
  m.order = {0, 0, 0, 2};
  m.value = abaDerivativesValue;
  m.compared = Compared::FigureReference;
  r.add(m);

  m = BenchMethod("pinocchio-route", Computes::AllTorqueCostGradient, "pinocchio",
                  "Pinocchio's route to the gradient of 1/2 |tau|^2: computeRNEADerivatives, then its transpose times tau",
                  {"Pinocchio derivatives + transpose", "tab:green", "P"});
  m.timed = {nullptr, nullptr, timedRoute};
  m.order = {0, 0, 2};
  m.value = routeValue;
  m.compared = Compared::FigureReference;
  r.add(m);
}

}  // namespace cmtm::peer
