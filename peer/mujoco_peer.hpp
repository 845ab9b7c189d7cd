// MuJoCo (Todorov, Erez & Tassa, IROS 2012) as a derivative peer, behind a header free of MuJoCo types so that only
// the adapter's own .cpp files include MuJoCo (the simulator is mujoco_simulator.hpp). The MuJoCo model is built
// with its model-editing API (mjSpec) from our Model (mujoco_model.hpp), body by body: the same placements, axes and
// inertias, no geoms, no contacts, no springs, dampers or armature, so that mj_inverse is the plain inverse dynamics. Joints are mapped by name, and states and forces are converted:
//   - MuJoCo quaternions are [w, x, y, z] (ours [x, y, z, w]);
//   - a ball joint's velocity is the body-frame angular velocity (our tangent spherical joint's; a coordinate
//     spherical joint's is J_r(phi) dphi), its force the body torque n, and our torque is S^T [0; n];
//   - a free joint's qpos is the body's world pose, its qvel [world linear velocity of the body origin; body angular
//     velocity] = [R nu; omega] of our body twist, its qacc [R (nudot + omega x nu); omegadot], its force
//     [world force; body torque], and our torque is S^T [R^T F; n].
// mjd_inverseFD and mjd_transitionFD differentiate in MuJoCo's tangent coordinates, which equal ours for hinge, slide
// and tangent ball joints; a tangent free joint's linear part is world-frame in MuJoCo and body-frame here, and the
// adapter maps its rows and columns by the chain rule (mujoco_peer.cpp). Rotation-vector spherical and free joints
// have no MuJoCo counterpart: their rows and columns are left out (comparableCoordinates).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "cmtm/derivatives/quantity.hpp"
#include "cmtm/dynamics/simulation_step.hpp"
#include "peer.hpp"

namespace cmtm::peer {

// MuJoCo's version string ("4.0.0").
std::string mujocoVersion();

struct MujocoModel;  // the compiled mjModel, its data and the conventions' maps (mujoco_model.hpp)

class MujocoPeer : public Peer {
 public:
  // Throws cmtm::Error with MuJoCo's compiler message if it refuses the model (a free joint below the root, a
  // moving body without mass, an inertia that breaks the triangle inequality).
  explicit MujocoPeer(const Model& model);
  ~MujocoPeer() override;
  MujocoPeer(const MujocoPeer&) = delete;
  MujocoPeer& operator=(const MujocoPeer&) = delete;

  // mj_inverse: the joint torques (nv) in our coordinates.
  const VectorXd& rnea(const State& state) override;
  // Our velocity coordinates that mjd_inverseFD's derivatives describe in our sense (all but rotation-vector
  // spherical and free joints), in our order.
  const std::vector<int>& comparableCoordinates() const override;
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

  // One step of MuJoCo's semi-implicit Euler integrator, or of its RK4 (mj_step, timestep h, the torques as the
  // motors' controls) from (q, v): (q', v') in our coordinates. Hinges, slides, tangent ball and free joints:
  // cmtm::Error naming a rotation-vector joint otherwise.
  void step(const VectorXd& q, const VectorXd& v, const VectorXd& tau, double h, VectorXd& q_next, VectorXd& v_next,
            Integrator integrator = Integrator::SemiImplicitEuler);
  // mjd_transitionFD of that step with step eps, forward or centred (flg_centered): A = d(q', v')/d(q, v)
  // (2 nv x 2 nv) and B = d(q', v')/dtau (2 nv x nv) in our order, the layout of StepDerivativesData.
  void transitionFD(const VectorXd& q, const VectorXd& v, const VectorXd& tau, double h, double eps, bool centred,
                    Eigen::Ref<Eigen::MatrixXd> A, Eigen::Ref<Eigen::MatrixXd> B);
  // Timing without conversions: prepareTransition sets the state (its ddq as MuJoCo's qacc, which a step does not
  // read), the controls and the step once; each timedTransitionFD call is one mjd_transitionFD.
  void prepareTransition(const State& state, const VectorXd& tau, double h);
  double timedTransitionFD(double eps, bool centred);

  // MuJoCo's forward dynamics (mj_forward with tau applied) at (q, dq): ddq in our coordinates. With tau = our RNEA at
  // a state, it returns that state's ddq: the check of the force conversion the simulation uses.
  VectorXd forwardAcceleration(const State& state, const VectorXd& tau);

 private:
  std::unique_ptr<MujocoModel> impl_;
};

// The registry's view of the peer: its name, version and loader (derivatives only, no simulation geometry).
PeerInfo mujocoPeerInfo();

// mjd_inverseFD for the torque and torque-row quantities, in our joint order and column layout (the `mujoco-fd`
// methods of eval: step eps, forward or centred). Throws cmtm::Error for other quantities and for models with
// coordinates outside MuJoCo's conventions (rotation-vector spherical or free joints).
JacobianResult mujocoJacobian(const Model& model, const State& state, const Quantity& q, double eps, bool centred);

}  // namespace cmtm::peer
