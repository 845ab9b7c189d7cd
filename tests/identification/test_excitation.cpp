// Base parameters and the excitation criterion (docs/theory.md §10): the reduction keeps Y_B phi, a free rigid body
// has all ten parameters identifiable, the condition-number gradient of a matrix is its FD, and the gradient of
// kappa over a trajectory's samples by DGC matches central FD of the reference regressor and the Jacobian route.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "cmtm/core/random.hpp"
#include "cmtm/identification/excitation.hpp"
#include "cmtm/identification/regressor.hpp"
#include "cmtm/io/model_source.hpp"
#include "test_support.hpp"

using namespace cmtm;

namespace {

Model floating(const std::string& spec) {
  ModelOptions o;
  o.floating_base = true;
  return loadModel(spec, o);
}

// kappa from the reference RNEA's kinematics, sample `k` perturbed: the independent side of the FD check.
double referenceKappa(const Model& model, const BaseParameters& base, const std::vector<State>& states, int k,
                      const VectorXd& delta, const VectorXd& dq, const VectorXd& ddq) {
  const int K = static_cast<int>(states.size());
  RneaData<double> rnea(model);
  Eigen::MatrixXd Y(6 * K, 10 * model.numLinks()), Ybar(6 * K, base.rank());
  for (int i = 0; i < K; ++i) {
    const State& s = states[static_cast<size_t>(i)];
    if (i == k)
      referenceInverseDynamics<double>(model, s.q, dq, ddq, delta, rnea);
    else
      referenceInverseDynamics<double>(model, s.q, s.dq, s.ddq, VectorXd(), rnea);
    baseRegressor(model, rnea, Y.middleRows(6 * i, 6));
  }
  reducedRegressor(base, Y, Ybar);
  return conditionNumber(Ybar);
}

}  // namespace

TEST(BaseParameters, AFreeRigidBodyHasAllTen) {
  ModelBuilder b("body");
  LinkSpec body;
  body.name = "body";
  body.type = JointType::Free;
  body.param = Parameterization::Tangent;
  body.inertia.mass = 3.0;
  body.inertia.com = Vector3d(0.1, 0.05, -0.02);
  body.inertia.inertia_com << 0.2, 0.01, 0, 0.01, 0.3, 0.02, 0, 0.02, 0.25;
  b.addLink(body);
  const Model model = std::move(b).build();
  const BaseParameters base = computeBaseParameters(model);
  EXPECT_EQ(base.rank(), 10);
  // Every parameter is its own base parameter: K is a permutation of the identity.
  EXPECT_LE((base.combination * base.combination.transpose() - Eigen::MatrixXd::Identity(10, 10)).norm(), 1e-12);
}

TEST(BaseParameters, AFixedBaseLinkKeepsOnlyWhatGravityShows) {
  // One link welded to the world: only its weight acts, F = -m g and n = (c x (-m g)): m and the two horizontal
  // components of m c (gravity along z) are identifiable, the vertical one and the inertia are not.
  const Model model = loadModel("serial:1");
  ModelBuilder b("welded");
  LinkSpec link;
  link.name = "welded";
  link.inertia = model.link(0).inertia;
  b.addLink(link);
  EXPECT_EQ(computeBaseParameters(std::move(b).build()).rank(), 3);
}

