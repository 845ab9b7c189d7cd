// The only translation unit that includes Pinocchio. Links the precompiled libpinocchio_default.
#include "pinocchio_peer.hpp"

#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/kinematics-derivatives.hpp>
#include <pinocchio/algorithm/rnea-derivatives.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/multibody.hpp>

#include "cmtm/core/error.hpp"

namespace cmtm::peer {

struct PinocchioPeer::Impl {
  pinocchio::Model model;
  std::unique_ptr<pinocchio::Data> data;
  std::vector<int> v_ours;  // for each of our velocity indices, Pinocchio's
  std::vector<std::pair<int, int>> q_map;  // (our q index, Pinocchio q index, copied over nq entries) per joint
  std::vector<int> q_len;
  Eigen::VectorXd q, v, a, tau, grad;
};

namespace {

pinocchio::SE3 toSE3(const Pose3d& T) { return pinocchio::SE3(T.R, T.p); }

pinocchio::Inertia toInertia(const RigidInertia& in) {
  return pinocchio::Inertia(in.mass, in.com, in.inertia_com);
}

}  // namespace

PinocchioPeer::PinocchioPeer(const Model& m) : impl_(std::make_unique<Impl>()) {
  Impl& p = *impl_;
  // Our link index -> Pinocchio joint id carrying it, and the placement of our link frame in that joint frame.
  std::vector<pinocchio::JointIndex> joint_of(static_cast<size_t>(m.numLinks()));
  std::vector<Pose3d> in_joint(static_cast<size_t>(m.numLinks()));
  // Pinocchio's derivative algorithms need every subtree's velocities contiguous: add the links depth-first.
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
    if ((L.type == JointType::Spherical || L.type == JointType::Free) && L.param != Parameterization::Tangent)
      throw Error("pinocchio peer: joint '" + L.joint_name + "' uses rotation-vector coordinates; use :tangent");
    if (L.type == JointType::Fixed) {
      joint_of[u] = parent;
      in_joint[u] = placement;
      p.model.appendBodyToJoint(parent, toInertia(L.inertia), toSE3(placement));
      continue;
    }
    pinocchio::JointIndex id = 0;
    const pinocchio::SE3 M = toSE3(placement);
    switch (L.type) {
      case JointType::Revolute:
        id = p.model.addJoint(parent, pinocchio::JointModelRevoluteUnaligned(L.axis), M, L.joint_name);
        break;
      case JointType::Prismatic:
        id = p.model.addJoint(parent, pinocchio::JointModelPrismaticUnaligned(L.axis), M, L.joint_name);
        break;
      case JointType::Spherical: id = p.model.addJoint(parent, pinocchio::JointModelSpherical(), M, L.joint_name); break;
      case JointType::Free: id = p.model.addJoint(parent, pinocchio::JointModelFreeFlyer(), M, L.joint_name); break;
      default: break;
    }
    p.model.appendBodyToJoint(id, toInertia(L.inertia), pinocchio::SE3::Identity());
    joint_of[u] = id;
    in_joint[u] = Pose3d::identity();
  }
  p.model.gravity.linear(m.gravity());
  p.data = std::make_unique<pinocchio::Data>(p.model);
  // Map by joint name.
  p.v_ours.assign(static_cast<size_t>(m.nv()), -1);
  for (const Link& L : m.links()) {
    if (L.nv == 0) continue;
    if (!p.model.existJointName(L.joint_name)) throw Error("pinocchio peer: no joint named '" + L.joint_name + "'");
    const auto& jm = p.model.joints[p.model.getJointId(L.joint_name)];
    if (jm.nv() != L.nv || jm.nq() != L.nq) throw Error("pinocchio peer: joint '" + L.joint_name + "' sizes differ");
    for (int k = 0; k < L.nv; ++k) p.v_ours[static_cast<size_t>(L.v_index + k)] = jm.idx_v() + k;
    p.q_map.emplace_back(L.q_index, jm.idx_q());
    p.q_len.push_back(L.nq);
  }
  p.q.setZero(p.model.nq);
  p.v.setZero(p.model.nv);
  p.a.setZero(p.model.nv);
  for (int k = 0; k < m.nv(); ++k) all_coordinates_.push_back(k);
}

PinocchioPeer::~PinocchioPeer() = default;

void PinocchioPeer::prepare(const State& s) {
  Impl& p = *impl_;
  for (size_t j = 0; j < p.q_map.size(); ++j)
    p.q.segment(p.q_map[j].second, p.q_len[j]) = s.q.segment(p.q_map[j].first, p.q_len[j]);
  for (size_t k = 0; k < p.v_ours.size(); ++k) {
    p.v[p.v_ours[k]] = s.dq[static_cast<long>(k)];
    p.a[p.v_ours[k]] = s.ddq[static_cast<long>(k)];
  }
}

double PinocchioPeer::timedRnea() {
  Impl& p = *impl_;
  return pinocchio::rnea(p.model, *p.data, p.q, p.v, p.a)[0];
}

