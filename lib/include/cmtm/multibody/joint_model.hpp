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

// The fast passes' joint step for a revolute joint about +-e_k (Link::axis_coordinate = k >= 0): computeJointMotion
// and liMi = T_off T_J(q) (parent frame to child frame). T_J = (R_k(+-q), 0), whose product with T_off mixes two
// columns of R_off and keeps p_off: 12 multiplications, where Rodrigues' formula and the pose product take about 70.
// The references (reference_dynamics_impl.hpp, the autodiff and finite-difference paths) keep the general formula.
CMTM_INLINE void coordinateAxisJointPlacement(const Link& link, const double* q, const double* dq, const double* ddq,
                                              JointMotion<double>& m, Pose3d& liMi) {
  // R_k(th) e_i = c e_i + s e_j and R_k(th) e_j = c e_j - s e_i for (k, i, j) cyclic, s = sign sin(q).
  const int k = link.axis_coordinate, i = (k + 1) % 3, j = (k + 2) % 3;
  const double sign = link.axis[k], c = std::cos(q[0]), s = sign * std::sin(q[0]);
  m.T.R.setZero();
  m.T.R(k, k) = 1.0;
  m.T.R(i, i) = c;
  m.T.R(j, j) = c;
  m.T.R(j, i) = s;
  m.T.R(i, j) = -s;
  m.T.p.setZero();
  const Matrix3d& Ro = link.offset.R;
  liMi.R.col(k) = Ro.col(k);
  liMi.R.col(i) = c * Ro.col(i) + s * Ro.col(j);
  liMi.R.col(j) = c * Ro.col(j) - s * Ro.col(i);
  liMi.p = link.offset.p;
  m.nu.setZero();
  m.nudot.setZero();
  m.nu[3 + k] = sign * dq[0];
  m.nudot[3 + k] = sign * ddq[0];
}

// computeJointMotion and liMi = T_off T_J(q), by coordinateAxisJointPlacement where it applies.
CMTM_INLINE void computeJointPlacement(const Link& link, const double* q, const double* dq, const double* ddq,
                                       JointMotion<double>& m, Pose3d& liMi) {
  if (link.axis_coordinate >= 0) {
    coordinateAxisJointPlacement(link, q, dq, ddq, m, liMi);
    return;
  }
  computeJointMotion<double>(link, q, dq, ddq, nullptr, m);
  liMi = link.offset * m.T;
}

// out += v x nu for the joint motion nu = [0; w e_k] of a revolute joint about +-e_k: v x nu = [nu_v x e_k; w_v x e_k] w,
// whose entries are entries of v (x x e_k = x_j e_i - x_i e_j for (k, i, j) cyclic): 4 multiplications instead of the
// 18 of crossMotion.
CMTM_INLINE void addCoordinateAxisCross(const Link& link, const Vector6d& v, const Vector6d& nu, Vector6d& out) {
  const int k = link.axis_coordinate, i = (k + 1) % 3, j = (k + 2) % 3;
  const double w = nu[3 + k];
  out[i] += w * v[j];
  out[j] -= w * v[i];
  out[3 + i] += w * v[3 + j];
  out[3 + j] -= w * v[3 + i];
}

// out += v x nu for the joint motion nu of `link`, by addCoordinateAxisCross where it applies.
CMTM_INLINE void addCrossJointMotion(const Link& link, const Vector6d& v, const Vector6d& nu, Vector6d& out) {
  if (link.axis_coordinate >= 0)
    addCoordinateAxisCross(link, v, nu, out);
  else
    out += crossMotion<double>(v, nu);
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
