// Derivatives of one semi-implicit Euler step (dynamics/simulation_step.hpp) and of a cost over a rollout of K
// steps (docs/theory.md §14). With F = FD(q, v, tau) and the per-joint maps of the step's kinematic half
// (eulerStepMaps: delta q' = Pq delta q + Qv dv + Qa d(ddq), dv' = Vv dv + Va d(ddq)):
//   dv'/dq = Va F_q,        dv'/dv = Vv + Va F_v,        dv'/dtau = Va F_tau,
//   dq'/dq = Pq + Qa F_q,   dq'/dv = Qv + Qa F_v,        dq'/dtau = Qa F_tau,
// every q column and row in the delta convention (tangent joints: right-multiplicative). The rollout's gradient is
// the discrete adjoint: one backward sweep of vector-Jacobian products, each one ABA, one light CMTM pass and one DGC
// pass (forwardDynamicsVectorJacobian), O(N) per step and no Jacobian. The RK4 step's A, B (forward mode through its
// stages) and its transposed products (reverse mode, for the rollout) follow below.
#pragma once

#include <functional>
#include <memory>

#include "cmtm/derivatives/forward_dynamics_derivatives.hpp"
#include "cmtm/dynamics/simulation_step.hpp"

namespace cmtm {

// The buffers of the step derivatives, sized once for a model.
struct StepDerivativesData {
  explicit StepDerivativesData(const Model& model);

  ForwardDynamicsDerivativesData forward;  // FD(q, v, tau) and its Jacobian [F_q | F_v | F_tau]
  EulerStepMaps maps;                      // Pq, Qv, Qa, Vv, Va at (v, ddq, h)
  VectorXd q_next, v_next;                 // q' and v'
  // A = d(q', v')/d(q, v) (2 nv x 2 nv) and B = d(q', v')/dtau (2 nv x nv): rows [delta q' | v'], columns of A
  // [delta q | v], the layout of MuJoCo's mjd_transitionFD (without actuator activations).
  Eigen::MatrixXd A, B;
  std::uint64_t model_fingerprint = 0;
};

// The step and its Jacobians A, B at (q, v, tau) with step h (validated like semiImplicitEulerStep). Fills every
// member of `data`. O(N^2) plus the solves of the forward-dynamics Jacobian; the composition is O(nv^2) (the maps
// are block diagonal).
void computeStepDerivatives(const Model& model, const VectorXd& q, const VectorXd& v, const VectorXd& tau, double h,
                            StepDerivativesData& data);

// The buffers of the RK4 step's derivatives (dynamics/simulation_step.hpp), sized once for a model.
struct RungeKutta4DerivativesData {
  explicit RungeKutta4DerivativesData(const Model& model);

