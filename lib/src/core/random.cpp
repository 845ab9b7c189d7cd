#include "cmtm/core/random.hpp"

#include <cmath>

#include "cmtm/spatial/so3.hpp"

namespace cmtm {

Vector3d Rng::unitVector() {
  // Normalized Gaussian-free construction: uniform in the cube, rejected outside the unit ball.
  for (;;) {
    const Vector3d v = vector3(-1.0, 1.0);
    const double n = v.norm();
    if (n > 1e-3 && n <= 1.0) return v / n;
  }
}

Eigen::Vector4d Rng::quaternion() {
  // Shoemake's method: uniform on S^3.
  const double u1 = uniform(), u2 = uniform(), u3 = uniform();
  const double a = std::sqrt(1.0 - u1), b = std::sqrt(u1), t1 = 2.0 * M_PI * u2, t2 = 2.0 * M_PI * u3;
  return Eigen::Vector4d(a * std::sin(t1), a * std::cos(t1), b * std::sin(t2), b * std::cos(t2));
}

Matrix3d Rng::rotation() { return quaternionToRotation<double>(quaternion()); }

}  // namespace cmtm
