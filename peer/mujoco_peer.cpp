// The MuJoCo derivative peer: mj_inverse and mjd_inverseFD on the dynamics-only model (no geoms, no contacts).
#include "mujoco_peer.hpp"

#include "cmtm/core/error.hpp"
#include "mujoco_model.hpp"

namespace cmtm::peer {

std::string mujocoVersion() { return mj_versionString(); }

MujocoPeer::MujocoPeer(const Model& model) : impl_(std::make_unique<MujocoModel>(model, nullptr)) {}

MujocoPeer::~MujocoPeer() = default;

const std::vector<int>& MujocoPeer::comparableCoordinates() const { return impl_->comparable; }

const VectorXd& MujocoPeer::rnea(const State& state) {
  impl_->setState(state);
  mj_inverse(impl_->m, impl_->d);
  impl_->toOurTorques(impl_->d->qfrc_inverse, impl_->tau);
  return impl_->tau;
}

void MujocoPeer::inverseDerivativesFD(const State& state, double eps, bool centred, Eigen::Ref<Eigen::MatrixXd> out) {
  const int c = static_cast<int>(impl_->comparable.size());
  if (out.rows() != c || out.cols() != 3 * c) throw Error("mujoco: derivative output must be c x 3c");
  MujocoModel& I = *impl_;
  I.setState(state);
  // Column-major nv x nv views of MuJoCo's outputs: DfDq[i nv + j] = d f_j / d q_i, i.e. element (j, i).
  mjd_inverseFD(I.m, I.d, eps, 0, I.DfDq.data(), I.DfDv.data(), I.DfDa.data(), nullptr, nullptr, nullptr, nullptr);
  if (centred) {
    mjd_inverseFD(I.m, I.d, -eps, 0, I.plus_q.data(), I.plus_v.data(), I.plus_a.data(), nullptr, nullptr, nullptr, nullptr);
    I.DfDq = 0.5 * (I.DfDq + I.plus_q), I.DfDv = 0.5 * (I.DfDv + I.plus_v), I.DfDa = 0.5 * (I.DfDa + I.plus_a);
  }
  const std::vector<int>& dof = I.comparable_dof;
  const Eigen::MatrixXd* parts[3] = {&I.DfDq, &I.DfDv, &I.DfDa};
  for (int p = 0; p < 3; ++p)
    for (int col = 0; col < c; ++col)
      for (int row = 0; row < c; ++row) out(row, p * c + col) = (*parts[p])(dof[static_cast<size_t>(row)], dof[static_cast<size_t>(col)]);
}

void MujocoPeer::torqueDerivatives(const State& state, Eigen::Ref<Eigen::MatrixXd> out) {
  inverseDerivativesFD(state, 1e-6, false, out);
}

void MujocoPeer::prepare(const State& state) { impl_->setState(state); }

double MujocoPeer::timedInverse() {
  mj_inverse(impl_->m, impl_->d);
  return impl_->d->qfrc_inverse[0];
}

double MujocoPeer::timedInverseFD(double eps) {
  MujocoModel& I = *impl_;
  mjd_inverseFD(I.m, I.d, eps, 0, I.DfDq.data(), I.DfDv.data(), I.DfDa.data(), nullptr, nullptr, nullptr, nullptr);
  return I.DfDq(0, 0);
}

double MujocoPeer::timedAllTorqueCostGradient(double eps) {
  MujocoModel& I = *impl_;
  const int nv = I.m->nv;
  mj_inverse(I.m, I.d);
  const Eigen::Map<const VectorXd> tau(I.d->qfrc_inverse, nv);
  const VectorXd t = tau;  // mjd_inverseFD overwrites qfrc_inverse while it perturbs
  mjd_inverseFD(I.m, I.d, eps, 0, I.DfDq.data(), I.DfDv.data(), I.DfDa.data(), nullptr, nullptr, nullptr, nullptr);
  // Column-major DfDx(j, i) = d f_j / d x_i: the gradient's block is DfDx^T t.
  I.gradient.resize(3 * nv);
  I.gradient.segment(0, nv).noalias() = I.DfDq.transpose() * t;
  I.gradient.segment(nv, nv).noalias() = I.DfDv.transpose() * t;
  I.gradient.segment(2 * nv, nv).noalias() = I.DfDa.transpose() * t;
  return I.gradient[0];
}

void MujocoPeer::allTorqueCostGradient(const State& state, double eps, VectorXd& gradient) {
  const int nv = impl_->model.nv();
  if (static_cast<int>(impl_->comparable.size()) != nv) throw Error("mujoco: the gradient route needs every coordinate in MuJoCo's conventions");
  Eigen::MatrixXd J(nv, 3 * nv);
  inverseDerivativesFD(state, eps, false, J);
  gradient = J.transpose() * rnea(state);
}

VectorXd MujocoPeer::forwardAcceleration(const State& state, const VectorXd& tau) {
  MujocoModel& I = *impl_;
  I.setState(state);
  I.toMujocoForces(tau, I.qfrc);
  Eigen::Map<VectorXd>(I.d->qfrc_applied, I.m->nv) = I.qfrc;
  mj_forward(I.m, I.d);
  VectorXd ddq;
  I.toOurAcceleration(I.d->qacc, state, ddq);
  mju_zero(I.d->qfrc_applied, I.m->nv);
  return ddq;
}

namespace {

// MuJoCo's state describes ours one to one for a step when every joint is a hinge, a slide or a tangent ball joint.
// A free joint is not: MuJoCo integrates its world-frame linear velocity, v_w' = v_w + h a_w, which in our body-frame
// velocity is nu' = E^T (nu + h (nudot + omega x nu)) with E = exp(h omega'^), not nu + h nudot: the two steps differ
// by h (omega - omega') x nu + O(h^2), so neither their values nor their Jacobians agree at FD accuracy.
void requireStepComparable(const MujocoModel& I) {
  for (const Link& L : I.model.links()) {
    if (L.type == JointType::Free)
      throw Error("mujoco: the simulation step of model '" + I.model.name() + "' is not compared: free joint '" +
                  L.joint_name + "' (MuJoCo integrates its world-frame linear velocity, we its body-frame one)");
    if (L.type == JointType::Spherical && L.param != Parameterization::Tangent)
      throw Error("mujoco: the simulation step of model '" + I.model.name() + "' needs tangent spherical joints (joint '" +
                  L.joint_name + "' is in rotation-vector coordinates)");
  }
}

}  // namespace

void MujocoPeer::prepareTransition(const VectorXd& q, const VectorXd& v, const VectorXd& tau, double h) {
  MujocoModel& I = *impl_;
  requireStepComparable(I);
  I.setState(State{q, v, VectorXd::Zero(v.size())});
  I.toMujocoForces(tau, I.qfrc);
  for (int i = 0; i < I.model.numLinks(); ++i) {  // motor L.v_index + k drives MuJoCo's dof dof_adr + k
    const Link& L = I.model.link(i);
    for (int k = 0; k < L.nv; ++k) I.d->ctrl[L.v_index + k] = I.qfrc[I.dof_adr[static_cast<size_t>(i)] + k];
  }
  I.m->opt.timestep = h;
  I.m->opt.integrator = mjINT_EULER;
}

double MujocoPeer::timedTransitionFD(double eps, bool centred) {
  MujocoModel& I = *impl_;
  const int n = 2 * I.m->nv;
  I.transition_A.resize(static_cast<size_t>(n * n));
  I.transition_B.resize(static_cast<size_t>(n * I.m->nu));
  mjd_transitionFD(I.m, I.d, eps, centred ? 1 : 0, I.transition_A.data(), I.transition_B.data(), nullptr, nullptr);
  return I.transition_A[0];
}

void MujocoPeer::step(const VectorXd& q, const VectorXd& v, const VectorXd& tau, double h, VectorXd& q_next,
                      VectorXd& v_next) {
  MujocoModel& I = *impl_;
  prepareTransition(q, v, tau, h);
  mj_step(I.m, I.d);
  q_next = q;
  v_next.resize(I.model.nv());
  for (int i = 0; i < I.model.numLinks(); ++i) {
    const Link& L = I.model.link(i);
    if (L.nv == 0) continue;
    const double* qpos = I.d->qpos + I.qpos_adr[static_cast<size_t>(i)];
    const double* qvel = I.d->qvel + I.dof_adr[static_cast<size_t>(i)];
    for (int k = 0; k < L.nv; ++k) v_next[L.v_index + k] = qvel[k];
    if (L.type == JointType::Spherical) {  // MuJoCo [w, x, y, z], ours [x, y, z, w]
      q_next.segment<4>(L.q_index) << qpos[1], qpos[2], qpos[3], qpos[0];
    } else {
      q_next[L.q_index] = qpos[0];
    }
  }
}

void MujocoPeer::transitionFD(const VectorXd& q, const VectorXd& v, const VectorXd& tau, double h, double eps,
                              bool centred, Eigen::Ref<Eigen::MatrixXd> A, Eigen::Ref<Eigen::MatrixXd> B) {
  MujocoModel& I = *impl_;
  const int nv = I.model.nv();
  if (A.rows() != 2 * nv || A.cols() != 2 * nv || B.rows() != 2 * nv || B.cols() != nv)
    throw Error("mujoco: transition outputs must be 2 nv x 2 nv and 2 nv x nv");
  prepareTransition(q, v, tau, h);
  timedTransitionFD(eps, centred);
  // MuJoCo's row-major A (2 nv x 2 nv) and B (2 nv x nu) over [dqpos | qvel] in its dof order, its motors in our
  // coordinate order.
  std::vector<int> dof(static_cast<size_t>(nv));
  for (int i = 0; i < I.model.numLinks(); ++i)
    for (int k = 0; k < I.model.link(i).nv; ++k)
      dof[static_cast<size_t>(I.model.link(i).v_index + k)] = I.dof_adr[static_cast<size_t>(i)] + k;
  const auto at = [&](int r) { return r < nv ? dof[static_cast<size_t>(r)] : nv + dof[static_cast<size_t>(r - nv)]; };
  for (int r = 0; r < 2 * nv; ++r) {
    for (int c = 0; c < 2 * nv; ++c) A(r, c) = I.transition_A[static_cast<size_t>(at(r) * 2 * nv + at(c))];
    for (int c = 0; c < nv; ++c) B(r, c) = I.transition_B[static_cast<size_t>(at(r) * nv + c)];
  }
}

JacobianResult mujocoJacobian(const Model& model, const State& state, const Quantity& q, double eps, bool centred) {
  if (q.kind != QuantityKind::Torque && q.kind != QuantityKind::TorqueRow) return torqueQuantity(model, q, {}, {}, "mujoco-fd");
  MujocoPeer mj(model);
  if (static_cast<int>(mj.comparableCoordinates().size()) != model.nv())
    throw Error("method mujoco-fd: model '" + model.name() +
                "' has a free or a rotation-vector spherical joint, whose MuJoCo coordinates differ from ours (use a "
                "fixed-base model, :tangent spherical joints, or the robots table, which compares the joint block)");
  Eigen::MatrixXd full(model.nv(), 3 * model.nv());
  mj.inverseDerivativesFD(state, eps, centred, full);  // all coordinates, in our order
  return torqueQuantity(model, q, mj.rnea(state), full, "mujoco-fd");
}

PeerInfo mujocoPeerInfo() {
  return {"mujoco", mj_versionString(),
          [](const Model& model) -> std::unique_ptr<Peer> { return std::make_unique<MujocoPeer>(model); }};
}

}  // namespace cmtm::peer
