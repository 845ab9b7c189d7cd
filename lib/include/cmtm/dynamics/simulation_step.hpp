// One step of a contact-free simulation by the semi-implicit (symplectic) Euler rule of MuJoCo's default integrator
// (docs/theory.md §14), and a rollout of K such steps under given torques. Per joint, with ddq = FD(q, v, tau):
//   coordinate joints     v' = v + h ddq,  q' = q + h v'   (their dq is the coordinates' rate);
//   tangent spherical     omega' = omega + h omegadot,  R' = R exp(h omega'^);
//   tangent free          omega' as above, w = nu + h (nudot + omega x nu) (MuJoCo's new world-frame linear
//                         velocity R w, seen in the old body frame), p' = p + h R w, R' = R exp(h omega'^),
//                         nu' = E^T w with E = exp(h omega'^);
// which is MuJoCo's mj_step with integrator Euler and no damping for hinges, slides, balls and free joints.
//
// And the classic Runge-Kutta step of MuJoCo's integrator RK4 as its 3.x source writes it (mj_RungeKutta): four
// evaluations of FD, every stage integrated from (q, v) in MuJoCo's integration rates (rungeKutta4Step below). It is
// MuJoCo 4.0's mj_step on hinges and slides; on ball and free joints 4.0 moves the quaternions by another rule
// (docs/theory.md §14).
#pragma once

#include <array>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "cmtm/dynamics/forward_dynamics.hpp"

