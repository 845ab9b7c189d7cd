#include "cmtm/identification/excitation.hpp"

#include <cmath>

#include "cmtm/core/error.hpp"
#include "cmtm/derivatives/cmtm_derivatives.hpp"
#include "cmtm/identification/regressor.hpp"

namespace cmtm {

ExcitationData::ExcitationData(const Model& model, const BaseParameters& base, int samples)
    : GradientData(model),
      Y(6 * samples, 10 * model.numLinks()),
      Ybar(6 * samples, base.rank()),
      dYbar(6, base.rank()),
      W(6, 10 * model.numLinks()) {}

void conditionSampleWeight(const BaseParameters& base, const Eigen::Ref<const Eigen::MatrixXd>& Ybar_k,
                           const ExtremeSingularPairs& pairs, double scale, Eigen::MatrixXd& dYbar_k,
                           Eigen::Ref<Eigen::MatrixXd> W) {
  const double s1 = pairs.sigma_max, sr = pairs.sigma_min, kappa = s1 / sr;
  // u = Ybar_k v on the stack (a sample has 6 rows, or 6 + the joint torques of the whole-body regressor): no heap.
  using Column = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxSampleRows, 1>;
  if (Ybar_k.rows() > kMaxSampleRows)
    throw Error("conditionSampleWeight: at most " + std::to_string(kMaxSampleRows) + " regressor rows per sample");
  const Column u1 = Ybar_k * pairs.v_max, ur = Ybar_k * pairs.v_min;
  dYbar_k.noalias() = u1 * ((scale / (s1 * sr)) * pairs.v_max.transpose());
  dYbar_k.noalias() -= ur * ((scale * kappa / (sr * sr)) * pairs.v_min.transpose());
  expandReducedGradient(base, dYbar_k, W);
}

double excitationConditionNumber(const Model& model, const BaseParameters& base, const std::vector<State>& states,
                                 GradientRoute route, ExcitationData& data, Eigen::MatrixXd* gradients) {
  const int K = static_cast<int>(states.size());
  if (data.Y.rows() != 6 * K) throw Error("excitation: data sized for " + std::to_string(data.Y.rows() / 6) + " samples");
  const bool want_gradient = gradients != nullptr;
  if (want_gradient && (gradients->rows() != 3 * model.nv() || gradients->cols() != K))
    throw Error("excitation: gradients must be 3 nv x samples");
  for (int k = 0; k < K; ++k) {
    computeCmtmDynamics(model, states[static_cast<size_t>(k)], data.cmtm);
    baseRegressor(model, data.cmtm, data.Y.middleRows(6 * k, 6));
  }
  reducedRegressor(base, data.Y, data.Ybar);
  const double kappa = conditionNumberByQr(data.Ybar, data.condition, data.pairs);
  if (!want_gradient || !std::isfinite(kappa)) return kappa;
  for (int k = 0; k < K; ++k) {
    const State& s = states[static_cast<size_t>(k)];
    conditionSampleWeight(base, data.Ybar.middleRows(6 * k, 6), data.pairs, 1.0, data.dYbar, data.W);
    CostSeeds& seeds = preparePass(model, s, route, data);
    addRegressorSeeds(model, data.cmtm, data.W, seeds);
    gradients->col(k) = gradientFromSeeds(model, s, route, data);
  }
  return kappa;
}

}  // namespace cmtm
