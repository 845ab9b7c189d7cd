// The base-link regressor (docs/theory.md §10): Y_B phi is the external wrench of the reference RNEA, the regressors
// from the CMTM pass and from the reference kinematics agree, and the gradient of <W, Y_B> by DGC seeds matches
// central finite differences of the reference regressor and the Jacobian route.
#include <gtest/gtest.h>

#include "cmtm/core/random.hpp"
#include "cmtm/derivatives/cmtm_derivatives.hpp"
#include "cmtm/gradient/dgc.hpp"
#include "cmtm/gradient/jacobian_route.hpp"
#include "cmtm/identification/regressor.hpp"
#include "cmtm/io/model_source.hpp"
#include "cmtm/multibody/joint_jet.hpp"
#include "test_support.hpp"

using namespace cmtm;

namespace {

// Every model of test::allModelSpecs, and each with a free root added (but those that have one).
Model loadVariant(const std::string& spec, bool floating) {
  ModelOptions o;
  o.floating_base = floating && spec.find("humanoid") == std::string::npos &&
                    spec.find("floating_quadruped") == std::string::npos;  // those have a free root already
  return loadModel(spec, o);
}

// h(xi (+) delta) = <W, Y_B> from the reference RNEA's kinematics: the independent side of the FD check.
double referenceContraction(const Model& model, const State& s, const VectorXd& delta, const VectorXd& dq,
                            const VectorXd& ddq, const Eigen::MatrixXd& W, RneaData<double>& rnea, Eigen::MatrixXd& Y) {
  referenceInverseDynamics<double>(model, s.q, dq, ddq, delta, rnea);
  baseRegressor(model, rnea, Y);
  return (W.array() * Y.array()).sum();
}

// h(xi (+) delta) = <WB, Y_B> + <Wt, Y_tau> from the reference RNEA's kinematics. Coordinate spherical and free
// joints move additively, so S_i(q) is taken at q + delta there (other joints have a constant S).
double referenceWholeBodyContraction(const Model& model, const State& s, const VectorXd& delta, const VectorXd& dq,
                                     const VectorXd& ddq, const Eigen::MatrixXd& WB, const Eigen::MatrixXd& Wt,
                                     RneaData<double>& rnea, Eigen::MatrixXd& Y, Eigen::MatrixXd& Yt) {
  const double hb = referenceContraction(model, s, delta, dq, ddq, WB, rnea, Y);
  VectorXd q = s.q;
  if (delta.size() > 0)
    for (const Link& L : model.links())
      if (hasTorqueCorrection(L)) q.segment(L.q_index, L.nq) += delta.segment(L.v_index, L.nv);
  torqueRegressor(model, rnea, q, Y, Yt);
  return hb + (Wt.array() * Yt.array()).sum();
}

// Central differences (step 1e-6) of h(delta, dq, ddq) w.r.t. [q (+) delta | dq | ddq] at the state s.
template <class H>
VectorXd centralDifferences(const State& s, H&& h) {
  const int nv = static_cast<int>(s.dq.size());
  VectorXd fd(3 * nv), delta(nv), dq, ddq;
  const double step = 1e-6;
  for (int c = 0; c < 3 * nv; ++c) {
    const int part = c / nv, k = c % nv;
    double value[2];
    for (int side = 0; side < 2; ++side) {
      delta.setZero();
      dq = s.dq;
      ddq = s.ddq;
      (part == 0 ? delta : part == 1 ? dq : ddq)[k] += side == 0 ? step : -step;
      value[side] = h(delta, dq, ddq);
    }
    fd[c] = (value[0] - value[1]) / (2 * step);
  }
  return fd;
}

class Regressor : public ::testing::TestWithParam<std::tuple<std::string, bool>> {};

}  // namespace

