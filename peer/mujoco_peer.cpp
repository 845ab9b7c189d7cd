#include "mujoco_peer.hpp"

#include <mujoco/mujoco.h>

#include <cmath>

#include "cmtm/core/error.hpp"
#include "cmtm/multibody/joint_jet.hpp"
#include "cmtm/spatial/so3.hpp"

namespace cmtm::peer {
namespace {

// MuJoCo's [w, x, y, z] of a rotation.
void toMujocoQuaternion(const Matrix3d& R, double* wxyz) {
  const Eigen::Vector4d q = rotationToQuaternion(R);  // [x, y, z, w]
  wxyz[0] = q[3], wxyz[1] = q[0], wxyz[2] = q[1], wxyz[3] = q[2];
}

}  // namespace

std::string mujocoVersion() { return mj_versionString(); }

struct MujocoPeer::Impl {
  const Model& model;
  mjModel* m = nullptr;
  mjData* d = nullptr;
  std::vector<int> qpos_adr, dof_adr;     // per our link (-1: no moving joint)
  std::vector<int> comparable_dof;        // MuJoCo's dof of each comparable coordinate
  std::vector<Pose3d> static_parent;      // of a free joint's link: the world pose of its (welded) parent
  std::vector<JointMotion<double>> motion;  // per link, of the last converted state
  VectorXd tau;
  Eigen::MatrixXd DfDq, DfDv, DfDa, plus_q, plus_v, plus_a;  // MuJoCo's transposed nv x nv outputs

  explicit Impl(const Model& mdl) : model(mdl), motion(static_cast<size_t>(mdl.numLinks())), tau(mdl.nv()) {}
  ~Impl() {
    if (d) mj_deleteData(d);
    if (m) mj_deleteModel(m);
  }

  // Our state into d->qpos, qvel, qacc (see the header for the conventions).
  void setState(const State& s) {
    for (int i = 0; i < model.numLinks(); ++i) {
      const Link& L = model.link(i);
      if (L.type == JointType::Fixed) continue;
      JointMotion<double>& jm = motion[static_cast<size_t>(i)];
      computeJointMotion<double>(L, s.q.data() + L.q_index, s.dq.data() + L.v_index, s.ddq.data() + L.v_index, nullptr, jm);
      double* qpos = d->qpos + qpos_adr[static_cast<size_t>(i)];
      double* qvel = d->qvel + dof_adr[static_cast<size_t>(i)];
      double* qacc = d->qacc + dof_adr[static_cast<size_t>(i)];
      switch (L.type) {
        case JointType::Revolute:
        case JointType::Prismatic:
          qpos[0] = s.q[L.q_index], qvel[0] = s.dq[L.v_index], qacc[0] = s.ddq[L.v_index];
          break;
        case JointType::Spherical:
          toMujocoQuaternion(jm.T.R, qpos);
          for (int k = 0; k < 3; ++k) qvel[k] = jm.nu[3 + k], qacc[k] = jm.nudot[3 + k];
          break;
        case JointType::Free: {
          const Pose3d T = static_parent[static_cast<size_t>(i)] * L.offset * jm.T;  // the body's world pose
          for (int k = 0; k < 3; ++k) qpos[k] = T.p[k];
          toMujocoQuaternion(T.R, qpos + 3);
          const Vector3d nu = jm.nu.head<3>(), w = jm.nu.tail<3>();
          const Vector3d v = T.R * nu, a = T.R * (jm.nudot.head<3>() + w.cross(nu));
          for (int k = 0; k < 3; ++k) qvel[k] = v[k], qvel[3 + k] = w[k], qacc[k] = a[k], qacc[3 + k] = jm.nudot[3 + k];
          break;
        }
        case JointType::Fixed: break;
      }
    }
  }

