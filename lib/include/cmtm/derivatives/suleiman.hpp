// Baseline: the conventional recursively differentiated Newton-Euler method (Suleiman et al. 2008; docs/theory.md §8).
// One O(N) pass per coordinate of (q, dq, ddq) gives one column for all torques, so one torque row costs all 3n
// passes, O(N^2). Implemented as the paper's conventional method: it shares no CMTM quantity.
// Only 1-DOF joints (revolute, prismatic) and fixed joints: other joints get a clear error, as in the paper.
#pragma once

#include <vector>

#include "cmtm/multibody/model.hpp"
#include "cmtm/multibody/state.hpp"

namespace cmtm {

struct SuleimanData {
  explicit SuleimanData(const Model& model);  // throws cmtm::Error for spherical or free joints
  std::vector<Pose3d> inv;                          // jX_lambda as the pose of the parent in the child frame
  std::vector<Vector6d> S, v, a, g, f, fJ;          // nominal RNEA (g: gravity in body frame, as a motion)
  std::vector<Vector6d> dv, da, dg, df, dfJ;        // one derivative pass
  VectorXd dtau;
};

// Throws cmtm::Error naming the first joint the method cannot handle.
void checkSuleimanSupported(const Model& model);

// Full torque Jacobian (nv x 3nv), all 3nv passes.
void suleimanTorqueJacobian(const Model& model, const State& state, SuleimanData& ws,
                            Eigen::Ref<Eigen::MatrixXd> out);
// The torque row of the joint of `link` (1 x 3nv): still all 3nv passes, keeping one entry of each.
void suleimanTorqueRow(const Model& model, const State& state, int link, SuleimanData& ws,
                       Eigen::Ref<Eigen::MatrixXd> out);

}  // namespace cmtm
