// Data: the workspace of every evaluation on one Model (Pinocchio's Model/Data split). It holds all buffers, so
// evaluations through it allocate nothing; create one per model and thread.
#pragma once

#include "cmtm/model.hpp"
#include "cmtm/reference_dynamics.hpp"
#include "cmtm/state.hpp"

namespace cmtm {

struct Data {
  explicit Data(const Model& model) : reference(model), empty_delta() {}
  ReferenceWorkspace<double> reference;  // reference FK / RNEA results
  VectorXd empty_delta;                  // "no configuration perturbation"
};

// Reference RNEA at `state`; returns data.reference.tau.
const VectorXd& inverseDynamics(const Model& model, const State& state, Data& data);

}  // namespace cmtm