TEST(RegressorParameters, InertiaAboutTheOriginAndNames) {
  RigidInertia in;
  in.mass = 2.0;
  in.com = Vector3d(0.1, -0.2, 0.3);
  in.inertia_com << 0.5, 0.01, 0.02, 0.01, 0.4, 0.03, 0.02, 0.03, 0.3;
  const InertialParameters phi = inertialParameters(in);
  EXPECT_DOUBLE_EQ(phi[0], 2.0);
  EXPECT_DOUBLE_EQ(phi[1], 0.2);
  EXPECT_DOUBLE_EQ(phi[3], 0.6);
  // Parallel-axis theorem by hand: I_xx = 0.5 + m (c_y^2 + c_z^2), I_xy = 0.01 - m c_x c_y.
  EXPECT_NEAR(phi[4], 0.5 + 2.0 * (0.04 + 0.09), 1e-15);
  EXPECT_NEAR(phi[5], 0.01 - 2.0 * (0.1 * -0.2), 1e-15);
  const Model model = loadModel("serial:2");
  const std::vector<std::string> names = inertialParameterNames(model);
  ASSERT_EQ(names.size(), 20u);
  EXPECT_EQ(names[13], model.link(1).name + ":mcz");
}

TEST_P(Regressor, TimesParametersIsTheReferenceWrench) {
  const Model model = loadVariant(std::get<0>(GetParam()), std::get<1>(GetParam()));
  const int n = model.numLinks();
  CmtmData data(model);
  RneaData<double> rnea(model);
  Eigen::MatrixXd Y(6, 10 * n), Yref(6, 10 * n);
  const VectorXd phi = modelInertialParameters(model);
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const State s = randomState(model, seed);
    computeCmtmDynamics(model, s, data);
    baseRegressor(model, data, Y);
    referenceInverseDynamics<double>(model, s.q, s.dq, s.ddq, VectorXd(), rnea);
    baseRegressor(model, rnea, Yref);
    EXPECT_LE(test::relativeError(Y * phi, rnea.fw), 1e-10) << "seed " << seed;
    EXPECT_LE(test::relativeError(Y, Yref), 1e-12) << "seed " << seed;
  }
}

TEST_P(Regressor, SeedGradientMatchesFiniteDifferencesAndJacobianRoute) {
  const Model model = loadVariant(std::get<0>(GetParam()), std::get<1>(GetParam()));
  const int n = model.numLinks();
  Rng rng(11);
  Eigen::MatrixXd W(6, 10 * n);
  for (int c = 0; c < W.cols(); ++c)
    for (int r = 0; r < 6; ++r) W(r, c) = rng.uniform(-1.0, 1.0);
  const State s = randomState(model, 5);
  CmtmData data(model);
  DgcData dgc(model);
  computeCmtmDerivatives(model, s, data);
  dgc.seeds.clear();
  const double h = addRegressorSeeds(model, data, W, dgc.seeds);
  JacobianRouteData route(model);
  route.seeds = dgc.seeds;
  jacobianRouteFromSeeds(model, data, route);
  dgcGradientFromSeeds(model, s, data, dgc);

  RneaData<double> rnea(model);
  Eigen::MatrixXd Y(6, 10 * n);
  EXPECT_NEAR(h, referenceContraction(model, s, VectorXd(), s.dq, s.ddq, W, rnea, Y), 1e-10 * std::max(1.0, std::abs(h)));
  const VectorXd fd = centralDifferences(s, [&](const VectorXd& delta, const VectorXd& dq, const VectorXd& ddq) {
    return referenceContraction(model, s, delta, dq, ddq, W, rnea, Y);
  });
  EXPECT_LE(test::relativeError(dgc.gradient, fd), 1e-6);
  EXPECT_LE(test::relativeError(dgc.gradient, route.gradient), 1e-10);
}

