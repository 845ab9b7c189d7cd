// The "without DGC" route to the gradient of a cost (paper §5's comparison): the CMTM Jacobians each term of the
// cost needs (derivatives/cmtm_derivatives.hpp), transposed and multiplied by the term's partials (the seeds).
// O(N) per Jacobian row block; the all-torque cost needs the full torque Jacobian, O(N^2).
#pragma once

#include "cmtm/derivatives/cmtm_derivatives.hpp"
#include "cmtm/gradient/cost.hpp"

namespace cmtm {

// Buffers of the "without DGC" route, so that repeated calls do not allocate.
struct JacobianRouteWorkspace {
  explicit JacobianRouteWorkspace(const Model& model);
  CmtmWorkspace cmtm;  // full CMTM pass (computeCmtmDerivatives)
  CostSeeds seeds;
  Eigen::MatrixXd torque_row, torque, J6, J18;
  VectorXd gradient;   // [dh/dq | dh/ddq | dh/dddq]
};

// The "without DGC" route: the Jacobians each term needs (CMTM), transposed and multiplied by its partials.
double jacobianRouteGradient(const Model& model, const State& state, const Cost& cost, JacobianRouteWorkspace& ws);
// The route alone, from ws.seeds after computeCmtmDerivatives(model, state, ws.cmtm).
void jacobianRouteFromSeeds(const Model& model, JacobianRouteWorkspace& ws);

}  // namespace cmtm
