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
      inverse_pivot(VectorXd::Zero(model.nv())),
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
  double depths = 0;  // the strictly lower nonzeros of L: the number of ancestors of every coordinate
  for (int k = 0; k < model.nv(); ++k)
    for (int j = coordinate_parent[static_cast<size_t>(k)]; j >= 0; j = coordinate_parent[static_cast<size_t>(j)]) ++depths;
  const double lower = 0.5 * model.nv() * (model.nv() - 1.0);
  dense_mass_matrix = model.nv() > 16 && depths > 0.5 * lower;
  if (dense_mass_matrix) dense_factor = Eigen::LLT<Eigen::MatrixXd>(model.nv());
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

// Solves M X = B in place for the columns of X (nv x m, row-major), with M = L^T D L from factorTreeSparse. Per
// block of W columns (16: eight SSE2 registers), held in registers: L^T from the leaves (each row, once final, scattered into its ancestors),
// then D^-1 and L from the root (each row gathering its ancestors'). Per column O(sum_k d_k), d_k the depth.
template <int W>
void solveColumnBlock(const std::vector<int>& parent, const Eigen::MatrixXd& H, const VectorXd& inverse_pivot,
                      double* X, long stride, long column, long width) {
  using Block = Eigen::Matrix<double, W == Eigen::Dynamic ? Eigen::Dynamic : W, 1>;
  using Row = Eigen::Map<Block, Eigen::Unaligned>;
  const int n = static_cast<int>(H.rows());
  const auto row = [&](int i) { return Row(X + i * stride + column, width); };
  for (int i = n - 1; i >= 0; --i) {
    const Block zi = row(i);
    // A zero row scatters nothing. The right-hand sides are tree-sparse (a column of dtau/dq lives on its
    // coordinate's subtree and root path, a unit vector on one coordinate), so on a branched robot most rows of a
    // block of neighbouring columns stay zero until the root path.
    if ((zi.array() == 0.0).all()) continue;
    for (int j = parent[static_cast<size_t>(i)]; j >= 0; j = parent[static_cast<size_t>(j)]) row(j) -= H(i, j) * zi;
  }
  for (int i = 0; i < n; ++i) {
    Block xi = inverse_pivot[i] * row(i);
    for (int j = parent[static_cast<size_t>(i)]; j >= 0; j = parent[static_cast<size_t>(j)]) xi -= H(i, j) * row(j);
    row(i) = xi;
  }
}

template <class RowMajorMatrix>
void solveTreeSparse(const std::vector<int>& parent, const Eigen::MatrixXd& H, const VectorXd& inverse_pivot,
                     RowMajorMatrix& X) {
  constexpr long kBlock = 16;
  const long m = X.cols();
  long c = 0;
  for (; c + kBlock <= m; c += kBlock) solveColumnBlock<kBlock>(parent, H, inverse_pivot, X.data(), m, c, kBlock);
  if (c < m) solveColumnBlock<Eigen::Dynamic>(parent, H, inverse_pivot, X.data(), m, c, m - c);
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
  if (nv == 0) return;  // nothing moves: an empty Jacobian (and no pivot to scale by)
  computeCmtmDerivatives(model, data.state, data.cmtm);
  torqueJacobian(model, data.cmtm, data.torque_jacobian);
  // Right-hand sides, one per column: -dtau/dq, -dtau/d(dq) and the identity (for M^-1).
  data.jacobian.leftCols(2 * nv) = -data.torque_jacobian.leftCols(2 * nv);
  data.jacobian.rightCols(nv).setIdentity();
  if (data.dense_mass_matrix) {
    data.dense_factor.compute(data.torque_jacobian.rightCols(nv));
    if (data.dense_factor.info() != Eigen::Success)
      throw Error("forward-dynamics derivatives: the mass matrix of model '" + model.name() + "' is not positive definite");
    data.dense_factor.solveInPlace(data.jacobian);
    return;
  }
  data.mass_factor = data.torque_jacobian.rightCols(nv);
  factorTreeSparse(model, data.coordinate_parent, data.mass_factor);
  data.inverse_pivot = data.mass_factor.diagonal().cwiseInverse();
  solveTreeSparse(data.coordinate_parent, data.mass_factor, data.inverse_pivot, data.jacobian);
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

double accelerationCostGradient(const Model& model, const VectorXd& q, const VectorXd& dq, const VectorXd& tau,
                                const VectorXd& weights, ForwardDynamicsDerivativesData& data, Eigen::Ref<VectorXd> out) {
  const int nv = model.nv();
  if ((weights.size() != 0 && weights.size() != nv) || out.size() != 3 * nv)
    throw Error("accelerationCostGradient: weights must have nv = " + std::to_string(nv) +
                " entries (or none) and out 3 nv = " + std::to_string(3 * nv));
  for (int k = 0; k < weights.size(); ++k)
    if (!std::isfinite(weights[k])) throw Error("accelerationCostGradient: weights[" + std::to_string(k) + "] is not finite");
  forwardState(model, q, dq, tau, data);
  computeCmtmDynamics(model, data.state, data.cmtm);
  const VectorXd& ddq = data.aba.ddq;
  if (weights.size())
    data.seed = weights.cwiseProduct(ddq);
  else
    data.seed = ddq;
  productAtState(model, data.seed, data, out);
  return 0.5 * ddq.dot(data.seed);
}

double accelerationCostFromJacobian(const Eigen::Ref<const Eigen::MatrixXd>& jacobian, const VectorXd& ddq,
                                    const VectorXd& weights, VectorXd& gradient) {
  if (jacobian.rows() != ddq.size() || jacobian.cols() != 3 * ddq.size() || weights.size() != ddq.size())
    throw Error("accelerationCostFromJacobian: the Jacobian must be nv x 3 nv and the weights have nv entries");
  const VectorXd seed = weights.cwiseProduct(ddq);
  gradient = jacobian.transpose() * seed;
  return 0.5 * ddq.dot(seed);
}

}  // namespace cmtm
