// The Jacobian methods a user can choose by name (`eval --method`): CMTM (the analytic method), finite
// differences and autodiff of the reference dynamics, and the Suleiman baseline.
#pragma once

#include <string>

#include "cmtm/derivatives/quantity.hpp"

namespace cmtm {

enum class Method { Cmtm, FiniteDifference, Autodiff, Suleiman };
const char* toString(Method m);
// "cmtm", "fd", "autodiff", "suleiman"; throws cmtm::Error listing the valid names otherwise.
Method parseMethod(const std::string& name);

// The quantity's value and Jacobian at `state` by `method`. Allocates its own buffers (a convenience for the CLI).
JacobianResult evaluateJacobian(const Model& model, const State& state, const Quantity& q, Method method);

}  // namespace cmtm
