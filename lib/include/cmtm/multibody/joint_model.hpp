// The five joint types of docs/theory.md §3.2, handled in one place: relative pose T_J(q), joint motion in the child
// frame (nu = S dq, nudot = S ddq + Sdot dq) and the torque projection tau = S(q)^T f^J.
// Templated on the scalar; `delta` (size nv, may be null) perturbs the configuration by q (+) delta:
// additively for coordinate joints, by right multiplication exp(delta) for tangent joints (docs/theory.md §9 FD protocol).
#pragma once

#include "cmtm/multibody/model.hpp"
#include "cmtm/spatial/so3.hpp"

namespace cmtm {

template <class S>
struct JointMotion {
  Pose<S> T;                             // T_J(q): joint frame to child frame
  Vec6<S> nu = Vec6<S>::Zero();          // S dq
  Vec6<S> nudot = Vec6<S>::Zero();       // S ddq + Sdot dq
  Mat3<S> Jr = Mat3<S>::Identity();      // J_r(phi) of a coordinate spherical/free joint, else I
  Mat3<S> Jrdot = Mat3<S>::Zero();       // d/dt J_r
};

template <class S>
void computeJointMotion(const Link& link, const double* q, const S* dq, const S* ddq, const S* delta,
                        JointMotion<S>& m) {
  using std::cos;
  using std::sin;
  const auto d = [&](int k) { return delta ? delta[k] : S(0); };
  const auto vec3 = [](const S* x) { return Vec3<S>(x[0], x[1], x[2]); };
  switch (link.type) {
    case JointType::Fixed:
      m = JointMotion<S>();
      return;
    case JointType::Revolute: {
      const Vec3<S> s = link.axis.cast<S>();
      const S th = S(q[0]) + d(0);
      // Rodrigues for a unit axis, entry by entry: R = cos I + sin s^ + (1 - cos) s s^T.
      const S c = cos(th), sn = sin(th), v = S(1) - c;
      const S xs = s.x() * sn, ys = s.y() * sn, zs = s.z() * sn;
      const S xv = s.x() * v, yv = s.y() * v, zv = s.z() * v;
      m.T.R(0, 0) = s.x() * xv + c;
      m.T.R(0, 1) = s.x() * yv - zs;
      m.T.R(0, 2) = s.x() * zv + ys;
      m.T.R(1, 0) = s.y() * xv + zs;
      m.T.R(1, 1) = s.y() * yv + c;
      m.T.R(1, 2) = s.y() * zv - xs;
      m.T.R(2, 0) = s.z() * xv - ys;
      m.T.R(2, 1) = s.z() * yv + xs;
      m.T.R(2, 2) = s.z() * zv + c;
      m.T.p.setZero();
      m.nu = stack<S>(Vec3<S>::Zero(), s * dq[0]);
      m.nudot = stack<S>(Vec3<S>::Zero(), s * ddq[0]);
      return;
    }
    case JointType::Prismatic: {
      const Vec3<S> s = link.axis.cast<S>();
      m.T.R.setIdentity();
      m.T.p = s * (S(q[0]) + d(0));
      m.nu = stack<S>(s * dq[0], Vec3<S>::Zero());
      m.nudot = stack<S>(s * ddq[0], Vec3<S>::Zero());
      return;
    }
    case JointType::Spherical: {
      if (link.param == Parameterization::Tangent) {
        m.T.R = quaternionToRotation<S>(q);
        if (delta) m.T.R = m.T.R * expSO3<S>(vec3(delta));
        m.T.p.setZero();
        m.nu = stack<S>(Vec3<S>::Zero(), vec3(dq));
        m.nudot = stack<S>(Vec3<S>::Zero(), vec3(ddq));
        return;
      }
      const Vec3<S> phi(S(q[0]) + d(0), S(q[1]) + d(1), S(q[2]) + d(2));
      const Vec3<S> phid = vec3(dq), phidd = vec3(ddq);
      m.T.R = expSO3<S>(phi);
      m.T.p.setZero();
      m.Jr = rightJacobian<S>(phi);
      m.Jrdot = rightJacobianDerivative<S>(phi, phid);
      m.nu = stack<S>(Vec3<S>::Zero(), m.Jr * phid);
      m.nudot = stack<S>(Vec3<S>::Zero(), m.Jrdot * phid + m.Jr * phidd);
      return;
    }
    case JointType::Free: {
      if (link.param == Parameterization::Tangent) {
        const Pose<S> T0{quaternionToRotation<S>(q + 3), Vec3<S>(S(q[0]), S(q[1]), S(q[2]))};
        if (delta) {
          // T0 * exp(delta^) with delta = [dnu; dw]: exp = (exp(dw^), J_l(dw) dnu), J_l(w) = J_r(-w).
          const Vec3<S> dv = vec3(delta), dw = vec3(delta + 3);
          m.T = T0 * Pose<S>{expSO3<S>(dw), rightJacobian<S>(Vec3<S>(-dw)) * dv};
        } else {
          m.T = T0;
        }
        for (int k = 0; k < 6; ++k) {
          m.nu[k] = dq[k];
          m.nudot[k] = ddq[k];
        }
        return;
      }
      const Vec3<S> p(S(q[0]) + d(0), S(q[1]) + d(1), S(q[2]) + d(2));
      const Vec3<S> phi(S(q[3]) + d(3), S(q[4]) + d(4), S(q[5]) + d(5));
      const Vec3<S> pd = vec3(dq), pdd = vec3(ddq), phid = vec3(dq + 3), phidd = vec3(ddq + 3);
      m.T.R = expSO3<S>(phi);
      m.T.p = p;
      m.Jr = rightJacobian<S>(phi);
      m.Jrdot = rightJacobianDerivative<S>(phi, phid);
      const Vec3<S> w = m.Jr * phid;
      const Vec3<S> RtPd = m.T.R.transpose() * pd;
      // S = blkdiag(R^T, J_r), Sdot = blkdiag(-w^ R^T, Jrdot) (docs/theory.md §3.2).
      m.nu = stack<S>(RtPd, w);
      m.nudot = stack<S>(m.T.R.transpose() * pdd - w.cross(RtPd), m.Jrdot * phid + m.Jr * phidd);
      return;
    }
  }
}

// The fast passes' joint step for a revolute joint about +-e_K (Link::axis_coordinate = K): computeJointMotion and
// liMi = T_off T_J(q) (parent frame to child frame). T_J = (R_K(+-q), 0), whose product with T_off mixes two columns
// of R_off and keeps p_off: 12 multiplications, where Rodrigues' formula and the pose product take about 70. K is a
// template argument so that every index is a constant (with run-time indices the entries go through memory).
// The references (reference_dynamics_impl.hpp, the autodiff and finite-difference paths) keep the general formula.
template <int K>
CMTM_INLINE void coordinateAxisJointPlacement(const Link& link, const double* q, const double* dq, const double* ddq,
                                              JointMotion<double>& m, Pose3d& liMi) {
  // R_K(th) e_I = c e_I + s e_J and R_K(th) e_J = c e_J - s e_I for (K, I, J) cyclic, s = sign sin(q).
  constexpr int I = (K + 1) % 3, J = (K + 2) % 3;
  const double sign = link.axis[K], c = std::cos(q[0]), s = sign * std::sin(q[0]);
  m.T.R.setZero();
  m.T.R(K, K) = 1.0;
  m.T.R(I, I) = c;
  m.T.R(J, J) = c;
  m.T.R(J, I) = s;
  m.T.R(I, J) = -s;
  m.T.p.setZero();
  const Matrix3d& Ro = link.offset.R;
  liMi.R.col(K) = Ro.col(K);
  liMi.R.col(I) = c * Ro.col(I) + s * Ro.col(J);
  liMi.R.col(J) = c * Ro.col(J) - s * Ro.col(I);
  liMi.p = link.offset.p;
  m.nu.setZero();
  m.nudot.setZero();
  m.nu[3 + K] = sign * dq[0];
  m.nudot[3 + K] = sign * ddq[0];
}

// out += v x nu for the joint motion nu = [0; w e_K] of a revolute joint about +-e_K: v x nu = [nu_v x e_K; w_v x e_K] w,
// whose entries are entries of v (x x e_K = x_J e_I - x_I e_J for (K, I, J) cyclic): 4 multiplications instead of the
// 18 of crossMotion.
template <int K>
CMTM_INLINE void addCoordinateAxisCross(const Vector6d& v, const Vector6d& nu, Vector6d& out) {
  constexpr int I = (K + 1) % 3, J = (K + 2) % 3;
  const double w = nu[3 + K];
  out[I] += w * v[J];
  out[J] -= w * v[I];
  out[3 + I] += w * v[3 + J];
  out[3 + J] -= w * v[3 + I];
}

// computeJointMotion and liMi = T_off T_J(q), by coordinateAxisJointPlacement where it applies.
CMTM_INLINE void computeJointPlacement(const Link& link, const double* q, const double* dq, const double* ddq,
                                       JointMotion<double>& m, Pose3d& liMi) {
  switch (link.axis_coordinate) {
    case 0: return coordinateAxisJointPlacement<0>(link, q, dq, ddq, m, liMi);
    case 1: return coordinateAxisJointPlacement<1>(link, q, dq, ddq, m, liMi);
    case 2: return coordinateAxisJointPlacement<2>(link, q, dq, ddq, m, liMi);
    default:
      computeJointMotion<double>(link, q, dq, ddq, nullptr, m);
      liMi = link.offset * m.T;
  }
}

// out += v x nu for the joint motion nu of `link`, by addCoordinateAxisCross where it applies.
CMTM_INLINE void addCrossJointMotion(const Link& link, const Vector6d& v, const Vector6d& nu, Vector6d& out) {
  switch (link.axis_coordinate) {
    case 0: return addCoordinateAxisCross<0>(v, nu, out);
    case 1: return addCoordinateAxisCross<1>(v, nu, out);
    case 2: return addCoordinateAxisCross<2>(v, nu, out);
    default: out += crossMotion<double>(v, nu);
  }
}

// tau = S(q)^T f for the joint of `link`, written to tau[0 .. nv).
template <class S>
void projectJointForce(const Link& link, const JointMotion<S>& m, const Vec6<S>& f, S* tau) {
  switch (link.type) {
    case JointType::Fixed: return;
    case JointType::Revolute: tau[0] = link.axis.cast<S>().dot(angular(f)); return;
    case JointType::Prismatic: tau[0] = link.axis.cast<S>().dot(linear(f)); return;
    case JointType::Spherical: {
      const Vec3<S> t = m.Jr.transpose() * angular(f);  // J_r = I for tangent joints
      for (int k = 0; k < 3; ++k) tau[k] = t[k];
      return;
    }
    case JointType::Free: {
      const Vec3<S> F = m.T.R * linear(f);  // coordinates: dual of the world-frame position rate
      const Vec3<S> n = m.Jr.transpose() * angular(f);
      const bool tangent = link.param == Parameterization::Tangent;
      for (int k = 0; k < 3; ++k) {
        tau[k] = tangent ? f[k] : F[k];
        tau[3 + k] = tangent ? f[3 + k] : n[k];
      }
      return;
    }
  }
}

}  // namespace cmtm
