// The MuJoCo derivative peer: mj_inverse and mjd_inverseFD on the dynamics-only model (no geoms, no contacts).
#include "mujoco_peer.hpp"

#include "cmtm/core/error.hpp"
#include "mujoco_model.hpp"
#include "cmtm/spatial/so3.hpp"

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
  const int nv = I.model.nv();
  const VectorXd f = rnea(state);  // our torques at the state (the free joints' chain rule needs them)
  // Column-major nv x nv views of MuJoCo's outputs: DfDq[i nv + j] = d f_j / d q_i, i.e. element (j, i).
  mjd_inverseFD(I.m, I.d, eps, 0, I.DfDq.data(), I.DfDv.data(), I.DfDa.data(), nullptr, nullptr, nullptr, nullptr);
  if (centred) {
    mjd_inverseFD(I.m, I.d, -eps, 0, I.plus_q.data(), I.plus_v.data(), I.plus_a.data(), nullptr, nullptr, nullptr, nullptr);
    I.DfDq = 0.5 * (I.DfDq + I.plus_q), I.DfDv = 0.5 * (I.DfDv + I.plus_v), I.DfDa = 0.5 * (I.DfDa + I.plus_a);
  }
  // In our coordinate order: MuJoCo's force over MuJoCo's tangent (dqpos, qvel, qacc).
  std::vector<int> dof(static_cast<size_t>(nv));
  for (int i = 0; i < I.model.numLinks(); ++i)
    for (int k = 0; k < I.model.link(i).nv; ++k)
      dof[static_cast<size_t>(I.model.link(i).v_index + k)] = I.dof_adr[static_cast<size_t>(i)] + k;
  Eigen::MatrixXd J(nv, 3 * nv);
  const Eigen::MatrixXd* parts[3] = {&I.DfDq, &I.DfDv, &I.DfDa};
  for (int p = 0; p < 3; ++p)
    for (int col = 0; col < nv; ++col)
      for (int row = 0; row < nv; ++row)
        J(row, p * nv + col) = (*parts[p])(dof[static_cast<size_t>(row)], dof[static_cast<size_t>(col)]);
  // A tangent free joint: MuJoCo's tangent is (world dp, theta; world linear velocity, omega; its rate, omegadot)
  // and its force the world force. With R the body's world rotation, (nu, omega) the body twist, nudot its rate:
  //   dp_w = R rho,  dv_w = R dnu - R nu^ theta,
  //   da_w = R dnudot + R omega^ dnu - R nu^ domega - R (nudot + omega x nu)^ theta   (a_w = R (nudot + omega x nu)),
  // and our force is R^T f_w, whose rotation adds (R^T f_w)^ theta. So J_ours = C^-1 J_mj L + [F^, 0, 0].
  bool any_free = false;
  for (const Link& L : I.model.links()) any_free = any_free || L.type == JointType::Free;
  if (any_free) {
    Eigen::MatrixXd L_map = Eigen::MatrixXd::Identity(3 * nv, 3 * nv), C_inverse = Eigen::MatrixXd::Identity(nv, nv);
    Eigen::MatrixXd rotation_term = Eigen::MatrixXd::Zero(nv, 3 * nv);
    for (int i = 0; i < I.model.numLinks(); ++i) {
      const Link& L = I.model.link(i);
      if (L.type != JointType::Free || L.param != Parameterization::Tangent) continue;
      const JointMotion<double>& jm = I.motion[static_cast<size_t>(i)];
      const Matrix3d R = I.freeBodyRotation(i, jm);
      const Vector3d nu = jm.nu.head<3>(), omega = jm.nu.tail<3>(), nudot = jm.nudot.head<3>();
      const int k = L.v_index;
      const int q = 0, v = nv, a = 2 * nv;  // the column (and row) offsets of the three parts
      for (int part : {q, v, a}) L_map.block<3, 3>(part + k, part + k) = R;
      L_map.block<3, 3>(v + k, q + k + 3) = -R * skew<double>(nu);
      L_map.block<3, 3>(a + k, q + k + 3) = -R * skew<double>(Vector3d(nudot + omega.cross(nu)));
      L_map.block<3, 3>(a + k, v + k) = R * skew<double>(omega);
      L_map.block<3, 3>(a + k, v + k + 3) = -R * skew<double>(nu);
      C_inverse.block<3, 3>(k, k) = R.transpose();
      rotation_term.block<3, 3>(k, k + 3) = skew<double>(Vector3d(f.segment<3>(k)));
    }
    J = (C_inverse * J * L_map + rotation_term).eval();
  }
  const std::vector<int>& comparable = I.comparable;
  for (int p = 0; p < 3; ++p)
    for (int col = 0; col < c; ++col)
      for (int row = 0; row < c; ++row)
        out(row, p * c + col) = J(comparable[static_cast<size_t>(row)], p * nv + comparable[static_cast<size_t>(col)]);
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

