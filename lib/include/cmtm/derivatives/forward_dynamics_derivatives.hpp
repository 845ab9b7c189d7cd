// Derivatives of forward dynamics ddq = FD(q, dq, tau) through the CMTM torque derivatives (docs/theory.md §13):
// tau(q, dq, FD(q, dq, tau)) = tau for all inputs, so at ddq = FD(q, dq, tau)
//   d ddq/dq = -M^-1 dtau/dq,   d ddq/ddq = -M^-1 dtau/d(dq),   d ddq/dtau = M^-1,   M = dtau/d(ddq).
// Column layout of every result (3 nv columns): [delta q (nv, tangent for tangent joints) | delta dq | delta tau].
#pragma once

#include <vector>

#include <Eigen/Cholesky>

#include "cmtm/derivatives/cmtm_derivatives.hpp"
#include "cmtm/dynamics/forward_dynamics.hpp"
#include "cmtm/gradient/dgc.hpp"

namespace cmtm {

// The buffers of the forward-dynamics derivatives, sized once for a model.
struct ForwardDynamicsDerivativesData {
  explicit ForwardDynamicsDerivativesData(const Model& model);

  AbaData aba;                     // the forward dynamics and its articulated factors (O(N) solves with M)
  State state;                     // (q, dq, ddq = FD(q, dq, tau)): where the torque derivatives are taken
  CmtmData cmtm;                   // the CMTM pass at `state`
  DgcData dgc;                     // the reverse pass of one row or one cost (seed g^tau = M^-1 mu)
  Eigen::MatrixXd torque_jacobian; // [dtau/dq | dtau/d(dq) | M] at `state` (nv x 3 nv), full Jacobian only
  // The tree-sparse factorization M = L^T D L (Featherstone, RBDA §6.5): D on the diagonal, L below it, nonzero
  // only where the column's coordinate is an ancestor of the row's (no fill-in on a tree). Full Jacobian only.
  Eigen::MatrixXd mass_factor;
  std::vector<int> coordinate_parent;  // lambda(k): the velocity coordinate before k on its path to the root, or -1
  // Whether M is mostly full (sum of the depths above half of nv (nv - 1) / 2: long chains): then a dense Cholesky
  // factorization and Eigen's blocked triangular solves beat the tree-sparse ones (the same count of products, at
  // matrix-product speed). Fixed by the model's structure.
  bool dense_mass_matrix = false;
  Eigen::LLT<Eigen::MatrixXd> dense_factor;
  VectorXd inverse_pivot;              // 1 / D_k of the factorization
  // Output [d ddq/dq | d ddq/d(dq) | M^-1] (nv x 3 nv), row-major: the solves run along its rows, one right-hand
  // side per column, sixteen columns at a time in registers.
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> jacobian;
  VectorXd lambda;                     // M^-1 mu of the last product
  VectorXd seed, product;              // scratch of forwardDynamicsRow: mu = e_r and its product (3 nv)
  std::uint64_t model_fingerprint = 0;
};

// ddq = FD(q, dq, tau) and its full Jacobian: the articulated-body algorithm, the CMTM preparation and torque
// Jacobian at (q, dq, ddq), the tree-sparse factorization of M and 3 nv solves with it (dense ones on a long chain,
// dense_mass_matrix). O(N^2) plus the solves (O(N d) each, d the tree depth). Uses model and the inputs (validated
// like forwardDynamics). Fills every member of `data`; the result is data.aba.ddq and data.jacobian. No allocation
// on the tree-sparse route; Eigen's blocked solves of the dense one may allocate their buffers.
void computeForwardDynamicsDerivatives(const Model& model, const VectorXd& q, const VectorXd& dq,
                                       const VectorXd& tau, ForwardDynamicsDerivativesData& data);

// The product mu^T d ddq/d(q, dq, tau) (3 nv): the gradient of mu^T ddq, O(N) and no Jacobian. lambda = M^-1 mu by
// the articulated factors; then [-lambda^T dtau/dq, -lambda^T dtau/d(dq)] by one DGC pass with the torque seed
// lambda over the light pass at (q, dq, ddq), and lambda itself for tau. Fills data.aba, state, cmtm (light
// pass), dgc, lambda and `out` (3 nv, checked). No allocation.
void forwardDynamicsVectorJacobian(const Model& model, const VectorXd& q, const VectorXd& dq, const VectorXd& tau,
                                   const Eigen::Ref<const VectorXd>& mu, ForwardDynamicsDerivativesData& data,
                                   Eigen::Ref<VectorXd> out);

// The rows of d ddq/d(q, dq, tau) of the joint of `link` (nv_j x 3 nv, checked): forward dynamics and the light
// pass once, then per row the product above with mu = e_r. O(N).
void forwardDynamicsRow(const Model& model, const VectorXd& q, const VectorXd& dq, const VectorXd& tau, int link,
                        ForwardDynamicsDerivativesData& data, Eigen::Ref<Eigen::MatrixXd> out);

// h = 1/2 sum_k w_k ddq_k^2 at ddq = FD(q, dq, tau) (weights w, nv; empty: all 1) and its gradient w.r.t.
// (q, dq, tau) (3 nv, checked): the product above with mu = w .* ddq, O(N). Fills what the product fills and `out`.
double accelerationCostGradient(const Model& model, const VectorXd& q, const VectorXd& dq, const VectorXd& tau,
                                const VectorXd& weights, ForwardDynamicsDerivativesData& data, Eigen::Ref<VectorXd> out);

// The same cost by the Jacobian route: h = 1/2 ddq . (w .* ddq) and gradient = J^T (w .* ddq) from a Jacobian J of
// ddq w.r.t. (q, dq, tau) (nv x 3 nv: ours, or a reference's) and the accelerations it was taken at; w has nv entries.
double accelerationCostFromJacobian(const Eigen::Ref<const Eigen::MatrixXd>& jacobian, const VectorXd& ddq,
                                    const VectorXd& weights, VectorXd& gradient);

}  // namespace cmtm
