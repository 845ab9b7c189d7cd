#include "pinocchio_model.hpp"

#include <pinocchio/multibody.hpp>

#include "cmtm/core/error.hpp"

namespace cmtm::peer {
namespace {

pinocchio::SE3 toSE3(const Pose3d& T) { return pinocchio::SE3(T.R, T.p); }

pinocchio::Inertia toInertia(const RigidInertia& in) { return pinocchio::Inertia(in.mass, in.com, in.inertia_com); }

}  // namespace

std::string pinocchioModelRefusal(const Model& m) {
  for (const Link& L : m.links())
    if ((L.type == JointType::Spherical || L.type == JointType::Free) && L.param != Parameterization::Tangent)
      return "joint '" + L.joint_name + "' uses rotation-vector coordinates; use :tangent";
  return "";
}

PinocchioModelOf buildPinocchioModel(const Model& m, const char* who) {
  if (const std::string why = pinocchioModelRefusal(m); !why.empty()) throw Error(std::string(who) + ": " + why);
  PinocchioModelOf out;
  pinocchio::Model& pm = out.model;
  // Our link index -> Pinocchio joint id carrying it, and the placement of our link frame in that joint frame.
  std::vector<pinocchio::JointIndex> joint_of(static_cast<size_t>(m.numLinks()));
  std::vector<Pose3d> in_joint(static_cast<size_t>(m.numLinks()));
  std::vector<int> order;
  std::vector<int> stack(m.roots().rbegin(), m.roots().rend());
  while (!stack.empty()) {
    const int i = stack.back();
    stack.pop_back();
    order.push_back(i);
    const std::vector<int>& ch = m.link(i).children;
    stack.insert(stack.end(), ch.rbegin(), ch.rend());
  }
  for (int i : order) {
    const Link& L = m.link(i);
    const size_t u = static_cast<size_t>(i);
    const pinocchio::JointIndex parent = L.parent < 0 ? 0 : joint_of[static_cast<size_t>(L.parent)];
    const Pose3d placement = L.parent < 0 ? L.offset : in_joint[static_cast<size_t>(L.parent)] * L.offset;
    if (L.type == JointType::Fixed) {
      joint_of[u] = parent;
      in_joint[u] = placement;
      pm.appendBodyToJoint(parent, toInertia(L.inertia), toSE3(placement));
      continue;
    }
    pinocchio::JointIndex id = 0;
    const pinocchio::SE3 M = toSE3(placement);
    switch (L.type) {
      case JointType::Revolute:
        id = pm.addJoint(parent, pinocchio::JointModelRevoluteUnaligned(L.axis), M, L.joint_name);
        break;
      case JointType::Prismatic:
        id = pm.addJoint(parent, pinocchio::JointModelPrismaticUnaligned(L.axis), M, L.joint_name);
        break;
      case JointType::Spherical: id = pm.addJoint(parent, pinocchio::JointModelSpherical(), M, L.joint_name); break;
      case JointType::Free: id = pm.addJoint(parent, pinocchio::JointModelFreeFlyer(), M, L.joint_name); break;
      default: break;
    }
    pm.appendBodyToJoint(id, toInertia(L.inertia), pinocchio::SE3::Identity());
    joint_of[u] = id;
    in_joint[u] = Pose3d::identity();
  }
  pm.gravity.linear(m.gravity());
  out.v_of_ours.assign(static_cast<size_t>(m.nv()), -1);
  for (const Link& L : m.links()) {
    if (L.nv == 0) continue;
    if (!pm.existJointName(L.joint_name)) throw Error(std::string(who) + ": no joint named '" + L.joint_name + "'");
    const auto& jm = pm.joints[pm.getJointId(L.joint_name)];
    if (jm.nv() != L.nv || jm.nq() != L.nq)
      throw Error(std::string(who) + ": joint '" + L.joint_name + "' sizes differ");
    for (int k = 0; k < L.nv; ++k) out.v_of_ours[static_cast<size_t>(L.v_index + k)] = jm.idx_v() + k;
    out.q_blocks.push_back({L.q_index, jm.idx_q(), L.nq});
  }
  return out;
}

void PinocchioModelOf::toPinocchio(const State& s, Eigen::VectorXd& q, Eigen::VectorXd& v, Eigen::VectorXd& a) const {
  q.resize(model.nq);
  v.resize(model.nv);
  a.resize(model.nv);
  for (const QBlock& b : q_blocks) q.segment(b.theirs, b.nq) = s.q.segment(b.ours, b.nq);
  for (size_t k = 0; k < v_of_ours.size(); ++k) {
    v[v_of_ours[k]] = s.dq[static_cast<long>(k)];
    a[v_of_ours[k]] = s.ddq[static_cast<long>(k)];
  }
}

}  // namespace cmtm::peer