  // MuJoCo's generalized forces `f` (its dof order) as our torques.
  void toOurTorques(const double* f, VectorXd& out) const {
    for (int i = 0; i < model.numLinks(); ++i) {
      const Link& L = model.link(i);
      const int adr = dof_adr[static_cast<size_t>(i)];
      const JointMotion<double>& jm = motion[static_cast<size_t>(i)];
      if (L.type == JointType::Revolute || L.type == JointType::Prismatic) {
        out[L.v_index] = f[adr];
      } else if (L.type == JointType::Spherical) {
        projectJointForce<double>(L, jm, stack<double>(Vector3d::Zero(), Vector3d(f[adr], f[adr + 1], f[adr + 2])), out.data() + L.v_index);
      } else if (L.type == JointType::Free) {
        const Matrix3d R = static_parent[static_cast<size_t>(i)].R * L.offset.R * jm.T.R;
        const Vector3d F = R.transpose() * Vector3d(f[adr], f[adr + 1], f[adr + 2]);
        projectJointForce<double>(L, jm, stack<double>(F, Vector3d(f[adr + 3], f[adr + 4], f[adr + 5])), out.data() + L.v_index);
      }
    }
  }
};

MujocoPeer::MujocoPeer(const Model& model) : impl_(std::make_unique<Impl>(model)) {
  mjSpec* spec = mj_makeSpec();
  if (!spec) throw Error("mujoco: mj_makeSpec failed");
  spec->compiler.alignfree = 0;       // a free joint's qpos is the body origin's pose, not the COM's
  spec->compiler.fusestatic = 0;
  spec->compiler.inertiafromgeom = mjINERTIAFROMGEOM_FALSE;
  spec->compiler.balanceinertia = 0;
  spec->compiler.autolimits = 0;
  for (int k = 0; k < 3; ++k) spec->option.gravity[k] = model.gravity()[k];
  spec->option.disableflags |= mjDSBL_CONTACT | mjDSBL_CONSTRAINT | mjDSBL_SPRING | mjDSBL_DAMPER;
  // MuJoCo refuses moving bodies without mass or inertia (our massless links, e.g. the base that a floating_base
  // option adds): it bounds them to 1e-12 kg and 1e-12 kg m^2, far below the round-off of any comparison here.
  spec->compiler.boundmass = 1e-12;
  spec->compiler.boundinertia = 1e-12;
  mjsBody* world = mjs_findBody(spec, "world");
  std::vector<mjsBody*> bodies(static_cast<size_t>(model.numLinks()), nullptr);
  std::vector<Pose3d> world_if_static(static_cast<size_t>(model.numLinks()));  // world pose of welded links
  std::vector<char> is_static(static_cast<size_t>(model.numLinks()), 0);
  impl_->static_parent.assign(static_cast<size_t>(model.numLinks()), Pose3d::identity());
  for (int i = 0; i < model.numLinks(); ++i) {
    const Link& L = model.link(i);
    const size_t ui = static_cast<size_t>(i), up = static_cast<size_t>(L.parent);
    const bool parent_static = L.parent < 0 || is_static[up];
    const Pose3d parent_pose = L.parent < 0 ? Pose3d::identity() : world_if_static[up];
    is_static[ui] = parent_static && L.type == JointType::Fixed;
    world_if_static[ui] = parent_pose * L.offset;
    // A free joint must sit on a child of the world in MuJoCo: below links welded to the world, it is attached to
    // the world at their pose (the same motion).
    const bool lift = L.type == JointType::Free && L.parent >= 0;
    if (lift && !parent_static) throw Error("mujoco: free joint '" + L.joint_name + "' is below a moving joint");
    mjsBody* b = mjs_addBody(L.parent < 0 || lift ? world : bodies[up], nullptr);
    bodies[ui] = b;
    const Pose3d placement = lift ? parent_pose * L.offset : L.offset;
    if (lift) impl_->static_parent[ui] = parent_pose;
    for (int k = 0; k < 3; ++k) b->pos[k] = placement.p[k];
    toMujocoQuaternion(placement.R, b->quat);
    const RigidInertia& in = L.inertia;
    b->mass = in.mass;
    for (int k = 0; k < 3; ++k) b->ipos[k] = in.com[k];
    const Matrix3d& I = in.inertia_com;
    if (I(0, 1) == 0.0 && I(0, 2) == 0.0 && I(1, 2) == 0.0) {
      // Axis-aligned (incl. massless links and point masses): as a diagonal, which may be zero. MuJoCo's full
      // inertia must be positive definite (its eigen decomposition is checked).
      for (int k = 0; k < 3; ++k) b->inertia[k] = I(k, k);
      b->fullinertia[0] = std::nan("");  // unset
    } else {
      const double full[6] = {I(0, 0), I(1, 1), I(2, 2), I(0, 1), I(0, 2), I(1, 2)};
      for (int k = 0; k < 6; ++k) b->fullinertia[k] = full[k];
    }
    b->explicitinertial = 1;
    if (L.type == JointType::Fixed) continue;
    mjsJoint* j = mjs_addJoint(b, nullptr);
    mjs_setName(j->element, L.joint_name.c_str());
    j->type = L.type == JointType::Revolute    ? mjJNT_HINGE
              : L.type == JointType::Prismatic ? mjJNT_SLIDE
              : L.type == JointType::Spherical ? mjJNT_BALL
                                               : mjJNT_FREE;
    for (int k = 0; k < 3; ++k) j->axis[k] = L.axis[k], j->pos[k] = 0.0;
    j->armature = 0.0;
  }
  impl_->m = mj_compile(spec, nullptr);
  const std::string message = impl_->m ? "" : mjs_getError(spec);
  mj_deleteSpec(spec);
  if (!impl_->m) throw Error("mujoco: model '" + model.name() + "' refused: " + message);
  impl_->d = mj_makeData(impl_->m);
  impl_->qpos_adr.assign(static_cast<size_t>(model.numLinks()), -1);
  impl_->dof_adr.assign(static_cast<size_t>(model.numLinks()), -1);
  for (int i = 0; i < model.numLinks(); ++i) {
    const Link& L = model.link(i);
    if (L.type == JointType::Fixed) continue;
    const int id = mj_name2id(impl_->m, mjOBJ_JOINT, L.joint_name.c_str());
    if (id < 0) throw Error("mujoco: joint '" + L.joint_name + "' lost in compilation");
    impl_->qpos_adr[static_cast<size_t>(i)] = impl_->m->jnt_qposadr[id];
    impl_->dof_adr[static_cast<size_t>(i)] = impl_->m->jnt_dofadr[id];
    const bool same_tangent = L.type == JointType::Revolute || L.type == JointType::Prismatic ||
                              (L.type == JointType::Spherical && L.param == Parameterization::Tangent);
    if (same_tangent)
      for (int k = 0; k < L.nv; ++k) {
        comparable_.push_back(L.v_index + k);
        impl_->comparable_dof.push_back(impl_->dof_adr[static_cast<size_t>(i)] + k);
      }
  }
  if (impl_->m->nv != model.nv()) throw Error("mujoco: nv differs (" + std::to_string(impl_->m->nv) + " vs " + std::to_string(model.nv()) + ")");
  const int nv = model.nv();
  for (Eigen::MatrixXd* M : {&impl_->DfDq, &impl_->DfDv, &impl_->DfDa, &impl_->plus_q, &impl_->plus_v, &impl_->plus_a})
    M->resize(nv, nv);
}

MujocoPeer::~MujocoPeer() = default;

const VectorXd& MujocoPeer::inverse(const State& state) {
  impl_->setState(state);
  mj_inverse(impl_->m, impl_->d);
  impl_->toOurTorques(impl_->d->qfrc_inverse, impl_->tau);
  return impl_->tau;
}

void MujocoPeer::inverseDerivativesFD(const State& state, double eps, bool centred, Eigen::Ref<Eigen::MatrixXd> out) {
  const int c = static_cast<int>(comparable_.size());
  if (out.rows() != c || out.cols() != 3 * c) throw Error("mujoco: derivative output must be c x 3c");
  Impl& I = *impl_;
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

void MujocoPeer::prepare(const State& state) { impl_->setState(state); }

double MujocoPeer::timedInverse() {
  mj_inverse(impl_->m, impl_->d);
  return impl_->d->qfrc_inverse[0];
}

double MujocoPeer::timedInverseFD(double eps) {
  Impl& I = *impl_;
  mjd_inverseFD(I.m, I.d, eps, 0, I.DfDq.data(), I.DfDv.data(), I.DfDa.data(), nullptr, nullptr, nullptr, nullptr);
  return I.DfDq(0, 0);
}

JacobianResult mujocoJacobian(const Model& model, const State& state, const Quantity& q, double eps, bool centred) {
  if (q.kind != QuantityKind::Torque && q.kind != QuantityKind::TorqueRow)
    throw Error("method mujoco-fd computes the quantities torque and torque-row only, not '" + q.name + "'");
  MujocoPeer mj(model);
  if (static_cast<int>(mj.comparableCoordinates().size()) != model.nv())
    throw Error("method mujoco-fd: model '" + model.name() +
                "' has a free or a rotation-vector spherical joint, whose MuJoCo coordinates differ from ours (use a "
                "fixed-base model, :tangent spherical joints, or the robots table, which compares the joint block)");
  Eigen::MatrixXd full(model.nv(), 3 * model.nv());
  mj.inverseDerivativesFD(state, eps, centred, full);  // all coordinates, in our order
  const VectorXd tau = mj.inverse(state);
  JacobianResult r;
  if (q.kind == QuantityKind::Torque) {
    r.value = tau;
    r.jacobian = full;
  } else {
    const Link& L = model.link(q.link);
    r.value = tau.segment(L.v_index, L.nv);
    r.jacobian = full.middleRows(L.v_index, L.nv);
  }
  return r;
}

}  // namespace cmtm::peer
