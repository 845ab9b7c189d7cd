// CMTM code specialized to one model (docs/theory.md §12): the light pass and its adjoint for torque seeds (DGC's
// joint-force recursion, then local per-joint co-vectors) run once on symbolic joint coordinates, with the model's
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
// Each function is one CodegenFunction below, generated (and compiled) on its own, so that a model too large for
// one of them (the full Jacobian's code grows as nv^2) still has the others.
#pragma once

#include <string>
#include <vector>

#include "cmtm/multibody/model.hpp"

namespace cmtm {

constexpr int kCmtmCodegenAbi = 1;

enum class CodegenFunction { Rnea, Row, GradientAll, GradientOne, TorqueVjp, Full };
constexpr int kCodegenFunctions = 6;
const char* toString(CodegenFunction f);  // "rnea", "row", "gradient-all", "gradient-one", "torque-vjp", "full"
std::string codegenSymbol(CodegenFunction f);  // "cmtm_gen_rnea", ...

// Why the generator cannot specialize `model` ("" when it can): spherical and free joints in rotation-vector
// coordinates (their torque correction D is not generated; the generic passes handle them).
std::string cmtmCodegenRefusal(const Model& model);

struct GeneratedFunction {
  std::string source;  // one C99 translation unit: #include <math.h>, cmtm_gen_abi and the function
  int operations = 0;  // arithmetic operations of the straight-line code (after folding and sharing)
};

// The C source of one function for `model`; `row_link` is the link of cmtm_gen_row and cmtm_gen_gradient_one (a
// moving joint's). Deterministic: the same model and arguments give the same bytes. Throws cmtm::Error with
// cmtmCodegenRefusal's reason, or naming row_link when it is not a moving joint's link.
GeneratedFunction generateCmtmFunction(const Model& model, CodegenFunction f, int row_link);

}  // namespace cmtm
