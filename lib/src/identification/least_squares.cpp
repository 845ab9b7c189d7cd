#include "cmtm/identification/least_squares.hpp"

#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <random>

#include "cmtm/core/error.hpp"
#include "cmtm/dynamics/reference_dynamics.hpp"
#include "cmtm/identification/regressor.hpp"

namespace cmtm {

namespace {

// Y_B (and Y_tau) reduced, and the clean measurements, along `states` (reference RNEA).
struct MeasuredRows {
  int rows = 0;  // per state
  Eigen::MatrixXd Ybar;
  VectorXd clean, rms;  // rms: per measured row kind over the states
};

MeasuredRows measuredRows(const Model& model, const BaseParameters& base, const std::vector<State>& states, bool whole_body) {
  const int K = static_cast<int>(states.size());
  const int nt = whole_body ? torqueRegressorRows(model) : 0, rows = 6 + nt;
  if (rows * K < base.rank()) throw Error("synthetic identification: fewer measured rows than base parameters");
  RneaData<double> rnea(model);
  Eigen::MatrixXd Y(rows * K, 10 * model.numLinks());
  MeasuredRows m;
  m.rows = rows;
  m.Ybar.resize(rows * K, base.rank());
  m.clean.resize(rows * K);
  for (int k = 0; k < K; ++k) {
    const State& s = states[static_cast<size_t>(k)];
    referenceInverseDynamics<double>(model, s.q, s.dq, s.ddq, VectorXd(), rnea);
    baseRegressor(model, rnea, Y.middleRows(rows * k, 6));
    m.clean.segment<6>(rows * k) = rnea.fw;
    if (whole_body) {
      torqueRegressor(model, rnea, s.q, Y.middleRows(rows * k, 6), Y.middleRows(rows * k + 6, nt));
      m.clean.segment(rows * k + 6, nt) = rnea.tau.tail(nt);
    }
  }
  reducedRegressor(base, Y, m.Ybar);
  m.rms = VectorXd::Zero(rows);
  for (int k = 0; k < K; ++k) m.rms += m.clean.segment(rows * k, rows).cwiseAbs2();
  m.rms = (m.rms / K).cwiseSqrt();
  return m;
}

// One noise draw: per-row noise level (each wrench axis, each torque) from the clean values; std::mt19937_64 +
// normal_distribution: reproducible per seed (with one standard library).
void identifyOnce(const MeasuredRows& m, const Eigen::ColPivHouseholderQR<Eigen::MatrixXd>& qr, const VectorXd& truth,
                  double noise, std::uint64_t seed, SyntheticIdentification& r) {
  std::mt19937_64 engine(seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  VectorXd measured = m.clean;
  const Eigen::Index K = m.clean.size() / m.rows;
  for (Eigen::Index k = 0; k < K; ++k)
    for (int a = 0; a < m.rows; ++a) measured[m.rows * k + a] += noise * m.rms[a] * gauss(engine);
  r.truth = truth;
  r.estimate = qr.solve(measured);
  r.relative_error = (r.estimate - r.truth).norm() / r.truth.norm();
  const double floor = 1e-3 * r.truth.norm();
  r.worst_parameter = 0;
  for (Eigen::Index i = 0; i < truth.size(); ++i)
    r.worst_parameter = std::max(r.worst_parameter, std::abs(r.estimate[i] - r.truth[i]) / std::max(std::abs(r.truth[i]), floor));
}

VectorXd scaledBaseParameters(const Model& model, const BaseParameters& base) {
  return base.scale.cwiseInverse().asDiagonal() * (base.combination * modelInertialParameters(model));
}

void medianAndRange(std::vector<double> v, double& median, double& lo, double& hi) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  median = n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  lo = v.front(), hi = v.back();
}

}  // namespace

SyntheticIdentification syntheticIdentification(const Model& model, const BaseParameters& base,
                                                const std::vector<State>& states, double noise, std::uint64_t seed,
                                                bool whole_body) {
  const MeasuredRows m = measuredRows(model, base, states, whole_body);
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(m.Ybar);
  SyntheticIdentification r;
  identifyOnce(m, qr, scaledBaseParameters(model, base), noise, seed, r);
  r.kappa = conditionNumber(m.Ybar);
  return r;
}

NoiseStatistics syntheticIdentificationOverSeeds(const Model& model, const BaseParameters& base,
                                                 const std::vector<State>& states, double noise,
                                                 std::uint64_t first_seed, int seeds, bool whole_body) {
  if (seeds < 1) throw Error("synthetic identification: need at least one noise seed");
  const MeasuredRows m = measuredRows(model, base, states, whole_body);
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(m.Ybar);
  const VectorXd truth = scaledBaseParameters(model, base);
  std::vector<double> errors, worst;
  SyntheticIdentification r;
  for (int i = 0; i < seeds; ++i) {
    identifyOnce(m, qr, truth, noise, first_seed + static_cast<std::uint64_t>(i), r);
    errors.push_back(r.relative_error), worst.push_back(r.worst_parameter);
  }
  NoiseStatistics st;
  st.seeds = seeds, st.noise = noise;
  medianAndRange(errors, st.error_median, st.error_min, st.error_max);
  medianAndRange(worst, st.worst_median, st.worst_min, st.worst_max);
  return st;
}

}  // namespace cmtm
