#include "cmtm/identification/base_parameters.hpp"

#include <Eigen/QR>
#include <Eigen/SVD>
#include <limits>
#include <cmath>

#include "cmtm/core/error.hpp"
#include "cmtm/derivatives/cmtm_derivatives.hpp"
#include "cmtm/identification/regressor.hpp"
#include "cmtm/multibody/state.hpp"

namespace cmtm {

BaseParameters computeBaseParameters(const Model& model, int states, std::uint64_t seed, double tolerance) {
  if (states < 1) throw Error("base parameters: need at least one random state");
  const int p = 10 * model.numLinks();
  Eigen::MatrixXd Y(6 * states, p);
  CmtmData data(model);
  for (int k = 0; k < states; ++k) {
    computeCmtmDynamics(model, randomState(model, seed + static_cast<std::uint64_t>(k)), data);
    baseRegressor(model, data, Y.middleRows(6 * k, 6));
  }
  // RMS of every column; columns that never act (a massless world-fixed link, say) stay at zero scale.
  VectorXd rms = Y.colwise().norm().transpose() / std::sqrt(static_cast<double>(Y.rows()));
  const double largest = rms.maxCoeff();
  if (!(largest > 0.0)) throw Error("base parameters: the regressor is zero at every state (no mass can act)");
  VectorXd inv(p);
  for (int c = 0; c < p; ++c) inv[c] = rms[c] > 1e-12 * largest ? 1.0 / rms[c] : 0.0;
  const Eigen::MatrixXd Ys = Y * inv.asDiagonal();
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(Ys);
  qr.setThreshold(tolerance);
  const int r = static_cast<int>(qr.rank());
  const Eigen::VectorXi pivots = qr.colsPermutation().indices();
  BaseParameters base;
  base.columns.resize(static_cast<size_t>(r));
  base.scale.resize(r);
  for (int i = 0; i < r; ++i) {
    base.columns[static_cast<size_t>(i)] = pivots[i];
    base.scale[i] = inv[pivots[i]];
  }
  // beta_s = R11^-1 R12 in scaled columns; beta = diag(1/rms_1)^-1 ... i.e. Y_2 = Y_1 diag(inv_1) beta_s diag(rms_2).
  const Eigen::MatrixXd R = qr.matrixR().topRows(r).template triangularView<Eigen::Upper>();
  // (Only when some columns depend on others: a triangular solve with an empty right-hand side makes Eigen bind a
  // reference to null data, which UBSan reports; found by the sanitizer build on a free body, rank 10 of 10.)
  const Eigen::MatrixXd beta_s = r < p ? Eigen::MatrixXd(R.leftCols(r).triangularView<Eigen::Upper>().solve(R.rightCols(p - r)))
                                       : Eigen::MatrixXd(r, 0);
  base.combination = Eigen::MatrixXd::Zero(r, p);
  for (int i = 0; i < r; ++i) base.combination(i, pivots[i]) = 1.0;
  for (int j = 0; j < p - r; ++j) {
    const int c = pivots[r + j];
    for (int i = 0; i < r; ++i) base.combination(i, c) = inv[pivots[i]] * beta_s(i, j) * rms[c];
  }
  return base;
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

// kappa and the extreme right singular vectors from an upper-triangular R (r x r) with A's singular values.
double conditionNumberOfR(ConditionWorkspace& ws, ExtremeSingularPairs& pairs) {
  const Eigen::Index r = ws.R.cols();
  ws.svd.compute(ws.R, Eigen::ComputeFullV);
  const VectorXd& s = ws.svd.singularValues();  // descending
  if (!(s[r - 1] > std::numeric_limits<double>::epsilon() * s[0])) return std::numeric_limits<double>::infinity();
  pairs.sigma_max = s[0];
  pairs.sigma_min = s[r - 1];
  pairs.v_max = ws.svd.matrixV().col(0);
  pairs.v_min = ws.svd.matrixV().col(r - 1);
  return s[0] / s[r - 1];
}

}  // namespace

double conditionNumberByQr(const Eigen::Ref<const Eigen::MatrixXd>& A, ConditionWorkspace& ws, ExtremeSingularPairs& pairs) {
  if (A.cols() < 1 || A.rows() < A.cols()) throw Error("condition number: need a tall matrix with at least one column");
  ws.qr.compute(A);
  ws.R = ws.qr.matrixQR().topRows(A.cols()).triangularView<Eigen::Upper>();
  return conditionNumberOfR(ws, pairs);
}

void prepareBlocks(int blocks, int columns, ConditionWorkspace& ws) {
  if (blocks < 1 || columns < 1) throw Error("condition number: need at least one block and one column");
  ws.block_qr.resize(static_cast<size_t>(blocks));
  ws.stacked.resize(static_cast<Eigen::Index>(blocks) * columns, columns);
}

void factorBlock(const Eigen::Ref<const Eigen::MatrixXd>& block, int b, ConditionWorkspace& ws) {
  const Eigen::Index r = ws.stacked.cols();
  if (block.cols() != r || block.rows() < r) throw Error("condition number: a row block must be tall and r wide");
  Eigen::HouseholderQR<Eigen::MatrixXd>& qr = ws.block_qr[static_cast<size_t>(b)];
  qr.compute(block);
  ws.stacked.middleRows(b * r, r) = qr.matrixQR().topRows(r).triangularView<Eigen::Upper>();
}

double conditionNumberOfBlocks(ConditionWorkspace& ws, ExtremeSingularPairs& pairs) {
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
