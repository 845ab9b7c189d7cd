// Spatial-vector algebra of docs/theory.md §1, templated on the scalar so that double and ceres::Jet share one code.
// 6-vectors are linear first: motion v = [nu; omega], force f = [F; n] (moment about the frame origin).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

// The spatial helpers below are a few flops each and sit in every inner loop; GCC does not inline them on its own.
#if defined(__GNUC__)
#define CMTM_INLINE inline __attribute__((always_inline))
#else
#define CMTM_INLINE inline
#endif

namespace cmtm {

template <class S> using Vec3 = Eigen::Matrix<S, 3, 1>;
template <class S> using Vec6 = Eigen::Matrix<S, 6, 1>;
template <class S> using Mat3 = Eigen::Matrix<S, 3, 3>;
template <class S> using Mat6 = Eigen::Matrix<S, 6, 6>;
template <class S> using VecX = Eigen::Matrix<S, Eigen::Dynamic, 1>;

using Vector3d = Eigen::Vector3d;
using Matrix3d = Eigen::Matrix3d;
using Vector6d = Vec6<double>;
using Matrix6d = Mat6<double>;
using VectorXd = Eigen::VectorXd;

template <class S>
CMTM_INLINE Mat3<S> skew(const Vec3<S>& w) {
  Mat3<S> m;
  m << S(0), -w.z(), w.y(),  //
      w.z(), S(0), -w.x(),   //
      -w.y(), w.x(), S(0);
  return m;
}

template <class S> CMTM_INLINE Vec3<S> linear(const Vec6<S>& v) { return v.template head<3>(); }
template <class S> CMTM_INLINE Vec3<S> angular(const Vec6<S>& v) { return v.template tail<3>(); }

// [top; bottom]. Written as two block assignments: Eigen's comma initializer is not inlined by GCC and showed in
// the profile of every pass (docs/derivations.md, "Profile").
template <class S>
CMTM_INLINE Vec6<S> stack(const Vec3<S>& top, const Vec3<S>& bottom) {
  Vec6<S> r;
  r.template head<3>() = top;
  r.template tail<3>() = bottom;
  return r;
}

// v x u with [v x] = [w^ nu^; 0 w^] (motion cross, ad-operator).
template <class S>
CMTM_INLINE Vec6<S> crossMotion(const Vec6<S>& v, const Vec6<S>& u) {
  const Vec3<S> nu = linear(v), w = angular(v);
  return stack<S>(w.cross(linear(u)) + nu.cross(angular(u)), w.cross(angular(u)));
}

// v x* f with [v x]* = [w^ 0; nu^ w^] (force cross).
template <class S>
CMTM_INLINE Vec6<S> crossForce(const Vec6<S>& v, const Vec6<S>& f) {
  const Vec3<S> nu = linear(v), w = angular(v);
  return stack<S>(w.cross(linear(f)), nu.cross(linear(f)) + w.cross(angular(f)));
}

// bar(h) z = [F x z_w; F x z_v + n x z_w] for h = [F; n], z = [z_v; z_w]: the force "swap" operator of
// cmtm_algebra.hpp's forceBar applied without forming the matrix ([z x]* h = -bar(h) z), on any scalar (doubles,
// the second-order passes' duals, the code generator's expressions).
template <class S>
CMTM_INLINE Vec6<S> applyForceBar(const Vec6<S>& h, const Vec6<S>& z) {
  const Vec3<S> F = linear(h), n = angular(h);
  return stack<S>(F.cross(angular(z)), F.cross(linear(z)) + n.cross(angular(z)));
}

// Gravity seen in a body frame whose world rotation is R: g_B = X^-1 [g; 0] = [R^T g; 0] (docs/theory.md §1).
template <class S>
CMTM_INLINE Vec6<S> bodyGravity(const Mat3<S>& R, const Vec3<S>& g) {
  return stack<S>(R.transpose() * g, Vec3<S>::Zero());
}

// Rigid transform T = (R, p) of frame B in frame A: x_A = R x_B + p.
template <class S>
struct Pose {
  Mat3<S> R = Mat3<S>::Identity();
  Vec3<S> p = Vec3<S>::Zero();

  static Pose identity() { return Pose(); }
  CMTM_INLINE Pose operator*(const Pose& o) const { return Pose{R * o.R, R * o.p + p}; }
  CMTM_INLINE Pose inverse() const { return Pose{R.transpose(), -(R.transpose() * p)}; }

  // X = Ad_T: B-motion -> A-motion.
  CMTM_INLINE Vec6<S> actMotion(const Vec6<S>& v) const {
    const Vec3<S> w = R * angular(v);
    return stack<S>(R * linear(v) + p.cross(w), w);
  }
  // X^{-1}: A-motion -> B-motion.
  CMTM_INLINE Vec6<S> actMotionInverse(const Vec6<S>& v) const {
    return stack<S>(R.transpose() * (linear(v) - p.cross(angular(v))), R.transpose() * angular(v));
  }
  // X^* = X^{-T}: B-force -> A-force.
  CMTM_INLINE Vec6<S> actForce(const Vec6<S>& f) const {
    const Vec3<S> F = R * linear(f);
    return stack<S>(F, p.cross(F) + R * angular(f));
  }
  // X^T: A-force -> B-force.
  CMTM_INLINE Vec6<S> actForceInverse(const Vec6<S>& f) const {
    return stack<S>(R.transpose() * linear(f), R.transpose() * (angular(f) - p.cross(linear(f))));
  }

  template <class T>
  Pose<T> cast() const {
    return Pose<T>{R.template cast<T>(), p.template cast<T>()};
  }
};

using Pose3d = Pose<double>;

// Rigid-body inertia about the body-frame origin given mass, COM and rotational inertia about the COM (docs/theory.md §1).
struct RigidInertia {
  double mass = 0.0;
  Vector3d com = Vector3d::Zero();
  Matrix3d inertia_com = Matrix3d::Zero();

  // M v without forming M: [m(nu + w x c); I_c w + c x m(nu + w x c)].
  template <class S>
  CMTM_INLINE Vec6<S> apply(const Vec6<S>& v) const {
    const Vec3<S> c = com.cast<S>();
    const Vec3<S> lin = S(mass) * (linear(v) + angular(v).cross(c));
    return stack<S>(lin, inertia_com.cast<S>() * angular(v) + c.cross(lin));
  }
  Matrix6d matrix() const;
};

inline Matrix6d RigidInertia::matrix() const {
  const Matrix3d C = skew<double>(com);
  Matrix6d M;
  M << mass * Matrix3d::Identity(), -mass * C, mass * C, inertia_com - mass * C * C;
  return M;
}

}  // namespace cmtm
