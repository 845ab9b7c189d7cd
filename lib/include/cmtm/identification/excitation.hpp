// The excitation criterion of an identification trajectory (paper §6.4; docs/theory.md §10): the condition number
// of the reduced base-link regressor stacked over the trajectory's samples, kappa = cond([Ybar(xi_1); ...; Ybar(xi_K)]),
// and its gradient w.r.t. every sample's (q, dq, ddq). One SVD per evaluation, then per sample the weight
// W_k = (d kappa / d Y)_k (6 x 10 N), which is a link-jet seed: one DGC pass per sample (GradientRoute::Dgc), or the
// contraction with CMTM link Jacobians (GradientRoute::Jacobian, the paper's "without DGC").
#pragma once

#include <vector>

#include "cmtm/gradient/gradient_data.hpp"
#include "cmtm/identification/base_parameters.hpp"

namespace cmtm {

// Buffers of one evaluation over K samples, sized by the constructor (no allocation in excitationConditionNumber but
// the factorizations' own workspace).
struct ExcitationData : GradientData {  // the CMTM pass and both routes' data of the sample being processed
  ExcitationData(const Model& model, const BaseParameters& base, int samples);
  Eigen::MatrixXd Y;         // 6 K x 10 N: Y_B of every sample, stacked
  Eigen::MatrixXd Ybar;      // 6 K x r: the reduced regressor
  ConditionData condition;   // kappa's QR and SVD
  ExtremeSingularPairs pairs;    // of Ybar
  Eigen::MatrixXd dYbar;     // 6 x r: d kappa / d Ybar of one sample
  Eigen::MatrixXd W;         // 6 x 10 N: d kappa / d Y_B of one sample
};

// Sample k's regressor weight W_k = scale (d kappa / d Ybar)_k carried to Y_B's columns, from its rows Ybar_k of the
// reduced regressor and the extreme singular pairs of the stack (docs/theory.md §10):
// (d kappa / d Ybar)_k = (Ybar_k v_1 v_1^T / sigma_1 - kappa Ybar_k v_r v_r^T / sigma_r) / sigma_r. W_k is then a
// link-jet seed (addRegressorSeeds). A sample has 6 rows (base-link regressor) or 6 + the joint-torque rows
// (whole-body), at most kMaxSampleRows; dYbar_k is rows x r scratch and W rows x 10 N. No allocation.
constexpr int kMaxSampleRows = 256;
void conditionSampleWeight(const BaseParameters& base, const Eigen::Ref<const Eigen::MatrixXd>& Ybar_k,
                           const ExtremeSingularPairs& pairs, double scale, Eigen::MatrixXd& dYbar_k,
                           Eigen::Ref<Eigen::MatrixXd> W);

// kappa of the reduced regressor over `states` (+inf if it is rank deficient there, the gradient then untouched); if
// `gradients` is not null (3 nv x K, checked), its column k is d kappa / d xi_k.
double excitationConditionNumber(const Model& model, const BaseParameters& base, const std::vector<State>& states,
                                 GradientRoute route, ExcitationData& data, Eigen::MatrixXd* gradients = nullptr);

}  // namespace cmtm
