#include "mujoco_peer.hpp"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>
#include <Eigen/LU>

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

// A shape as a MuJoCo geom of body b (its frame is the shape's frame), colliding per contype/conaffinity.
void addGeom(mjsBody* b, const Shape& shape, int contype, int conaffinity, double friction) {
  mjsGeom* g = mjs_addGeom(b, nullptr);
  g->friction[0] = friction;
  g->contype = contype;
  g->conaffinity = conaffinity;
  g->mass = 0;  // inertias come from the model (inertiafromgeom is off); a geom adds none
  switch (shape.kind) {
    case ShapeKind::Sphere:
      g->type = mjGEOM_SPHERE;
      g->size[0] = shape.radius;
      for (int k = 0; k < 3; ++k) g->pos[k] = shape.center[k];
      break;
    case ShapeKind::Capsule:
      g->type = mjGEOM_CAPSULE;
      g->size[0] = shape.radius;
      for (int k = 0; k < 3; ++k) g->fromto[k] = shape.a[k], g->fromto[3 + k] = shape.b[k];
      break;
    case ShapeKind::Box:
      g->type = mjGEOM_BOX;
      for (int k = 0; k < 3; ++k) g->size[k] = shape.half_extents[k], g->pos[k] = shape.center[k];
      toMujocoQuaternion(shape.rotation, g->quat);
      break;
  }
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
  std::vector<int> sites;                 // MuJoCo site ids of the tracked frames
  // Simulation scratch, sized by simReset (no allocation per step).
  VectorXd plan_qpos, error, qfrc, sim_qpos, sim_qvel, plan_qvel, pd_acceleration, pd, unit, column;
  VectorXd gradient;                      // of timedAllTorqueCostGradient
  bool actuated_base = true;              // see SimulationGeometry
  std::vector<int> body_id;               // MuJoCo body of each link (simulation only)
  std::vector<JointMotion<double>> motion;  // per link, of the last converted state
  VectorXd tau;
  Eigen::MatrixXd DfDq, DfDv, DfDa, plus_q, plus_v, plus_a;  // MuJoCo's transposed nv x nv outputs

  explicit Impl(const Model& mdl) : model(mdl), motion(static_cast<size_t>(mdl.numLinks())), tau(mdl.nv()) {}
  ~Impl() {
    if (d) mj_deleteData(d);
    if (m) mj_deleteModel(m);
  }

  // World rotation of a free joint's link (its parent is the world or welded to it) at joint motion jm.
  Matrix3d freeBodyRotation(int i, const JointMotion<double>& jm) const {
    return static_parent[static_cast<size_t>(i)].R * model.link(i).offset.R * jm.T.R;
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

  // Our torques as MuJoCo generalized forces at the joint maps of the last setState (the inverse of toOurTorques).
  void toMujocoForces(const VectorXd& tau, VectorXd& f) const {
    f.resize(m->nv);
    for (int i = 0; i < model.numLinks(); ++i) {
      const Link& L = model.link(i);
      const int adr = dof_adr[static_cast<size_t>(i)];
      const JointMotion<double>& jm = motion[static_cast<size_t>(i)];
      if (L.type == JointType::Revolute || L.type == JointType::Prismatic) {
        f[adr] = tau[L.v_index];
      } else if (L.type == JointType::Spherical) {  // tau = J_r^T n (coordinates), n (tangent)
        const Vector3d t = tau.segment<3>(L.v_index);
        f.segment<3>(adr) = L.param == Parameterization::Tangent ? t : Vector3d(jm.Jr.transpose().fullPivLu().solve(t));
      } else if (L.type == JointType::Free) {
        if (!actuated_base && L.parent < 0) {  // an unactuated floating base
          f.segment<6>(adr).setZero();
          continue;
        }
        if (L.param != Parameterization::Tangent) throw Error("mujoco: forces on a free joint in coordinates are not supported");
        const Matrix3d R = freeBodyRotation(i, jm);
        f.segment<3>(adr) = R * tau.segment<3>(L.v_index);
        f.segment<3>(adr + 3) = tau.segment<3>(L.v_index + 3);
      }
    }
  }

  // MuJoCo's qacc (its dofs) as our ddq, at the joint maps of the last setState.
  void toOurAcceleration(const double* qacc, const State& s, VectorXd& ddq) const {
    ddq.resize(model.nv());
    for (int i = 0; i < model.numLinks(); ++i) {
      const Link& L = model.link(i);
      const int adr = dof_adr[static_cast<size_t>(i)];
      const JointMotion<double>& jm = motion[static_cast<size_t>(i)];
      if (L.type == JointType::Revolute || L.type == JointType::Prismatic) {
        ddq[L.v_index] = qacc[adr];
      } else if (L.type == JointType::Spherical) {  // omegadot = J_r phidd + Jrdot phid
        const Vector3d wd(qacc[adr], qacc[adr + 1], qacc[adr + 2]);
        ddq.segment<3>(L.v_index) = L.param == Parameterization::Tangent
                                        ? wd
                                        : Vector3d(jm.Jr.fullPivLu().solve(wd - jm.Jrdot * s.dq.segment<3>(L.v_index)));
      } else if (L.type == JointType::Free) {
        if (L.param != Parameterization::Tangent) throw Error("mujoco: free joints in coordinates are not supported here");
        const Matrix3d R = freeBodyRotation(i, jm);
        const Vector3d nu = jm.nu.head<3>(), w = jm.nu.tail<3>();
        ddq.segment<3>(L.v_index) = R.transpose() * Vector3d(qacc[adr], qacc[adr + 1], qacc[adr + 2]) - w.cross(nu);
        ddq.segment<3>(L.v_index + 3) = Vector3d(qacc[adr + 3], qacc[adr + 4], qacc[adr + 5]);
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
        const Matrix3d R = freeBodyRotation(i, jm);
        const Vector3d F = R.transpose() * Vector3d(f[adr], f[adr + 1], f[adr + 2]);
        projectJointForce<double>(L, jm, stack<double>(F, Vector3d(f[adr + 3], f[adr + 4], f[adr + 5])), out.data() + L.v_index);
      }
    }
  }
};

MujocoPeer::MujocoPeer(const Model& model, const SimulationGeometry* simulation)
    : impl_(std::make_unique<Impl>(model)), applied_(VectorXd::Zero(model.nv())) {
  mjSpec* spec = mj_makeSpec();
  if (!spec) throw Error("mujoco: mj_makeSpec failed");
  spec->compiler.alignfree = 0;       // a free joint's qpos is the body origin's pose, not the COM's
  spec->compiler.fusestatic = 0;
  spec->compiler.inertiafromgeom = mjINERTIAFROMGEOM_FALSE;
  spec->compiler.balanceinertia = 0;
  spec->compiler.autolimits = 0;
  for (int k = 0; k < 3; ++k) spec->option.gravity[k] = model.gravity()[k];
  spec->option.disableflags |= mjDSBL_SPRING | mjDSBL_DAMPER;
  if (simulation) {  // contacts between link shapes (contype 1) and world shapes (conaffinity 1) only
    spec->option.timestep = simulation->timestep;
    spec->option.integrator = mjINT_RK4;
  } else {
    spec->option.disableflags |= mjDSBL_CONTACT | mjDSBL_CONSTRAINT;
  }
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
  if (simulation) {
    const double mu = simulation->friction;
    for (const auto& [link, shape] : simulation->link_shapes) addGeom(bodies.at(static_cast<size_t>(link)), shape, 1, 0, mu);
    for (const Shape& shape : simulation->world_shapes) addGeom(world, shape, 0, 1, mu);
    if (simulation->floor) {
      mjsGeom* plane = mjs_addGeom(world, nullptr);
      plane->type = mjGEOM_PLANE;
      plane->size[0] = plane->size[1] = 0.0, plane->size[2] = 1.0;  // infinite
      plane->pos[2] = simulation->floor_height;
      plane->contype = 0, plane->conaffinity = 1, plane->friction[0] = mu;
    }
    impl_->actuated_base = simulation->actuated_base;
    for (int i = 0; i < model.numLinks(); ++i) mjs_setName(bodies[static_cast<size_t>(i)]->element, ("cmtm_link_" + std::to_string(i)).c_str());
    for (const Frame& f : simulation->tracked) {
      mjsSite* site = mjs_addSite(bodies.at(static_cast<size_t>(f.link)), nullptr);
      for (int k = 0; k < 3; ++k) site->pos[k] = f.offset.p[k];
      mjs_setName(site->element, ("cmtm_tracked_" + std::to_string(&f - simulation->tracked.data())).c_str());
    }
  }
  impl_->m = mj_compile(spec, nullptr);
  const std::string message = impl_->m ? "" : mjs_getError(spec);
  mj_deleteSpec(spec);
  if (!impl_->m) throw Error("mujoco: model '" + model.name() + "' refused: " + message);
  impl_->d = mj_makeData(impl_->m);
  if (simulation) {  // compiled ids follow the body tree: look them up by name
    for (size_t k = 0; k < simulation->tracked.size(); ++k)
      impl_->sites.push_back(mj_name2id(impl_->m, mjOBJ_SITE, ("cmtm_tracked_" + std::to_string(k)).c_str()));
    for (int i = 0; i < model.numLinks(); ++i)
      impl_->body_id.push_back(mj_name2id(impl_->m, mjOBJ_BODY, ("cmtm_link_" + std::to_string(i)).c_str()));
  }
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

const VectorXd& MujocoPeer::rnea(const State& state) {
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

void MujocoPeer::torqueDerivatives(const State& state, Eigen::Ref<Eigen::MatrixXd> out) {
  inverseDerivativesFD(state, 1e-6, false, out);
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

double MujocoPeer::timedAllTorqueCostGradient(double eps) {
  Impl& I = *impl_;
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
  if (static_cast<int>(comparable_.size()) != nv) throw Error("mujoco: the gradient route needs every coordinate in MuJoCo's conventions");
  Eigen::MatrixXd J(nv, 3 * nv);
  inverseDerivativesFD(state, eps, false, J);
  gradient = J.transpose() * rnea(state);
}

void MujocoPeer::simReset(const State& state) {
  Impl& I = *impl_;
  mj_resetData(I.m, I.d);
  I.setState(state);
  mju_zero(I.d->qacc, I.m->nv);
  mj_forward(I.m, I.d);
  for (VectorXd* v : {&I.plan_qpos, &I.sim_qpos}) v->resize(I.m->nq);
  for (VectorXd* v : {&I.error, &I.qfrc, &I.sim_qvel, &I.plan_qvel, &I.pd_acceleration, &I.pd, &I.column}) v->resize(I.m->nv);
  I.unit = VectorXd::Zero(I.m->nv);
}

void MujocoPeer::simStep(const State& plan, const State& at, const VectorXd& tau_ff, double kp, double kd) {
  Impl& I = *impl_;
  const int nq = I.m->nq, nv = I.m->nv;
  // The plan in MuJoCo's coordinates, without disturbing the simulated state.
  const VectorXd& qpos = I.sim_qpos = Eigen::Map<const VectorXd>(I.d->qpos, nq);
  const VectorXd& qvel = I.sim_qvel = Eigen::Map<const VectorXd>(I.d->qvel, nv);
  I.setState(plan);
  I.plan_qpos = Eigen::Map<const VectorXd>(I.d->qpos, nq);
  I.plan_qvel = Eigen::Map<const VectorXd>(I.d->qvel, nv);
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
    if (I.plan_qpos.segment<4>(adr).dot(qpos.segment<4>(adr)) < 0) I.plan_qpos.segment<4>(adr) *= -1.0;
  }
  mj_differentiatePos(I.m, I.error.data(), 1.0, qpos.data(), I.plan_qpos.data());  // plan (-) q, tangent
  tracking_error_ = I.error.norm();
  // The PD in acceleration units, scaled by MuJoCo's mass matrix at the simulated state (one gain for links of any
  // size: a light wrist and the base joint get the same bandwidth).
  mj_forward(I.m, I.d);
  I.pd_acceleration = kp * I.error + kd * (I.plan_qvel - qvel);
  VectorXd& pd = I.pd;
  if (I.actuated_base) {
    mj_mulM(I.m, I.d, pd.data(), I.pd_acceleration.data());
  } else {  // joint by joint (the diagonal of M), and nothing on an unactuated free root. (The full M (kp e + kd edot)
            // with the root's rows dropped was tried: its joint rows push against the base's error through the
            // contact and the humanoid fell within 0.4 s.)
    for (int i = 0; i < nv; ++i) {  // M_ii by M e_i (MuJoCo's sparse layout stays MuJoCo's business)
      I.unit[i] = 1.0;
      mj_mulM(I.m, I.d, I.column.data(), I.unit.data());
      I.unit[i] = 0.0;
      pd[i] = I.column[i] * I.pd_acceleration[i];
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

VectorXd MujocoPeer::forwardAcceleration(const State& state, const VectorXd& tau) {
  Impl& I = *impl_;
  I.setState(state);
  I.toMujocoForces(tau, I.qfrc);
  Eigen::Map<VectorXd>(I.d->qfrc_applied, I.m->nv) = I.qfrc;
  mj_forward(I.m, I.d);
  VectorXd ddq;
  I.toOurAcceleration(I.d->qacc, state, ddq);
  mju_zero(I.d->qfrc_applied, I.m->nv);
  return ddq;
}

VectorXd MujocoPeer::simConfiguration(const VectorXd& near) const {
  const Impl& I = *impl_;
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

State MujocoPeer::simState(const VectorXd& near) const {
  const Impl& I = *impl_;
  State st;
  st.q = simConfiguration(near);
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

double MujocoPeer::simTime() const { return impl_->d->time; }

int MujocoPeer::simContacts() const { return impl_->d->ncon; }

double MujocoPeer::simPenetration() const {
  double deepest = 0.0;
  for (int c = 0; c < impl_->d->ncon; ++c) deepest = std::max(deepest, -impl_->d->contact[c].dist);
  return deepest;
}

ContactSummary MujocoPeer::simContactsOf(int link) const {
  const Impl& I = *impl_;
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

Vector3d MujocoPeer::simFramePosition(int k) const {
  const double* p = impl_->d->site_xpos + 3 * impl_->sites.at(static_cast<size_t>(k));
  return Vector3d(p[0], p[1], p[2]);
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
