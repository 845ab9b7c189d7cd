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

}  // namespace cmtm
