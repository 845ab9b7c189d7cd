// One model at one state with every buffer the registry's methods need, built before timing so that a timed unit
// only evaluates, and a session of each peer of the registry that accepts the model.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "cmtm/derivatives/cmtm_derivatives.hpp"
#include "cmtm/derivatives/forward_dynamics_derivatives.hpp"
#include "cmtm/derivatives/quantity.hpp"
#include "cmtm/derivatives/step_derivatives.hpp"
#include "cmtm/derivatives/suleiman.hpp"
#include "cmtm/dynamics/inverse_dynamics.hpp"
#include "cmtm/gradient/cost.hpp"
#include "cmtm/gradient/dgc.hpp"
#include "cmtm/gradient/hessian.hpp"
#include "cmtm/gradient/jacobian_route.hpp"
#include "method_registry.hpp"

namespace cmtm::methods {

struct BenchCase {
  // Throws cmtm::Error when the model has no moving joint (no row, no cost to measure).
  BenchCase(Model model, std::uint64_t state_seed, const MethodRegistry& registry);

  Model model;
  State state;  // randomState(model, state_seed)
  // The row of Fig. 3 and the cost of Fig. 4 are those of one scalar torque: figureLink's.
  int first = -1;
  Quantity row_quantity;  // torque-row:<first joint>
  Cost cost_one;          // torque:<first joint>, Fig. 4
  Cost cost_all;          // torque, Fig. 5
  // Our buffers, filled by the timed units.
  RneaData<double> rnea;
  CmtmData cmtm;
  DgcData dgc;
  JacobianRouteData route;
  std::unique_ptr<SuleimanData> suleiman;  // null: the model has spherical or free joints
  Eigen::MatrixXd row, full;               // nv_first x 3nv, nv x 3nv
  VectorXd grad;                           // 3 nv, the references' gradients
  // Fig. 6, forward dynamics at the operating point tau = RNEA(state), so that FD(q, dq, tau) = state.ddq.
  VectorXd tau;
  std::string forward_refusal;  // why Fig. 6 cannot run here ("" when it can): a singular mass matrix
  Quantity fd_row_quantity;  // forward-dynamics-row:<first joint>
  Eigen::MatrixXd fd_row;  // nv_first x 3nv: the first joint's row of d ddq/d(q, dq, tau)
  // Sized on first use (forwardData()): its O(nv^2) buffers only in runs that time Fig. 6.
  std::unique_ptr<ForwardDynamicsDerivativesData> forward;
  ForwardDynamicsDerivativesData& forwardData();
  // Fig. 7, one semi-implicit Euler step of kSimulationStep from the state under tau (docs/theory.md §14).
  static constexpr double kSimulationStep = 0.002;  // MuJoCo's default timestep
  Eigen::MatrixXd step_jacobian;                    // 2 nv x 3 nv: [A | B] of the references
  std::unique_ptr<StepDerivativesData> step;        // sized on first use (stepData()), like `forward`
  StepDerivativesData& stepData();
  std::unique_ptr<RungeKutta4DerivativesData> rk4;  // the same step by RK4, sized on first use (rk4Data())
  RungeKutta4DerivativesData& rk4Data();
  // Fig. 8, second order at the state (docs/theory.md §15): lambda (nv) and the product's direction (3 nv), uniform
  // in [-1, 1] from a fixed seed, and the contracted Hessian of lambda^T tau (3 nv x 3 nv); sized on first use.
  struct SecondOrder {
    explicit SecondOrder(const Model& model);
    HessianData data;
    VectorXd lambda, direction;
    Eigen::MatrixXd hessian;
  };
  std::unique_ptr<SecondOrder> second_order;
  SecondOrder& secondOrder();
  // One session per peer of the registry, in its order, opened on the first method that needs it (a peer that
  // generates code compiles on opening) and prepared at `state`; null with the peer's reason.
  mutable std::vector<std::unique_ptr<peer::Peer>> peers;
  mutable std::vector<std::string> peer_refusals;
  mutable std::vector<bool> peer_opened;

  // The session of the method's peer (nullptr for our own methods); cmtm::Error if the peer refused the model.
  peer::Peer* peerFor(const BenchMethod& method, const MethodRegistry& registry) const;
  // Why `method` cannot run on this case, "" when it can: its peer refused the model, or its own refusal.
  std::string refusal(const BenchMethod& method, const MethodRegistry& registry) const;
};

// The refusal of every Fig. 6 method: the bench case's forward_refusal.
std::string forwardDynamicsRefusal(const BenchCase& b, peer::Peer*);

// The link of the figures' scalar torque: the first 1-DOF joint's (the base joint of an arm, a hip or wheel joint of
// a floating robot), the first moving joint's if there is none; -1 for a model without moving joints.
int figureLink(const Model& model);

// Rows and columns of `full` (nv x 3 nv) on the coordinates `c` (c x 3c): a peer's comparable block.
Eigen::MatrixXd comparableBlock(const std::vector<int>& c, const Eigen::MatrixXd& full);

}  // namespace cmtm::methods
