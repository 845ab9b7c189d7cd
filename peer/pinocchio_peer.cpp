// The only translation unit that includes Pinocchio. Links the precompiled libpinocchio_default.
#include "pinocchio_peer.hpp"

#include <pinocchio/algorithm/aba-derivatives.hpp>
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/kinematics-derivatives.hpp>
#include <pinocchio/algorithm/rnea-derivatives.hpp>
#include <pinocchio/algorithm/rnea-second-order-derivatives.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/multibody.hpp>

#include "cmtm/core/error.hpp"
#include "pinocchio_model.hpp"

namespace cmtm::peer {

struct PinocchioPeer::Impl {
  PinocchioModelOf built;
  pinocchio::Model& model;
  std::unique_ptr<pinocchio::Data> data;
  const std::vector<int>& v_ours;  // for each of our velocity indices, Pinocchio's
  Eigen::VectorXd q, v, a, tau, grad;
  Eigen::VectorXd ddq;     // forward dynamics, our order
  Eigen::VectorXd tau_fd;  // the torques forward dynamics is timed at, Pinocchio's order
  explicit Impl(PinocchioModelOf b) : built(std::move(b)), model(built.model), v_ours(built.v_of_ours) {}
};

PinocchioPeer::PinocchioPeer(const Model& m)
    : impl_(std::make_unique<Impl>(buildPinocchioModel(m, "pinocchio peer"))) {
  Impl& p = *impl_;
  p.data = std::make_unique<pinocchio::Data>(p.model);
  p.q.setZero(p.model.nq);
  p.v.setZero(p.model.nv);
  p.a.setZero(p.model.nv);
  for (int k = 0; k < m.nv(); ++k) all_coordinates_.push_back(k);
}

PinocchioPeer::~PinocchioPeer() = default;

void PinocchioPeer::prepare(const State& s) {
  Impl& p = *impl_;
  p.built.toPinocchio(s, p.q, p.v, p.a);
  // Forward dynamics is timed at the state's own torques (Pinocchio's rnea), like ours at our RNEA's.
  p.tau_fd = pinocchio::rnea(p.model, *p.data, p.q, p.v, p.a);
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

double PinocchioPeer::timedRneaSecondOrder() {
  Impl& p = *impl_;
  pinocchio::ComputeRNEASecondOrderDerivatives(p.model, *p.data, p.q, p.v, p.a);
  return p.data->d2tau_dqdq(0, 0, 0);
}

void PinocchioPeer::torqueSecondDerivatives(const State& s, TorqueTensors& out) {
  Impl& p = *impl_;
  const long nv = static_cast<long>(p.v_ours.size());
  prepare(s);
  pinocchio::Data& d = *p.data;
  // Pinocchio assigns every entry it computes (its .hxx) and leaves the structural zeros alone: zeroed here, so that a
  // previous model's or call's values cannot remain (the timed unit skips this, as a user zeroing once would).
  d.d2tau_dqdq.setZero();
  d.d2tau_dvdv.setZero();
  d.d2tau_dqdv.setZero();
  d.d2tau_dadq.setZero();
  pinocchio::ComputeRNEASecondOrderDerivatives(p.model, d, p.q, p.v, p.a);
  for (Eigen::MatrixXd* m : {&out.dqdq, &out.dvdv, &out.dqdv, &out.dadq}) m->resize(nv, nv * nv);
  for (long i = 0; i < nv; ++i)
    for (long j = 0; j < nv; ++j)
      for (long k = 0; k < nv; ++k) {
        const int pi = p.v_ours[static_cast<size_t>(i)], pj = p.v_ours[static_cast<size_t>(j)],
                  pk = p.v_ours[static_cast<size_t>(k)];
        out.dqdq(i, j + nv * k) = d.d2tau_dqdq(pi, pj, pk);
        out.dvdv(i, j + nv * k) = d.d2tau_dvdv(pi, pj, pk);
        out.dqdv(i, j + nv * k) = d.d2tau_dqdv(pi, pj, pk);  // rows tau, columns q, pages v (measured; the header's
                                                              // remark says columns v, pages q)
        out.dadq(i, j + nv * k) = d.d2tau_dadq(pi, pj, pk);  // rows tau, columns a, pages q: dM/dq
      }
}

void PinocchioPeer::contractedTorqueHessian(const State& s, const VectorXd& lambda, Eigen::Ref<Eigen::MatrixXd> out) {
  const long nv = static_cast<long>(impl_->v_ours.size());
  if (lambda.size() != nv || out.rows() != 3 * nv || out.cols() != 3 * nv)
    throw Error("pinocchio peer: contractedTorqueHessian needs lambda of nv entries and a 3 nv x 3 nv output");
  TorqueTensors T;
  torqueSecondDerivatives(s, T);
  out.setZero();
  for (long j = 0; j < nv; ++j)
    for (long k = 0; k < nv; ++k) {
      const long c = j + nv * k;
      const double qq = lambda.dot(T.dqdq.col(c)), vv = lambda.dot(T.dvdv.col(c)), qv = lambda.dot(T.dqdv.col(c)),
                   aq = lambda.dot(T.dadq.col(c));
      out(j, k) = qq;
      out(nv + j, nv + k) = vv;
      out(j, nv + k) = qv;  // d^2 / d q_j d dq_k
      out(nv + k, j) = qv;
      out(2 * nv + j, k) = aq;  // d^2 / d ddq_j d q_k
      out(k, 2 * nv + j) = aq;
    }
}

void PinocchioPeer::prepareForward(const VectorXd& q, const VectorXd& dq, const VectorXd& tau) {
  // Torques are tangent vectors like accelerations: the same index map (through the acceleration slot).
  Impl& p = *impl_;
  p.built.toPinocchio(State{q, dq, tau}, p.q, p.v, p.tau_fd);
}

double PinocchioPeer::timedAba() {
  Impl& p = *impl_;
  return pinocchio::aba(p.model, *p.data, p.q, p.v, p.tau_fd, pinocchio::Convention::LOCAL)[0];
}

double PinocchioPeer::timedAbaDerivatives() {
  Impl& p = *impl_;
  pinocchio::computeABADerivatives(p.model, *p.data, p.q, p.v, p.tau_fd);
  return p.data->ddq_dq(0, 0);
}

const VectorXd& PinocchioPeer::forwardDynamics(const VectorXd& q, const VectorXd& dq, const VectorXd& tau) {
  Impl& p = *impl_;
  prepareForward(q, dq, tau);
  const Eigen::VectorXd ddq = pinocchio::aba(p.model, *p.data, p.q, p.v, p.tau_fd, pinocchio::Convention::LOCAL);
  p.ddq.resize(static_cast<long>(p.v_ours.size()));
  for (size_t k = 0; k < p.v_ours.size(); ++k) p.ddq[static_cast<long>(k)] = ddq[p.v_ours[k]];
  return p.ddq;
}

void PinocchioPeer::forwardDynamicsDerivatives(const VectorXd& q, const VectorXd& dq, const VectorXd& tau,
                                               Eigen::Ref<Eigen::MatrixXd> out) {
  Impl& p = *impl_;
  prepareForward(q, dq, tau);
  pinocchio::computeABADerivatives(p.model, *p.data, p.q, p.v, p.tau_fd);
  pinocchio::Data& d = *p.data;
  // Only the upper triangle of Minv is filled (Pinocchio's documentation of computeABADerivatives).
  d.Minv.triangularView<Eigen::StrictlyLower>() = d.Minv.transpose().triangularView<Eigen::StrictlyLower>();
  const long nv = static_cast<long>(p.v_ours.size());
  p.ddq.resize(nv);
  for (long r = 0; r < nv; ++r) {
    const int pr = p.v_ours[static_cast<size_t>(r)];
    p.ddq[r] = d.ddq[pr];
    for (long c = 0; c < nv; ++c) {
      const int pc = p.v_ours[static_cast<size_t>(c)];
      out(r, c) = d.ddq_dq(pr, pc);
      out(r, nv + c) = d.ddq_dv(pr, pc);
      out(r, 2 * nv + c) = d.Minv(pr, pc);
    }
  }
}

JacobianResult pinocchioJacobian(const Model& model, const State& state, const Quantity& q) {
  if (isForwardDynamicsQuantity(q.kind)) {  // at Pinocchio's own tau = rnea(state), like the other methods
    PinocchioPeer pin(model);
    const VectorXd tau = pin.rnea(state);
    Eigen::MatrixXd full(model.nv(), 3 * model.nv());
    pin.forwardDynamicsDerivatives(state.q, state.dq, tau, full);
    const VectorXd ddq = pin.forwardDynamics(state.q, state.dq, tau);
    return forwardDynamicsQuantity(model, q, ddq, full, "pinocchio");
  }
  if (!isTorqueQuantity(q.kind)) return torqueQuantity(model, q, {}, {}, "pinocchio");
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
