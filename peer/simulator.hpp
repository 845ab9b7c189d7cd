// The interface of a simulator peer (MuJoCo today): our model with collision shapes, stepped under our torques
// with a PD on a planned state, read back in our coordinates. Free of any simulator's types; the registration point
// (peer/registration.hpp, makeSimulator) opens one.
#pragma once

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "cmtm/motion/geometry.hpp"
#include "cmtm/multibody/model.hpp"
#include "cmtm/multibody/state.hpp"

namespace cmtm::peer {

// What a simulation adds to the dynamics-only model: collision shapes on links (colliding with the world's shapes
// only, not with each other), static world shapes, a frame to track, and the integrator step (MuJoCo's RK4).
struct SimulationGeometry {
  std::vector<std::pair<int, Shape>> link_shapes;  // (link, shape in the link frame)
  std::vector<Shape> world_shapes;                 // obstacles, world frame
  std::vector<Frame> tracked;                      // frames whose world positions simFramePosition reports
  double timestep = 1e-3;                          // [s]
  double friction = 1.0;                           // sliding friction of every geom (a pair takes the larger)
  bool floor = false;                              // a floor plane at floor_height (z up), for the link shapes
  double floor_height = 0.0;
  bool actuated_base = true;  // false: a free root gets no force at all (a floating robot standing on its feet);
                              // the PD then scales by the diagonal of the mass matrix, joint by joint
};

// Contacts of one link's shapes after a step: their count, the total normal force [N] and its centre of pressure
// (world frame; the mean of the contact points weighted by their normal forces).
struct ContactSummary {
  int contacts = 0;
  double normal_force = 0.0;
  Vector3d center_of_pressure = Vector3d::Zero();
};

class Simulator {
 public:
  virtual ~Simulator() = default;
  // The simulator's name and version ("MuJoCo", "4.0.0").
  virtual std::string name() const = 0;
  virtual std::string version() const = 0;
  // Starts at our state's (q, dq), time 0.
  virtual void reset(const State& state) = 0;
  // One step under the feed-forward torques tau_ff (held over the step) plus a PD on
  // the error to the planned state `plan` in the simulator's tangent coordinates, scaled by the mass matrix:
  // qfrc = ff + M(q) (kp (plan (-) q) + kd (dq_plan - dq)), kp [1/s^2], kd [1/s] (0, 0: feed-forward only).
  // Spherical joints in coordinates: the ball torque n with J_r^T n = tau.
  // tau_ff are our torques at the state `at` (the step's midpoint), converted with its joint maps.
  virtual void step(const State& plan, const State& at, const VectorXd& tau_ff, double kp, double kd) = 0;
  virtual double time() const = 0;
  // The forces applied in the last step, in our coordinates (with the joint maps of the feed-forward's state).
  virtual const VectorXd& appliedTorques() const = 0;
  // |plan (-) q| (tangent coordinates) at the start of the last step.
  virtual double trackingError() const = 0;
  // Contacts after the last step, and the deepest penetration among them [m] (0 without contact).
  virtual int contacts() const = 0;
  virtual double penetration() const = 0;
  // The simulated configuration in our coordinates (nq). A rotation vector is defined up to turns of 2 pi along its
  // axis: the one closest to `near` (e.g. the plan; empty: |phi| <= pi) is returned, so that paths do not jump.
  virtual VectorXd configuration(const VectorXd& near = VectorXd()) const = 0;
  virtual ContactSummary contactsOf(int link) const = 0;
  // The simulated state in our coordinates: q as configuration(near), dq converted from the simulator's (ddq 0).
  virtual State state(const VectorXd& near = VectorXd()) const = 0;
  // World position of tracked frame k after the last step.
  virtual Vector3d framePosition(int k) const = 0;
};

}  // namespace cmtm::peer
