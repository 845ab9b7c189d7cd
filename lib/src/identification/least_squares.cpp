#include "cmtm/identification/least_squares.hpp"

#include <Eigen/QR>
#include <cmath>
#include <random>

#include "cmtm/core/error.hpp"
#include "cmtm/dynamics/reference_dynamics.hpp"
#include "cmtm/identification/regressor.hpp"

namespace cmtm {

SyntheticIdentification syntheticIdentification(const Model& model, const BaseParameters& base,
                                                const std::vector<State>& states, double noise, std::uint64_t seed) {
  const int K = static_cast<int>(states.size());
  if (6 * K < base.rank()) throw Error("synthetic identification: fewer wrench rows than base parameters");
  RneaData<double> rnea(model);
  Eigen::MatrixXd Y(6 * K, 10 * model.numLinks()), Ybar(6 * K, base.rank());
  VectorXd wrench(6 * K);
  for (int k = 0; k < K; ++k) {
    const State& s = states[static_cast<size_t>(k)];
    referenceInverseDynamics<double>(model, s.q, s.dq, s.ddq, VectorXd(), rnea);
    baseRegressor(model, rnea, Y.middleRows(6 * k, 6));
    wrench.segment<6>(6 * k) = rnea.fw;
  }
  reducedRegressor(base, Y, Ybar);
  // Per-axis noise level from the clean wrenches; std::mt19937_64 + normal_distribution: reproducible per seed.
  Eigen::Matrix<double, 6, 1> rms = Eigen::Matrix<double, 6, 1>::Zero();
  for (int k = 0; k < K; ++k) rms += wrench.segment<6>(6 * k).cwiseAbs2();
  rms = (rms / K).cwiseSqrt();
  std::mt19937_64 engine(seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  VectorXd measured = wrench;
  for (int k = 0; k < K; ++k)
    for (int a = 0; a < 6; ++a) measured[6 * k + a] += noise * rms[a] * gauss(engine);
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
