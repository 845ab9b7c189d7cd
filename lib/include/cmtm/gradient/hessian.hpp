// Second-order derivatives of a scalar of the dynamics (docs/theory.md §15): Hessian-vector products of any cost of
// cost.hpp, the Hessian of a cost, and the contracted Hessian of lambda^T tau, all w.r.t. x = (q, dq, ddq).
//
// The Hessian is that of h(q (+) delta, dq, ddq) at delta = 0, the configuration moved as everywhere in the library
// (additively for coordinate joints, right-multiplicatively for tangent joints): a symmetric 3 nv x 3 nv matrix in the
// layout of the gradient, [delta q | dq | ddq].
//
// How: forward mode over the reverse pass (forward-over-reverse). The light pass and the adjoint of the light pass
// (the reverse pass of §12, for every seed of §6) run once on dual numbers whose tangent is the direction v; the
// tangent of the gradient is H v, after the chart term of the tangent joints (§15). O(N) per product; the Hessians are
// 3 nv products (a cost) or, for lambda^T tau, 2 nv (its ddq-ddq and dq-ddq blocks are zero, its ddq-q block
// lambda^T dM/dq is the transpose of the q-ddq one) or, on a branched tree, 3 d (d its depth in coordinates: one
// product per depth class, §15), O(N^2).
// References: nested ceres::Jet of the reference dynamics (reference/autodiff.hpp, autodiffCostHessian) and central
// differences of the DGC gradient (reference/finite_difference.hpp).
#pragma once

#include <memory>

#include "cmtm/gradient/cost.hpp"
#include "cmtm/multibody/state.hpp"

namespace cmtm {

// The buffers of the second-order passes for one model (dual-number copies of the light pass and of the adjoint's
// co-vectors), sized once; one per thread. Evaluations do not allocate.
class HessianData {
 public:
  explicit HessianData(const Model& model);
  ~HessianData();
  HessianData(HessianData&&) noexcept;
  HessianData& operator=(HessianData&&) noexcept;

  VectorXd gradient;        // 3 nv: the gradient of the last product's cost at the state (its value part)
  VectorXd hessian_vector;  // 3 nv: H v of the last product

  struct Passes;  // private (gradient/hessian.cpp)
  std::unique_ptr<Passes> passes;
};

// h = cost(state); fills data.gradient (dh/dx) and data.hessian_vector (H v) for the direction v (3 nv, layout of the
// gradient). Throws cmtm::Error for a bad state, a v of another size or with a non-finite entry, a cost of another
// model, and an undefined ZMP. O(N).
double costHessianVector(const Model& model, const State& state, const Cost& cost, const VectorXd& v,
                         HessianData& data);

// The same for h = lambda^T tau(state), lambda of size nv.
double torqueHessianVector(const Model& model, const State& state, const VectorXd& lambda, const VectorXd& v,
                           HessianData& data);

// The Hessian of the cost (3 nv x 3 nv, `out` sized by the caller): 3 nv products, symmetrized as (H + H^T) / 2 (the
// two triangles come from different products and differ by rounding). O(N^2).
void costHessian(const Model& model, const State& state, const Cost& cost, HessianData& data,
                 Eigen::Ref<Eigen::MatrixXd> out);

// The contracted Hessian of lambda^T tau (3 nv x 3 nv): 2 nv products along q and dq, the ddq columns following from
// tau being linear in ddq (zero ddq-ddq and ddq-dq blocks, the ddq-q block the transpose of the q-ddq one); or, when
// 3 d < 2 nv, 3 d products along the sums of each depth class's q, dq and ddq directions, each column read on its
// joint's subtree and completed by symmetry (docs/theory.md §15). Symmetrized like costHessian. O(N^2).
void torqueHessian(const Model& model, const State& state, const VectorXd& lambda, HessianData& data,
                   Eigen::Ref<Eigen::MatrixXd> out);

// The second derivatives of every torque, in the layout of Pinocchio's ComputeRNEASecondOrderDerivatives: four
// nv x nv x nv tensors, each stored as an nv x nv^2 matrix with entry (i, j + nv k) =
//   dqdq:   d^2 tau_i / dq_j dq_k        dvdv: d^2 tau_i / ddq_j ddq_k (velocities)
//   dqdv:   d^2 tau_i / dq_j d(dq)_k     dadq: d^2 tau_i / dddq_j dq_k = dM_ij / dq_k
// (the other combinations are zero). One contracted Hessian per torque (lambda = e_i), O(N^3) in all: for the
// comparison with Pinocchio's tensors, not for speed. In the fixed chart like everything here; `local_frame` gives
// Pinocchio's convention instead (toLocalFrameHessian per torque).
struct TorqueTensors {
  Eigen::MatrixXd dqdq, dvdv, dqdv, dadq;
};
void torqueSecondDerivatives(const Model& model, const State& state, HessianData& data, TorqueTensors& out,
                             bool local_frame = false);

// A Hessian in the convention of libraries that differentiate the gradient in the local frame at each configuration
// (Pinocchio's ComputeRNEASecondOrderDerivatives): H minus the chart term of docs/theory.md §15, 1/2 e_k x* g in the
// rows and columns of each tangent joint's q (g: that joint's entries of the gradient, 3 nv like H's). Not symmetric.
// Coordinate joints are unchanged.
void toLocalFrameHessian(const Model& model, const VectorXd& gradient, Eigen::Ref<Eigen::MatrixXd> hessian);

}  // namespace cmtm
