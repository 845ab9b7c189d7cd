// Position inverse kinematics of one frame by L-BFGS (Ceres) on h(q) = 1/2 |p(q) - p*|^2 + 1/2 eps |q - q_ref|^2,
// with dh/dq from DGC. Used to build initial guesses for motion optimization (it ignores obstacles and limits).
#pragma once

#include "cmtm/multibody/model.hpp"

namespace cmtm {

struct IkResult {
  VectorXd q;
  double error = 0.0;  // |p(q) - p*| in metres
};

// Starts at q_ref; `regularization` (eps) keeps the solution near it in redundant arms. Models with tangent
// joints are rejected (q is optimized as plain coordinates).
IkResult solvePositionIk(const Model& model, const Frame& frame, const Vector3d& target, const VectorXd& q_ref,
                         double regularization = 1e-6, int max_iterations = 500);

}  // namespace cmtm
