// SO(3) exponential, quaternions and the right Jacobian J_r with its first and second derivatives (docs/theory.md §3.3).
// Templated on the scalar (double, ceres::Jet). Near |phi| = 0 every coefficient uses its power series:
// the closed forms lose all accuracy there (docs/theory.md §9), and their derivatives are singular at 0 for autodiff.
#pragma once

#include <cmath>

#include "cmtm/spatial/spatial_algebra.hpp"

namespace cmtm {

// Below this angle the series are used (docs/theory.md §3.3: the closed forms of a'', b'' lose digits below 0.5).
inline constexpr double kSo3SeriesAngle = 0.5;

// Scalar functions of s = |phi|^2 used by exp and J_r (docs/theory.md §3.3):
//   sinc = sin(t)/t, a = (cos t - 1)/t^2, b = (t - sin t)/t^3 and the derivatives of a, b with respect to s.
template <class S>
struct So3Coefficients {
  S sinc, a, b, da, db, dda, ddb;
};

namespace detail {
// Power series f(s) = sum_k c[k] s^k of sinc, a and b, and their first and second derivatives in s.
struct So3Series {
  static constexpr int kTerms = 12;
  double sinc[kTerms], a[kTerms], b[kTerms], da[kTerms], db[kTerms], dda[kTerms], ddb[kTerms];
};
const So3Series& so3Series();

template <class S>
S horner(const double* c, int n, const S& s) {
  S r = S(c[n - 1]);
  for (int k = n - 2; k >= 0; --k) r = r * s + S(c[k]);
  return r;
}
}  // namespace detail

template <class S>
So3Coefficients<S> so3Coefficients(const S& s) {
  using std::cos;
  using std::sin;
  using std::sqrt;
  So3Coefficients<S> k;
  if (s < S(kSo3SeriesAngle * kSo3SeriesAngle)) {
    const auto& c = detail::so3Series();
    const int n = detail::So3Series::kTerms;
    k.sinc = detail::horner(c.sinc, n, s);
    k.a = detail::horner(c.a, n, s);
    k.b = detail::horner(c.b, n, s);
    k.da = detail::horner(c.da, n, s);
    k.db = detail::horner(c.db, n, s);
    k.dda = detail::horner(c.dda, n, s);
    k.ddb = detail::horner(c.ddb, n, s);
    return k;
  }
  const S t = sqrt(s);
  const S ct = cos(t), st = sin(t);
  const S t3 = t * s, t5 = t3 * s, t7 = t5 * s;
  k.sinc = st / t;
  k.a = (ct - S(1)) / s;
  k.b = (t - st) / t3;
  k.da = (S(1) - ct - S(0.5) * t * st) / (s * s);
  k.dda = (-s * ct + S(5) * t * st + S(8) * ct - S(8)) / (S(4) * s * s * s);
  k.db = (S(3) * st - t * ct - S(2) * t) / (S(2) * t5);
  k.ddb = (s * st + S(7) * t * ct + S(8) * t - S(15) * st) / (S(4) * t7);
  return k;
}

// R = exp(phi^) (Rodrigues).
template <class S>
Mat3<S> expSO3(const Vec3<S>& phi) {
  const So3Coefficients<S> k = so3Coefficients<S>(phi.squaredNorm());
  const Mat3<S> K = skew<S>(phi);
  return Mat3<S>::Identity() + k.sinc * K - k.a * (K * K);
}

// J_r(phi) = I + a K + b K^2, with R^T dR = (J_r dphi)^.
template <class S>
Mat3<S> rightJacobian(const Vec3<S>& phi) {
  const So3Coefficients<S> k = so3Coefficients<S>(phi.squaredNorm());
  const Mat3<S> K = skew<S>(phi);
  return Mat3<S>::Identity() + k.a * K + k.b * (K * K);
}

// Directional derivative dJ_r(phi)[u] (docs/theory.md §3.3).
template <class S>
Mat3<S> rightJacobianDerivative(const Vec3<S>& phi, const Vec3<S>& u) {
  const So3Coefficients<S> k = so3Coefficients<S>(phi.squaredNorm());
  const Mat3<S> K = skew<S>(phi), U = skew<S>(u);
  const S pu = phi.dot(u);
  return S(2) * k.da * pu * K + k.a * U + S(2) * k.db * pu * (K * K) + k.b * (U * K + K * U);
}

// Second directional derivative d^2J_r(phi)[u, w] (docs/theory.md §3.3).
template <class S>
Mat3<S> rightJacobianSecondDerivative(const Vec3<S>& phi, const Vec3<S>& u, const Vec3<S>& w) {
  const So3Coefficients<S> k = so3Coefficients<S>(phi.squaredNorm());
  const Mat3<S> K = skew<S>(phi), U = skew<S>(u), W = skew<S>(w);
  const S pu = phi.dot(u), pw = phi.dot(w), uw = u.dot(w);
  return (S(4) * k.dda * pu * pw + S(2) * k.da * uw) * K + S(2) * k.da * pu * W + S(2) * k.da * pw * U +
         (S(4) * k.ddb * pu * pw + S(2) * k.db * uw) * (K * K) + S(2) * k.db * pu * (W * K + K * W) +
         S(2) * k.db * pw * (U * K + K * U) + k.b * (U * W + W * U);
}

// Rotation of a unit quaternion stored as [qx, qy, qz, qw] (the order of Pinocchio and of our state files).
template <class S, class Q>
Mat3<S> quaternionToRotation(const Q& q) {
  const S x = S(q[0]), y = S(q[1]), z = S(q[2]), w = S(q[3]);
  Mat3<S> R;
  R << S(1) - S(2) * (y * y + z * z), S(2) * (x * y - z * w), S(2) * (x * z + y * w),  //
      S(2) * (x * y + z * w), S(1) - S(2) * (x * x + z * z), S(2) * (y * z - x * w),   //
      S(2) * (x * z - y * w), S(2) * (y * z + x * w), S(1) - S(2) * (x * x + y * y);
  return R;
}

// [qx, qy, qz, qw] of a rotation matrix, with qw >= 0.
Eigen::Vector4d rotationToQuaternion(const Matrix3d& R);

// Rotation vector phi with exp(phi^) = R and |phi| <= pi.
Vector3d logSO3(const Matrix3d& R);

// Rotation from roll-pitch-yaw (URDF convention: R = Rz(yaw) Ry(pitch) Rx(roll)).
Matrix3d rotationFromRpy(const Vector3d& rpy);

}  // namespace cmtm
