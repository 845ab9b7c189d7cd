// The MuJoCo adapter's private core, shared by the derivative peer (mujoco_peer.cpp) and the simulator
// (mujoco_simulator.cpp): the mjModel built from our Model with MuJoCo's model-editing API (mjSpec), its mjData, and
// the conversions of states, forces and accelerations between our conventions and MuJoCo's (mujoco_peer.hpp lists
// them). Only the adapter's own .cpp files include this header (and through it MuJoCo).
#pragma once

#include <mujoco/mujoco.h>

#include <vector>

#include "cmtm/multibody/joint_jet.hpp"
#include "cmtm/multibody/model.hpp"
#include "cmtm/multibody/state.hpp"
#include "simulator.hpp"

namespace cmtm::peer {

// MuJoCo's [w, x, y, z] of a rotation.
void toMujocoQuaternion(const Matrix3d& R, double* wxyz);

struct MujocoModel {
  const Model& model;
  mjModel* m = nullptr;
  mjData* d = nullptr;
  std::vector<int> qpos_adr, dof_adr;     // per our link (-1: no moving joint)
  std::vector<int> comparable;            // our velocity coordinates MuJoCo's derivatives describe, our order
  std::vector<Pose3d> static_parent;      // of a free joint's link: the world pose of its (welded) parent
  std::vector<int> sites;                 // MuJoCo site ids of the tracked frames
  VectorXd qfrc;                          // MuJoCo forces of toMujocoForces
  VectorXd gradient;                      // of timedAllTorqueCostGradient
  bool actuated_base = true;              // see SimulationGeometry
  std::vector<int> body_id;               // MuJoCo body of each link (simulation only)
  std::vector<JointMotion<double>> motion;  // per link, of the last converted state
  VectorXd tau;
  Eigen::MatrixXd DfDq, DfDv, DfDa, plus_q, plus_v, plus_a;  // MuJoCo's transposed nv x nv outputs
  std::vector<double> transition_A, transition_B;  // mjd_transitionFD's row-major outputs

  // Builds and compiles the mjSpec of `mdl` (with the simulation's shapes, or none: then without contacts or
  // constraints, so that mj_inverse is the plain inverse dynamics). Throws cmtm::Error with MuJoCo's message if it
  // refuses the model.
  MujocoModel(const Model& mdl, const SimulationGeometry* simulation);
  MujocoModel(const MujocoModel&) = delete;
  MujocoModel& operator=(const MujocoModel&) = delete;
  ~MujocoModel() {
    if (d) mj_deleteData(d);
    if (m) mj_deleteModel(m);
  }

  // World rotation of a free joint's link (its parent is the world or welded to it) at joint motion jm.
  Matrix3d freeBodyRotation(int i, const JointMotion<double>& jm) const {
    return static_parent[static_cast<size_t>(i)].R * model.link(i).offset.R * jm.T.R;
  }

  // Our state into d->qpos, qvel, qacc (mujoco_peer.hpp lists the conventions).
  void setState(const State& s);

  // Our torques as MuJoCo generalized forces at the joint maps of the last setState (the inverse of toOurTorques).
  void toMujocoForces(const VectorXd& tau, VectorXd& f) const;

  // MuJoCo's qacc (its dofs) as our ddq, at the joint maps of the last setState.
  void toOurAcceleration(const double* qacc, const State& s, VectorXd& ddq) const;

  // MuJoCo's generalized forces `f` (its dof order) as our torques.
  void toOurTorques(const double* f, VectorXd& out) const;
};

}  // namespace cmtm::peer