// The whole-body regressor's torque rows: Y_tau phi = the reference RNEA's joint torques (all but a free root's).
TEST_P(Regressor, TorqueRowsTimesParametersAreTheReferenceTorques) {
  const Model model = loadVariant(std::get<0>(GetParam()), std::get<1>(GetParam()));
  const int n = model.numLinks(), rows = torqueRegressorRows(model);
  const int first = (model.link(0).type == JointType::Free) ? model.link(0).nv : 0;
  ASSERT_EQ(rows, model.nv() - first);
  CmtmData data(model);
  RneaData<double> rnea(model);
  Eigen::MatrixXd Y(6, 10 * n), Yt(rows, 10 * n), Yref(6, 10 * n), Ytref(rows, 10 * n);
  const VectorXd phi = modelInertialParameters(model);
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const State s = randomState(model, seed);
    computeCmtmDynamics(model, s, data);
    baseRegressor(model, data, Y);
    torqueRegressor(model, data, Y, Yt);
    referenceInverseDynamics<double>(model, s.q, s.dq, s.ddq, VectorXd(), rnea);
    baseRegressor(model, rnea, Yref);
    torqueRegressor(model, rnea, s.q, Yref, Ytref);
    EXPECT_LE(test::relativeError(Yt * phi, rnea.tau.tail(rows)), 1e-10) << "seed " << seed;
    EXPECT_LE(test::relativeError(Yt, Ytref), 1e-12) << "seed " << seed;
  }
}

// d/dxi (<WB, Y_B> + <Wt, Y_tau>) by one DGC pass (the torque rows' seeds folded into WB, pose seeds and direct q
// partials) against central FD of the reference regressors and the Jacobian route.
TEST_P(Regressor, WholeBodySeedGradientMatchesFiniteDifferencesAndJacobianRoute) {
  const Model model = loadVariant(std::get<0>(GetParam()), std::get<1>(GetParam()));
  const int n = model.numLinks(), nv = model.nv(), rows = torqueRegressorRows(model);
  Rng rng(12);
  Eigen::MatrixXd W0(6, 10 * n), Wt(rows, 10 * n);
  for (int c = 0; c < 10 * n; ++c) {
    for (int r = 0; r < 6; ++r) W0(r, c) = rng.uniform(-1.0, 1.0);
    for (int r = 0; r < rows; ++r) Wt(r, c) = rng.uniform(-1.0, 1.0);
  }
  const State s = randomState(model, 6);
  CmtmData data(model);
  DgcData dgc(model);
  computeCmtmDerivatives(model, s, data);
  Eigen::MatrixXd Y(6, 10 * n), Yt(rows, 10 * n), WB = W0;
  baseRegressor(model, data, Y);
  dgc.seeds.clear();
  VectorXd direct = VectorXd::Zero(3 * nv);
  const double ht = addTorqueRegressorSeeds(model, data, Y, Wt, s.q.data(), WB, dgc.seeds, direct.data());
  const double hb = addRegressorSeeds(model, data, WB, dgc.seeds) - (WB - W0).cwiseProduct(Y).sum();
  JacobianRouteData route(model);
  route.seeds = dgc.seeds;
  jacobianRouteFromSeeds(model, data, route);
  dgcGradientFromSeeds(model, s, data, dgc);
  const VectorXd by_dgc = dgc.gradient + direct, by_route = route.gradient + direct;

  RneaData<double> rnea(model);
  Eigen::MatrixXd Yr(6, 10 * n), Ytr(rows, 10 * n);
  const double h = referenceWholeBodyContraction(model, s, VectorXd(), s.dq, s.ddq, W0, Wt, rnea, Yr, Ytr);
  EXPECT_NEAR(hb + ht, h, 1e-10 * std::max(1.0, std::abs(h)));
  const VectorXd fd = centralDifferences(s, [&](const VectorXd& delta, const VectorXd& dq, const VectorXd& ddq) {
    return referenceWholeBodyContraction(model, s, delta, dq, ddq, W0, Wt, rnea, Yr, Ytr);
  });
  EXPECT_LE(test::relativeError(by_dgc, fd), 1e-6);
  EXPECT_LE(test::relativeError(by_dgc, by_route), 1e-10);
}

INSTANTIATE_TEST_SUITE_P(Models, Regressor,
                         ::testing::Combine(::testing::ValuesIn(test::allModelSpecs()), ::testing::Bool()),
                         [](const auto& info) {
                           return test::paramName(std::get<0>(info.param)) +
                                  (std::get<1>(info.param) ? "_floating" : "_fixed");
                         });
