#include "cmtm/motion/inverse_kinematics.hpp"

#include <ceres/ceres.h>

#include "cmtm/gradient/dgc.hpp"
#include "cmtm/core/error.hpp"

namespace cmtm {
namespace {

class IkCost : public ceres::FirstOrderFunction {
 public:
  IkCost(const Model& m, const Frame& f, const Vector3d& target, const VectorXd& q_ref, double eps)
      : m_(m), q_ref_(q_ref), eps_(eps), cmtm_(m), dgc_(m), state_{q_ref, VectorXd::Zero(m.nv()), VectorXd::Zero(m.nv())} {
    CostTerm t;
    t.kind = CostKind::Position;
    t.text = "position:" + f.name;
    t.frame = f;
    t.link = f.link;
    t.target3 = target;
    cost_.text = t.text;
    cost_.terms.push_back(t);
  }
  bool Evaluate(const double* x, double* cost, double* gradient) const override {
    state_.q = Eigen::Map<const VectorXd>(x, m_.nq());
    const VectorXd d = state_.q - q_ref_;
    *cost = dgcGradient(m_, state_, cost_, cmtm_, dgc_) + 0.5 * eps_ * d.squaredNorm();
    if (gradient) Eigen::Map<VectorXd>(gradient, m_.nv()) = dgc_.gradient.head(m_.nv()) + eps_ * d;
    return true;
  }
  int NumParameters() const override { return m_.nq(); }

 private:
  const Model& m_;
  VectorXd q_ref_;
  double eps_;
  Cost cost_;
  mutable CmtmData cmtm_;  // Ceres calls Evaluate const: the buffers of one evaluation
  mutable DgcData dgc_;
  mutable State state_;
};

}  // namespace

IkResult solvePositionIk(const Model& model, const Frame& frame, const Vector3d& target, const VectorXd& q_ref,
                         double regularization, int max_iterations) {
  if (model.nq() != model.nv()) throw Error("inverse kinematics: model '" + model.name() + "' has quaternion joints");
  if (q_ref.size() != model.nq()) throw Error("inverse kinematics: q_ref has the wrong size");
  ceres::GradientProblem problem(new IkCost(model, frame, target, q_ref, regularization));
  ceres::GradientProblemSolver::Options o;
  o.max_num_iterations = max_iterations;
  o.function_tolerance = 1e-14;
  o.gradient_tolerance = 1e-14;
  ceres::GradientProblemSolver::Summary summary;
  IkResult r;
  r.q = q_ref;
  ceres::Solve(o, problem, r.q.data(), &summary);
  CmtmData cmtm(model);
  computeCmtmDynamics(model, State{r.q, VectorXd::Zero(model.nv()), VectorXd::Zero(model.nv())}, cmtm);
  r.error = (frameCmtm(cmtm, frame).T.p - target).norm();
  return r;
}

}  // namespace cmtm