double PinocchioPeer::timedRneaDerivatives() {
  Impl& p = *impl_;
  pinocchio::computeRNEADerivatives(p.model, *p.data, p.q, p.v, p.a);
  return p.data->dtau_dq(0, 0);
}

double PinocchioPeer::timedAllTorqueCostGradient() {
  Impl& p = *impl_;
  pinocchio::Data& d = *p.data;
  pinocchio::computeRNEADerivatives(p.model, d, p.q, p.v, p.a);
  const long nv = p.model.nv;
  p.grad.resize(3 * nv);
  p.grad.head(nv).noalias() = d.dtau_dq.transpose() * d.tau;
  p.grad.segment(nv, nv).noalias() = d.dtau_dv.transpose() * d.tau;
  p.grad.tail(nv).noalias() = d.M.selfadjointView<Eigen::Upper>() * d.tau;  // M is filled in its upper triangle
  return p.grad[0];
}

void PinocchioPeer::allTorqueCostGradient(const State& s, VectorXd& gradient) {
  Impl& p = *impl_;
  prepare(s);
  timedAllTorqueCostGradient();
  const long nv = static_cast<long>(p.v_ours.size());
  gradient.resize(3 * nv);
  for (long k = 0; k < nv; ++k)
    for (int part = 0; part < 3; ++part) gradient[part * nv + k] = p.grad[part * p.model.nv + p.v_ours[static_cast<size_t>(k)]];
}

void PinocchioPeer::linkMotionDerivatives(const State& s, const std::string& joint_name,
                                          Eigen::Ref<Eigen::MatrixXd> out) {
  Impl& p = *impl_;
  if (!p.model.existJointName(joint_name)) throw Error("pinocchio peer: no moving joint named '" + joint_name + "'");
  prepare(s);
  pinocchio::computeForwardKinematicsDerivatives(p.model, *p.data, p.q, p.v, p.a);
  const long n = p.model.nv;
  Eigen::MatrixXd vq = Eigen::MatrixXd::Zero(6, n), vv = vq, aq = vq, av = vq, aa = vq;
  pinocchio::getJointAccelerationDerivatives(p.model, *p.data, p.model.getJointId(joint_name), pinocchio::LOCAL, vq, vv,
                                             aq, av, aa);
  const long nv = static_cast<long>(p.v_ours.size());
  out.setZero();
  for (long k = 0; k < nv; ++k) {
    const int c = p.v_ours[static_cast<size_t>(k)];
    out.block<6, 1>(0, k) = vq.col(c);
    out.block<6, 1>(0, nv + k) = vv.col(c);
    out.block<6, 1>(6, k) = aq.col(c);
    out.block<6, 1>(6, nv + k) = av.col(c);
    out.block<6, 1>(6, 2 * nv + k) = aa.col(c);
  }
}

const VectorXd& PinocchioPeer::rnea(const State& s) {
  Impl& p = *impl_;
  prepare(s);
  const Eigen::VectorXd tau = pinocchio::rnea(p.model, *p.data, p.q, p.v, p.a);  // rnea returns data.tau: copy
  p.tau.resize(static_cast<long>(p.v_ours.size()));
  for (size_t k = 0; k < p.v_ours.size(); ++k) p.tau[static_cast<long>(k)] = tau[p.v_ours[k]];
  return p.tau;
}

void PinocchioPeer::torqueDerivatives(const State& s, Eigen::Ref<Eigen::MatrixXd> out) {
  Impl& p = *impl_;
  prepare(s);
  pinocchio::computeRNEADerivatives(p.model, *p.data, p.q, p.v, p.a);
  pinocchio::Data& d = *p.data;
  d.M.triangularView<Eigen::StrictlyLower>() = d.M.transpose().triangularView<Eigen::StrictlyLower>();
  const long nv = static_cast<long>(p.v_ours.size());
  for (long r = 0; r < nv; ++r)
    for (long c = 0; c < nv; ++c) {
      const int pr = p.v_ours[static_cast<size_t>(r)], pc = p.v_ours[static_cast<size_t>(c)];
      out(r, c) = d.dtau_dq(pr, pc);
      out(r, nv + c) = d.dtau_dv(pr, pc);
      out(r, 2 * nv + c) = d.M(pr, pc);
    }
}

JacobianResult pinocchioJacobian(const Model& model, const State& state, const Quantity& q) {
  if (q.kind != QuantityKind::Torque && q.kind != QuantityKind::TorqueRow) return torqueQuantity(model, q, {}, {}, "pinocchio");
  PinocchioPeer pin(model);
  Eigen::MatrixXd full(model.nv(), 3 * model.nv());
  pin.torqueDerivatives(state, full);
  return torqueQuantity(model, q, pin.rnea(state), full, "pinocchio");
}

PeerInfo pinocchioPeerInfo() {
  return {"pinocchio", PINOCCHIO_VERSION, [](const Model& model) -> std::unique_ptr<Peer> {
            return std::make_unique<PinocchioPeer>(model);
          }};
}

}  // namespace cmtm::peer
