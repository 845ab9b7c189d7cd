// Decomposed gradient computation (paper §5, docs/theory.md §6): the gradient of a scalar cost of link motion, forces,
// torques and the ZMP w.r.t. (q, dq, ddq) in O(N), without forming any Jacobian: seeds gamma_j from the cost's
// partials, one root-to-leaf pass (eta, only for joint forces/torques/ZMP) and one leaf-to-root pass (Gamma).
// The references it is checked against: jacobian_route.hpp (CMTM Jacobians times partials) and
// reference/finite_difference.hpp, reference/autodiff.hpp (the reference dynamics).
#pragma once

#include <vector>

#include "cmtm/derivatives/cmtm_derivatives.hpp"
#include "cmtm/gradient/cost.hpp"

namespace cmtm {

// The data of DGC: the seeds it reads and the recursion buffers it fills, one entry per link. The CMTM pass it runs
// on lives in a CmtmData the caller holds (so one CmtmData can serve DGC, the Jacobian route and the getters).
struct DgcData {
  explicit DgcData(const Model& model);
  CostSeeds seeds;                 // partials of h w.r.t. link jets, forces, torques, the wrench (input, §6)
  std::vector<Vector6d> eta;       // root to leaf, frame i: eta_i = g^J_i + iX_lambda eta_lambda (§6, family 5.3)
  std::vector<Vector18d> Gamma;    // leaf to root, co-jet of link i: gamma_i + sum_c (liXi_c^-1)^T Gamma_c (§6)
  // Whether eta_i and Gamma_i may be non-zero: zero ones are neither transformed nor propagated (a torque row's
  // seeds live on the joint's subtree and its path to the root; the other links' co-jets are exact zeros).
  std::vector<unsigned char> eta_live, gamma_live;
  JointSquare D;                   // scratch: torque correction of the joint being reduced
  VectorXd gradient;               // output [dh/dq | dh/ddq | dh/dddq] (3 nv): Sbar_i^T Gamma_i (+ D_i^T g^tau_i)
};

// h = cost(state) and its gradient, O(N). Runs computeCmtmDynamics into `data`, fills dgc.seeds from the cost,
// then dgcGradientFromSeeds. Fills data (light-pass members) and every member of `dgc`. No allocation.
double dgcGradient(const Model& model, const State& state, const Cost& cost, CmtmData& data, DgcData& dgc);

// The two DGC passes alone, for costs that fill dgc.seeds themselves after computeCmtmDynamics(model, state, data)
// (the motion problems' penalties). Uses data (light-pass members), dgc.seeds (g^J is modified: the torque seeds
// are folded into it as S g^tau). Fills dgc.eta, Gamma, gradient. No allocation.
void dgcGradientFromSeeds(const Model& model, const State& state, const CmtmData& data, DgcData& dgc);

// The torque rows of the joint of `link` by reverse mode (docs/theory.md §6 with the seed g^tau = e_r): the light
// pass once, then one DGC reduction per torque of the joint (nv_j rows), O(N) in all and about two RNEA calls for a
// 1-DOF joint, against a full Jacobian preparation for the composite-based torqueRowJacobian (paper §4).
// Fills data (light-pass members), dgc and `out` (nv_j x 3 nv, checked). No allocation.
void torqueRowAdjoint(const Model& model, const State& state, int link, CmtmData& data, DgcData& dgc,
                      Eigen::Ref<Eigen::MatrixXd> out);

}  // namespace cmtm
