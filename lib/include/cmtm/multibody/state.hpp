// Robot state (q, dq, ddq) in the model's joint order: seeded random states on the manifold and validation.
// The JSON state format is read and written by io/state_json.hpp.
#pragma once

#include <cstdint>
#include <string>

#include "cmtm/multibody/model.hpp"

namespace cmtm {

struct State {
  VectorXd q, dq, ddq;
};

// Random state: revolute angles in [-pi, pi], prismatic displacements in [-0.5, 0.5] m, rotation vectors with
// |phi| < 3 (< pi), uniform unit quaternions, free-joint positions in [-1, 1] m, dq and ddq in [-1, 1].
State randomState(const Model& model, std::uint64_t seed);

// Zero velocity and acceleration; q at the neutral configuration (zero angles, identity quaternions).
State neutralState(const Model& model);

// Throws cmtm::Error naming the field and entry: wrong lengths, NaN/Inf, quaternions of norm off 1 by > 1e-9.
void validateState(const Model& model, const State& state);
// The same checks for the input of forward dynamics: q (nq), dq and tau (nv), fields named "q", "dq", "tau".
void validateForwardDynamicsInput(const Model& model, const VectorXd& q, const VectorXd& dq, const VectorXd& tau);

}  // namespace cmtm
