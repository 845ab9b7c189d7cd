// Inverse dynamics tau = RNEA(q, dq, ddq) in double precision: the time unit of every benchmark ("x RNEA") and the
// value every CMTM pass is checked against. The buffers are the reference dynamics' RneaData<double>.
#pragma once

#include "cmtm/dynamics/reference_dynamics.hpp"
#include "cmtm/multibody/state.hpp"

namespace cmtm {

// Reference RNEA at `state` (docs/theory.md §4). Uses model, state; fills every member of `data` (poses, body
// twists and accelerations, inertial and joint forces, the world wrench); returns data.tau (size nv). No allocation.
const VectorXd& inverseDynamics(const Model& model, const State& state, RneaData<double>& data);

}  // namespace cmtm