TEST(BaseParameters, ReductionKeepsTheWrenchAtNewStates) {
  for (const char* spec : {"serial:5", "tree:8", "humanoid:tangent", "spherical:3"}) {
    const Model model = spec == std::string("humanoid:tangent") ? loadModel(spec) : floating(spec);
    const BaseParameters base = computeBaseParameters(model);
    ASSERT_GT(base.rank(), 0) << spec;
    const VectorXd phi = modelInertialParameters(model);
    const VectorXd theta = base.scale.cwiseInverse().asDiagonal() * (base.combination * phi);  // Ybar theta = Y phi
    CmtmData data(model);
    Eigen::MatrixXd Y(6, 10 * model.numLinks()), Ybar(6, base.rank());
    for (std::uint64_t seed = 1000; seed < 1005; ++seed) {
      computeCmtmDynamics(model, randomState(model, seed), data);
      baseRegressor(model, data, Y);
      reducedRegressor(base, Y, Ybar);
      EXPECT_LE(test::relativeError(Ybar * theta, Y * phi), 1e-9) << spec << " seed " << seed;
      EXPECT_LE(test::relativeError(Y * phi, data.fw), 1e-10) << spec;
    }
    // The reduced regressor is well conditioned on new random states: the reduction kept independent columns only.
    const int K = 60;
    std::vector<State> states;
    for (int k = 0; k < K; ++k) states.push_back(randomState(model, 5000 + static_cast<std::uint64_t>(k)));
    ExcitationData ex(model, base, K);
    const double kappa = excitationConditionNumber(model, base, states, GradientRoute::Dgc, ex);
    EXPECT_LT(kappa, 1e6) << spec << " rank " << base.rank();
  }
}

// Y_B stacked over `states` random states from `seed`, as computeBaseParameters forms it.
static Eigen::MatrixXd stackedRegressor(const Model& model, int states, std::uint64_t seed) {
  Eigen::MatrixXd Y(6 * states, 10 * model.numLinks());
  CmtmData data(model);
  for (int k = 0; k < states; ++k) {
    computeCmtmDynamics(model, randomState(model, seed + static_cast<std::uint64_t>(k)), data);
    baseRegressor(model, data, Y.middleRows(6 * k, 6));
  }
  return Y;
}

TEST(BaseParameters, AColumnPermutationOfTheRegressorChoosesTheSameParameters) {
  // The pivots of the reduction do not depend on the order of the columns (the links' order in a model): ties,
  // which after the 1/RMS scaling every first step is, go to the parameter first by label.
  for (const char* spec : {"humanoid:tangent", "tree:8"}) {
    const Model model = spec == std::string("humanoid:tangent") ? loadModel(spec) : floating(spec);
    const int p = 10 * model.numLinks();
    const Eigen::MatrixXd Y = stackedRegressor(model, 60, 1);
    const std::vector<int> tie = parameterTieOrder(model);
    const BaseParameters base = baseParametersFromRegressor(Y, tie);
    ASSERT_EQ(base.rank(), computeBaseParameters(model).rank()) << spec;
    std::vector<int> perm(static_cast<size_t>(p));
    for (int c = 0; c < p; ++c) perm[static_cast<size_t>(c)] = c;
    std::mt19937_64 engine(7);
    std::shuffle(perm.begin(), perm.end(), engine);
    Eigen::MatrixXd Yp(Y.rows(), p);
    std::vector<int> tie_p(static_cast<size_t>(p)), identity(static_cast<size_t>(p));
    for (int c = 0; c < p; ++c) {
      Yp.col(c) = Y.col(perm[static_cast<size_t>(c)]);
      tie_p[static_cast<size_t>(c)] = tie[static_cast<size_t>(perm[static_cast<size_t>(c)])];
      identity[static_cast<size_t>(c)] = c;
    }
    const BaseParameters base_p = baseParametersFromRegressor(Yp, tie_p);
    ASSERT_EQ(base_p.rank(), base.rank()) << spec;
    for (int i = 0; i < base.rank(); ++i) {
      EXPECT_EQ(perm[static_cast<size_t>(base_p.columns[static_cast<size_t>(i)])], base.columns[static_cast<size_t>(i)])
          << spec << " pivot " << i;
      EXPECT_DOUBLE_EQ(base_p.scale[i], base.scale[i]) << spec;
    }
    for (int c = 0; c < p; ++c)
      EXPECT_LE((base_p.combination.col(c) - base.combination.col(perm[static_cast<size_t>(c)])).norm(), 1e-9) << spec;
    // The same kappa of the reduced regressor on new states.
    const Eigen::MatrixXd Z = stackedRegressor(model, 60, 900);
    Eigen::MatrixXd Zp(Z.rows(), p), Zbar(Z.rows(), base.rank()), Zbar_p(Z.rows(), base.rank());
    for (int c = 0; c < p; ++c) Zp.col(c) = Z.col(perm[static_cast<size_t>(c)]);
    reducedRegressor(base, Z, Zbar);
    reducedRegressor(base_p, Zp, Zbar_p);
    EXPECT_LE(std::abs(conditionNumber(Zbar_p) / conditionNumber(Zbar) - 1.0), 1e-9) << spec;
    // Control: ties broken by column position instead of label pick another first pivot, so the ties are real and
    // the test above can fail.
    const BaseParameters by_position = baseParametersFromRegressor(Yp, identity);
    EXPECT_NE(perm[static_cast<size_t>(by_position.columns[0])], base.columns[0]) << spec;
  }
}

