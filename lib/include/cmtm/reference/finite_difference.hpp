// Central finite differences of the reference dynamics (dynamics/reference_dynamics.hpp): the independent
// reference every analytic Jacobian and gradient is checked against. Protocol of docs/theory.md §9: coordinate
// joints are perturbed additively, tangent joints by right multiplication q exp(+-h e_k) with the child-frame
// velocity held; pose outputs are compared as body-frame variations. 2 (3 nv) reference RNEA calls per result.
#pragma once

#include "cmtm/derivatives/quantity.hpp"
#include "cmtm/dynamics/simulation_step.hpp"
#include "cmtm/gradient/cost.hpp"

namespace cmtm {

// The smallest step accepted (cmtm::Error below it or above 1): under it the difference of q + h and q is rounding.
constexpr double kMinFiniteDifferenceStep = 1e-10;

// Jacobian of quantity `q` at `state` (rows x 3 nv, columns [dq | d(dq) | d(ddq)]) and its value.
JacobianResult finiteDifferenceJacobian(const Model& model, const State& state, const Quantity& q, double step = 1e-6);

// ddq = FD(q, dq, tau) by the reference forward dynamics (dynamics/reference_dynamics.hpp) and its Jacobian
// (nv x 3 nv, columns [delta q | delta dq | delta tau]), same protocol: 2 (3 nv) reference forward dynamics.
JacobianResult finiteDifferenceForwardDynamicsJacobian(const Model& model, const VectorXd& q, const VectorXd& dq,
                                                       const VectorXd& tau, double step = 1e-6);

// One step (semi-implicit Euler or RK4, dynamics/simulation_step.hpp's rules) by the reference forward dynamics and
// its Jacobian [A | B] (2 nv x 3 nv: rows [delta q' | v'], columns [delta q | v | tau]), same protocol: the inputs
// moved by q (+) delta (integrateConfiguration), the outputs compared by differenceConfiguration. Value: [q' (nq); v' (nv)].
JacobianResult finiteDifferenceStepJacobian(const Model& model, const VectorXd& q, const VectorXd& v,
                                            const VectorXd& tau, double h, double step = 1e-6,
                                            Integrator integrator = Integrator::SemiImplicitEuler);

// Value of `cost` at `state`; fills `gradient` (3 nv: [dh/dq | dh/ddq | dh/dddq]), resizing it.
double finiteDifferenceGradient(const Model& model, const State& state, const Cost& cost, VectorXd& gradient,
                                double step = 1e-6);

// The Hessian (3 nv x 3 nv) of `cost` by second differences of its value through the reference dynamics,
// [h(x+te_r+te_c) - h(x+te_r-te_c) - h(x-te_r+te_c) + h(x-te_r-te_c)] / 4t^2 with the configuration moved once,
// q (+) (+-t e_r +-t e_c), the chart of gradient/hessian.hpp. Truncation ~t^2 h^(4), rounding ~1e-16 h / t^2: t = 1e-4
// gives ~1e-7 relative; symmetric by construction. 2 (3 nv)^2 cost evaluations.
Eigen::MatrixXd finiteDifferenceCostHessian(const Model& model, const State& state, const Cost& cost,
                                            double step = 1e-4);

}  // namespace cmtm
