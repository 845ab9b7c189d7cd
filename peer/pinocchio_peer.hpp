// Pinocchio (Carpentier & Mansard, RSS 2018) as a peer library, behind a header free of Pinocchio types so that
// only pinocchio_peer.cpp includes Pinocchio (it is slow to compile). The Pinocchio model is built from our Model
// joint by joint (same placements, axes, inertias; fixed links appended as bodies), with our joint names; results
// are mapped back by joint name. Only models whose spherical and free joints use the tangent parameterization
// can be expressed (Pinocchio's quaternion joints).
#pragma once

#include <memory>

#include "cmtm/derivatives/quantity.hpp"
#include "cmtm/gradient/hessian.hpp"
#include "peer.hpp"

namespace cmtm::peer {

class PinocchioPeer : public Peer {
 public:
  explicit PinocchioPeer(const Model& model);  // throws cmtm::Error for coordinate spherical/free joints
  ~PinocchioPeer() override;
  PinocchioPeer(const PinocchioPeer&) = delete;
  PinocchioPeer& operator=(const PinocchioPeer&) = delete;

  // Every coordinate: Pinocchio's tangent conventions are ours.
  const std::vector<int>& comparableCoordinates() const override { return all_coordinates_; }
  // Pinocchio's rnea, in our joint order.
  const VectorXd& rnea(const State& state) override;
  // computeRNEADerivatives: [dtau/dq | dtau/ddq | dtau/dddq] (nv x 3nv) in our joint order and column layout.
  void torqueDerivatives(const State& state, Eigen::Ref<Eigen::MatrixXd> out) override;
  // Body velocity and acceleration Jacobians of a moving link (Pinocchio's LOCAL frame of the joint carrying it,
  // which is our link frame): rows [dv (6); da (6)], columns [q | dq | ddq] (12 x 3nv), our order.
  void linkMotionDerivatives(const State& state, const std::string& joint_name, Eigen::Ref<Eigen::MatrixXd> out);
  // Timing helpers without any conversion (state already in Pinocchio's order, set by prepare()).
  void prepare(const State& state) override;
  double timedRnea();
  double timedRneaDerivatives();
  // Pinocchio's route to the gradient of 1/2 |tau|^2: computeRNEADerivatives, then [dtau/dq dtau/dv M]^T tau.
  double timedAllTorqueCostGradient();
  // The same gradient mapped to our order ([q | dq | ddq], 3 nv).
  void allTorqueCostGradient(const State& state, VectorXd& gradient);

  // ComputeRNEASecondOrderDerivatives at the state, contracted with lambda (our order) into the Hessian of
  // lambda^T tau in our layout (3 nv x 3 nv, [q | dq | ddq]): from d2tau/dq2, d2tau/dv2, d(dtau/dq)/dv and dM/dq
  // (Pinocchio's four tensors; the ddq-ddq and ddq-dq blocks are zero). The q blocks are Pinocchio's, which
  // differentiates dtau/dq in its local frame at each configuration: they equal the fixed chart's only for
  // coordinate joints (docs/theory.md §15). Not symmetrized.
  void contractedTorqueHessian(const State& state, const VectorXd& lambda, Eigen::Ref<Eigen::MatrixXd> out);
  // The four tensors themselves in our order and layout (gradient/hessian.hpp's TorqueTensors), Pinocchio's
  // local-frame convention.
  void torqueSecondDerivatives(const State& state, TorqueTensors& out);
  // The four tensors alone, after prepare() (the timed unit of the second-order comparison).
  double timedRneaSecondOrder();

  // Forward dynamics: Pinocchio's aba at (q, dq, tau), ddq in our order.
  const VectorXd& forwardDynamics(const VectorXd& q, const VectorXd& dq, const VectorXd& tau);
  // computeABADerivatives: [d ddq/dq | d ddq/d(dq) | M^-1] (nv x 3nv) in our order and column layout; ddq as well.
  void forwardDynamicsDerivatives(const VectorXd& q, const VectorXd& dq, const VectorXd& tau,
                                  Eigen::Ref<Eigen::MatrixXd> out);
  // Timing helpers at the input of prepareForward (converted once), or after prepare(state) at the state's torques
  // (Pinocchio's rnea there), so that forward dynamics returns the state's ddq.
  void prepareForward(const VectorXd& q, const VectorXd& dq, const VectorXd& tau);
  double timedAba();
  double timedAbaDerivatives();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::vector<int> all_coordinates_;
};

// Why a Pinocchio model of `model` cannot be built ("" when it can): a spherical or free joint in rotation-vector
// coordinates (Pinocchio's are quaternions with a tangent velocity).
std::string pinocchioModelRefusal(const Model& model);

// The registry's view of the peer: its name, version and loader.
PeerInfo pinocchioPeerInfo();

// Pinocchio's computeRNEADerivatives for the torque and torque-row quantities, in our joint order and column
// layout (the `pinocchio` method of eval and validate). Throws cmtm::Error for other quantities.
JacobianResult pinocchioJacobian(const Model& model, const State& state, const Quantity& q);

}  // namespace cmtm::peer
