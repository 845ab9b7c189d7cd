// Inverse dynamics tau = RNEA(q, dq, ddq) in double precision: the time unit of every benchmark ("x RNEA"). The
// buffers are the reference dynamics' RneaData<double>.
#pragma once

#include "cmtm/dynamics/reference_dynamics.hpp"
#include "cmtm/multibody/state.hpp"

namespace cmtm {

// What inverseDynamics fills beyond the torques.
struct RneaOptions {
  bool world_poses = false;  // also chain the world poses oMi (one more pose product per link)
};

// RNEA at `state` (docs/theory.md §4, "The RNEA unit"), gravity folded into the root acceleration. Uses model,
// state (sizes checked: cmtm::Error). Fills joint, liMi, v, f, fJ, tau and fw of `data` like the reference
// dynamics, and a with a_i - g_i (the body acceleration relative to free fall, g_i = R_i^T g: what the folded
// recursion carries); oMi only with options.world_poses. Returns data.tau (size nv). No allocation. The reference
// dynamics (referenceInverseDynamics) fill every member with its plain meaning and are what this is tested against.
const VectorXd& inverseDynamics(const Model& model, const State& state, RneaData<double>& data,
                                const RneaOptions& options = {});

}  // namespace cmtm
