// A synthetic identification, to judge an excitation trajectory as an identification engineer would (paper §6.4):
// "measured" base wrenches (and, for the whole-body regressor, joint torques) from the reference RNEA along the trajectory plus Gaussian noise, the base parameters
// by least squares on the reduced regressor, and their error against the truth.
#pragma once

#include <cstdint>
#include <vector>

#include "cmtm/identification/base_parameters.hpp"
#include "cmtm/multibody/state.hpp"

namespace cmtm {

struct SyntheticIdentification {
  VectorXd truth;              // theta = diag(scale)^-1 K phi: the scaled base parameters of the model
  VectorXd estimate;           // least-squares theta from the noisy wrenches
  double relative_error = 0;   // |estimate - truth| / |truth|
  double worst_parameter = 0;  // max_i |estimate_i - truth_i| / max(|truth_i|, 1e-3 |truth|)
  double kappa = 0;            // of the stacked reduced regressor
};

// Noise: per wrench axis (and per joint torque), Gaussian with standard deviation `noise` times the RMS of that row
// over the states. `whole_body`: the joint torques are measured too (the whole-body regressor, rows [Y_B; Y_tau]).
SyntheticIdentification syntheticIdentification(const Model& model, const BaseParameters& base,
                                                const std::vector<State>& states, double noise, std::uint64_t seed,
                                                bool whole_body = false);

// The synthetic identification over noise seeds first_seed, ..., first_seed + seeds - 1 (one draw says little: the
// error of one trajectory moves by about 2x between draws): median (of an even count, the mean of the middle two),
// smallest and largest relative error and worst-parameter error. The regressor is formed once.
struct NoiseStatistics {
  int seeds = 0;
  double noise = 0;
  double error_median = 0, error_min = 0, error_max = 0;  // relative_error
  double worst_median = 0, worst_min = 0, worst_max = 0;  // worst_parameter
};
NoiseStatistics syntheticIdentificationOverSeeds(const Model& model, const BaseParameters& base,
                                                 const std::vector<State>& states, double noise,
                                                 std::uint64_t first_seed, int seeds, bool whole_body = false);

}  // namespace cmtm
