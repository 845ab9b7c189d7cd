#include "cmtm/identification/excitation.hpp"

#include "cmtm/core/error.hpp"
#include "cmtm/derivatives/cmtm_derivatives.hpp"
#include "cmtm/identification/regressor.hpp"

namespace cmtm {

ExcitationData::ExcitationData(const Model& model, const BaseParameters& base, int samples)
    : cmtm(model),
      dgc(model),
      route(model),
      Y(6 * samples, 10 * model.numLinks()),
      Ybar(6 * samples, base.rank()),
      dYbar(6 * samples, base.rank()),
      W(6, 10 * model.numLinks()) {}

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
  Eigen::MatrixXd* dYbar = want_gradient ? &data.dYbar : nullptr;
  const double kappa = conditionNumber(data.Ybar, dYbar, &data.singular_values);
  if (!want_gradient) return kappa;
  for (int k = 0; k < K; ++k) {
    const State& s = states[static_cast<size_t>(k)];
    expandReducedGradient(base, data.dYbar.middleRows(6 * k, 6), data.W);
    if (route == GradientRoute::Dgc) {
      computeCmtmDynamics(model, s, data.cmtm);
      data.dgc.seeds.clear();
      addRegressorSeeds(model, data.cmtm, data.W, data.dgc.seeds);
      dgcGradientFromSeeds(model, s, data.cmtm, data.dgc);
      gradients->col(k) = data.dgc.gradient;
    } else {
      computeCmtmDerivatives(model, s, data.cmtm);
      data.route.seeds.clear();
      addRegressorSeeds(model, data.cmtm, data.W, data.route.seeds);
      jacobianRouteFromSeeds(model, data.cmtm, data.route);
      gradients->col(k) = data.route.gradient;
    }
  }
  return kappa;
}

}  // namespace cmtm
