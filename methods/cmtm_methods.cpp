// This library's methods in the registry: the reference RNEA (the time unit), the CMTM torque row by composites
// (paper §4) and by reverse mode, the full torque Jacobian, DGC and the Jacobian route, and CMTM's Jacobian of any
// quantity for eval and validate.
#include "bench_case.hpp"
#include "cmtm/gradient/hessian.hpp"
#include "cmtm/multibody/configuration.hpp"

namespace cmtm::methods {
namespace {

double timedRnea(BenchCase& b, peer::Peer*) { return inverseDynamics(b.model, b.state, b.rnea)[0]; }

double timedRow(BenchCase& b, peer::Peer*) {
  computeCmtmDerivatives(b.model, b.state, b.cmtm);
  torqueRowJacobian(b.model, b.cmtm, b.first, b.row);
  return b.row(0, 0);
}

// One torque row by reverse mode: the light pass and one DGC reduction with the seed e_first.
double timedRowAdjoint(BenchCase& b, peer::Peer*) {
  torqueRowAdjoint(b.model, b.state, b.first, b.cmtm, b.dgc, b.row);
  return b.row(0, 0);
}

double timedFull(BenchCase& b, peer::Peer*) {
  computeCmtmDerivatives(b.model, b.state, b.cmtm);
  torqueJacobian(b.model, b.cmtm, b.full);
  b.row = b.full.middleRows(b.model.link(b.first).v_index, b.model.link(b.first).nv);
  return b.full(0, 0);
}

// Figs. 4 and 5 differ only in the cost: the first joint's torque or all torques. Resolved at compile time, so that
// the timed unit makes no branch on the figure.
template <int Figure>
const Cost& figureCost(const BenchCase& b) {
  return Figure == 4 ? b.cost_one : b.cost_all;
}
template <int Figure>
double timedDgc(BenchCase& b, peer::Peer*) {
  return dgcGradient(b.model, b.state, figureCost<Figure>(b), b.cmtm, b.dgc);
}
template <int Figure>
double timedRoute(BenchCase& b, peer::Peer*) {
  return jacobianRouteGradient(b.model, b.state, figureCost<Figure>(b), b.cmtm, b.route);
}

Eigen::MatrixXd rneaValue(BenchCase& b, peer::Peer* p, int) {
  timedRnea(b, p);
  return b.rnea.tau;
}
Eigen::MatrixXd rowValue(BenchCase& b, peer::Peer* p, int) {
  timedRow(b, p);
  return b.row;
}
Eigen::MatrixXd rowAdjointValue(BenchCase& b, peer::Peer* p, int) {
  timedRowAdjoint(b, p);
  return b.row;
}
Eigen::MatrixXd fullValue(BenchCase& b, peer::Peer* p, int) {
  timedFull(b, p);
  return b.row;
}
Eigen::MatrixXd dgcValue(BenchCase& b, peer::Peer* p, int figure) {
  figure == 4 ? timedDgc<4>(b, p) : timedDgc<5>(b, p);
  return b.dgc.gradient;
}
Eigen::MatrixXd routeValue(BenchCase& b, peer::Peer* p, int figure) {
  figure == 4 ? timedRoute<4>(b, p) : timedRoute<5>(b, p);
  return b.route.gradient;
}

// Fig. 6: forward dynamics at tau = RNEA(state) and its derivatives (docs/theory.md §13).
double timedAba(BenchCase& b, peer::Peer*) {
  return forwardDynamics(b.model, b.state.q, b.state.dq, b.tau, b.forwardData().aba)[0];
}
double timedForwardRow(BenchCase& b, peer::Peer*) {
  forwardDynamicsRow(b.model, b.state.q, b.state.dq, b.tau, b.first, b.forwardData(), b.fd_row);
  return b.fd_row(0, 0);
}
double timedForwardFull(BenchCase& b, peer::Peer*) {
  ForwardDynamicsDerivativesData& f = b.forwardData();
  computeForwardDynamicsDerivatives(b.model, b.state.q, b.state.dq, b.tau, f);
  b.fd_row = f.jacobian.middleRows(b.model.link(b.first).v_index, b.model.link(b.first).nv);
  return f.jacobian(0, 0);
}
double timedAccelerationGradient(BenchCase& b, peer::Peer*) {
  return accelerationCostGradient(b.model, b.state.q, b.state.dq, b.tau, VectorXd(), b.forwardData(), b.grad);
}
Eigen::MatrixXd abaValue(BenchCase& b, peer::Peer* p, int) {
  timedAba(b, p);
  return b.forwardData().aba.ddq;
}
Eigen::MatrixXd forwardRowValue(BenchCase& b, peer::Peer* p, int) {
  timedForwardRow(b, p);
  return b.fd_row;
}
Eigen::MatrixXd forwardFullValue(BenchCase& b, peer::Peer* p, int) {
  timedForwardFull(b, p);
  return b.fd_row;
}
Eigen::MatrixXd accelerationGradientValue(BenchCase& b, peer::Peer* p, int) {
  timedAccelerationGradient(b, p);
  return b.grad;
}
// The reference of the O(N) gradient: the full Jacobian's transpose times ddq (the dense route).
Eigen::MatrixXd accelerationGradientByFullJacobian(BenchCase& b, peer::Peer* p, int) {
  timedForwardFull(b, p);
  const ForwardDynamicsDerivativesData& f = b.forwardData();
  return f.jacobian.transpose() * f.aba.ddq;
}
// Fig. 7: one simulation step's Jacobians [A | B] at (q, dq, tau = RNEA(state)) (docs/theory.md §14).
double timedStep(BenchCase& b, peer::Peer*) {
  StepDerivativesData& s = b.stepData();
  computeStepDerivatives(b.model, b.state.q, b.state.dq, b.tau, BenchCase::kSimulationStep, s);
  return s.A(0, 0);
}
// [A | B], the figure's compared value.
Eigen::MatrixXd sideBySide(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B) {
  Eigen::MatrixXd AB(A.rows(), A.cols() + B.cols());
  AB << A, B;
  return AB;
}
Eigen::MatrixXd stepValue(BenchCase& b, peer::Peer* p, int) {
  timedStep(b, p);
  return sideBySide(b.stepData().A, b.stepData().B);
}
// Fig. 7's RK4 row: the same step by MuJoCo's RK4, its A and B forward through the four stages (docs/theory.md §14).
double timedRungeKutta4Step(BenchCase& b, peer::Peer*) {
  RungeKutta4DerivativesData& s = b.rk4Data();
  computeRungeKutta4Derivatives(b.model, b.state.q, b.state.dq, b.tau, BenchCase::kSimulationStep, s);
  return s.A(0, 0);
}
Eigen::MatrixXd rungeKutta4StepValue(BenchCase& b, peer::Peer* p, int) {
  timedRungeKutta4Step(b, p);
  return sideBySide(b.rk4Data().A, b.rk4Data().B);
}
// Its check: central differences (step 1e-6) of the RK4 step with ABA, 6 nv + 1 steps of four O(N) solves each
// (the tests hold it to the reference forward dynamics too, test_simulation_step.cpp).
Eigen::MatrixXd rungeKutta4StepByFiniteDifferences(BenchCase& b, peer::Peer*, int) {
  const int nv = b.model.nv();
  const double h = BenchCase::kSimulationStep, e = 1e-6;
  AbaData aba(b.model);
  RungeKutta4Stages stages;
  VectorXd q_next, v_next, qp, vp, qm, vm, delta(nv), v, tau;
  rungeKutta4Step(b.model, b.state.q, b.state.dq, b.tau, h, aba, stages, q_next, v_next);
  Eigen::MatrixXd AB(2 * nv, 3 * nv);
  for (int c = 0; c < 3 * nv; ++c) {
    const auto run = [&](double sign, VectorXd& q_out, VectorXd& v_out) {
      delta.setZero();
      v = b.state.dq;
      tau = b.tau;
      (c < nv ? delta : c < 2 * nv ? v : tau)[c % nv] += sign * e;
      rungeKutta4Step(b.model, integrateConfiguration(b.model, b.state.q, delta), v, tau, h, aba, stages, q_out, v_out);
    };
    run(1, qp, vp);
    run(-1, qm, vm);
    AB.col(c) << (differenceConfiguration(b.model, q_next, qp) - differenceConfiguration(b.model, q_next, qm)) / (2 * e),
        (vp - vm) / (2 * e);
  }
  return AB;
}
// Fig. 8: second order (docs/theory.md §15). One product H v of the Hessian of lambda^T tau, O(N), and the
// contracted Hessian itself, O(N^2) (2 nv products, or 3 d by depth classes on a branched tree).
double timedTorqueHessianVector(BenchCase& b, peer::Peer*) {
  BenchCase::SecondOrder& s = b.secondOrder();
  return torqueHessianVector(b.model, b.state, s.lambda, s.direction, s.data);
}
Eigen::MatrixXd torqueHessianVectorValue(BenchCase& b, peer::Peer* p, int) {
  timedTorqueHessianVector(b, p);
  return b.secondOrder().data.hessian_vector;
}
double timedTorqueHessian(BenchCase& b, peer::Peer*) {
  BenchCase::SecondOrder& s = b.secondOrder();
  torqueHessian(b.model, b.state, s.lambda, s.data, s.hessian);
  return s.hessian(0, 0);
}
Eigen::MatrixXd torqueHessianValue(BenchCase& b, peer::Peer* p, int) {
  timedTorqueHessian(b, p);
  return b.secondOrder().hessian;
}
// The product's check: the contracted Hessian times the direction.
Eigen::MatrixXd torqueHessianTimesDirection(BenchCase& b, peer::Peer* p, int) {
  timedTorqueHessian(b, p);
  return b.secondOrder().hessian * b.secondOrder().direction;
}
// The unit's check: FD(q, dq, RNEA(q, dq, ddq)) = ddq.
Eigen::MatrixXd stateAcceleration(BenchCase& b, peer::Peer*, int) { return b.state.ddq; }

JacobianResult cmtmQuantityJacobian(const Model& model, const State& state, const Quantity& q, double) {
  CmtmData data(model);
  return cmtmJacobian(model, state, q, data);
}

double dgcCostGradient(const Model& model, const State& state, const Cost& cost, VectorXd& gradient, double) {
  CmtmData cmtm(model);
  DgcData dgc(model);
  const double h = dgcGradient(model, state, cost, cmtm, dgc);
  gradient = dgc.gradient;
  return h;
}

// Forward mode over the reverse pass (gradient/hessian.hpp).
double dgcCostHessian(const Model& model, const State& state, const Cost& cost, Eigen::MatrixXd& hessian, double) {
  HessianData data(model);
  hessian.resize(3 * model.nv(), 3 * model.nv());
  costHessian(model, state, cost, data, hessian);
  return costHessianVector(model, state, cost, VectorXd::Zero(3 * model.nv()), data);
}

double routeCostGradient(const Model& model, const State& state, const Cost& cost, VectorXd& gradient, double) {
  CmtmData cmtm(model);
  JacobianRouteData route(model);
  const double h = jacobianRouteGradient(model, state, cost, cmtm, route);
  gradient = route.gradient;
  return h;
}

// Acceleration costs: DGC with the torque seed M^-1 (w .* ddq), and the Jacobian route through the full
// d ddq/d(q, dq, tau) (docs/theory.md §13).
double dgcAccelerationGradient(const Model& model, const VectorXd& q, const VectorXd& dq, const VectorXd& tau,
                               const VectorXd& weights, VectorXd& gradient, double) {
  ForwardDynamicsDerivativesData data(model);
  gradient.resize(3 * model.nv());
  return accelerationCostGradient(model, q, dq, tau, weights, data, gradient);
}
double routeAccelerationGradient(const Model& model, const VectorXd& q, const VectorXd& dq, const VectorXd& tau,
                                 const VectorXd& weights, VectorXd& gradient, double) {
  ForwardDynamicsDerivativesData data(model);
  computeForwardDynamicsDerivatives(model, q, dq, tau, data);
  return accelerationCostFromJacobian(data.jacobian, data.aba.ddq, weights, gradient);
}

}  // namespace

void addCmtmMethods(MethodRegistry& r) {
  BenchMethod m("rnea", Computes::Rnea, "cmtm",
                  "the reference Newton-Euler inverse dynamics (the time unit of every ratio)",
                  {"RNEA (one call)", "black", "o"});
  m.tolerance = Tolerance::Unchecked;
  m.timed = {timedRnea, timedRnea, timedRnea, timedRnea, timedRnea, timedRnea};
  m.order = {1, 1, 1, 1, 1, 1};
  m.value = rneaValue;
  r.add(m);

  m = BenchMethod("cmtm-row", Computes::TorqueRow, "cmtm",
                  "one torque row by CMTM composites (paper §4): computeCmtmDerivatives, torqueRowJacobian",
                  {"CMTM row (composites, paper §4)", "tab:blue", "s"});
  m.timed = {timedRow, nullptr, nullptr};
  m.order = {1, 0, 0};
  m.value = rowValue;
  m.ratio_band = 1.5;
  r.add(m);

  m = BenchMethod("cmtm-row-adjoint", Computes::TorqueRow, "cmtm",
                  "one torque row by reverse mode: the light pass and one DGC reduction (torqueRowAdjoint)",
                  {"CMTM row (reverse mode, DGC seed)", "navy", "*"});
  m.timed = {timedRowAdjoint, nullptr, nullptr};
  m.order = {1, 0, 0};
  m.value = rowAdjointValue;
  m.compared = Compared::FigureReference;
  m.ratio_band = 1.5;
  r.add(m);

  m = BenchMethod("cmtm-full", Computes::TorqueJacobian, "cmtm",
                  "the full torque Jacobian: computeCmtmDerivatives, torqueJacobian (compared on the first row)",
                  {"CMTM full Jacobian", "tab:cyan", "^"});
  m.timed = {timedFull, nullptr, nullptr};
  m.order = {2, 0, 0};
  m.value = fullValue;
  m.compared = Compared::FigureReference;
  m.ratio_band = 1.5;
  r.add(m);

  m = BenchMethod("dgc", Computes::CostGradient, "cmtm",
                  "the decomposed gradient computation (DGC) of a scalar cost, O(N)",
                  {"with DGC", "tab:blue", "s"});
  m.timed = {nullptr, timedDgc<4>, timedDgc<5>};
  m.order = {0, 1, 1};
  m.value = dgcValue;
  m.gradient = dgcCostGradient;
  m.acceleration_gradient = dgcAccelerationGradient;
  m.hessian = dgcCostHessian;
  m.max_hessian_nv = 500;
  m.ratio_band = 1.5;
  r.add(m);

  m = BenchMethod("jacobian-route", Computes::CostGradient, "cmtm",
                  "a cost's gradient through CMTM Jacobians times the cost's partials (one row for Fig. 4, all for Fig. 5)",
                  {"without DGC (Jacobian)", "tab:orange", "^"});
  m.timed = {nullptr, timedRoute<4>, timedRoute<5>};
  m.order = {0, 1, 2};
  m.value = routeValue;
  m.compared = Compared::FigureReference;
  m.gradient = routeCostGradient;
  m.acceleration_gradient = routeAccelerationGradient;
  m.aliases = {"jacobian"};
  r.add(m);

  m = BenchMethod("aba", Computes::ForwardDynamics, "cmtm",
                  "forward dynamics by the articulated-body algorithm, gravity folded (forwardDynamics), O(N)",
                  {"forward dynamics (ABA)", "dimgray", "o"});
  m.timed = {nullptr, nullptr, nullptr, timedAba};
  m.refusal = forwardDynamicsRefusal;
  m.order = {0, 0, 0, 1};
  m.value = abaValue;
  m.compared = Compared::OwnReference;
  m.reference = stateAcceleration;
  // FD(q, dq, RNEA(q, dq, ddq)) = ddq holds to cond(M) times the rounding of both (7.7e-10 at serial:160, whose M
  // has a condition number near 1e7): checked at the finite-difference class, not the analytic one.
  m.tolerance = Tolerance::FiniteDifference;
  r.add(m);

  m = BenchMethod("cmtm-fd-row", Computes::ForwardDynamicsRow, "cmtm",
                  "one row of d ddq/d(q, dq, tau): ABA, the light pass, one solve with M and one DGC reduction, O(N)",
                  {"CMTM forward-dynamics row (DGC seed M^-1 e)", "navy", "*"});
  m.timed = {nullptr, nullptr, nullptr, timedForwardRow};
  m.refusal = forwardDynamicsRefusal;
  m.order = {0, 0, 0, 1};
  m.value = forwardRowValue;
  r.add(m);

  m = BenchMethod("cmtm-fd-full", Computes::ForwardDynamicsJacobian, "cmtm",
                  "the full d ddq/d(q, dq, tau): ABA, the torque Jacobian, M's tree-sparse factorization and solves",
                  {"CMTM forward-dynamics Jacobian", "tab:cyan", "^"});
  m.timed = {nullptr, nullptr, nullptr, timedForwardFull};
  m.refusal = forwardDynamicsRefusal;
  m.order = {0, 0, 0, 2};
  m.value = forwardFullValue;
  m.compared = Compared::FigureReference;
  r.add(m);

  m = BenchMethod("cmtm-fd-grad", Computes::AccelerationCostGradient, "cmtm",
                  "the gradient of 1/2 |ddq|^2 w.r.t. (q, dq, tau): one solve with M and one DGC pass, O(N)",
                  {"CMTM gradient of 1/2 |ddq|^2", "tab:blue", "s"});
  m.timed = {nullptr, nullptr, nullptr, timedAccelerationGradient};
  m.refusal = forwardDynamicsRefusal;
  m.order = {0, 0, 0, 1};
  m.value = accelerationGradientValue;
  m.compared = Compared::OwnReference;
  m.reference = accelerationGradientByFullJacobian;
  r.add(m);

  m = BenchMethod("cmtm-step", Computes::StepJacobians, "cmtm",
                  "one semi-implicit Euler step's A and B (h = 2 ms): the forward-dynamics Jacobian through the step's "
                  "per-joint maps, O(N^2)",
                  {"CMTM step Jacobians A, B", "tab:blue", "s"});
  m.timed = {nullptr, nullptr, nullptr, nullptr, timedStep};
  m.refusal = forwardDynamicsRefusal;
  m.order = {0, 0, 0, 0, 2};
  m.value = stepValue;
  r.add(m);

  m = BenchMethod("cmtm-step-rk4", Computes::StepJacobians, "cmtm",
                  "the same step by MuJoCo's RK4 (no MuJoCo derivative exists): A and B forward through the four "
                  "stages, four forward-dynamics Jacobians, O(N^2 + nv^3)",
                  {"CMTM RK4 step Jacobians A, B", "tab:olive", "P"});
  m.timed = {nullptr, nullptr, nullptr, nullptr, timedRungeKutta4Step};
  m.refusal = forwardDynamicsRefusal;
  m.order = {0, 0, 0, 0, 3};
  m.value = rungeKutta4StepValue;
  m.compared = Compared::OwnReference;
  m.reference = rungeKutta4StepByFiniteDifferences;
  m.tolerance = Tolerance::FiniteDifference;
  r.add(m);

  m = BenchMethod("cmtm-torque-hessian", Computes::TorqueHessian, "cmtm",
                  "the contracted Hessian of lambda^T tau w.r.t. (q, dq, ddq) by forward mode over the reverse pass: "
                  "2 nv products, or 3 d by depth classes on a branched tree, O(N^2) (docs/theory.md §15)",
                  {"CMTM contracted Hessian of lambda^T tau", "tab:blue", "s"});
  m.timed = {nullptr, nullptr, nullptr, nullptr, nullptr, timedTorqueHessian};
  m.order = {0, 0, 0, 0, 0, 2};
  m.value = torqueHessianValue;
  r.add(m);

  m = BenchMethod("cmtm-hvp", Computes::TorqueHessianVector, "cmtm",
                  "one Hessian-vector product of lambda^T tau, forward mode over the reverse pass, O(N)",
                  {"CMTM Hessian-vector product", "tab:cyan", "^"});
  m.timed = {nullptr, nullptr, nullptr, nullptr, nullptr, timedTorqueHessianVector};
  m.order = {0, 0, 0, 0, 0, 1};
  m.value = torqueHessianVectorValue;
  m.compared = Compared::OwnReference;
  m.reference = torqueHessianTimesDirection;
  r.add(m);

  m = BenchMethod("cmtm", Computes::AnyQuantity, "cmtm",
                  "CMTM's Jacobian of any quantity of eval (docs/theory.md §5)");
  m.jacobian = cmtmQuantityJacobian;
  r.add(m);
}

}  // namespace cmtm::methods
