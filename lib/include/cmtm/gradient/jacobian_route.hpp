// The "without DGC" route to the gradient of a cost (paper §5's comparison): the CMTM Jacobians each term of the
// cost needs (derivatives/cmtm_derivatives.hpp), transposed and multiplied by the term's partials (the seeds).
// O(N) per Jacobian row block; the all-torque cost needs the full torque Jacobian, O(N^2).
#pragma once

#include "cmtm/derivatives/cmtm_derivatives.hpp"
#include "cmtm/gradient/cost.hpp"

namespace cmtm {

// The routes to a gradient everywhere they are compared: DGC, CMTM Jacobians times partials, or code generated for
// the model (gradient_data.hpp's SpecializedPass, for costs of torques and link poses).
enum class GradientRoute { Dgc, Jacobian, Generated };
const char* toString(GradientRoute route);

// The data of the route: the seeds it reads, Jacobian buffers sized once (so repeated calls do not allocate) and
// the gradient. The CMTM pass it reads lives in a CmtmData the caller holds.
struct JacobianRouteData {
  explicit JacobianRouteData(const Model& model);
  CostSeeds seeds;                  // partials of h (input, as for DGC)
  Eigen::MatrixXd torque_row;       // 6 x 3 nv: one joint's torque rows
  Eigen::MatrixXd torque;           // nv x 3 nv: the full torque Jacobian
  Eigen::MatrixXd J6, J18;          // 6 x 3 nv and 18 x 3 nv: force and link Jacobians
  VectorXd gradient;                // output [dh/dq | dh/ddq | dh/dddq] (3 nv): sum over terms of J^T g
};

// h = cost(state) and its gradient by the Jacobian route. Runs computeCmtmDerivatives into `data`, fills
// route.seeds, then jacobianRouteFromSeeds. No allocation.
double jacobianRouteGradient(const Model& model, const State& state, const Cost& cost, CmtmData& data,
                             JacobianRouteData& route);
// The route alone, from route.seeds after computeCmtmDerivatives(model, state, data). Fills route.gradient and
// the Jacobian buffers.
void jacobianRouteFromSeeds(const Model& model, const CmtmData& data, JacobianRouteData& route);

}  // namespace cmtm