TEST(ConditionNumber, GradientIsTheFiniteDifference) {
  Rng rng(3);
  Eigen::MatrixXd A(12, 5);
  for (int c = 0; c < 5; ++c)
    for (int r = 0; r < 12; ++r) A(r, c) = rng.uniform(-1, 1);
  Eigen::MatrixXd grad;
  const double kappa = conditionNumber(A, &grad);
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(A);
  EXPECT_NEAR(kappa, svd.singularValues()[0] / svd.singularValues()[4], 1e-12 * kappa);
  Eigen::MatrixXd fd(12, 5);
  const double h = 1e-6;
  for (int c = 0; c < 5; ++c)
    for (int r = 0; r < 12; ++r) {
      Eigen::MatrixXd P = A, M = A;
      P(r, c) += h;
      M(r, c) -= h;
      fd(r, c) = (conditionNumber(P) - conditionNumber(M)) / (2 * h);
    }
  EXPECT_LE(test::relativeError(grad, fd), 1e-7);
}

TEST(ConditionNumber, TheQrRouteAgreesWithTheSvd) {
  Rng rng(4);
  Eigen::MatrixXd A(300, 40);
  ConditionData ws;
  for (int c = 0; c < A.cols(); ++c)
    for (int r = 0; r < A.rows(); ++r) A(r, c) = rng.uniform(-1, 1) * (1.0 + c);  // kappa of a few hundred
  Eigen::MatrixXd grad;
  const double kappa = conditionNumber(A, &grad);
  ExtremeSingularPairs sv;
  EXPECT_NEAR(conditionNumberByQr(A, ws, sv), kappa, 1e-12 * kappa);
  const Eigen::MatrixXd by_qr = (A * sv.v_max * sv.v_max.transpose() / sv.sigma_max -
                                 kappa * A * sv.v_min * sv.v_min.transpose() / sv.sigma_min) / sv.sigma_min;
  EXPECT_LE(test::relativeError(by_qr, grad), 1e-9);
  // The tall-skinny QR over row blocks gives the same kappa and singular vectors (up to sign).
  for (int blocks : {1, 2, 3}) {
    ConditionData bw;
    ExtremeSingularPairs bs;
    prepareBlocks(blocks, 40, bw);
    for (int b = 0; b < blocks; ++b) factorBlock(A.middleRows(b * 300 / blocks, (b + 1) * 300 / blocks - b * 300 / blocks), b, bw);
    EXPECT_NEAR(conditionNumberOfBlocks(bw, bs), kappa, 1e-12 * kappa) << blocks << " blocks";
    EXPECT_NEAR(std::abs(bs.v_min.dot(sv.v_min)), 1.0, 1e-12);
    EXPECT_NEAR(std::abs(bs.v_max.dot(sv.v_max)), 1.0, 1e-12);
  }
  A.col(3) = 2.0 * A.col(7);  // rank deficient
  EXPECT_TRUE(std::isinf(conditionNumberByQr(A, ws, sv)));
}

