#include "cmtm/identification/base_parameters.hpp"

#include <Eigen/QR>
#include <Eigen/SVD>
#include <algorithm>
#include <optional>
#include <string>
#include <limits>
#include <cmath>

#include "cmtm/core/error.hpp"
#include "cmtm/derivatives/cmtm_derivatives.hpp"
#include "cmtm/identification/regressor.hpp"
#include "cmtm/multibody/state.hpp"

namespace cmtm {

namespace {

// The relative gap under which two remaining column norms count as tied (docs/theory.md §10): far above the rounding
// of the norms (about sqrt(rows) eps, 1e-14 here) and far below the gaps between columns that are not symmetric.
constexpr double kPivotTieTolerance = 1e-9;

}  // namespace

PivotedQr pivotedQr(const Eigen::Ref<const Eigen::MatrixXd>& A, const std::vector<int>& tie_order, double tolerance) {
  const Eigen::Index m = A.rows(), p = A.cols();
  if (static_cast<Eigen::Index>(tie_order.size()) != p) throw Error("pivotedQr: one tie rank per column");
  PivotedQr out;
  Eigen::MatrixXd W = A;
  out.pivots.resize(static_cast<size_t>(p));
  for (Eigen::Index c = 0; c < p; ++c) out.pivots[static_cast<size_t>(c)] = static_cast<int>(c);
  VectorXd norms(p);
  double first = 0.0;
  Eigen::Index k = 0;
  for (; k < std::min(m, p); ++k) {
    // Exact norms of the remaining parts, recomputed at every step (no downdating, whose error would decide ties).
    for (Eigen::Index c = k; c < p; ++c) norms[c] = W.col(c).tail(m - k).norm();
    const double best = norms.segment(k, p - k).maxCoeff();
    if (k == 0) first = best;
    if (!(best > tolerance * first) || !(best > 0.0)) break;
    Eigen::Index chosen = -1;
    for (Eigen::Index c = k; c < p; ++c)
      if (norms[c] >= best * (1.0 - kPivotTieTolerance) &&
          (chosen < 0 || tie_order[static_cast<size_t>(out.pivots[static_cast<size_t>(c)])] <
                             tie_order[static_cast<size_t>(out.pivots[static_cast<size_t>(chosen)])]))
        chosen = c;
    if (chosen != k) {
      W.col(k).swap(W.col(chosen));
      std::swap(out.pivots[static_cast<size_t>(k)], out.pivots[static_cast<size_t>(chosen)]);
    }
    // Householder reflection H = I - 2 v v^T / (v^T v) with v = x - beta e_1, beta = -sign(x_0) |x| (no cancellation
    // in v_0): it takes x to [beta; 0] and is applied to the remaining columns as W -= v (2 v^T W / v^T v).
    auto x = W.col(k).tail(m - k);
    const double norm_x = x.norm();
    const double beta = x[0] > 0 ? -norm_x : norm_x;
    if (m - k > 1) {
      VectorXd v = x;
      v[0] -= beta;
      const double vv = v.squaredNorm();
      if (vv > 0.0) {
        auto block = W.block(k, k + 1, m - k, p - k - 1);
        const Eigen::RowVectorXd w = (v.transpose() * block) * (2.0 / vv);
        block.noalias() -= v * w;
      }
    }
    x.setZero();
    x[0] = beta;
  }
  out.rank = static_cast<int>(k);
  out.R = W.topRows(std::min(m, p)).triangularView<Eigen::Upper>();
  return out;
}

BaseParameters baseParametersFromRegressor(const Eigen::Ref<const Eigen::MatrixXd>& Y, const std::vector<int>& tie_order,
                                           double tolerance) {
  const Eigen::Index p = Y.cols();
  if (Y.rows() < 1 || p < 1) throw Error("base parameters: the stacked regressor is empty");
  // RMS of every column; columns that never act (a massless world-fixed link, say) stay at zero scale.
  VectorXd rms = Y.colwise().norm().transpose() / std::sqrt(static_cast<double>(Y.rows()));
  const double largest = rms.maxCoeff();
  if (!(largest > 0.0)) throw Error("base parameters: the regressor is zero at every state (no mass can act)");
  VectorXd inv(p);
  for (Eigen::Index c = 0; c < p; ++c) inv[c] = rms[c] > 1e-12 * largest ? 1.0 / rms[c] : 0.0;
  const PivotedQr qr = pivotedQr(Y * inv.asDiagonal(), tie_order, tolerance);
  const int r = qr.rank;
  const auto pivot = [&qr](Eigen::Index i) { return qr.pivots[static_cast<size_t>(i)]; };
  BaseParameters base;
  base.columns.assign(qr.pivots.begin(), qr.pivots.begin() + r);
  base.scale.resize(r);
  for (int i = 0; i < r; ++i) base.scale[i] = inv[pivot(i)];
  // beta_s = R11^-1 R12 in scaled columns, i.e. Y_2 = Y_1 diag(inv_1) beta_s diag(rms_2).
  const Eigen::MatrixXd R = qr.R.topRows(r);
  // (Only when some columns depend on others: a triangular solve with an empty right-hand side makes Eigen bind a
  // reference to null data, which UBSan reports; found by the sanitizer build on a free body, rank 10 of 10.)
  const Eigen::MatrixXd beta_s = r < p ? Eigen::MatrixXd(R.leftCols(r).triangularView<Eigen::Upper>().solve(R.rightCols(p - r)))
                                       : Eigen::MatrixXd(r, 0);
  base.combination = Eigen::MatrixXd::Zero(r, p);
  for (int i = 0; i < r; ++i) base.combination(i, pivot(i)) = 1.0;
  for (Eigen::Index j = 0; j < p - r; ++j) {
    const int c = pivot(r + j);
    for (int i = 0; i < r; ++i) base.combination(i, c) = inv[pivot(i)] * beta_s(i, j) * rms[c];
  }
  return base;
}

std::vector<int> parameterTieOrder(const Model& model) {
  const int p = 10 * model.numLinks();
  std::vector<int> by_label(static_cast<size_t>(p));
  for (int c = 0; c < p; ++c) by_label[static_cast<size_t>(c)] = c;
  std::sort(by_label.begin(), by_label.end(), [&model](int a, int b) {
    const std::string &la = model.link(a / 10).name, &lb = model.link(b / 10).name;
    return la != lb ? la < lb : a % 10 < b % 10;
  });
  std::vector<int> tie_order(static_cast<size_t>(p));
  for (int i = 0; i < p; ++i) tie_order[static_cast<size_t>(by_label[static_cast<size_t>(i)])] = i;
  return tie_order;
}

BaseParameters computeBaseParameters(const Model& model, int states, std::uint64_t seed, double tolerance) {
  if (states < 1) throw Error("base parameters: need at least one random state");
  Eigen::MatrixXd Y(6 * states, 10 * model.numLinks());
  CmtmData data(model);
  for (int k = 0; k < states; ++k) {
    computeCmtmDynamics(model, randomState(model, seed + static_cast<std::uint64_t>(k)), data);
    baseRegressor(model, data, Y.middleRows(6 * k, 6));
  }
  return baseParametersFromRegressor(Y, parameterTieOrder(model), tolerance);
}

void reducedRegressor(const BaseParameters& base, const Eigen::Ref<const Eigen::MatrixXd>& Y, Eigen::Ref<Eigen::MatrixXd> Ybar) {
  if (Ybar.rows() != Y.rows() || Ybar.cols() != base.rank()) throw Error("reducedRegressor: output has the wrong size");
  for (int i = 0; i < base.rank(); ++i) Ybar.col(i) = Y.col(base.columns[static_cast<size_t>(i)]) * base.scale[i];
}

void expandReducedGradient(const BaseParameters& base, const Eigen::Ref<const Eigen::MatrixXd>& dYbar,
                           Eigen::Ref<Eigen::MatrixXd> dY) {
  if (dYbar.cols() != base.rank() || dY.rows() != dYbar.rows()) throw Error("expandReducedGradient: wrong sizes");
  dY.setZero();
  for (int i = 0; i < base.rank(); ++i) dY.col(base.columns[static_cast<size_t>(i)]) = dYbar.col(i) * base.scale[i];
}

double conditionNumber(const Eigen::Ref<const Eigen::MatrixXd>& A, Eigen::MatrixXd* gradient, VectorXd* singular_values) {
  if (A.cols() < 1 || A.rows() < A.cols()) throw Error("condition number: need a tall matrix with at least one column");
  const Eigen::BDCSVD<Eigen::MatrixXd> svd(A, gradient ? Eigen::ComputeThinU | Eigen::ComputeThinV : 0);
  const VectorXd& s = svd.singularValues();
  const int r = static_cast<int>(s.size()) - 1;
  if (!(s[r] > 0.0)) throw Error("condition number: the reduced regressor is rank deficient on these samples");
  const double kappa = s[0] / s[r];
  if (gradient)
    *gradient = (svd.matrixU().col(0) * svd.matrixV().col(0).transpose() -
                 kappa * svd.matrixU().col(r) * svd.matrixV().col(r).transpose()) / s[r];
  if (singular_values) *singular_values = s;
  return kappa;
}

namespace {

// Eigenvalues of a symmetric tridiagonal T with zero diagonal and off-diagonal b (size m - 1) below x: the Sturm
// count, from the signs of the pivots of T - x I (a zero pivot is nudged to a tiny negative, as in LAPACK's dstebz).
int sturmCountBelow(const VectorXd& b, double x, double tiny) {
  int count = 0;
  double q = -x;
  for (Eigen::Index i = 0;; ++i) {
    if (std::abs(q) < tiny) q = -tiny;
    if (q < 0) ++count;
    if (i == b.size()) break;
    q = -x - b[i] * b[i] / q;
  }
  return count;
}

// The eigenvalue of T (as above) whose Sturm count crosses `k` (the k-th smallest, 1-based), by bisection on [lo, hi]
// to the last bit.
double bisectEigenvalue(const VectorXd& b, int k, double lo, double hi, double tiny) {
  for (int it = 0; it < 200 && hi - lo > 2 * std::numeric_limits<double>::epsilon() * std::abs(hi); ++it) {
    const double mid = 0.5 * (lo + hi);
    if (mid <= lo || mid >= hi) break;
    (sturmCountBelow(b, mid, tiny) >= k ? hi : lo) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace

struct ConditionData::Storage {
  Eigen::HouseholderQR<Eigen::MatrixXd> qr;
  Eigen::MatrixXd R;
  // The extreme singular pairs of R: its bidiagonalization, the Golub-Kahan off-diagonal, and the tridiagonal LU
  // scratch of the inverse iteration. Engaged at the first use: Eigen 3.4's default constructor sizes its band
  // storage -1 and throws bad_alloc.
  std::optional<Eigen::internal::UpperBidiagonalization<Eigen::MatrixXd>> bidiagonal;
  VectorXd golub_kahan, tri_d, tri_du, tri_du2, tri_dl, tri_z;
  std::vector<char> tri_swapped;
  std::vector<Eigen::HouseholderQR<Eigen::MatrixXd>> block_qr;  // tall-skinny QR: one per row block
  Eigen::MatrixXd stacked;                                       // [R_1; ...; R_B]
};

ConditionData::ConditionData() : storage_(std::make_unique<Storage>()) {}
ConditionData::~ConditionData() = default;
ConditionData::ConditionData(ConditionData&&) noexcept = default;
ConditionData& ConditionData::operator=(ConditionData&&) noexcept = default;

namespace {

// An eigenvector of T (as above) for its eigenvalue lambda: two steps of inverse iteration, solving (T - lambda I) z =
// z_prev by Gaussian elimination with partial pivoting on the tridiagonal (a zero pivot becomes `tiny`).
void tridiagonalEigenvector(const VectorXd& b, double lambda, double tiny, ConditionData::Storage& ws, VectorXd& z) {
  const Eigen::Index m = b.size() + 1;
  VectorXd &d = ws.tri_d, &du = ws.tri_du, &du2 = ws.tri_du2, &dl = ws.tri_dl;
  std::vector<char>& swapped = ws.tri_swapped;
  d.setConstant(m, -lambda);
  du.resize(m), du2.setZero(m), dl.resize(m), swapped.assign(static_cast<size_t>(m), 0);
  du.head(m - 1) = b, dl.head(m - 1) = b;
  for (Eigen::Index i = 0; i + 1 < m; ++i) {  // LU: U has two superdiagonals after row swaps
    if (std::abs(d[i]) >= std::abs(dl[i])) {
      if (std::abs(d[i]) < tiny) d[i] = tiny;
      const double f = dl[i] / d[i];
      dl[i] = f;
      d[i + 1] -= f * du[i];
    } else {  // swap rows i and i + 1
      const double f = d[i] / dl[i];
      d[i] = dl[i];
      dl[i] = f;
      const double t = du[i];
      du[i] = d[i + 1];
      d[i + 1] = t - f * d[i + 1];
      if (i + 2 < m) {
        du2[i] = du[i + 1];
        du[i + 1] = -f * du[i + 1];
      }
      swapped[static_cast<size_t>(i)] = 1;
    }
  }
  if (std::abs(d[m - 1]) < tiny) d[m - 1] = tiny;
  z.resize(m);
  for (Eigen::Index i = 0; i < m; ++i) z[i] = 1.0 + 0.5 * std::sin(1.7 * static_cast<double>(i) + 0.3);  // fixed start
  for (int step = 0; step < 2; ++step) {
    for (Eigen::Index i = 0; i + 1 < m; ++i) {  // L y = P z
      if (swapped[static_cast<size_t>(i)]) std::swap(z[i], z[i + 1]);
      z[i + 1] -= dl[i] * z[i];
    }
    for (Eigen::Index i = m - 1; i >= 0; --i) {  // U x = y
      double t = z[i];
      if (i + 1 < m) t -= du[i] * z[i + 1];
      if (i + 2 < m) t -= du2[i] * z[i + 2];
      z[i] = t / d[i];
    }
    z.normalize();
  }
}

// kappa and the extreme right singular vectors of an upper-triangular R (r x r) with A's singular values: the
// Householder bidiagonalization R = U B V^T, then B's extreme singular values by bisection on its Golub-Kahan form
// (T = P [0 B^T; B 0] P^T, tridiagonal with zero diagonal and off-diagonal d_1, e_1, d_2, ..., d_r, eigenvalues
// +-sigma_i, eigenvector [v_1, u_1, v_2, u_2, ...] / sqrt 2), their vectors by inverse iteration on T, and v = V v_B.
// Only the two pairs the gradient needs: 1.8 ms against 7.7 ms for a full SVD of a 189 x 189 R (bench_identification).
double conditionNumberOfR(ConditionData::Storage& ws, ExtremeSingularPairs& pairs) {
  const Eigen::Index r = ws.R.cols();
  if (ws.bidiagonal && ws.bidiagonal->bidiagonal().cols() == r)
    ws.bidiagonal->compute(ws.R);
  else
    ws.bidiagonal.emplace(ws.R);  // constructing from R sizes the band storage, then computes
  // The band storage of B (one superdiagonal): entry (i, j) is coeffs(1 + i - j, j).
  const auto& C = ws.bidiagonal->bidiagonal().coeffs();
  VectorXd& b = ws.golub_kahan;
  b.resize(2 * r - 1);
  for (Eigen::Index i = 0; i < r; ++i) {
    b[2 * i] = C(1, i);                         // d_i = B(i, i)
    if (i + 1 < r) b[2 * i + 1] = C(0, i + 1);  // e_i = B(i, i + 1)
  }
  double bound = 0.0;  // Gershgorin: every |eigenvalue| of T is below the largest row sum
  for (Eigen::Index i = 0; i < 2 * r; ++i)
    bound = std::max(bound, (i > 0 ? std::abs(b[i - 1]) : 0.0) + (i < 2 * r - 1 ? std::abs(b[i]) : 0.0));
  if (!(bound > 0.0) || !std::isfinite(bound)) return std::numeric_limits<double>::infinity();
  const double tiny = std::numeric_limits<double>::min() / std::numeric_limits<double>::epsilon() + 1e-300 * bound;
  const int m = static_cast<int>(2 * r);
  const double sigma_max = bisectEigenvalue(b, m, 0.0, bound, tiny);  // the largest of the 2 r eigenvalues
  // sigma_min: the smallest positive eigenvalue, the (r + 1)-th; below eps sigma_max R is rank deficient.
  const double floor = std::numeric_limits<double>::epsilon() * sigma_max;
  if (sturmCountBelow(b, floor, tiny) > r) return std::numeric_limits<double>::infinity();
  const double sigma_min = bisectEigenvalue(b, static_cast<int>(r) + 1, floor, bound, tiny);
  pairs.sigma_max = sigma_max;
  pairs.sigma_min = sigma_min;
  for (int which = 0; which < 2; ++which) {
    tridiagonalEigenvector(b, which == 0 ? sigma_max : sigma_min, std::numeric_limits<double>::epsilon() * bound, ws, ws.tri_z);
    VectorXd& v = which == 0 ? pairs.v_max : pairs.v_min;
    v.resize(r);
    for (Eigen::Index i = 0; i < r; ++i) v[i] = ws.tri_z[2 * i];
    v.normalize();
    v = ws.bidiagonal->householderV() * v;
  }
  return sigma_max / sigma_min;
}

}  // namespace

double conditionNumberByQr(const Eigen::Ref<const Eigen::MatrixXd>& A, ConditionData& workspace,
                           ExtremeSingularPairs& pairs) {
  ConditionData::Storage& ws = workspace.storage();
  if (A.cols() < 1 || A.rows() < A.cols()) throw Error("condition number: need a tall matrix with at least one column");
  ws.qr.compute(A);
  ws.R = ws.qr.matrixQR().topRows(A.cols()).triangularView<Eigen::Upper>();
  return conditionNumberOfR(ws, pairs);
}

void prepareBlocks(int blocks, int columns, ConditionData& workspace) {
  ConditionData::Storage& ws = workspace.storage();
  if (blocks < 1 || columns < 1) throw Error("condition number: need at least one block and one column");
  ws.block_qr.resize(static_cast<size_t>(blocks));
  ws.stacked.resize(static_cast<Eigen::Index>(blocks) * columns, columns);
}

void factorBlock(const Eigen::Ref<const Eigen::MatrixXd>& block, int b, ConditionData& workspace) {
  ConditionData::Storage& ws = workspace.storage();
  const Eigen::Index r = ws.stacked.cols();
  if (block.cols() != r || block.rows() < r) throw Error("condition number: a row block must be tall and r wide");
  Eigen::HouseholderQR<Eigen::MatrixXd>& qr = ws.block_qr[static_cast<size_t>(b)];
  qr.compute(block);
  ws.stacked.middleRows(b * r, r) = qr.matrixQR().topRows(r).triangularView<Eigen::Upper>();
}

double conditionNumberOfBlocks(ConditionData& workspace, ExtremeSingularPairs& pairs) {
  ConditionData::Storage& ws = workspace.storage();
  const Eigen::Index r = ws.stacked.cols();
  if (ws.block_qr.size() == 1) {
    ws.R = ws.stacked;
  } else {
    ws.qr.compute(ws.stacked);
    ws.R = ws.qr.matrixQR().topRows(r).triangularView<Eigen::Upper>();
  }
  return conditionNumberOfR(ws, pairs);
}

}  // namespace cmtm
