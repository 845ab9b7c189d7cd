// Scalar costs of link motion, forces, torques and the ZMP at one state, and their partial derivatives
// ("seeds") with respect to those quantities, which the decomposed gradient computation (dgc.hpp) turns into
// the gradient w.r.t. (q, dq, ddq). A cost is a weighted sum of terms, written as a comma-separated list:
//   torque                      1/2 sum_j tau_j^2
//   torque:JOINT                1/2 tau_j^2 of one joint (Fig. 4 of the paper)
//   joint-force:JOINT           1/2 |fJ|^2 (body frame)
//   position:FRAME:x,y,z        1/2 |p - p*|^2 (world position of the frame origin)
//   orientation:FRAME:r,p,y     1/2 ||R - R*||_F^2, R* from roll-pitch-yaw
//   velocity:FRAME:v1,..,v6     1/2 |v - v*|^2 (body twist [nu; omega])
//   acceleration:FRAME:a1,..,a6 1/2 |a - a*|^2 (body acceleration)
//   zmp:px,py[,h]               1/2 |p_zmp - p*|^2 on the plane z = h (default 0)
// each optionally followed by *W (weight, default 1), e.g. "torque*0.01,zmp:0,0.05*10".
// Costs of forward dynamics, functions of (q, dq, tau) rather than of a state, are a family of their own
// (parseAccelerationCost): acceleration-fd and acceleration-fd:JOINT.
#pragma once

#include <optional>
#include <type_traits>
#include <string>
#include <vector>

#include "cmtm/derivatives/cmtm_derivatives.hpp"
#include "cmtm/multibody/model.hpp"

namespace cmtm {

enum class CostKind { Torque, TorqueJoint, JointForce, Position, Orientation, Velocity, Acceleration, Zmp };

struct CostTerm {
  CostKind kind = CostKind::Torque;
  std::string text;
  double weight = 1.0;
  int link = -1;       // TorqueJoint, JointForce
  Frame frame;         // Position .. Acceleration
  Vector3d target3 = Vector3d::Zero();
  Matrix3d target_rotation = Matrix3d::Identity();
  Vector6d target6 = Vector6d::Zero();
  Eigen::Vector2d zmp_target = Eigen::Vector2d::Zero();
  double zmp_height = 0.0;
};

struct Cost {
  std::string text;
  std::vector<CostTerm> terms;
  // Model::structureFingerprint of the model it was parsed on (0: built by hand, not checked). Its terms hold link
  // indices of that model: every evaluation checks it (checkCostModel).
  std::uint64_t model_fingerprint = 0;
  std::string model_name;
};

// Parses a cost against `model`; the result is bound to it (model_fingerprint).
Cost parseCost(const Model& model, const std::string& text);
// cmtm::Error when `cost` was parsed on a model of another structure (it would index links that are not there).
void checkCostModel(const Model& model, const Cost& cost);

// A cost of the accelerations ddq = FD(q, dq, tau) under given torques, h = 1/2 sum_k w_k ddq_k^2, written like the
// costs above with the terms
//   acceleration-fd             1/2 |ddq|^2 (every velocity coordinate)
//   acceleration-fd:JOINT       1/2 |ddq_j|^2 of one joint's coordinates
// each optionally *W; the weights of the terms add up per coordinate. Returns the weights w (nv), or nullopt when no
// term is an acceleration-fd term; throws cmtm::Error naming the term when the text mixes the two families (their
// gradients are w.r.t. (q, dq, tau) and (q, dq, ddq)), names an unknown or fixed joint or has a bad weight.
std::optional<VectorXd> parseAccelerationCost(const Model& model, const std::string& text);

// The acceleration costs `validate` checks on `model`: all coordinates, one middle joint, a weighted mix.
std::vector<std::string> validationAccelerationCosts(const Model& model);

// One cost of every family on `model` (its last link and frame, a middle joint, the ZMP) and a mixed one;
// used by `validate` and the tests.
std::vector<std::string> validationCosts(const Model& model);

// Partial derivatives of h w.r.t. the quantities of docs/theory.md §6, per link (body frames) plus the world wrench.
struct CostSeeds {
  explicit CostSeeds(const Model& model);
  std::uint64_t model_fingerprint;  // the structureFingerprint() of the model it was made for (checked on use)
  void clear();
  std::vector<Vector6d> g_x, g_v, g_a;  // link pose variation, velocity, acceleration
  std::vector<Vector6d> g_f;            // inertial force
  std::vector<Vector6d> g_J;            // joint constraint force
  VectorXd g_tau;                       // joint torques (kept apart: DGC maps them to g_J = S g_tau)
  Vector6d g_w = Vector6d::Zero();      // world external wrench
  bool any_joint_force = false, any_wrench = false;  // g_J / g_w set (g_tau is tested separately)
};

// Link-pose seed of a partial g (world frame) w.r.t. the world position of a point fixed at `point` in the frame
// of a link with world rotation R: the point p + R a moves by R (dnu + dtheta x a) under the body pose variation,
// so the seed is [R^T g; a x R^T g].
// On any scalar S (the rotation's; g is converted to it).
template <class S = double>
Vec6<S> pointPositionSeed(const Mat3<S>& R, const Vector3d& point, const std::common_type_t<Vec3<S>>& g) {
  const Vec3<S> f = R.transpose() * g;
  return stack<S>(f, point.cast<S>().cross(f));
}

// Value of the cost after computeCmtmDynamics, and its seeds (accumulated into `seeds`, which is cleared first).
double evaluateCost(const Model& model, const CmtmData& data, const Cost& cost, CostSeeds& seeds);

}  // namespace cmtm