// The extreme singular pairs (bidiagonalization, Golub-Kahan bisection, inverse iteration) against a full SVD on
// matrices with prescribed singular values: kappa from 10 to 1e8, the two smallest 1 % apart, and the largest two
// tied (sigma_max is still exact; its vector is not unique, so only the value is compared there).
TEST(ConditionNumber, ExtremePairsMatchAFullSvdUpToKappa1e8) {
  Rng rng(8);
  const int m = 250, r = 60;
  const auto orthonormal = [&](int rows, int cols) {
    Eigen::MatrixXd G(rows, cols);
    for (int c = 0; c < cols; ++c)
      for (int i = 0; i < rows; ++i) G(i, c) = rng.uniform(-1, 1);
    return Eigen::MatrixXd(Eigen::HouseholderQR<Eigen::MatrixXd>(G).householderQ() * Eigen::MatrixXd::Identity(rows, cols));
  };
  for (double kappa : {10.0, 1e4, 1e6, 1e8}) {
    for (bool tie : {false, true}) {
      VectorXd sigma(r);
      for (int i = 0; i < r; ++i) sigma[i] = std::pow(kappa, -static_cast<double>(i) / (r - 1));  // 1 ... 1/kappa
      sigma[r - 2] = 1.01 * sigma[r - 1];
      if (tie) sigma[1] = sigma[0];
      const Eigen::MatrixXd A = orthonormal(m, r) * sigma.asDiagonal() * orthonormal(r, r).transpose();
      Eigen::BDCSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeThinV);
      ConditionData ws;
      ExtremeSingularPairs p;
      const double k = conditionNumberByQr(A, ws, p);
      EXPECT_NEAR(k / kappa, 1.0, 1e-14 * kappa) << kappa;  // A itself is exact only to eps kappa
      EXPECT_NEAR(p.sigma_max, svd.singularValues()[0], 1e-14);
      EXPECT_NEAR(p.sigma_min / svd.singularValues()[r - 1], 1.0, 1e-14 * kappa);
      EXPECT_NEAR(std::abs(p.v_min.dot(svd.matrixV().col(r - 1))), 1.0, 1e-12 * kappa) << kappa;
      if (!tie) {
        EXPECT_NEAR(std::abs(p.v_max.dot(svd.matrixV().col(0))), 1.0, 1e-12) << kappa;
      }
      EXPECT_NEAR((A * p.v_min).norm() / p.sigma_min, 1.0, 1e-14 * kappa);
    }
  }
}

TEST(Excitation, GradientMatchesFiniteDifferencesAndTheJacobianRoute) {
  for (const char* spec : {"serial:3", "spherical:2:tangent"}) {
    const Model model = floating(spec);
    const int nv = model.nv();
    const BaseParameters base = computeBaseParameters(model);
    const int K = (base.rank() + 5) / 6 + 3;  // 6 K rows > r: a tall stacked regressor
    std::vector<State> states;
    for (int k = 0; k < K; ++k) states.push_back(randomState(model, 77 + static_cast<std::uint64_t>(k)));
    ExcitationData ex(model, base, K);
    Eigen::MatrixXd by_dgc(3 * nv, K), by_jacobians(3 * nv, K);
    const double kappa = excitationConditionNumber(model, base, states, GradientRoute::Dgc, ex, &by_dgc);
    const double kappa_j = excitationConditionNumber(model, base, states, GradientRoute::Jacobian, ex, &by_jacobians);
    EXPECT_DOUBLE_EQ(kappa, kappa_j);
    EXPECT_NEAR(kappa, referenceKappa(model, base, states, -1, VectorXd(), VectorXd(), VectorXd()), 1e-9 * kappa);
    Eigen::MatrixXd fd(3 * nv, K);
    const double step = 1e-6;
    VectorXd delta(nv), dq, ddq;
    for (int k = 0; k < K; ++k)
      for (int c = 0; c < 3 * nv; ++c) {
        const int part = c / nv, i = c % nv;
        double value[2];
        for (int side = 0; side < 2; ++side) {
          const State& s = states[static_cast<size_t>(k)];
          delta.setZero();
          dq = s.dq;
          ddq = s.ddq;
          (part == 0 ? delta : part == 1 ? dq : ddq)[i] += side == 0 ? step : -step;
          value[side] = referenceKappa(model, base, states, k, delta, dq, ddq);
        }
        fd(c, k) = (value[0] - value[1]) / (2 * step);
      }
    EXPECT_LE(test::relativeError(by_dgc, fd) , 1e-6) << spec << " kappa " << kappa;
    EXPECT_LE(test::relativeError(by_dgc, by_jacobians), 1e-10) << spec;
  }
}
