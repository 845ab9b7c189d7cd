// Forward-dynamics derivatives from the CMTM torque derivatives (docs/theory.md §13).
#include "cmtm/derivatives/forward_dynamics_derivatives.hpp"

#include <cmath>
#include <string>

#include "cmtm/core/error.hpp"
#include "cmtm/core/parse.hpp"

namespace cmtm {

ForwardDynamicsDerivativesData::ForwardDynamicsDerivativesData(const Model& model)
    : aba(model),
      state{VectorXd::Zero(model.nq()), VectorXd::Zero(model.nv()), VectorXd::Zero(model.nv())},
      cmtm(model),
      dgc(model),
      torque_jacobian(model.nv(), 3 * model.nv()),
      mass_factor(model.nv(), model.nv()),
      coordinate_parent(static_cast<size_t>(model.nv()), -1),
      solved(3 * model.nv(), model.nv()),
      jacobian(model.nv(), 3 * model.nv()),
      lambda(VectorXd::Zero(model.nv())),
      seed(VectorXd::Zero(model.nv())),
      product(VectorXd::Zero(3 * model.nv())),
      model_fingerprint(model.structureFingerprint()) {
  // lambda(k): within a joint the previous coordinate; a joint's first coordinate hangs on the last coordinate of its
  // nearest moving ancestor. Links are parent-before-child, so lambda(k) < k.
  for (const Link& L : model.links()) {
    if (L.nv == 0) continue;
    int above = -1;
    for (int p = L.parent; p >= 0; p = model.link(p).parent)
      if (model.link(p).nv > 0) {
        above = model.link(p).v_index + model.link(p).nv - 1;
        break;
      }
    for (int k = 0; k < L.nv; ++k) coordinate_parent[static_cast<size_t>(L.v_index + k)] = k == 0 ? above : L.v_index + k - 1;
  }
}

namespace {

// Forward dynamics, then (q, dq, ddq) as the state the torque derivatives are taken at.
void forwardState(const Model& model, const VectorXd& q, const VectorXd& dq, const VectorXd& tau,
                  ForwardDynamicsDerivativesData& data) {
  model.requireOwnFingerprint(data.model_fingerprint, "ForwardDynamicsDerivativesData");
  forwardDynamics(model, q, dq, tau, data.aba);
  data.state.q = q;
  data.state.dq = dq;
  data.state.ddq = data.aba.ddq;
}

// M = L^T D L in place (RBDA Table 6.3, "LTDL"): eliminating from the leaves, each coordinate touches only its
// ancestors, so the factor keeps M's tree sparsity. H's lower triangle in, the factor out.
void factorTreeSparse(const Model& model, const std::vector<int>& parent, Eigen::MatrixXd& H) {
  const int n = static_cast<int>(H.rows());
  const double scale = H.diagonal().cwiseAbs().maxCoeff();
  for (int k = n - 1; k >= 0; --k) {
    if (!(H(k, k) > 1e-14 * scale))
      throw Error("forward-dynamics derivatives: the mass matrix of model '" + model.name() +
                  "' is singular at velocity coordinate " + std::to_string(k) + " (pivot " + formatNumber(H(k, k)) + ")");
    for (int i = parent[static_cast<size_t>(k)]; i >= 0; i = parent[static_cast<size_t>(i)]) {
      const double a = H(k, i) / H(k, k);
      for (int j = i; j >= 0; j = parent[static_cast<size_t>(j)]) H(i, j) -= a * H(k, j);
      H(k, i) = a;
    }
  }
}

// Solves M x = b for every column of X^T in place: X holds one right-hand side per row (so that the elimination
// works on contiguous columns of X). L^T from the leaves, D, then L from the root.
void solveTreeSparse(const std::vector<int>& parent, const Eigen::MatrixXd& H, Eigen::MatrixXd& X) {
  const int n = static_cast<int>(H.rows());
  for (int i = n - 1; i >= 0; --i)
    for (int j = parent[static_cast<size_t>(i)]; j >= 0; j = parent[static_cast<size_t>(j)])
      X.col(j) -= H(i, j) * X.col(i);
  for (int i = 0; i < n; ++i) X.col(i) /= H(i, i);
  for (int i = 0; i < n; ++i)
    for (int j = parent[static_cast<size_t>(i)]; j >= 0; j = parent[static_cast<size_t>(j)])
      X.col(i) -= H(i, j) * X.col(j);
}

// out = [-lambda^T dtau/dq, -lambda^T dtau/d(dq), lambda] with lambda = M^-1 mu, after forwardState and the light
// pass at data.state.
void productAtState(const Model& model, const Eigen::Ref<const VectorXd>& mu, ForwardDynamicsDerivativesData& data,
                    Eigen::Ref<VectorXd> out) {
  const int nv = model.nv();
  solveMassMatrix(model, data.aba, mu, data.lambda);
  data.dgc.seeds.clear();
  data.dgc.seeds.g_tau = data.lambda;
  dgcGradientFromSeeds(model, data.state, data.cmtm, data.dgc);
  out.head(2 * nv) = -data.dgc.gradient.head(2 * nv);
  out.tail(nv) = data.lambda;
}

}  // namespace

void computeForwardDynamicsDerivatives(const Model& model, const VectorXd& q, const VectorXd& dq,
                                       const VectorXd& tau, ForwardDynamicsDerivativesData& data) {
  forwardState(model, q, dq, tau, data);
  const int nv = model.nv();
  computeCmtmDerivatives(model, data.state, data.cmtm);
  torqueJacobian(model, data.cmtm, data.torque_jacobian);
  data.mass_factor = data.torque_jacobian.rightCols(nv);
  factorTreeSparse(model, data.coordinate_parent, data.mass_factor);
  // Right-hand sides, one per row of `solved`: -dtau/dq, -dtau/d(dq) (transposed) and the identity (M^-1).
  data.solved.topRows(2 * nv) = -data.torque_jacobian.leftCols(2 * nv).transpose();
  data.solved.bottomRows(nv).setIdentity();
  solveTreeSparse(data.coordinate_parent, data.mass_factor, data.solved);
  data.jacobian = data.solved.transpose();
}

void forwardDynamicsVectorJacobian(const Model& model, const VectorXd& q, const VectorXd& dq, const VectorXd& tau,
                                   const Eigen::Ref<const VectorXd>& mu, ForwardDynamicsDerivativesData& data,
                                   Eigen::Ref<VectorXd> out) {
  const int nv = model.nv();
  if (mu.size() != nv || out.size() != 3 * nv)
    throw Error("forwardDynamicsVectorJacobian: mu must have nv = " + std::to_string(nv) + " entries and out 3 nv = " +
                std::to_string(3 * nv));
  for (int k = 0; k < nv; ++k)
    if (!std::isfinite(mu[k])) throw Error("forwardDynamicsVectorJacobian: mu[" + std::to_string(k) + "] is not finite");
  forwardState(model, q, dq, tau, data);
  computeCmtmDynamics(model, data.state, data.cmtm);
  productAtState(model, mu, data, out);
}

void forwardDynamicsRow(const Model& model, const VectorXd& q, const VectorXd& dq, const VectorXd& tau, int link,
                        ForwardDynamicsDerivativesData& data, Eigen::Ref<Eigen::MatrixXd> out) {
  if (link < 0 || link >= model.numLinks()) throw Error("forwardDynamicsRow: no link " + std::to_string(link));
  const Link& L = model.link(link);
  const int nv = model.nv();
  if (out.rows() != L.nv || out.cols() != 3 * nv)
    throw Error("forwardDynamicsRow: output must be " + std::to_string(L.nv) + " x " + std::to_string(3 * nv));
  forwardState(model, q, dq, tau, data);
  computeCmtmDynamics(model, data.state, data.cmtm);
  for (int r = 0; r < L.nv; ++r) {
    data.seed.setZero();
    data.seed[L.v_index + r] = 1.0;
    productAtState(model, data.seed, data, data.product);
    out.row(r) = data.product.transpose();
  }
}

}  // namespace cmtm
