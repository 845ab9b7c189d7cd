#include "cmtm/identification/least_squares.hpp"

#include <Eigen/QR>
#include <cmath>
#include <random>

#include "cmtm/core/error.hpp"
#include "cmtm/dynamics/reference_dynamics.hpp"
#include "cmtm/identification/regressor.hpp"

namespace cmtm {

SyntheticIdentification syntheticIdentification(const Model& model, const BaseParameters& base,
                                                const std::vector<State>& states, double noise, std::uint64_t seed,
                                                bool whole_body) {
  const int K = static_cast<int>(states.size());
  const int nt = whole_body ? torqueRegressorRows(model) : 0, rows = 6 + nt;
  if (rows * K < base.rank()) throw Error("synthetic identification: fewer measured rows than base parameters");
  RneaData<double> rnea(model);
  Eigen::MatrixXd Y(rows * K, 10 * model.numLinks()), Ybar(rows * K, base.rank());
  VectorXd clean(rows * K);
  for (int k = 0; k < K; ++k) {
    const State& s = states[static_cast<size_t>(k)];
    referenceInverseDynamics<double>(model, s.q, s.dq, s.ddq, VectorXd(), rnea);
    baseRegressor(model, rnea, Y.middleRows(rows * k, 6));
    clean.segment<6>(rows * k) = rnea.fw;
    if (whole_body) {
      torqueRegressor(model, rnea, s.q, Y.middleRows(rows * k, 6), Y.middleRows(rows * k + 6, nt));
      clean.segment(rows * k + 6, nt) = rnea.tau.tail(nt);
    }
  }
  reducedRegressor(base, Y, Ybar);
  // Per-row noise level (each wrench axis, each torque) from the clean values; std::mt19937_64 +
  // normal_distribution: reproducible per seed.
  VectorXd rms = VectorXd::Zero(rows);
  for (int k = 0; k < K; ++k) rms += clean.segment(rows * k, rows).cwiseAbs2();
  rms = (rms / K).cwiseSqrt();
  std::mt19937_64 engine(seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  VectorXd measured = clean;
  for (int k = 0; k < K; ++k)
    for (int a = 0; a < rows; ++a) measured[rows * k + a] += noise * rms[a] * gauss(engine);
  SyntheticIdentification r;
  r.truth = base.scale.cwiseInverse().asDiagonal() * (base.combination * modelInertialParameters(model));
  r.estimate = Ybar.colPivHouseholderQr().solve(measured);
  r.relative_error = (r.estimate - r.truth).norm() / r.truth.norm();
  const double floor = 1e-3 * r.truth.norm();
  for (int i = 0; i < base.rank(); ++i)
    r.worst_parameter = std::max(r.worst_parameter, std::abs(r.estimate[i] - r.truth[i]) / std::max(std::abs(r.truth[i]), floor));
  r.kappa = conditionNumber(Ybar);
  return r;
}

}  // namespace cmtm
