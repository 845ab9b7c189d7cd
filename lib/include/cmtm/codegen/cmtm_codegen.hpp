// CMTM code specialized to one model (docs/theory.md §12): the light pass and its adjoint for torque, link-jet and
// wrench seeds (DGC's joint-force recursion, then local per-joint co-vectors) run once on symbolic joint coordinates,
// with the model's
// constants (joint axes, fixed offsets and rotations, inertias) folded and common subexpressions shared, and written as straight-line C99 (math.h only, no allocation, fixed sizes).
// The caller compiles it (peer/generated_cmtm.hpp compiles, caches and loads it); `cmtm-bench codegen` writes it.
//
// The C ABI of a generated file, all arrays of doubles, configurations in the model's q order, velocities and
// gradients in its v order, Jacobians column-major with columns [d/dq | d/ddq | d/dddq] (tangent-space q for
// tangent-parameterized joints, as everywhere in the library):
//   int    cmtm_gen_abi(void);                                              kCmtmCodegenAbi
//   void   cmtm_gen_rnea(q, dq, ddq, tau);                                  tau[nv]
//   void   cmtm_gen_row(q, dq, ddq, row);                                   the row link's torque rows, nv_j x 3nv
//   double cmtm_gen_gradient_all(q, dq, ddq, grad);                         1/2 |tau|^2 and its gradient, grad[3nv]
//   double cmtm_gen_gradient_one(q, dq, ddq, grad);                         1/2 |tau_j|^2 of the row link (Fig. 4)
//   void   cmtm_gen_torque_vjp(q, dq, ddq, lambda, grad);                   lambda^T dtau/d(q, dq, ddq), grad[3nv]
//   void   cmtm_gen_full(q, dq, ddq, jac);                                  dtau/d(q, dq, ddq), nv x 3nv
//   void   cmtm_gen_poses_torques(q, dq, ddq, tau, poses);                  tau[nv] and each link's world pose,
//                                                                           poses[12 links]: R column-major, then p
//   void   cmtm_gen_seed_vjp(q, dq, ddq, lambda, gx, grad);                 the gradient of a cost with torque seeds
//          lambda and link-pose seeds gx[6 links] (CostSeeds' g_tau and g_x: body frame, [linear; angular])
//   void   cmtm_gen_jet_seed_vjp(q, dq, ddq, lambda, gx, gv, ga, gw, grad); the same with the link velocity and
//          acceleration seeds gv, ga[6 links] and the world wrench seed gw[6] (CostSeeds' g_v, g_a, g_w)
// Each function is one CodegenFunction below, generated (and compiled) on its own, so that a model too large for
// one of them (the full Jacobian's code grows as nv^2) still has the others.
#pragma once

#include <string>
#include <vector>

#include "cmtm/multibody/model.hpp"

namespace cmtm {

constexpr int kCmtmCodegenAbi = 1;

enum class CodegenFunction { Rnea, Row, GradientAll, GradientOne, TorqueVjp, Full, PosesTorques, SeedVjp, JetSeedVjp };
constexpr int kCodegenFunctions = 9;
// "rnea", "row", "gradient-all", "gradient-one", "torque-vjp", "full", "poses-torques", "seed-vjp",
// "jet-seed-vjp"
const char* toString(CodegenFunction f);
std::string codegenSymbol(CodegenFunction f);  // "cmtm_gen_rnea", ...

struct GeneratedFunction {
  std::string source;  // one C99 translation unit: #include <math.h>, cmtm_gen_abi and the function
  int operations = 0;  // arithmetic operations of the straight-line code (after folding and sharing)
};

// The C source of one function for `model`; `row_link` is the link of cmtm_gen_row and cmtm_gen_gradient_one (a
// moving joint's). Deterministic: the same model and arguments give the same bytes. Throws cmtm::Error naming
// row_link when it is not a moving joint's link. Every joint type and parameterization of the library is generated.
GeneratedFunction generateCmtmFunction(const Model& model, CodegenFunction f, int row_link);

}  // namespace cmtm
