// The references in the registry: the Suleiman-style differentiated Newton-Euler baseline, forward-mode autodiff
// (ceres::Jet) and central finite differences of the reference dynamics; timed on the figures' row and gradients,
// and offered by name to eval, grad and validate.
#include "bench_case.hpp"
#include "cmtm/core/error.hpp"
#include "cmtm/derivatives/suleiman.hpp"
#include "cmtm/reference/autodiff.hpp"
#include "cmtm/reference/finite_difference.hpp"

namespace cmtm::methods {
namespace {

// The references' size bound (BenchMethod::max_nv): O(nv^2), about 15 s at nv = 2000 on this machine.
constexpr int kMaxReferenceNv = 2000;

double timedSuleimanRow(BenchCase& b, peer::Peer*) {
  suleimanTorqueRow(b.model, b.state, b.first, *b.suleiman, b.row);
  return b.row(0, 0);
}
// The references allocate: the allocations are part of their cost.
double timedAutodiffRow(BenchCase& b, peer::Peer*) {
  b.row = autodiffJacobian(b.model, b.state, b.row_quantity).jacobian;
  return b.row(0, 0);
}
double timedFdRow(BenchCase& b, peer::Peer*) {
  b.row = finiteDifferenceJacobian(b.model, b.state, b.row_quantity).jacobian;
  return b.row(0, 0);
}
// Fig. 6: the references differentiate the reference forward dynamics (nv + 1 reference RNEA calls and a dense
// Cholesky solve per evaluation), so a row costs O(N^3): timed up to kMaxForwardReferenceNv.
constexpr int kMaxForwardReferenceNv = 48;
double timedAutodiffForwardRow(BenchCase& b, peer::Peer*) {
  b.fd_row = autodiffJacobian(b.model, b.state, b.fd_row_quantity).jacobian;
  return b.fd_row(0, 0);
}
double timedFdForwardRow(BenchCase& b, peer::Peer*) {
  b.fd_row = finiteDifferenceJacobian(b.model, b.state, b.fd_row_quantity).jacobian;
  return b.fd_row(0, 0);
}
template <TimedFn Row>
Eigen::MatrixXd forwardRowValue(BenchCase& b, peer::Peer* p, int) {
  Row(b, p);
  return b.fd_row;
}
std::string forwardReferenceRefusal(const BenchCase& b, peer::Peer* p) {
  if (!b.forward_refusal.empty()) return forwardDynamicsRefusal(b, p);
  return b.model.nv() > kMaxForwardReferenceNv
             ? "the forward-dynamics references cost O(nv^3) per row: timed up to nv = " +
                   std::to_string(kMaxForwardReferenceNv)
             : std::string();
}

// Fig. 7: central differences (step 1e-6) of the step by the reference forward dynamics, 6 nv + 1 steps of O(N^3).
double timedFdStep(BenchCase& b, peer::Peer*) {
  b.step_jacobian =
      finiteDifferenceStepJacobian(b.model, b.state.q, b.state.dq, b.tau, BenchCase::kSimulationStep).jacobian;
  return b.step_jacobian(0, 0);
}
Eigen::MatrixXd fdStepValue(BenchCase& b, peer::Peer* p, int) {
  timedFdStep(b, p);
  return b.step_jacobian;
}

// Acceleration costs by the references: the product of their forward-dynamics Jacobian (central differences or
// ceres::Jet through the reference forward dynamics) with w .* ddq.
double fdAccelerationGradient(const Model& model, const VectorXd& q, const VectorXd& dq, const VectorXd& tau,
                              const VectorXd& weights, VectorXd& gradient, double fd_step) {
  const JacobianResult r = finiteDifferenceForwardDynamicsJacobian(model, q, dq, tau, fd_step);
  return accelerationCostFromJacobian(r.jacobian, r.value, weights, gradient);
}
double autodiffAccelerationGradient(const Model& model, const VectorXd& q, const VectorXd& dq, const VectorXd& tau,
                                    const VectorXd& weights, VectorXd& gradient, double) {
  const JacobianResult r = autodiffForwardDynamicsJacobian(model, q, dq, tau);
  return accelerationCostFromJacobian(r.jacobian, r.value, weights, gradient);
}

template <int Figure>
double timedAutodiffGrad(BenchCase& b, peer::Peer*) {
  return autodiffGradient(b.model, b.state, Figure == 4 ? b.cost_one : b.cost_all, b.grad);
}
template <int Figure>
double timedFdGrad(BenchCase& b, peer::Peer*) {
  return finiteDifferenceGradient(b.model, b.state, Figure == 4 ? b.cost_one : b.cost_all, b.grad);
}

template <TimedFn Row>
Eigen::MatrixXd rowValue(BenchCase& b, peer::Peer* p, int) {
  Row(b, p);
  return b.row;
}
template <TimedFn Fig4, TimedFn Fig5>
Eigen::MatrixXd gradValue(BenchCase& b, peer::Peer* p, int figure) {
  figure == 4 ? Fig4(b, p) : Fig5(b, p);
  return b.grad;
}

std::string suleimanRefusal(const BenchCase& b, peer::Peer*) {
  return b.suleiman ? std::string() : "it has spherical or free joints";
}

JacobianResult fdJacobian(const Model& model, const State& state, const Quantity& q, double step) {
  return finiteDifferenceJacobian(model, state, q, step);
}
JacobianResult autodiffQuantityJacobian(const Model& model, const State& state, const Quantity& q, double) {
  return autodiffJacobian(model, state, q);
}
JacobianResult suleimanQuantityJacobian(const Model& model, const State& state, const Quantity& q, double) {
  return suleimanJacobian(model, state, q);
}
std::string suleimanModelRefusal(const Model& model) {
  try {
    checkSuleimanSupported(model);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}
double fdCostGradient(const Model& model, const State& state, const Cost& cost, VectorXd& gradient, double step) {
  return finiteDifferenceGradient(model, state, cost, gradient, step);
}
double autodiffCostGradient(const Model& model, const State& state, const Cost& cost, VectorXd& gradient, double) {
  return autodiffGradient(model, state, cost, gradient);
}
// Second differences of the cost's value (step: grad --hessian's, 1e-4 unless --fd-step is given) and forward over
// forward mode; the value from the same reference dynamics.
double fdCostHessian(const Model& model, const State& state, const Cost& cost, Eigen::MatrixXd& hessian, double step) {
  hessian = finiteDifferenceCostHessian(model, state, cost, step);
  VectorXd gradient;
  return finiteDifferenceGradient(model, state, cost, gradient, step);
}
double autodiffCostHessian(const Model& model, const State& state, const Cost& cost, Eigen::MatrixXd& hessian, double) {
  hessian = cmtm::autodiffCostHessian(model, state, cost);
  VectorXd gradient;
  return autodiffGradient(model, state, cost, gradient);
}

}  // namespace

void addReferenceMethods(MethodRegistry& r) {
  BenchMethod m("suleiman-row", Computes::TorqueRow, "reference",
                  "one torque row by the Suleiman-style differentiated Newton-Euler baseline, O(N^2); 1-DOF joints",
                  {"Suleiman row", "tab:red", "v"});
  m.timed = {timedSuleimanRow, nullptr, nullptr};
  m.order = {2, 0, 0};
  m.value = rowValue<timedSuleimanRow>;
  m.compared = Compared::FigureReference;
  m.refusal = suleimanRefusal;
  r.add(m);

  m = BenchMethod("autodiff-row", Computes::TorqueRow, "reference",
                  "one torque row by forward-mode autodiff (ceres::Jet) of the reference dynamics",
                  {"autodiff (ceres::Jet)", "tab:purple", "D"});
  m.timed = {timedAutodiffRow, nullptr, nullptr};
  m.order = {2, 0, 0};
  m.value = rowValue<timedAutodiffRow>;
  m.compared = Compared::FigureReference;
  r.add(m);

  m = BenchMethod("fd-row", Computes::TorqueRow, "reference",
                  "one torque row by central finite differences (step 1e-6) of the reference dynamics",
                  {"finite differences", "tab:gray", "x"});
  m.tolerance = Tolerance::FiniteDifference;
  m.timed = {timedFdRow, nullptr, nullptr};
  m.order = {2, 0, 0};
  m.value = rowValue<timedFdRow>;
  m.compared = Compared::FigureReference;
  r.add(m);

  m = BenchMethod("autodiff-fd-row", Computes::ForwardDynamicsRow, "reference",
                  "one row of d ddq/d(q, dq, tau) by autodiff (ceres::Jet) of the reference forward dynamics",
                  {"autodiff (ceres::Jet)", "tab:purple", "D"});
  m.timed = {nullptr, nullptr, nullptr, timedAutodiffForwardRow};
  m.order = {0, 0, 0, 3};
  m.value = forwardRowValue<timedAutodiffForwardRow>;
  m.compared = Compared::FigureReference;
  m.refusal = forwardReferenceRefusal;
  r.add(m);

  m = BenchMethod("fd-fd-row", Computes::ForwardDynamicsRow, "reference",
                  "one row of d ddq/d(q, dq, tau) by central finite differences (step 1e-6) of the reference forward dynamics",
                  {"finite differences", "tab:gray", "x"});
  m.tolerance = Tolerance::FiniteDifference;
  m.timed = {nullptr, nullptr, nullptr, timedFdForwardRow};
  m.order = {0, 0, 0, 3};
  m.value = forwardRowValue<timedFdForwardRow>;
  m.compared = Compared::FigureReference;
  m.refusal = forwardReferenceRefusal;
  r.add(m);

  m = BenchMethod("fd-step", Computes::StepJacobians, "reference",
                  "one step's A and B by central finite differences (step 1e-6) of the step with the reference forward dynamics",
                  {"finite differences", "tab:gray", "x"});
  m.tolerance = Tolerance::FiniteDifference;
  m.timed = {nullptr, nullptr, nullptr, nullptr, timedFdStep};
  m.order = {0, 0, 0, 0, 4};
  m.value = fdStepValue;
  m.compared = Compared::FigureReference;
  m.refusal = forwardReferenceRefusal;
  r.add(m);

  m = BenchMethod("autodiff-grad", Computes::CostGradient, "reference",
                  "a cost's gradient by forward-mode autodiff (ceres::Jet) of the reference dynamics",
                  {"autodiff (ceres::Jet)", "tab:purple", "D"});
  m.timed = {nullptr, timedAutodiffGrad<4>, timedAutodiffGrad<5>};
  m.order = {0, 2, 2};
  m.value = gradValue<timedAutodiffGrad<4>, timedAutodiffGrad<5>>;
  m.compared = Compared::FigureReference;
  r.add(m);

  m = BenchMethod("fd-grad", Computes::CostGradient, "reference",
                  "a cost's gradient by central finite differences (step 1e-6) of the reference dynamics",
                  {"finite differences", "tab:gray", "x"});
  m.tolerance = Tolerance::FiniteDifference;
  m.timed = {nullptr, timedFdGrad<4>, timedFdGrad<5>};
  m.order = {0, 2, 2};
  m.value = gradValue<timedFdGrad<4>, timedFdGrad<5>>;
  m.compared = Compared::FigureReference;
  r.add(m);

  m = BenchMethod("fd", Computes::AnyQuantity, "reference",
                  "central finite differences of the reference dynamics (--fd-step): any quantity, any cost");
  m.tolerance = Tolerance::FiniteDifference;
  m.jacobian = fdJacobian;
  m.gradient = fdCostGradient;
  m.acceleration_gradient = fdAccelerationGradient;
  m.hessian = fdCostHessian;
  m.max_hessian_nv = 100;
  m.max_nv = kMaxReferenceNv;
  r.add(m);

  m = BenchMethod("autodiff", Computes::AnyQuantity, "reference",
                  "forward-mode autodiff (ceres::Jet) of the reference dynamics: any quantity, any cost");
  m.jacobian = autodiffQuantityJacobian;
  m.gradient = autodiffCostGradient;
  m.acceleration_gradient = autodiffAccelerationGradient;
  m.hessian = autodiffCostHessian;
  m.max_hessian_nv = 100;
  m.max_nv = kMaxReferenceNv;
  r.add(m);

  m = BenchMethod("suleiman", Computes::AnyQuantity, "reference",
                  "the Suleiman baseline: torque and torque-row quantities of models with 1-DOF joints only");
  m.tolerance = Tolerance::Rounding;
  m.jacobian = suleimanQuantityJacobian;
  m.jacobian_refusal = suleimanModelRefusal;
  m.validation_pair = "cmtm-suleiman";
  m.handles_quantity = isTorqueQuantity;
  m.max_nv = kMaxReferenceNv;
  r.add(m);
}

}  // namespace cmtm::methods
