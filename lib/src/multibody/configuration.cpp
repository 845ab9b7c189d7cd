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

Matrix3d rotationAt(const VectorXd& q, int index) { return quaternionToRotation<double>(q.data() + index); }

}  // namespace

void rotateQuaternion(const double* q, const Vector3d& u, double* out) {
  const Eigen::Quaterniond a(q[3], q[0], q[1], q[2]);
  const double angle = u.norm();
  const Eigen::Quaterniond b = angle > 0 ? Eigen::Quaterniond(Eigen::AngleAxisd(angle, u / angle))
                                         : Eigen::Quaterniond::Identity();
  Eigen::Quaterniond c = a * b;
  c.normalize();
  out[0] = c.x(), out[1] = c.y(), out[2] = c.z(), out[3] = c.w();
}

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

}  // namespace cmtm