// MuJoCo's state describes ours for a step when every joint is a hinge, a slide, a tangent ball joint or a tangent
// free joint. The free joint's state is converted (its world pose and world-frame linear velocity); its step is
// the same as ours because ours integrates MuJoCo's world-frame linear velocity (docs/theory.md §14). Rotation-vector
// joints have no MuJoCo step in their coordinates.
void requireStepComparable(const MujocoModel& I) {
  for (const Link& L : I.model.links())
    if ((L.type == JointType::Spherical || L.type == JointType::Free) && L.param != Parameterization::Tangent)
      throw Error("mujoco: the simulation step of model '" + I.model.name() + "' needs tangent spherical and free " +
                  "joints (joint '" + L.joint_name + "' is in rotation-vector coordinates)");
}

// The world rotation of free-joint link i at configuration q.
Matrix3d freeWorldRotation(const MujocoModel& I, int i, const VectorXd& q) {
  const Link& L = I.model.link(i);
  return I.static_parent[static_cast<size_t>(i)].R * L.offset.R * quaternionToRotation<double>(q.data() + L.q_index + 3);
}

// The step state's tangent map x_mj = T x_ours at (q, v), per tangent free joint (R its world rotation, nu its body
// linear velocity): dp_w = R rho, theta, dv_w = R dnu - R nu^ theta, domega; the identity elsewhere (2 nv x 2 nv,
// rows and columns [delta q | v] in our order; transitionFD reorders MuJoCo's). `inverse` gives T^-1:
// rho = R^T dp_w, dnu = R^T dv_w + nu^ theta.
Eigen::MatrixXd stepTangentMap(const MujocoModel& I, const VectorXd& q, const VectorXd& v, bool inverse) {
  const int nv = I.model.nv();
  Eigen::MatrixXd T = Eigen::MatrixXd::Identity(2 * nv, 2 * nv);
  for (int i = 0; i < I.model.numLinks(); ++i) {
    const Link& L = I.model.link(i);
    if (L.type != JointType::Free) continue;
    const Matrix3d R = freeWorldRotation(I, i, q);
    const Vector3d nu = v.segment<3>(L.v_index);
    const int k = L.v_index;
    T.block<3, 3>(k, k) = inverse ? Matrix3d(R.transpose()) : R;
    T.block<3, 3>(nv + k, nv + k) = inverse ? Matrix3d(R.transpose()) : R;
    T.block<3, 3>(nv + k, k + 3) = inverse ? skew<double>(nu) : Matrix3d(-R * skew<double>(nu));
  }
  return T;
}

}  // namespace