  ForwardDynamicsDerivativesData forward;  // FD and [F_q | F_v | F_tau] at the stage being differentiated
  RungeKutta4Stages stages;                // the step's four stages
  // Per stage i, the derivatives with respect to x = [delta q | v | tau] (nv x 3 nv each): of delta q_i (the delta
  // convention at q_i), v_i, the rates U_i and their rates udot_i.
  std::array<Eigen::MatrixXd, 4> dq, dv, du, dudot;
  Eigen::MatrixXd d_increment, d_acceleration;  // scratch: d(s)/dx and d(ddq_i)/dx
  VectorXd q_next, v_next;                      // q' and v'
  Eigen::MatrixXd A, B;                         // as in StepDerivativesData, of the RK4 step
  std::uint64_t model_fingerprint = 0;
};

// The RK4 step and its Jacobians A, B at (q, v, tau) with step h: forward-mode through the four stages, each one
// forward-dynamics Jacobian (computeForwardDynamicsDerivatives) and the linear maps of the rates and of
// advanceConfiguration (docs/theory.md §14):
//   stage i: d(delta q_i) = G_q d(delta q) + G_s h a_i dU_{i-1},  dU_i = dU_0 + h a_i dudot_{i-1},
//            dv_i = Phi^-1_q d(delta q_i) + Phi^-1_U dU_i,  d(ddq_i) = F^i [d(delta q_i); dv_i; dtau],
//            dudot_i = Psi_q d(delta q_i) + Psi_v dv_i + Psi_a d(ddq_i),
// and the step the same with the weights b. Four times the forward-dynamics Jacobian plus O(nv^3) products. Fills
// every member of `data`. (MuJoCo's mjd_transitionFD refuses RK4: it differentiates its Euler and implicit steps.)
void computeRungeKutta4Derivatives(const Model& model, const VectorXd& q, const VectorXd& v, const VectorXd& tau,
                                   double h, RungeKutta4DerivativesData& data);

// The transposed products of one RK4 step's Jacobians with the co-vectors (gq', gv') of (delta q', v'), without
// forming A or B: [out_q; out_v] = A^T [gq'; gv'] and out_tau = B^T [gq'; gv']. Reverse mode through the stages of
// computeRungeKutta4Derivatives (the transposes of the same per-joint maps) with one forward-dynamics
// vector-Jacobian product per stage (forwardDynamicsVectorJacobian): the step again (four ABA) and four products,
// O(N). `stages` and `forward` are scratch; the step's stages are recomputed from (q, v, tau).
struct RungeKutta4AdjointData {
  explicit RungeKutta4AdjointData(const Model& model);
  ForwardDynamicsDerivativesData forward;
  RungeKutta4Stages stages;
  std::array<VectorXd, 4> lambda_u, lambda_udot;      // adjoints of U_i and udot_i
  VectorXd lambda_qi, lambda_vi, lambda_a, product;  // scratch of one stage
  VectorXd increment, lambda_increment, lambda_u_next;  // s, its co-vector, the co-vector of U'
  VectorXd q_next, v_next;
};
void rungeKutta4VectorJacobian(const Model& model, const VectorXd& q, const VectorXd& v, const VectorXd& tau, double h,
                               const Eigen::Ref<const VectorXd>& gq, const Eigen::Ref<const VectorXd>& gv,
                               RungeKutta4AdjointData& data, Eigen::Ref<VectorXd> out_q, Eigen::Ref<VectorXd> out_v,
                               Eigen::Ref<VectorXd> out_tau);

// The cost of one state of a rollout, l_k(q_k, v_k) for k = 1 .. K: returns its value and writes its gradient with
// respect to q_k (delta convention, nv) and v_k (nv); both arrive zeroed.
using RolloutStateCost = std::function<double(int k, const VectorXd& q, const VectorXd& v, Eigen::Ref<VectorXd> grad_q,
                                              Eigen::Ref<VectorXd> grad_v)>;

// The buffers of a rollout and its adjoint, sized once for a model.
struct RolloutData {
  explicit RolloutData(const Model& model);

  ForwardDynamicsDerivativesData forward;  // the vector-Jacobian products of FD
  Eigen::MatrixXd qs, vs;                  // the trajectory: nq x (K + 1) and nv x (K + 1), column 0 the start
  Eigen::MatrixXd accelerations;           // ddq of each step, nv x K
  EulerStepMaps maps;                      // the maps of the step being swept
  VectorXd lambda_q, lambda_v;             // the adjoint of the state being swept (nv each)
  VectorXd mu, product, through_q, through_v, cost_q, cost_v;  // scratch of the sweep
  std::unique_ptr<RungeKutta4AdjointData> rk4;  // the RK4 sweep's buffers, made on its first use
};

// c = sum_{k=1..K} l_k(q_k, v_k) along the rollout of K = taus.cols() steps from (q0, v0) (simulateRollout) and its
// gradient: grad_start = dc/d(q0, v0) (2 nv, [delta q0 | v0]) and grad_taus = dc/dtau_k per column (nv x K).
// Backward sweep from lambda_K = grad l_K: at step k (maps at v_k, ddq_k), mu = Qa^T lambda_q + Va^T lambda_v, then
// [g_q, g_v, g_tau] = mu^T dFD/d(q_k, v_k, tau_k) and lambda_q <- Pq^T lambda_q + g_q + grad_q l_k,
// lambda_v <- Qv^T lambda_q + Vv^T lambda_v + g_v + grad_v l_k (old lambdas on the right), grad_tau_k = g_tau.
// Fills data; returns c.
// With integrator RK4 each step's products are rungeKutta4VectorJacobian's (O(N) per stage).
double rolloutCostGradient(const Model& model, const VectorXd& q0, const VectorXd& v0, const Eigen::MatrixXd& taus,
                           double h, const RolloutStateCost& cost, RolloutData& data, VectorXd& grad_start,
                           Eigen::MatrixXd& grad_taus, Integrator integrator = Integrator::SemiImplicitEuler);

}  // namespace cmtm
