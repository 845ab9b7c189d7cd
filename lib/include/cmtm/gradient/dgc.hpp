// Decomposed gradient computation (paper §5, spec §6): the gradient of a scalar cost of link motion, forces,
// torques and the ZMP w.r.t. (q, dq, ddq) in O(N), without forming any Jacobian: seeds gamma_j from the cost's
// partials, one root-to-leaf pass (eta, only for joint forces/torques/ZMP) and one leaf-to-root pass (Gamma).
// The references it is checked against: jacobian_route.hpp (CMTM Jacobians times partials) and
// reference/finite_difference.hpp, reference/autodiff.hpp (the reference dynamics).
#pragma once

#include <vector>

#include "cmtm/derivatives/cmtm_derivatives.hpp"
#include "cmtm/gradient/cost.hpp"

namespace cmtm {

struct DgcWorkspace {
  explicit DgcWorkspace(const Model& model);
  CmtmWorkspace cmtm;              // light CMTM pass (computeCmtmDynamics)
  CostSeeds seeds;
  std::vector<Vector6d> eta;       // spec §6, 5.3: eta_j = g^J_j + jX_lambda eta_lambda (plus the wrench part)
  std::vector<Vector18d> Gamma;    // Gamma_j = gamma_j + sum_c (lambda X_c^-1)^T Gamma_c
  JointSquare D;                   // scratch for the torque correction
  VectorXd gradient;               // [dh/dq | dh/ddq | dh/dddq], 3 nv
};

// h and its gradient (in ws.gradient). No allocation.
double dgcGradient(const Model& model, const State& state, const Cost& cost, DgcWorkspace& ws);
// The two DGC passes alone, for costs that fill ws.seeds themselves after computeCmtmDynamics(model, state,
// ws.cmtm) (motion_problem.hpp's penalties): the gradient of the seeded cost into ws.gradient. No allocation.
void dgcGradientFromSeeds(const Model& model, const State& state, DgcWorkspace& ws);

}  // namespace cmtm