void MujocoPeer::prepareTransition(const State& state, const VectorXd& tau, double h) {
  MujocoModel& I = *impl_;
  requireStepComparable(I);
  I.setState(state);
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
                      VectorXd& v_next, Integrator integrator) {
  MujocoModel& I = *impl_;
  prepareTransition(State{q, v, VectorXd::Zero(v.size())}, tau, h);
  if (integrator == Integrator::RungeKutta4) I.m->opt.integrator = mjINT_RK4;
  mj_step(I.m, I.d);
  I.m->opt.integrator = mjINT_EULER;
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
    } else if (L.type == JointType::Free) {  // the world pose back into the joint's own, nu = R^T v_w
      const Eigen::Quaterniond r(qpos[3], qpos[4], qpos[5], qpos[6]);
      const Pose3d world{r.normalized().toRotationMatrix(), Vector3d(qpos[0], qpos[1], qpos[2])};
      const Pose3d joint = (I.static_parent[static_cast<size_t>(i)] * L.offset).inverse() * world;
      const Eigen::Quaterniond j(joint.R);
      q_next.segment<7>(L.q_index) << joint.p, j.x(), j.y(), j.z(), j.w();
      v_next.segment<3>(L.v_index) = world.R.transpose() * Vector3d(qvel[0], qvel[1], qvel[2]);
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
  VectorXd q_next, v_next;  // MuJoCo's own next state, for the tangent map at the step's end
  step(q, v, tau, h, q_next, v_next);
  prepareTransition(State{q, v, VectorXd::Zero(v.size())}, tau, h);
  timedTransitionFD(eps, centred);
  // MuJoCo's row-major A (2 nv x 2 nv) and B (2 nv x nu) over [dqpos | qvel] in its dof order, its motors in our
  // coordinate order.
  std::vector<int> dof(static_cast<size_t>(nv));
  for (int i = 0; i < I.model.numLinks(); ++i)
    for (int k = 0; k < I.model.link(i).nv; ++k)
      dof[static_cast<size_t>(I.model.link(i).v_index + k)] = I.dof_adr[static_cast<size_t>(i)] + k;
  const auto at = [&](int r) { return r < nv ? dof[static_cast<size_t>(r)] : nv + dof[static_cast<size_t>(r - nv)]; };
  Eigen::MatrixXd A_mj(2 * nv, 2 * nv), B_mj(2 * nv, nv);
  for (int r = 0; r < 2 * nv; ++r) {
    for (int c = 0; c < 2 * nv; ++c) A_mj(r, c) = I.transition_A[static_cast<size_t>(at(r) * 2 * nv + at(c))];
    for (int c = 0; c < nv; ++c) B_mj(r, c) = I.transition_B[static_cast<size_t>(at(r) * nv + c)];
  }
  // Into our tangent: B = T(x')^-1 B_mj C(x), C the motors' force map (R on a free joint's force rows: MuJoCo's
  // control is the world-frame force f_w = R F). MuJoCo's A holds its controls, so a rotation theta of the base turns
  // our body-frame force, F(theta) = F + F^ theta: A_mj T(x) = T(x') (A + B D) with D's block (F^ at the force rows,
  // the rotation columns), hence A = T(x')^-1 (A_mj T(x) - B_mj C D).
  const Eigen::MatrixXd T_next_inverse = stepTangentMap(I, q_next, v_next, true);
  Eigen::MatrixXd C = Eigen::MatrixXd::Identity(nv, nv), D = Eigen::MatrixXd::Zero(nv, 2 * nv);
  for (int i = 0; i < I.model.numLinks(); ++i)
    if (I.model.link(i).type == JointType::Free) {
      const int k = I.model.link(i).v_index;
      C.block<3, 3>(k, k) = freeWorldRotation(I, i, q);
      D.block<3, 3>(k, k + 3) = skew<double>(Vector3d(tau.segment<3>(k)));
    }
  B = T_next_inverse * B_mj * C;
  A = T_next_inverse * (A_mj * stepTangentMap(I, q, v, false) - B_mj * C * D);
}

JacobianResult mujocoJacobian(const Model& model, const State& state, const Quantity& q, double eps, bool centred) {
  if (q.kind != QuantityKind::Torque && q.kind != QuantityKind::TorqueRow) return torqueQuantity(model, q, {}, {}, "mujoco-fd");
  MujocoPeer mj(model);
  if (static_cast<int>(mj.comparableCoordinates().size()) != model.nv())
    throw Error("method mujoco-fd: model '" + model.name() +
                "' has a rotation-vector spherical or free joint, whose coordinates MuJoCo has no derivative in (use "
                ":tangent joints, or the robots table, which compares the other coordinates' block)");
  Eigen::MatrixXd full(model.nv(), 3 * model.nv());
  mj.inverseDerivativesFD(state, eps, centred, full);  // all coordinates, in our order
  return torqueQuantity(model, q, mj.rnea(state), full, "mujoco-fd");
}

PeerInfo mujocoPeerInfo() {
  return {"mujoco", mj_versionString(),
          [](const Model& model) -> std::unique_ptr<Peer> { return std::make_unique<MujocoPeer>(model); }};
}

}  // namespace cmtm::peer
