#include "cmtm/trajectory.hpp"

#include <algorithm>
#include <cmath>

#include "cmtm/error.hpp"

namespace cmtm {

SplineTrajectory::SplineTrajectory(int coordinates, int control_points, double knot_spacing)
    : n_(coordinates), K_(control_points), h_(knot_spacing) {
  if (coordinates < 1) throw Error("spline: need at least one coordinate");
  if (control_points < 4) throw Error("spline: a cubic B-spline needs at least 4 control points");
  if (!(knot_spacing > 0) || !std::isfinite(knot_spacing)) throw Error("spline: knot spacing must be positive");
}

void SplineTrajectory::basis(double t, int& first, double B[4], double dB[4], double ddB[4]) const {
  const double x = std::clamp(t, 0.0, horizon()) / h_;
  const int s = std::min(static_cast<int>(std::floor(x)), K_ - 4);
  const double u = x - s, v = 1.0 - u;
  first = s;
  // Uniform cubic B-spline segment in u in [0, 1]; derivatives in t carry 1/h and 1/h^2.
  B[0] = v * v * v / 6;
  B[1] = (3 * u * u * u - 6 * u * u + 4) / 6;
  B[2] = (-3 * u * u * u + 3 * u * u + 3 * u + 1) / 6;
  B[3] = u * u * u / 6;
  const double ih = 1.0 / h_, ih2 = ih * ih;
  dB[0] = -v * v / 2 * ih;
  dB[1] = (3 * u * u - 4 * u) / 2 * ih;
  dB[2] = (-3 * u * u + 2 * u + 1) / 2 * ih;
  dB[3] = u * u / 2 * ih;
  ddB[0] = v * ih2;
  ddB[1] = (3 * u - 2) * ih2;
  ddB[2] = (-3 * u + 1) * ih2;
  ddB[3] = u * ih2;
}

State SplineTrajectory::sample(const Eigen::MatrixXd& control, double t) const {
  if (control.rows() != K_ || control.cols() != n_)
    throw Error("spline: control points must be " + std::to_string(K_) + " x " + std::to_string(n_));
  int first = 0;
  double B[4], dB[4], ddB[4];
  basis(t, first, B, dB, ddB);
  State s{VectorXd::Zero(n_), VectorXd::Zero(n_), VectorXd::Zero(n_)};
  for (int k = 0; k < 4; ++k) {
    s.q += B[k] * control.row(first + k).transpose();
    s.dq += dB[k] * control.row(first + k).transpose();
    s.ddq += ddB[k] * control.row(first + k).transpose();
  }
  return s;
}

double trajectoryCost(const Model& model, const SplineTrajectory& spline, const Eigen::MatrixXd& control,
                      const std::vector<double>& times, const Cost& cost, GradientRoute route, DgcWorkspace& ws,
                      Eigen::MatrixXd& gradient) {
  if (model.nq() != model.nv())
    throw Error("trajectory: model '" + model.name() + "' has quaternion joints; spline rotation vectors (:coord)");
  if (spline.coordinates() != model.nv()) throw Error("trajectory: spline and model sizes differ");
  const int nv = model.nv();
  gradient.setZero(spline.controlPoints(), nv);
  VectorXd route_gradient;
  double total = 0.0;
  for (double t : times) {
    const State s = spline.sample(control, t);
    const VectorXd* g = nullptr;
    if (route == GradientRoute::Dgc) {
      total += dgcGradient(model, s, cost, ws);
      g = &ws.gradient;
    } else {
      total += jacobianRouteGradient(model, s, cost, ws.cmtm, route_gradient);
      g = &route_gradient;
    }
    int first = 0;
    double B[4], dB[4], ddB[4];
    spline.basis(t, first, B, dB, ddB);
    for (int k = 0; k < 4; ++k)  // spec §6: dh/dc_k = B_k dh/dq + dB_k dh/ddq + ddB_k dh/dddq
      gradient.row(first + k) +=
          (B[k] * g->head(nv) + dB[k] * g->segment(nv, nv) + ddB[k] * g->tail(nv)).transpose();
  }
  return total;
}

}  // namespace cmtm
