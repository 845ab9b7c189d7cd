// Our Model as a Pinocchio model, shared by the adapters that include Pinocchio (pinocchio_peer.cpp and
// casadi_peer.cpp, which casts it to casadi::SX). Includes Pinocchio: only those translation units include this.
//
// Built joint by joint, depth first (Pinocchio's derivative algorithms need every subtree's velocities contiguous),
// with the same placements, axes and inertias, fixed links appended as bodies of their parent joint, and our joint
// names, so that results are mapped back by name. Only models whose spherical and free joints use the tangent
// parameterization can be expressed (Pinocchio's quaternion joints).
#pragma once

#include <utility>
#include <vector>

#include <pinocchio/multibody.hpp>

#include "cmtm/multibody/model.hpp"
#include "cmtm/multibody/state.hpp"
#include "pinocchio_peer.hpp"  // pinocchioModelRefusal

namespace cmtm::peer {

struct PinocchioModelOf {
  pinocchio::Model model;
  std::vector<int> v_of_ours;  // for each of our velocity indices, Pinocchio's
  // Per moving joint: (our q index, Pinocchio's q index, nq): the configuration blocks copied over.
  struct QBlock {
    int ours, theirs, nq;
  };
  std::vector<QBlock> q_blocks;

  // Our state in Pinocchio's order (q, v, a of sizes model.nq, model.nv, model.nv).
  void toPinocchio(const State& s, Eigen::VectorXd& q, Eigen::VectorXd& v, Eigen::VectorXd& a) const;
};

// The Pinocchio model of `model`; cmtm::Error "<who>: joint 'J' uses rotation-vector coordinates; use :tangent" for a
// spherical or free joint in rotation-vector coordinates.
PinocchioModelOf buildPinocchioModel(const Model& model, const char* who);

}  // namespace cmtm::peer
