// An excitation-trajectory scenario for humanoid inertial-parameter identification (paper §6.4;
// docs/scenario-format.md, "Identification scenarios"): a floating-base robot standing on one foot moves so that
// the base-link regressor stacked over the samples is as well conditioned as possible, while the stance foot stays
// flat and fixed, the ZMP stays in a box around the stance-foot centre, the contact force stays in a linearized
// friction cone and the swing foot above the floor, within joint position and velocity limits. The motion starts
// and ends at rest in the standing posture; optionally within joint torque limits under the contact and without
// self-collisions between two groups of links (the legs).
#pragma once

#include <string>
#include <vector>


#include "cmtm/identification/base_parameters.hpp"
#include "cmtm/motion/scenario.hpp"

namespace cmtm {

// Weights of the cost and the squared-hinge penalties (each 1/2 w sum over samples of the violation squared).
struct IdentificationWeights {
  double condition = 1.0;     // on log(kappa) of the stacked reduced regressor
  double smoothness = 1e-6;   // spline smoothness (as in §6.3)
  double foot = 1e4;          // stance-foot pose: (|p - p*| - a)^2 + (||R - R*||_F - b)^2 beyond the tolerances
  double clearance = 1e4;     // swing sole height above the floor plus the clearance
  double zmp = 1e4;           // ZMP outside its box [m]
  double friction = 1e-2;     // |F_x| - mu F_z, |F_y| - mu F_z, F_min - F_z [N]
  double joint_limit = 1e3;   // position outside [lo, hi] [rad or m]
  double velocity_limit = 1e2;  // |dq| above the limit
  double torque_limit = 1e-2;   // |tau_c| above (1 - torque_margin) times its limit [N m or N]
  double self_collision = 1e4;  // capsule pair distance below clearance + collision_margin [m]
  // Safety margins on the hinges, so that a penalty solution meets the hard constraints: the ZMP box is shrunk by
  // zmp_margin (m), the friction coefficient scaled by (1 - friction_margin), the clearance raised by clearance_margin.
  // The stance-foot hinges start at (1 - foot_margin) times the tolerances: a = (1 - m) tol_p, b = sqrt(2) (1 - m) tol_R
  // (||R - R*||_F = 2 sqrt(2) sin(theta / 2), about sqrt(2) theta).
  double zmp_margin = 0.002, friction_margin = 0.05, clearance_margin = 0.005, foot_margin = 0.3;
  double torque_margin = 0.05, collision_margin = 0.005;
  // Position limits: the hinges start limit_margin inside [lo, hi]; velocity: at (1 - velocity_margin) of the limit.
  double limit_margin = 0.005, velocity_margin = 0.05;
};

struct IdentificationScenario {
  std::string name, description, source, model_spec;
  Model model;                  // floating base, coordinate parameterization (splined rotation vectors)
  Frame stance, swing;          // sole frames of the two feet
  VectorXd posture;             // the standing posture (nq): start and end at rest
  Pose3d stance_pose;           // world pose of the stance sole in the posture (what the foot must keep)
  double floor_height = 0.0;    // world z of the floor: the stance sole's height in the posture
  double horizon = 10.0, sample_period = 0.025;
  int control_points = 24;
  double zmp_front = 0.04, zmp_back = 0.04, zmp_lateral = 0.01;  // box around the stance sole centre [m]
  double friction = 0.5, min_normal_force = 50.0;                  // mu; F_z >= min [N]
  double swing_clearance = 0.02;                                   // swing sole at least this above the floor [m]
  double foot_position_tolerance = 1e-3, foot_rotation_tolerance = 1e-3;  // the stance sole's "fixed" [m], [rad]
  VectorXd q_min, q_max, dq_max;  // per coordinate (nv); infinite on the floating base
  // Joint torques with the stance foot in contact (docs/theory.md §10, "Joint torques under the contact"): |tau_c,i| <= tau_max[i] for 1-DOF joints
  // (infinite: unlimited; always infinite on the floating base and on multi-DOF joints).
  VectorXd tau_max;
  // Self-collision: capsules of the links of two groups (capsulesFromModel), every capsule of one group against
  // every capsule of the other at least `collision_clearance` apart.
  std::vector<LinkCapsule> collision_capsules;
  std::vector<std::pair<int, int>> collision_pairs;  // indices into collision_capsules
  double collision_clearance = 0.0;                  // [m]
  // "regressor": "base" (the base-link regressor, rows Y_B: needs only the contact wrench) or "whole_body" ([Y_B;
  // Y_tau]: the joint torques are measured too, docs/theory.md §10).
  bool whole_body = false;
  int base_states = 60;           // random states of the base-parameter reduction
  std::uint64_t base_seed = 1;
  double guess_amplitude = 0.1;   // initial guess: the posture plus smooth random joint offsets of this size
  std::uint64_t guess_seed = 1;
  IdentificationWeights weights;
  OptimizerSettings optimizer;
  BaseParameters base;            // computed when the scenario is read
  int numSamples() const;
};

// A scenario from its JSON text; `source` names it in errors, relative model paths resolve against base_directory.
IdentificationScenario identificationScenarioFromText(const std::string& json_text, const std::string& source,
                                                      const std::string& base_directory);
IdentificationScenario loadIdentificationScenario(const std::string& file);

}  // namespace cmtm
