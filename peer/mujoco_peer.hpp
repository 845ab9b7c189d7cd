// MuJoCo (Todorov, Erez & Tassa, IROS 2012) as a peer library, behind a header free of MuJoCo types so that only
// mujoco_peer.cpp includes MuJoCo. The MuJoCo model is built with its model-editing API (mjSpec) from our Model,
// body by body: the same placements, axes and inertias, no geoms, no contacts, no springs, dampers or armature, so
// that mj_inverse is the plain inverse dynamics. Joints are mapped by name, and states and forces are converted:
//   - MuJoCo quaternions are [w, x, y, z] (ours [x, y, z, w]);
//   - a ball joint's velocity is the body-frame angular velocity (our tangent spherical joint's; a coordinate
//     spherical joint's is J_r(phi) dphi), its force the body torque n, and our torque is S^T [0; n];
//   - a free joint's qpos is the body's world pose, its qvel [world linear velocity of the body origin; body angular
//     velocity] = [R nu; omega] of our body twist, its qacc [R (nudot + omega x nu); omegadot], its force
//     [world force; body torque], and our torque is S^T [R^T F; n].
// mjd_inverseFD differentiates in MuJoCo's tangent coordinates, which equal ours for hinge, slide and tangent ball
// joints; a free joint's linear part is world-frame in MuJoCo and body-frame here, so its rows and columns (and those
// of coordinate spherical and free joints) are left out of the derivative comparison (comparableCoordinates).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "cmtm/derivatives/quantity.hpp"
#include "cmtm/motion/geometry.hpp"
#include "peer.hpp"

namespace cmtm::peer {

// MuJoCo's version string ("4.0.0").
std::string mujocoVersion();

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

class MujocoPeer : public Peer {
 public:
  // Throws cmtm::Error with MuJoCo's compiler message if it refuses the model (a free joint below the root, a
  // moving body without mass, an inertia that breaks the triangle inequality).
  explicit MujocoPeer(const Model& model, const SimulationGeometry* simulation = nullptr);
  ~MujocoPeer() override;
  MujocoPeer(const MujocoPeer&) = delete;
  MujocoPeer& operator=(const MujocoPeer&) = delete;

  // mj_inverse: the joint torques (nv) in our coordinates.
  const VectorXd& rnea(const State& state) override;
  // Our velocity coordinates that mjd_inverseFD's derivatives describe in our sense (all but free joints and
  // coordinate spherical joints), in our order.
  const std::vector<int>& comparableCoordinates() const override { return comparable_; }
  // inverseDerivativesFD with MuJoCo's usual step, 1e-6, forward.
  void torqueDerivatives(const State& state, Eigen::Ref<Eigen::MatrixXd> out) override;
  // mjd_inverseFD with step eps: [dtau/dq | dtau/ddq | dtau/dddq] restricted to comparableCoordinates (rows and
  // columns; c x 3c). Forward differences (MuJoCo's), or centred: the mean of MuJoCo's steps +eps and -eps.
  void inverseDerivativesFD(const State& state, double eps, bool centred, Eigen::Ref<Eigen::MatrixXd> out);

  // Timing helpers without conversions: prepare() sets MuJoCo's state once, then each call is MuJoCo's own work.
  void prepare(const State& state) override;
  double timedInverse();
  double timedInverseFD(double eps);
  // The route a MuJoCo user has to the gradient of 1/2 |tau|^2: mj_inverse, mjd_inverseFD (forward, step eps), then
  // [dtau/dq dtau/ddq dtau/dddq]^T tau (timed without conversions; the state set by prepare()).
  double timedAllTorqueCostGradient(double eps);
  // The same gradient in our order ([q | dq | ddq], 3 nv); every coordinate must be comparable.
  void allTorqueCostGradient(const State& state, double eps, VectorXd& gradient);

  // MuJoCo's forward dynamics (mj_forward with tau applied) at (q, dq): ddq in our coordinates. With tau = our RNEA at
  // a state, it returns that state's ddq: the check of the force conversion the simulation uses.
  VectorXd forwardAcceleration(const State& state, const VectorXd& tau);

  // --- Simulation (needs the SimulationGeometry; contacts between link and world shapes, RK4) ---
  // Starts at our state's (q, dq), time 0.
  void simReset(const State& state);
  // One step under the feed-forward torques tau_ff (held over the step) plus a PD on
  // the error to the planned state `plan` in MuJoCo's tangent coordinates, scaled by the mass matrix:
  // qfrc = ff + M(q) (kp (plan (-) q) + kd (dq_plan - dq)), kp [1/s^2], kd [1/s] (0, 0: feed-forward only).
  // Spherical joints in coordinates: the ball torque n with J_r^T n = tau.
  // tau_ff are our torques at the state `at` (the step's midpoint), converted with its joint maps.
  void simStep(const State& plan, const State& at, const VectorXd& tau_ff, double kp, double kd);
  double simTime() const;
  // The forces applied in the last step, in our coordinates (with the joint maps of the feed-forward's state).
  const VectorXd& simAppliedTorques() const { return applied_; }
  // |plan (-) q| (tangent coordinates) at the start of the last step.
  double simTrackingError() const { return tracking_error_; }
  // Contacts after the last step, and the deepest penetration among them [m] (0 without contact).
  int simContacts() const;
  double simPenetration() const;
  // The simulated configuration in our coordinates (nq). A rotation vector is defined up to turns of 2 pi along its
  // axis: the one closest to `near` (e.g. the plan; empty: |phi| <= pi) is returned, so that paths do not jump.
  VectorXd simConfiguration(const VectorXd& near = VectorXd()) const;
  ContactSummary simContactsOf(int link) const;
  // The simulated state in our coordinates: q as simConfiguration(near), dq converted from MuJoCo's qvel (ddq 0).
  State simState(const VectorXd& near = VectorXd()) const;
  // World position of tracked frame k after the last step.
  Vector3d simFramePosition(int k) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::vector<int> comparable_;
  VectorXd applied_;
  double tracking_error_ = 0.0;
};

// The registry's view of the peer: its name, version and loader (derivatives only, no simulation geometry).
PeerInfo mujocoPeerInfo();

// mjd_inverseFD for the torque and torque-row quantities, in our joint order and column layout (the `mujoco-fd`
// methods of eval: step eps, forward or centred). Throws cmtm::Error for other quantities and for models with
// coordinates outside MuJoCo's conventions (a free joint, rotation-vector spherical joints).
JacobianResult mujocoJacobian(const Model& model, const State& state, const Quantity& q, double eps, bool centred);

}  // namespace cmtm::peer