namespace cmtm {

// Throws cmtm::Error unless h is finite and positive ("h: ..."): a zero or negative step is not a simulation.
void validateStepSize(double h);

// The kinematic half of the step: (q', v') from (q, v) and the accelerations ddq by the rule above.
void eulerStepKinematics(const Model& model, const VectorXd& q, const VectorXd& v, const VectorXd& ddq, double h,
                         VectorXd& q_next, VectorXd& v_next);

// One semi-implicit Euler step from (q, v) under tau with step h. Uses model and the inputs (validated like
// forwardDynamics, h by validateStepSize). Fills data (the forward dynamics at (q, v, tau)), q_next (nq) and v_next (nv).
void semiImplicitEulerStep(const Model& model, const VectorXd& q, const VectorXd& v, const VectorXd& tau, double h,
                           AbaData& data, VectorXd& q_next, VectorXd& v_next);

// The linear maps of the kinematic half, per joint (blocks nv_j x nv_j, the top-left corner of each 6 x 6), in the
// delta convention of multibody/configuration.hpp for q and q':
//   delta q' = Pq delta q + Qv dv + Qa d(ddq),   dv' = Vv dv + Va d(ddq).
// Coordinate joints: Pq = Vv = I, Qv = Va = h I, Qa = h^2 I. Tangent spherical (E = exp(h omega'^), J = J_r(h omega')):
// Pq = E^T, Qv = h J, Qa = h^2 J, Vv = I, Va = h I. Tangent free: docs/theory.md §14. Depends on v, ddq and h only.
struct EulerStepMaps {
  std::vector<Matrix6d> Pq, Qv, Qa, Vv, Va;  // per link
};
void eulerStepMaps(const Model& model, const VectorXd& v, const VectorXd& ddq, double h, EulerStepMaps& maps);

// The transposed products of the maps with the co-vectors (gq', gv') of (delta q', v'), joint block by joint block,
// O(nv): out_q = Pq^T gq', out_v = Qv^T gq' + Vv^T gv', out_ddq = Qa^T gq' + Va^T gv'.
void eulerStepTransposedProducts(const Model& model, const EulerStepMaps& maps, const Eigen::Ref<const VectorXd>& gq,
                                 const Eigen::Ref<const VectorXd>& gv, Eigen::Ref<VectorXd> out_q,
                                 Eigen::Ref<VectorXd> out_v, Eigen::Ref<VectorXd> out_ddq);



// The integrators of the step: MuJoCo's Euler (semi-implicit) and RK4.
enum class Integrator { SemiImplicitEuler, RungeKutta4 };
const char* integratorName(Integrator integrator);                    // "euler", "rk4"
std::optional<Integrator> parseIntegrator(const std::string& name);  // the names above, or nullopt

// The Butcher tableau of MuJoCo's RK4 (c = 0, 1/2, 1/2, 1): stage i > 0 moves from (q, v) by h a_i times stage
// i - 1's rates, the step by h sum_j b_j times stage j's.
constexpr std::array<double, 3> kRungeKutta4A = {0.5, 0.5, 1.0};
constexpr std::array<double, 4> kRungeKutta4B = {1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0};

// MuJoCo's integration rates u = Phi(q, v), the velocity its RK4 adds up across stages (docs/theory.md §14): the
// velocity itself for coordinate and spherical joints; for a tangent free joint (R nu, omega), its world-frame linear
// velocity and body angular velocity. Their rates: Psi(q, v, ddq) = ddq, and (R (nudot + omega x nu), omegadot)
// for a free joint. velocityFromRates inverts Phi at q; advanceConfiguration(q, s) moves q by the rate increment s:
// q + s (coordinates), R exp(s^) (spherical), (p + s_lin, R exp(s_ang^)) (free), MuJoCo's mj_integratePos.
void integrationRates(const Model& model, const VectorXd& q, const VectorXd& v, VectorXd& u);
void integrationRateDerivatives(const Model& model, const VectorXd& q, const VectorXd& v, const VectorXd& ddq,
                                VectorXd& udot);
void velocityFromRates(const Model& model, const VectorXd& q, const VectorXd& u, VectorXd& v);
void advanceConfiguration(const Model& model, const VectorXd& q, const VectorXd& s, VectorXd& q_next);

// The stages of one RK4 step: stage i's (q_i, v_i), its accelerations ddq_i = FD(q_i, v_i, tau), its rates u_i and
// their rates udot_i (stage 0 is the start).
struct RungeKutta4Stages {
  std::array<VectorXd, 4> q, v, ddq, u, udot;
};

// Forward dynamics at (q, v) under the step's torques, writing ddq: the step's one model-specific ingredient (ABA
// for the library, the reference forward dynamics for the finite-difference reference).
using StepDynamics = std::function<void(const VectorXd& q, const VectorXd& v, VectorXd& ddq)>;

// One RK4 step from (q, v) with step h, MuJoCo's rule: U_0 = Phi(q, v); for i = 1, 2, 3: q_i = q (+) h a_i u_{i-1}
// (advanceConfiguration), U_i = U_0 + h a_i udot_{i-1}, v_i = Phi^-1(q_i, U_i); then q' = q (+) h sum_j b_j u_j,
// v' = Phi^-1(q', U_0 + h sum_j b_j udot_j). Fills stages, q_next and v_next. Validates h only (`dynamics` checks
// its inputs).
void rungeKutta4Step(const Model& model, const VectorXd& q, const VectorXd& v, double h, const StepDynamics& dynamics,
                     RungeKutta4Stages& stages, VectorXd& q_next, VectorXd& v_next);

// The same with ABA under tau (inputs validated like forwardDynamics). `data` holds the last stage's dynamics.
void rungeKutta4Step(const Model& model, const VectorXd& q, const VectorXd& v, const VectorXd& tau, double h,
                     AbaData& data, RungeKutta4Stages& stages, VectorXd& q_next, VectorXd& v_next);

// K = taus.cols() steps from (q0, v0) with the torques of column k at step k, by `integrator`: the configurations
// (nq x (K + 1)), velocities (nv x (K + 1)), column 0 the start, and the accelerations of each step at its start
// state (nv x K; RK4's stage 0).
void simulateRollout(const Model& model, const VectorXd& q0, const VectorXd& v0, const Eigen::MatrixXd& taus, double h,
                     AbaData& data, Eigen::MatrixXd& qs, Eigen::MatrixXd& vs, Eigen::MatrixXd& accelerations,
                     Integrator integrator = Integrator::SemiImplicitEuler);

}  // namespace cmtm
