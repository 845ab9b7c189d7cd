// CMTM algebra (docs/theory.md §2) against its dense 18x18 definition and against time derivatives by finite differences.
#include <gtest/gtest.h>

#include <functional>

#include "cmtm/spatial/cmtm_algebra.hpp"
#include "cmtm/core/random.hpp"
#include "cmtm/spatial/so3.hpp"
#include "test_support.hpp"

using namespace cmtm;
using cmtm::test::relativeError;

namespace {

Vector6d random6(Rng& rng) {
  Vector6d v;
  for (int k = 0; k < 6; ++k) v[k] = rng.uniform(-1, 1);
  return v;
}
Vector18d random18(Rng& rng) {
  Vector18d v;
  for (int k = 0; k < 18; ++k) v[k] = rng.uniform(-1, 1);
  return v;
}
Cmtm randomCmtm(Rng& rng) { return Cmtm{Pose3d{rng.rotation(), rng.vector3(-1, 1)}, random6(rng), random6(rng)}; }

// Jet J(u) = [u; du/dt; 1/2 d2u/dt2] of a motion vector u(t) = u0 + t u1 + t^2 u2.
Matrix18d jetOfTransform(const std::function<Matrix6d(double)>& X) {
  const double h = 1e-4;
  const Matrix6d X0 = X(0), X1 = (X(h) - X(-h)) / (2 * h), X2 = 0.5 * (X(h) - 2 * X0 + X(-h)) / (h * h);
  Matrix18d m = Matrix18d::Zero();
  for (int k = 0; k < 3; ++k) m.block<6, 6>(6 * k, 6 * k) = X0;
  m.block<6, 6>(6, 0) = X1;
  m.block<6, 6>(12, 6) = X1;
  m.block<6, 6>(12, 0) = X2;
  return m;
}

}  // namespace

TEST(CmtmAlgebra, DenseFormIsTheJetOfTheMotionTransform) {
  // A pose moving with constant body velocity v and acceleration a: T(t) = T0 exp(t v + t^2/2 a) to second order.
  Rng rng(1);
  const Cmtm C = randomCmtm(rng);
  const auto X = [&](double t) {
    const Vector6d xi = t * C.v + 0.5 * t * t * C.a;
    const Matrix3d R = expSO3<double>(Vector3d(angular(xi)));
    const Pose3d step{R, rightJacobian<double>(Vector3d(-angular(xi))) * linear(xi)};
    return motionTransform(C.T * step);
  };
  EXPECT_LT(relativeError(C.dense(), jetOfTransform(X)), 1e-6);
}

TEST(CmtmAlgebra, ProductInverseAndActionsMatchDenseMatrices) {
  Rng rng(2);
  for (int trial = 0; trial < 10; ++trial) {
    const Cmtm A = randomCmtm(rng), B = randomCmtm(rng);
    EXPECT_LT(relativeError((A * B).dense(), A.dense() * B.dense()), 1e-14);  // closure
    EXPECT_LT(relativeError(A.inverse().dense(), A.dense().inverse()), 1e-13);
    EXPECT_LT(relativeError((A * A.inverse()).dense(), Matrix18d::Identity()), 1e-14);
    const Vector18d u = random18(rng);
    EXPECT_LT(relativeError(A.apply(u), A.dense() * u), 1e-14);
    EXPECT_LT(relativeError(A.applyTranspose(u), A.dense().transpose() * u), 1e-14);
    // (X^-1)^T without forming the inverse (the DGC backward step), against the dense inverse's transpose.
    EXPECT_LT(relativeError(A.applyInverseTranspose(u), A.dense().inverse().transpose() * u), 1e-13);
    Vector18d lower = u, last = u;
    lower.head<6>().setZero();
    last.head<12>().setZero();
    EXPECT_LT(relativeError(A.applyLowerBlocks(lower), A.dense() * lower), 1e-14);
    EXPECT_LT(relativeError(A.applyLastBlock(last), A.dense() * last), 1e-14);
    Matrix6x18d Bm;
    for (int c = 0; c < 18; ++c) Bm.col(c) = random6(rng);
    EXPECT_LT(relativeError(A.rightMultiply(Bm), Bm * A.dense()), 1e-14);
  }
}

TEST(CmtmAlgebra, WithoutTheHalfTheBlockMatrixIsNotClosed) {
  // Negative control N5: T(X, Xdot, Xddot) without the 1/2 is not closed under products.
  Rng rng(3);
  const Cmtm A = randomCmtm(rng), B = randomCmtm(rng);
  const auto noHalf = [](const Cmtm& C) {
    Matrix18d m = C.dense();
    m.block<6, 6>(12, 0) *= 2.0;
    return m;
  };
  EXPECT_GT(relativeError(noHalf(A * B), noHalf(A) * noHalf(B)), 1e-2);
}

TEST(CmtmAlgebra, CrossOperatorIdentities) {
  Rng rng(4);
  const Cmtm X = randomCmtm(rng);
  const Vector18d u = random18(rng), w = random18(rng);
  // X [u x] X^-1 = [(X u) x]  (docs/theory.md §2.3, the analogue of Eq. 5)
  EXPECT_LT(relativeError(X.dense() * cross18(u) * X.inverse().dense(), cross18(X.apply(u))), 1e-13);
  // J(u x w) = [J(u) x] J(w) for u(t), w(t) polynomials: the jet of a cross product.
  const auto at = [](const Vector18d& j, double t) {
    return Vector6d(j.segment<6>(0) + t * j.segment<6>(6) + t * t * j.segment<6>(12));
  };
  const double h = 1e-4;
  const auto cr = [&](double t) { return crossMotion<double>(at(u, t), at(w, t)); };
  Vector18d jet;
  jet << cr(0), (cr(h) - cr(-h)) / (2 * h), 0.5 * (cr(h) - 2 * cr(0) + cr(-h)) / (h * h);
  EXPECT_LT(relativeError(cross18(u) * w, jet), 1e-7);
}

TEST(CmtmAlgebra, VariationMapAndItsInverse) {
  Rng rng(5);
  const Vector6d v = random6(rng), a = random6(rng);
  EXPECT_LT(relativeError(variationMap(v, a) * variationMapInverse(v, a), Matrix18d::Identity()), 1e-15);
  const Vector18d x = random18(rng);
  EXPECT_LT(relativeError(applyVariationMap(v, a, x), variationMap(v, a) * x), 1e-15);
  EXPECT_LT(relativeError(applyVariationMapInverse(v, a, x), variationMapInverse(v, a) * x), 1e-15);
}

TEST(CmtmAlgebra, VariationOfACmtmIsXTimesCrossOfLTimesVariation) {
  // delta X = X [delta x_jet x] with delta x_jet = L(v, a) [delta x; delta v; delta a] (docs/theory.md §2.3, Eq. 14).
  Rng rng(6);
  const Cmtm C = randomCmtm(rng);
  const Vector6d dx = random6(rng), dv = random6(rng), da = random6(rng);
  const double h = 1e-6;
  const auto perturbed = [&](double e) {
    const Matrix3d R = expSO3<double>(Vector3d(e * angular(dx)));
    const Pose3d step{R, rightJacobian<double>(Vector3d(-e * angular(dx))) * (e * linear(dx))};
    return Cmtm{C.T * step, C.v + e * dv, C.a + e * da}.dense();
  };
  const Matrix18d dX = (perturbed(h) - perturbed(-h)) / (2 * h);
  Vector18d var;
  var << dx, dv, da;
  EXPECT_LT(relativeError(dX, C.dense() * cross18(variationMap(C.v, C.a) * var)), 1e-8);
}
