#include "cmtm/spatial/so3.hpp"

#include <Eigen/Geometry>

namespace cmtm {
namespace detail {

namespace {
// Fills c with the first and second s-derivatives of the series f = sum_k f[k] s^k.
void differentiate(const double* f, double* df, int n) {
  for (int k = 0; k < n; ++k) df[k] = (k + 1 < n) ? (k + 1) * f[k + 1] : 0.0;
}

So3Series makeSeries() {
  So3Series c{};
  // factorial[m] = m!
  double factorial[2 * So3Series::kTerms + 8];
  factorial[0] = 1.0;
  for (int m = 1; m < 2 * So3Series::kTerms + 8; ++m) factorial[m] = factorial[m - 1] * m;
  for (int k = 0; k < So3Series::kTerms; ++k) {
    const double sign = (k % 2 == 0) ? 1.0 : -1.0;
    c.sinc[k] = sign / factorial[2 * k + 1];  // sin t / t
    c.a[k] = -sign / factorial[2 * k + 2];    // (cos t - 1)/t^2
    c.b[k] = sign / factorial[2 * k + 3];     // (t - sin t)/t^3
  }
  differentiate(c.a, c.da, So3Series::kTerms);
  differentiate(c.b, c.db, So3Series::kTerms);
  differentiate(c.da, c.dda, So3Series::kTerms);
  differentiate(c.db, c.ddb, So3Series::kTerms);
  return c;
}
}  // namespace

const So3Series& so3Series() {
  static const So3Series series = makeSeries();
  return series;
}

}  // namespace detail

Eigen::Vector4d rotationToQuaternion(const Matrix3d& R) {
  Eigen::Quaterniond q(R);
  q.normalize();
  if (q.w() < 0) q.coeffs() *= -1.0;
  return q.coeffs();  // Eigen stores [x, y, z, w]
}

Vector3d logSO3(const Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

Matrix3d rotationFromRpy(const Vector3d& rpy) {
  return (Eigen::AngleAxisd(rpy.z(), Vector3d::UnitZ()) * Eigen::AngleAxisd(rpy.y(), Vector3d::UnitY()) *
          Eigen::AngleAxisd(rpy.x(), Vector3d::UnitX()))
      .toRotationMatrix();
}

}  // namespace cmtm
