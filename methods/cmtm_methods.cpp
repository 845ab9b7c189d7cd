// This library's methods in the registry: the reference RNEA (the time unit), the CMTM torque row by composites
// (paper §4) and by reverse mode, the full torque Jacobian, DGC and the Jacobian route, and CMTM's Jacobian of any
// quantity for eval and validate.
#include "bench_case.hpp"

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

double routeCostGradient(const Model& model, const State& state, const Cost& cost, VectorXd& gradient, double) {
  CmtmData cmtm(model);
  JacobianRouteData route(model);
  const double h = jacobianRouteGradient(model, state, cost, cmtm, route);
  gradient = route.gradient;
  return h;
}

}  // namespace

void addCmtmMethods(MethodRegistry& r) {
  BenchMethod m("rnea", Computes::Rnea, "cmtm",
                  "the reference Newton-Euler inverse dynamics (the time unit of every ratio)",
                  {"RNEA (one call)", "black", "o"});
  m.tolerance = Tolerance::Unchecked;
  m.timed = {timedRnea, timedRnea, timedRnea};
  m.order = {1, 1, 1};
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
  m.aliases = {"jacobian"};
  r.add(m);

  m = BenchMethod("cmtm", Computes::AnyQuantity, "cmtm",
                  "CMTM's Jacobian of any quantity of eval (docs/theory.md §5)");
  m.jacobian = cmtmQuantityJacobian;
  r.add(m);
}

}  // namespace cmtm::methods
