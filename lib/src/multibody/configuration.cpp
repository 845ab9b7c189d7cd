#include "cmtm/multibody/configuration.hpp"

#include <cmath>
#include <string>

#include <Eigen/Geometry>
#include <Eigen/LU>

#include "cmtm/core/error.hpp"
#include "cmtm/spatial/so3.hpp"

namespace cmtm {
namespace {

bool tangent(const Link& L) { return L.param == Parameterization::Tangent; }

void checkLength(const VectorXd& x, Eigen::Index n, const char* name) {
  if (x.size() != n)
    throw Error(std::string(name) + ": expected " + std::to_string(n) + " entries, got " + std::to_string(x.size()));
}

// The unit quaternion [x, y, z, w] of q exp(u^) (right multiplication: u in the body frame), renormalized.
void rotateQuaternion(const double* q, const Vector3d& u, double* out) {
  const Eigen::Quaterniond a(q[3], q[0], q[1], q[2]);
  const double angle = u.norm();
  const Eigen::Quaterniond b = angle > 0 ? Eigen::Quaterniond(Eigen::AngleAxisd(angle, u / angle))
                                         : Eigen::Quaterniond::Identity();
  Eigen::Quaterniond c = a * b;
  c.normalize();
  out[0] = c.x(), out[1] = c.y(), out[2] = c.z(), out[3] = c.w();
}

Matrix3d rotationAt(const VectorXd& q, int index) { return quaternionToRotation<double>(q.data() + index); }

}  // namespace

VectorXd integrateConfiguration(const Model& model, const VectorXd& q, const VectorXd& delta) {
  checkLength(q, model.nq(), "q");
  checkLength(delta, model.nv(), "delta");
  VectorXd out = q;
  for (const Link& L : model.links()) {
    if (L.type == JointType::Fixed) continue;
    const double* d = delta.data() + L.v_index;
    if (!tangent(L) || L.type == JointType::Revolute || L.type == JointType::Prismatic) {
      out.segment(L.q_index, L.nq) += delta.segment(L.v_index, L.nv);
    } else if (L.type == JointType::Spherical) {
      rotateQuaternion(q.data() + L.q_index, Vector3d(d[0], d[1], d[2]), out.data() + L.q_index);
    } else {  // tangent free: T exp(delta^) = (R exp(w^), p + R J_l(w) v), J_l(w) = J_r(-w)
      const Vector3d v(d[0], d[1], d[2]), w(d[3], d[4], d[5]);
      const Matrix3d R = rotationAt(q, L.q_index + 3);
      out.segment<3>(L.q_index) += R * (rightJacobian<double>(Vector3d(-w)) * v);
      rotateQuaternion(q.data() + L.q_index + 3, w, out.data() + L.q_index + 3);
    }
  }
  return out;
}

VectorXd differenceConfiguration(const Model& model, const VectorXd& q0, const VectorXd& q1) {
  checkLength(q0, model.nq(), "q0");
  checkLength(q1, model.nq(), "q1");
  VectorXd out(model.nv());
  for (const Link& L : model.links()) {
    if (L.type == JointType::Fixed) continue;
    if (!tangent(L) || L.type == JointType::Revolute || L.type == JointType::Prismatic) {
      out.segment(L.v_index, L.nv) = q1.segment(L.q_index, L.nq) - q0.segment(L.q_index, L.nq);
    } else if (L.type == JointType::Spherical) {
      out.segment<3>(L.v_index) = logSO3(rotationAt(q0, L.q_index).transpose() * rotationAt(q1, L.q_index));
    } else {
      const Matrix3d R0 = rotationAt(q0, L.q_index + 3);
      const Vector3d w = logSO3(R0.transpose() * rotationAt(q1, L.q_index + 3));
      const Vector3d dp = R0.transpose() * (q1.segment<3>(L.q_index) - q0.segment<3>(L.q_index));
      out.segment<3>(L.v_index) = rightJacobian<double>(Vector3d(-w)).partialPivLu().solve(dp);
      out.segment<3>(L.v_index + 3) = w;
    }
  }
  return out;
}

VectorXd eulerConfigurationUpdate(const Model& model, const VectorXd& q, const VectorXd& u) {
  checkLength(q, model.nq(), "q");
  checkLength(u, model.nv(), "u");
  VectorXd out = q;
  for (const Link& L : model.links()) {
    if (L.type == JointType::Fixed) continue;
    const double* d = u.data() + L.v_index;
    if (!tangent(L) || L.type == JointType::Revolute || L.type == JointType::Prismatic) {
      out.segment(L.q_index, L.nq) += u.segment(L.v_index, L.nv);
    } else if (L.type == JointType::Spherical) {
      rotateQuaternion(q.data() + L.q_index, Vector3d(d[0], d[1], d[2]), out.data() + L.q_index);
    } else {  // MuJoCo's free joint: p' = p + R w (world-frame velocity at the old rotation), R' = R exp(u_ang^)
      out.segment<3>(L.q_index) += rotationAt(q, L.q_index + 3) * Vector3d(d[0], d[1], d[2]);
      rotateQuaternion(q.data() + L.q_index + 3, Vector3d(d[3], d[4], d[5]), out.data() + L.q_index + 3);
    }
  }
  return out;
}

void eulerUpdateJacobians(const Model& model, const VectorXd& u, EulerUpdateJacobians& out) {
  checkLength(u, model.nv(), "u");
  const int nv = model.nv();
  out.by_configuration.setZero(nv, nv);
  out.by_increment.setZero(nv, nv);
  for (const Link& L : model.links()) {
    if (L.type == JointType::Fixed) continue;
    const int k = L.v_index;
    if (!tangent(L) || L.type == JointType::Revolute || L.type == JointType::Prismatic) {
      out.by_configuration.block(k, k, L.nv, L.nv).setIdentity();
      out.by_increment.block(k, k, L.nv, L.nv).setIdentity();
    } else if (L.type == JointType::Spherical) {
      const Vector3d a = u.segment<3>(k);
      out.by_configuration.block<3, 3>(k, k) = expSO3<double>(a).transpose();
      out.by_increment.block<3, 3>(k, k) = rightJacobian<double>(a);
    } else {
      const Vector3d w = u.segment<3>(k), a = u.segment<3>(k + 3);
      const Matrix3d Et = expSO3<double>(a).transpose();
      out.by_configuration.block<3, 3>(k, k) = Et;
      out.by_configuration.block<3, 3>(k, k + 3) = -Et * skew<double>(w);
      out.by_configuration.block<3, 3>(k + 3, k + 3) = Et;
      out.by_increment.block<3, 3>(k, k) = Et;
      out.by_increment.block<3, 3>(k + 3, k + 3) = rightJacobian<double>(a);
    }
  }
}

void eulerUpdateTransposedProducts(const Model& model, const VectorXd& u, const Eigen::Ref<const VectorXd>& g,
                                   Eigen::Ref<VectorXd> gq, Eigen::Ref<VectorXd> gu) {
  const int nv = model.nv();
  if (u.size() != nv || g.size() != nv || gq.size() != nv || gu.size() != nv)
    throw Error("eulerUpdateTransposedProducts: expected vectors of " + std::to_string(nv) + " entries");
  for (const Link& L : model.links()) {
    if (L.type == JointType::Fixed) continue;
    const int k = L.v_index;
    if (!tangent(L) || L.type == JointType::Revolute || L.type == JointType::Prismatic) {
      gq.segment(k, L.nv) = g.segment(k, L.nv);
      gu.segment(k, L.nv) = g.segment(k, L.nv);
    } else if (L.type == JointType::Spherical) {
      const Vector3d a = u.segment<3>(k), gk = g.segment<3>(k);
      gq.segment<3>(k) = expSO3<double>(a) * gk;
      gu.segment<3>(k) = rightJacobian<double>(a).transpose() * gk;
    } else {  // transposes of the free joint's blocks: [E, 0; w^ E, E] and [E, 0; 0, J_r^T]
      const Vector3d w = u.segment<3>(k), a = u.segment<3>(k + 3);
      const Vector3d g_lin = g.segment<3>(k), g_ang = g.segment<3>(k + 3);
      const Matrix3d E = expSO3<double>(a);
      const Vector3d E_lin = E * g_lin;
      gq.segment<3>(k) = E_lin;
      gq.segment<3>(k + 3) = w.cross(E_lin) + E * g_ang;
      gu.segment<3>(k) = E_lin;
      gu.segment<3>(k + 3) = rightJacobian<double>(a).transpose() * g_ang;
    }
  }
}

}  // namespace cmtm
