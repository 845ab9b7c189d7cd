#include "mujoco_simulator.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>
#include <Eigen/LU>

#include "cmtm/core/error.hpp"
#include "cmtm/spatial/so3.hpp"
#include "mujoco_model.hpp"

namespace cmtm::peer {

MujocoSimulator::MujocoSimulator(const Model& model, const SimulationGeometry& geometry)
    : model_(std::make_unique<MujocoModel>(model, &geometry)), applied_(VectorXd::Zero(model.nv())) {}

MujocoSimulator::~MujocoSimulator() = default;

std::string MujocoSimulator::version() const { return mj_versionString(); }

void MujocoSimulator::reset(const State& state) {
  MujocoModel& I = *model_;
  mj_resetData(I.m, I.d);
  I.setState(state);
  mju_zero(I.d->qacc, I.m->nv);
  mj_forward(I.m, I.d);
  for (VectorXd* v : {&scratch_.plan_qpos, &scratch_.sim_qpos}) v->resize(I.m->nq);
  for (VectorXd* v : {&scratch_.error, &I.qfrc, &scratch_.sim_qvel, &scratch_.plan_qvel, &scratch_.pd_acceleration, &scratch_.pd, &scratch_.column}) v->resize(I.m->nv);
  scratch_.unit = VectorXd::Zero(I.m->nv);
}

void MujocoSimulator::step(const State& plan, const State& at, const VectorXd& tau_ff, double kp, double kd) {
  MujocoModel& I = *model_;
  const int nq = I.m->nq, nv = I.m->nv;
  // The plan in MuJoCo's coordinates, without disturbing the simulated state.
  const VectorXd& qpos = scratch_.sim_qpos = Eigen::Map<const VectorXd>(I.d->qpos, nq);
  const VectorXd& qvel = scratch_.sim_qvel = Eigen::Map<const VectorXd>(I.d->qvel, nv);
  I.setState(plan);
  scratch_.plan_qpos = Eigen::Map<const VectorXd>(I.d->qpos, nq);
  scratch_.plan_qvel = Eigen::Map<const VectorXd>(I.d->qvel, nv);
  I.setState(at);  // the feed-forward as MuJoCo forces with the joint maps of its own state (kept for applied_)
  I.toMujocoForces(tau_ff, I.qfrc);
  Eigen::Map<VectorXd>(I.d->qpos, nq) = qpos;
  Eigen::Map<VectorXd>(I.d->qvel, nv) = qvel;
  // q and -q are the same rotation: the plan's quaternions join the simulated ones' hemisphere (ours have w >= 0,
  // MuJoCo's integrate continuously), or a 270-degree sweep would look like an error of 2 pi.
  for (int i = 0; i < I.model.numLinks(); ++i) {
    const Link& L = I.model.link(i);
    if (L.type != JointType::Spherical && L.type != JointType::Free) continue;
    const int adr = I.qpos_adr[static_cast<size_t>(i)] + (L.type == JointType::Free ? 3 : 0);
    if (scratch_.plan_qpos.segment<4>(adr).dot(qpos.segment<4>(adr)) < 0) scratch_.plan_qpos.segment<4>(adr) *= -1.0;
  }
  mj_differentiatePos(I.m, scratch_.error.data(), 1.0, qpos.data(), scratch_.plan_qpos.data());  // plan (-) q, tangent
  tracking_error_ = scratch_.error.norm();
  // The PD in acceleration units, scaled by MuJoCo's mass matrix at the simulated state (one gain for links of any
  // size: a light wrist and the base joint get the same bandwidth).
  mj_forward(I.m, I.d);
  scratch_.pd_acceleration = kp * scratch_.error + kd * (scratch_.plan_qvel - qvel);
  VectorXd& pd = scratch_.pd;
  if (I.actuated_base) {
    mj_mulM(I.m, I.d, pd.data(), scratch_.pd_acceleration.data());
  } else {  // joint by joint (the diagonal of M), and nothing on an unactuated free root. (The full M (kp e + kd edot)
            // with the root's rows dropped was tried: its joint rows push against the base's error through the
            // contact and the humanoid fell within 0.4 s.)
    for (int i = 0; i < nv; ++i) {  // M_ii by M e_i (MuJoCo's sparse layout stays MuJoCo's business)
      scratch_.unit[i] = 1.0;
      mj_mulM(I.m, I.d, scratch_.column.data(), scratch_.unit.data());
      scratch_.unit[i] = 0.0;
      pd[i] = scratch_.column[i] * scratch_.pd_acceleration[i];
    }
    for (int i = 0; i < I.model.numLinks(); ++i) {  // (toMujocoForces left the root's feed-forward at zero)
      const Link& L = I.model.link(i);
      if (L.type == JointType::Free && L.parent < 0) pd.segment<6>(I.dof_adr[static_cast<size_t>(i)]).setZero();
    }
  }
  I.qfrc += pd;
  Eigen::Map<VectorXd>(I.d->qfrc_applied, nv) = I.qfrc;
  I.toOurTorques(I.qfrc.data(), applied_);
  mj_step(I.m, I.d);
}

VectorXd MujocoSimulator::configuration(const VectorXd& near) const {
  const MujocoModel& I = *model_;
  VectorXd q(I.model.nq());
  for (int i = 0; i < I.model.numLinks(); ++i) {
    const Link& L = I.model.link(i);
    if (L.type == JointType::Fixed) continue;
    const double* qpos = I.d->qpos + I.qpos_adr[static_cast<size_t>(i)];
    const auto rotation = [](const double* wxyz) {
      return Eigen::Quaterniond(wxyz[0], wxyz[1], wxyz[2], wxyz[3]).normalized().toRotationMatrix();
    };
    if (L.type == JointType::Revolute || L.type == JointType::Prismatic) {
      q[L.q_index] = qpos[0];
      continue;
    }
    const bool ball = L.type == JointType::Spherical;
    Pose3d T{rotation(qpos + (ball ? 0 : 3)), ball ? Vector3d::Zero() : Vector3d(qpos[0], qpos[1], qpos[2])};
    if (!ball) T = (I.static_parent[static_cast<size_t>(i)] * L.offset).inverse() * T;  // back to the joint's motion
    const int r = ball ? 0 : 3;  // where the rotation starts in our q
    if (!ball) q.segment<3>(L.q_index) = T.p;
    if (L.param == Parameterization::Tangent) {
      q.segment<4>(L.q_index + r) = rotationToQuaternion(T.R);
    } else {
      Vector3d phi = logSO3(T.R);
      const double angle = phi.norm();
      if (near.size() == q.size() && angle > 1e-9) {  // phi + 2 pi k phi / |phi|, the k nearest to the reference
        const Vector3d u = phi / angle;
        const double k = std::round((u.dot(near.segment<3>(L.q_index + r)) - angle) / (2 * M_PI));
        phi += 2 * M_PI * k * u;
      }
      q.segment<3>(L.q_index + r) = phi;
    }
  }
  return q;
}

State MujocoSimulator::state(const VectorXd& near) const {
  const MujocoModel& I = *model_;
  State st;
  st.q = configuration(near);
  st.dq.resize(I.model.nv());
  st.ddq = VectorXd::Zero(I.model.nv());
  JointMotion<double> jm;
  const VectorXd zero = VectorXd::Zero(I.model.nv());
  for (int i = 0; i < I.model.numLinks(); ++i) {
    const Link& L = I.model.link(i);
    if (L.type == JointType::Fixed) continue;
    const double* qvel = I.d->qvel + I.dof_adr[static_cast<size_t>(i)];
    if (L.type == JointType::Revolute || L.type == JointType::Prismatic) {
      st.dq[L.v_index] = qvel[0];
      continue;
    }
    computeJointMotion<double>(L, st.q.data() + L.q_index, zero.data(), zero.data(), nullptr, jm);  // T_J, J_r
    const bool ball = L.type == JointType::Spherical;
    const Vector3d w(qvel[ball ? 0 : 3], qvel[ball ? 1 : 4], qvel[ball ? 2 : 5]);
    const int r = ball ? 0 : 3;  // where the rotation rates start in our dq
    st.dq.segment<3>(L.v_index + r) = L.param == Parameterization::Tangent ? w : Vector3d(jm.Jr.fullPivLu().solve(w));
    if (!ball) {  // MuJoCo: world velocity of the origin; ours: body frame (tangent) or the joint position's rate
      const Pose3d P = I.static_parent[static_cast<size_t>(i)] * L.offset;
      const Vector3d v(qvel[0], qvel[1], qvel[2]);
      st.dq.segment<3>(L.v_index) =
          L.param == Parameterization::Tangent ? Vector3d((P.R * jm.T.R).transpose() * v) : Vector3d(P.R.transpose() * v);
    }
  }
  return st;
}

double MujocoSimulator::time() const { return model_->d->time; }

int MujocoSimulator::contacts() const { return model_->d->ncon; }

double MujocoSimulator::penetration() const {
  double deepest = 0.0;
  for (int c = 0; c < model_->d->ncon; ++c) deepest = std::max(deepest, -model_->d->contact[c].dist);
  return deepest;
}

ContactSummary MujocoSimulator::contactsOf(int link) const {
  const MujocoModel& I = *model_;
  ContactSummary out;
  const int body = I.body_id.at(static_cast<size_t>(link));
  for (int c = 0; c < I.d->ncon; ++c) {
    const mjContact& con = I.d->contact[c];
    if (I.m->geom_bodyid[con.geom[0]] != body && I.m->geom_bodyid[con.geom[1]] != body) continue;
    double f[6];
    mj_contactForce(I.m, I.d, c, f);  // contact frame: the normal first
    ++out.contacts;
    out.normal_force += f[0];
    out.center_of_pressure += f[0] * Vector3d(con.pos[0], con.pos[1], con.pos[2]);
  }
  if (out.normal_force > 0) out.center_of_pressure /= out.normal_force;
  return out;
}

Vector3d MujocoSimulator::framePosition(int k) const {
  const double* p = model_->d->site_xpos + 3 * model_->sites.at(static_cast<size_t>(k));
  return Vector3d(p[0], p[1], p[2]);
}

}  // namespace cmtm::peer
