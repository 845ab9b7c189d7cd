// Motion-optimization scenarios (JSON, docs/scenario-format.md): a robot, a spline horizon, a start configuration
// held at rest, end-effector via points and a target, torque limits, capsule radii for the links, obstacles
// (unions of spheres, capsules and boxes), penalty weights and optimizer settings. Loading validates every field
// and names the offending one ("spherical-arm.json: obstacles[2].shapes[0].radius: must be > 0").
#pragma once

#include <string>
#include <vector>


#include "cmtm/motion/geometry.hpp"
#include "cmtm/multibody/model.hpp"

namespace cmtm {

struct ViaPoint {
  double time = 0.0;
  Vector3d position = Vector3d::Zero();
  double tolerance = 0.01;  // the constraint is |p_ee(time) - position| <= tolerance
};

// A link's collision capsule: segment a-b in the link frame, radius.
struct LinkCapsule {
  int link = 0;
  Vector3d a = Vector3d::Zero(), b = Vector3d::Zero();
  double radius = 0.0;
};

// Weights of the penalty terms (motion_problem.hpp gives their formulas) and the safety margins that make a
// converged penalty solution meet the hard constraints.
struct PenaltySettings {
  double effort = 1e-3;          // torque effort, per second
  double smoothness = 1e-6;      // second differences of the control points
  double torque_limit = 10.0;
  double clearance = 1e3;
  double via = 1e3;
  double torque_margin = 0.05;   // penalize |tau| above (1 - margin) * limit
  double clearance_margin = 0.01;  // m: penalize distances below clearance + margin
  double via_margin = 0.5;       // penalize via errors above (1 - margin) * tolerance
};

struct OptimizerSettings {
  int max_iterations = 3000;        // L-BFGS iterations over all penalty rounds
  int iterations_per_round = 500;   // at most this many in one round
  int penalty_rounds = 6;     // rounds of "solve, then multiply the weights of violated constraints"
  double penalty_growth = 10.0;
  // Round 1 without the torque-limit penalty: first a collision-free motion through the via points, which the
  // later rounds bend under the torque limits (starting with the limits on tends to stall behind an obstacle).
  bool geometry_first = true;
  double function_tolerance = 1e-9;
  double gradient_tolerance = 1e-10;
};

struct Scenario {
  std::string name, description, source;
  Model model;
  std::string model_spec;
  Frame end_effector;
  double horizon = 2.0, sample_period = 0.005;
  int control_points = 24;
  VectorXd start;  // configuration at t = 0 (at rest)
  std::vector<ViaPoint> via_points;
  ViaPoint target;  // at t = horizon, where the motion ends at rest
  VectorXd torque_limit;  // per velocity coordinate; +inf = unlimited
  std::vector<LinkCapsule> capsules;
  std::vector<Obstacle> obstacles;
  double clearance = 0.0;  // hard constraint: every link-obstacle distance >= clearance
  // Initial guess: "ik" (default; keyframes from position IK at each via point and the target, interpolated
  // linearly; it ignores obstacles and limits), "rest" (hold the start) or explicit keyframes {time, q}.
  enum class InitialGuess { Ik, Rest, Keyframes } initial_guess_kind = InitialGuess::Ik;
  std::vector<std::pair<double, VectorXd>> initial_guess;
  PenaltySettings penalty;
  OptimizerSettings optimizer;

  // The via points, then the target: the end-effector position constraints in time order of the file.
  size_t numWaypoints() const { return via_points.size() + 1; }
  const ViaPoint& waypoint(size_t i) const { return i < via_points.size() ? via_points[i] : target; }
  std::string waypointName(size_t i) const { return i < via_points.size() ? "via" + std::to_string(i + 1) : "target"; }
};

// A scenario from its JSON text; `source` names it in errors, relative model paths resolve against base_directory.
Scenario scenarioFromText(const std::string& json_text, const std::string& source, const std::string& base_directory);
Scenario loadScenario(const std::string& file);

// A model name resolved against the scenario's directory unless it is a generator name (shared with the
// identification scenario).
Model loadScenarioModel(const std::string& spec, const std::string& base_directory);
// One capsule of radius r per parent-child segment of every link (from its origin to the child joint's origin), and
// per frame of a leaf link; segments shorter than 1e-9 m are skipped.
std::vector<LinkCapsule> capsulesFromModel(const Model& model, double r);

// Resolved geometry (obstacles, link capsules) and constraints as JSON text, for outputs and plots.
std::string scenarioGeometryJson(const Scenario& scenario);

}  // namespace cmtm
