// SO(3) helpers against finite differences and closed forms, including the series branch near zero.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "cmtm/core/random.hpp"
#include "cmtm/spatial/so3.hpp"

using namespace cmtm;

namespace {

// vee(R^T dR) per unit step along u, by central differences.
Matrix3d numericJrColumns(const Vector3d& phi) {
  const double h = 1e-6;
  Matrix3d J;
  for (int k = 0; k < 3; ++k) {
    const Vector3d e = Vector3d::Unit(k) * h;
    const Matrix3d dR = (expSO3<double>(Vector3d(phi + e)) - expSO3<double>(Vector3d(phi - e))) / (2 * h);
    const Matrix3d W = expSO3<double>(phi).transpose() * dR;
    J.col(k) = Vector3d(W(2, 1), W(0, 2), W(1, 0));
  }
  return J;
}

}  // namespace

TEST(So3, ExpMatchesEigenAngleAxisAcrossBranches) {
  Rng rng(3);
  for (double angle : {0.0, 1e-8, 1e-3, 0.3, 0.49999, 0.5, 1.0, 2.0, 3.1}) {
    const Vector3d axis = rng.unitVector();
    const Matrix3d expected = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
    EXPECT_LT((expSO3<double>(Vector3d(angle * axis)) - expected).cwiseAbs().maxCoeff(), 1e-15) << angle;
  }
}

TEST(So3, RightJacobianMatchesFiniteDifferences) {
  Rng rng(4);
  for (double angle : {1e-3, 0.3, 0.6, 2.0, 3.0}) {
    const Vector3d phi = rng.unitVector() * angle;
    EXPECT_LT((rightJacobian<double>(phi) - numericJrColumns(phi)).cwiseAbs().maxCoeff(), 1e-9) << angle;
  }
}

TEST(So3, RightJacobianDerivativesMatchFiniteDifferences) {
  Rng rng(5);
  const double h = 1e-5;
  for (double angle : {1e-3, 0.3, 0.49, 0.51, 2.0, 3.0}) {
    const Vector3d phi = rng.unitVector() * angle, u = rng.vector3(-1, 1), w = rng.vector3(-1, 1);
    const Matrix3d dJ = (rightJacobian<double>(Vector3d(phi + h * u)) - rightJacobian<double>(Vector3d(phi - h * u))) / (2 * h);
    EXPECT_LT((rightJacobianDerivative<double>(phi, u) - dJ).cwiseAbs().maxCoeff(), 1e-9) << angle;
    const Matrix3d d2J = (rightJacobianDerivative<double>(Vector3d(phi + h * w), u) -
                          rightJacobianDerivative<double>(Vector3d(phi - h * w), u)) / (2 * h);
    EXPECT_LT((rightJacobianSecondDerivative<double>(phi, u, w) - d2J).cwiseAbs().maxCoeff(), 1e-8) << angle;
  }
}

TEST(So3, SeriesAndClosedFormAgreeAtTheSwitch) {
  const double s = kSo3SeriesAngle * kSo3SeriesAngle;
  const So3Coefficients<double> below = so3Coefficients<double>(s * (1 - 1e-12));
  const So3Coefficients<double> above = so3Coefficients<double>(s * (1 + 1e-12));
  EXPECT_NEAR(below.a, above.a, 1e-12);
  EXPECT_NEAR(below.b, above.b, 1e-12);
  EXPECT_NEAR(below.da, above.da, 1e-11);
  EXPECT_NEAR(below.db, above.db, 1e-11);
  EXPECT_NEAR(below.dda, above.dda, 1e-10);
  EXPECT_NEAR(below.ddb, above.ddb, 1e-10);
}

TEST(So3, QuaternionRoundTrip) {
  Rng rng(6);
  for (int i = 0; i < 20; ++i) {
    const Matrix3d R = rng.rotation();
    EXPECT_LT((quaternionToRotation<double>(rotationToQuaternion(R)) - R).cwiseAbs().maxCoeff(), 1e-14);
    EXPECT_LT((expSO3<double>(logSO3(R)) - R).cwiseAbs().maxCoeff(), 1e-13);
  }
}
