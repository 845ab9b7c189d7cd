#include "cmtm/multibody/tangent_state.hpp"

#include <string>

#include "cmtm/core/error.hpp"
#include "cmtm/multibody/joint_model.hpp"
#include "cmtm/spatial/so3.hpp"

namespace cmtm {
namespace {

bool coordinateRotation(const Link& L) {
  return (L.type == JointType::Spherical || L.type == JointType::Free) && L.param == Parameterization::Coordinates;
}

void checkSize(const VectorXd& x, Eigen::Index n, const char* name) {
  if (x.size() != n)
    throw Error(std::string(name) + ": expected " + std::to_string(n) + " entries, got " + std::to_string(x.size()));
  if (!x.allFinite()) throw Error(std::string(name) + ": has a NaN or an infinite entry");
}

// Calls visit(link, R = exp(phi), J_r(phi), r) for every rotation-vector joint at configuration q, r being the offset
// of the rotation in the joint's q and dq (3 for a free joint, whose first three are the position).
template <class Visit>
void forEachRotationVectorJoint(const Model& model, const VectorXd& q, Visit&& visit) {
  checkSize(q, model.nq(), "q");
  for (const Link& L : model.links()) {
    if (!coordinateRotation(L)) continue;
    const int r = L.type == JointType::Free ? 3 : 0;
    const Vector3d phi = q.segment<3>(L.q_index + r);
    visit(L, Matrix3d(expSO3<double>(phi)), Matrix3d(rightJacobian<double>(phi)), r);
  }
}

}  // namespace

int tangentJointNq(const Link& L) {
  if (L.type == JointType::Spherical) return 4;
  if (L.type == JointType::Free) return 7;
  return L.nq;
}

int tangentNq(const Model& model) {
  int n = 0;
  for (const Link& L : model.links()) n += tangentJointNq(L);
  return n;
}

std::vector<int> tangentQIndices(const Model& model) {
  std::vector<int> out;
  int n = 0;
  for (const Link& L : model.links()) {
    out.push_back(L.type == JointType::Fixed ? -1 : n);
    n += tangentJointNq(L);
  }
  return out;
}

TangentState toTangentState(const Model& model, const State& s) {
  validateState(model, s);
  const std::vector<int> qt = tangentQIndices(model);
  TangentState t;
  t.q.resize(tangentNq(model));
  t.v = s.dq;  // the velocity layout is the same; rotation-vector joints are overwritten below
  t.a = s.ddq;
  for (int i = 0; i < model.numLinks(); ++i) {
    const Link& L = model.link(i);
    if (L.type == JointType::Fixed) continue;
    const int at = qt[static_cast<size_t>(i)];
    if (!coordinateRotation(L)) {
      t.q.segment(at, L.nq) = s.q.segment(L.q_index, L.nq);
      continue;
    }
    JointMotion<double> m;
    computeJointMotion<double>(L, s.q.data() + L.q_index, s.dq.data() + L.v_index, s.ddq.data() + L.v_index, nullptr, m);
    if (L.type == JointType::Free) t.q.segment<3>(at) = m.T.p;
    t.q.segment<4>(at + (L.type == JointType::Free ? 3 : 0)) = rotationToQuaternion(m.T.R);
    t.v.segment(L.v_index, L.nv) = m.nu.tail(L.nv);  // a spherical joint's nu is [0; w]
    t.a.segment(L.v_index, L.nv) = m.nudot.tail(L.nv);
  }
  return t;
}

State fromTangentState(const Model& model, const TangentState& t) {
  checkSize(t.q, tangentNq(model), "q");
  checkSize(t.v, model.nv(), "v");
  checkSize(t.a, model.nv(), "a");
  const std::vector<int> qt = tangentQIndices(model);
  State s;
  s.q.resize(model.nq());
  s.dq = t.v;  // the velocity layout is the same; rotation-vector joints are overwritten below
  s.ddq = t.a;
  for (int i = 0; i < model.numLinks(); ++i) {
    const Link& L = model.link(i);
    if (L.type == JointType::Fixed) continue;
    const int at = qt[static_cast<size_t>(i)];
    const bool free = L.type == JointType::Free;
    if (free || L.type == JointType::Spherical) {
      const Eigen::Vector4d quat = t.q.segment<4>(at + (free ? 3 : 0));
      if (std::abs(quat.norm() - 1.0) > 1e-6)
        throw Error("q: the quaternion of joint '" + L.joint_name + "' has norm " + std::to_string(quat.norm()) + ", not 1");
    }
    if (!coordinateRotation(L)) {
      s.q.segment(L.q_index, L.nq) = t.q.segment(at, L.nq);
      continue;
    }
    const int r = free ? 3 : 0;  // offset of the rotation in q, dq and ddq
    const Matrix3d R = quaternionToRotation<double>(t.q.segment<4>(at + r).normalized());
    const Vector3d phi = logSO3(R);
    const Matrix3d Jr = rightJacobian<double>(phi);
    const Vector3d w = t.v.segment<3>(L.v_index + r), wd = t.a.segment<3>(L.v_index + r);
    const Vector3d phid = Jr.fullPivLu().solve(w);                                                  // w = J_r phid
    const Vector3d phidd = Jr.fullPivLu().solve(wd - rightJacobianDerivative<double>(phi, phid) * phid);
    s.q.segment<3>(L.q_index + r) = phi;
    s.dq.segment<3>(L.v_index + r) = phid;
    s.ddq.segment<3>(L.v_index + r) = phidd;
    if (free) {  // nu = R^T pd, nudot = R^T pdd - w x nu (joint_model.hpp)
      const Vector3d nu = t.v.segment<3>(L.v_index), nud = t.a.segment<3>(L.v_index);
      s.q.segment<3>(L.q_index) = t.q.segment<3>(at);
      s.dq.segment<3>(L.v_index) = R * nu;
      s.ddq.segment<3>(L.v_index) = R * (nud + w.cross(nu));
    }
  }
  return s;
}

VectorXd toTangentTorque(const Model& model, const VectorXd& q, const VectorXd& tau) {
  checkSize(tau, model.nv(), "tau");
  VectorXd f = tau;
  forEachRotationVectorJoint(model, q, [&](const Link& L, const Matrix3d& R, const Matrix3d& Jr, int r) {
    f.segment<3>(L.v_index + r) = Jr.transpose().fullPivLu().solve(Vector3d(tau.segment<3>(L.v_index + r)));  // tau = J_r^T n
    if (r) f.segment<3>(L.v_index) = R.transpose() * tau.segment<3>(L.v_index);                               // tau = R F
  });
  return f;
}

VectorXd fromTangentTorque(const Model& model, const VectorXd& q, const VectorXd& f) {
  checkSize(f, model.nv(), "f");
  VectorXd tau = f;
  forEachRotationVectorJoint(model, q, [&](const Link& L, const Matrix3d& R, const Matrix3d& Jr, int r) {
    tau.segment<3>(L.v_index + r) = Jr.transpose() * f.segment<3>(L.v_index + r);
    if (r) tau.segment<3>(L.v_index) = R * f.segment<3>(L.v_index);
  });
  return tau;
}

}  // namespace cmtm
