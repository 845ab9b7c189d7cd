#include "mujoco_model.hpp"

#include <cmath>
#include <string>

#include <Eigen/LU>

#include "cmtm/core/error.hpp"
#include "cmtm/spatial/so3.hpp"

namespace cmtm::peer {

void toMujocoQuaternion(const Matrix3d& R, double* wxyz) {
  const Eigen::Vector4d q = rotationToQuaternion(R);  // [x, y, z, w]
  wxyz[0] = q[3], wxyz[1] = q[0], wxyz[2] = q[1], wxyz[3] = q[2];
}

namespace {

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


MujocoModel::MujocoModel(const Model& mdl, const SimulationGeometry* simulation)
    : model(mdl), motion(static_cast<size_t>(mdl.numLinks())), tau(mdl.nv()) {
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
  } else {  // the plain dynamics, and for mjd_transitionFD the semi-implicit Euler step of dynamics/simulation_step.hpp
    spec->option.disableflags |= mjDSBL_CONTACT | mjDSBL_CONSTRAINT;
    spec->option.integrator = mjINT_EULER;
  }
  // MuJoCo refuses moving bodies without mass or inertia (our massless links, e.g. the base that a floating_base
  // option adds): it bounds them to 1e-12 kg and 1e-12 kg m^2, far below the round-off of any comparison here.
  spec->compiler.boundmass = 1e-12;
  spec->compiler.boundinertia = 1e-12;
  mjsBody* world = mjs_findBody(spec, "world");
  std::vector<mjsBody*> bodies(static_cast<size_t>(model.numLinks()), nullptr);
  std::vector<Pose3d> world_if_static(static_cast<size_t>(model.numLinks()));  // world pose of welded links
  std::vector<char> is_static(static_cast<size_t>(model.numLinks()), 0);
  static_parent.assign(static_cast<size_t>(model.numLinks()), Pose3d::identity());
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
    if (lift && !parent_static) {
      mj_deleteSpec(spec);
      throw Error("mujoco: free joint '" + L.joint_name + "' is below a moving joint");
    }
    mjsBody* b = mjs_addBody(L.parent < 0 || lift ? world : bodies[up], nullptr);
    bodies[ui] = b;
    const Pose3d placement = lift ? parent_pose * L.offset : L.offset;
    if (lift) static_parent[ui] = parent_pose;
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
    if (!simulation)  // one motor per velocity coordinate (gear e_k, ctrl = MuJoCo's generalized force): the inputs
      for (int k = 0; k < L.nv; ++k) {  // of mjd_transitionFD's B, in our coordinate order
        mjsActuator* act = mjs_addActuator(spec, nullptr);
        act->trntype = mjTRN_JOINT;
        mjs_setString(act->target, L.joint_name.c_str());
        for (int g = 0; g < 6; ++g) act->gear[g] = g == k ? 1.0 : 0.0;
        act->gaintype = mjGAIN_FIXED;
        act->gainprm[0] = 1.0;
        act->biastype = mjBIAS_NONE;
        act->dyntype = mjDYN_NONE;
        act->ctrllimited = mjLIMITED_FALSE;
        act->forcelimited = mjLIMITED_FALSE;
      }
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
    actuated_base = simulation->actuated_base;
    for (int i = 0; i < model.numLinks(); ++i) mjs_setName(bodies[static_cast<size_t>(i)]->element, ("cmtm_link_" + std::to_string(i)).c_str());
    for (const Frame& f : simulation->tracked) {
      mjsSite* site = mjs_addSite(bodies.at(static_cast<size_t>(f.link)), nullptr);
      for (int k = 0; k < 3; ++k) site->pos[k] = f.offset.p[k];
      mjs_setName(site->element, ("cmtm_tracked_" + std::to_string(&f - simulation->tracked.data())).c_str());
    }
  }
  m = mj_compile(spec, nullptr);
  const std::string message = m ? "" : mjs_getError(spec);
  mj_deleteSpec(spec);
  if (!m) throw Error("mujoco: model '" + model.name() + "' refused: " + message);
  d = mj_makeData(m);
  try {  // a constructor that throws runs no destructor: free MuJoCo's model and data here
    if (simulation) {  // compiled ids follow the body tree: look them up by name
      for (size_t k = 0; k < simulation->tracked.size(); ++k)
        sites.push_back(mj_name2id(m, mjOBJ_SITE, ("cmtm_tracked_" + std::to_string(k)).c_str()));
      for (int i = 0; i < model.numLinks(); ++i)
        body_id.push_back(mj_name2id(m, mjOBJ_BODY, ("cmtm_link_" + std::to_string(i)).c_str()));
    }
    qpos_adr.assign(static_cast<size_t>(model.numLinks()), -1);
    dof_adr.assign(static_cast<size_t>(model.numLinks()), -1);
    for (int i = 0; i < model.numLinks(); ++i) {
      const Link& L = model.link(i);
      if (L.type == JointType::Fixed) continue;
      const int id = mj_name2id(m, mjOBJ_JOINT, L.joint_name.c_str());
      if (id < 0) throw Error("mujoco: joint '" + L.joint_name + "' lost in compilation");
      qpos_adr[static_cast<size_t>(i)] = m->jnt_qposadr[id];
      dof_adr[static_cast<size_t>(i)] = m->jnt_dofadr[id];
      // Hinges, slides and tangent ball joints share MuJoCo's tangent; a tangent free joint's is mapped
      // (MujocoPeer::inverseDerivativesFD); rotation-vector joints have no MuJoCo counterpart.
      const bool comparable_joint = L.type == JointType::Revolute || L.type == JointType::Prismatic ||
                                    L.param == Parameterization::Tangent;
      if (comparable_joint)
        for (int k = 0; k < L.nv; ++k) comparable.push_back(L.v_index + k);
    }
    if (m->nv != model.nv()) throw Error("mujoco: nv differs (" + std::to_string(m->nv) + " vs " + std::to_string(model.nv()) + ")");
  } catch (...) {
    mj_deleteData(d);
    mj_deleteModel(m);
    throw;
  }
  const int nv = model.nv();
  for (Eigen::MatrixXd* M : {&DfDq, &DfDv, &DfDa, &plus_q, &plus_v, &plus_a})
    M->resize(nv, nv);
}

void MujocoModel::setState(const State& s) {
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

void MujocoModel::toMujocoForces(const VectorXd& tau, VectorXd& f) const {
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

void MujocoModel::toOurAcceleration(const double* qacc, const State& s, VectorXd& ddq) const {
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

void MujocoModel::toOurTorques(const double* f, VectorXd& out) const {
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

}  // namespace cmtm::peer
