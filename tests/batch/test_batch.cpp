// Batch derivatives against the single calls they are made of: bitwise equal for every thread count (the states
// split into contiguous blocks, each worker on its own buffers), every joint type and both parameterizations; bad
// states are errors naming the first bad index before any work, and a non-finite result names the lowest failing
// state whatever the timing.
#include <gtest/gtest.h>

#include <limits>

#include "cmtm/batch/batch_derivatives.hpp"
#include "cmtm/core/error.hpp"
#include "cmtm/core/random.hpp"
#include "cmtm/derivatives/cmtm_derivatives.hpp"
#include "cmtm/dynamics/inverse_dynamics.hpp"
#include "cmtm/gradient/dgc.hpp"
#include "cmtm/gradient/hessian.hpp"
#include "cmtm/io/model_source.hpp"
#include "test_support.hpp"

using namespace cmtm;

namespace {

struct Batch {
  Eigen::MatrixXd Q, DQ, DDQ;
};

Batch randomBatch(const Model& model, int B, std::uint64_t seed) {
  Batch b{Eigen::MatrixXd(model.nq(), B), Eigen::MatrixXd(model.nv(), B), Eigen::MatrixXd(model.nv(), B)};
  for (int k = 0; k < B; ++k) {
    const State s = randomState(model, seed + static_cast<std::uint64_t>(k));
    b.Q.col(k) = s.q;
    b.DQ.col(k) = s.dq;
    b.DDQ.col(k) = s.ddq;
  }
  return b;
}

State stateOf(const Batch& b, int k) { return State{b.Q.col(k), b.DQ.col(k), b.DDQ.col(k)}; }

// A middle link with a moving joint (the figure joint of the other tests).
int middleJointLink(const Model& model) {
  for (int i = model.numLinks() / 2; i < model.numLinks(); ++i)
    if (model.link(i).nv > 0) return i;
  for (int i = 0; i < model.numLinks(); ++i)
    if (model.link(i).nv > 0) return i;
  return -1;
}

class BatchOnEveryModel : public ::testing::TestWithParam<std::string> {};

}  // namespace

TEST_P(BatchOnEveryModel, BitwiseEqualsTheSingleCallsForEveryThreadCount) {
  const Model model = loadModel(GetParam());
  const int nv = model.nv(), B = 13;  // not a multiple of the thread counts: blocks of unequal length
  const Batch in = randomBatch(model, B, 40);
  const int link = middleJointLink(model), rows = model.link(link).nv;
  const Cost cost = parseCost(model, validationCosts(model).back());  // the mixed cost of every family
  // The single calls, one state at a time.
  RneaData<double> rnea(model);
  CmtmData cmtm(model);
  DgcData dgc(model);
  HessianData hessian(model);
  Eigen::MatrixXd tau(nv, B), gradients(3 * nv, B), products(3 * nv, B), V(3 * nv, B);
  Rng rng(41);
  for (int i = 0; i < V.size(); ++i) V.data()[i] = rng.uniform(-1.0, 1.0);
  VectorXd values(B), hvp_values(B);
  std::vector<double> jacobians(static_cast<size_t>(B) * nv * 3 * nv), row_blocks(static_cast<size_t>(B) * rows * 3 * nv);
  for (int k = 0; k < B; ++k) {
    const State s = stateOf(in, k);
    tau.col(k) = inverseDynamics(model, s, rnea);
    computeCmtmDerivatives(model, s, cmtm);
    Eigen::Map<Eigen::MatrixXd> J(jacobians.data() + static_cast<size_t>(k) * nv * 3 * nv, nv, 3 * nv);
    torqueJacobian(model, cmtm, J);
    Eigen::Map<Eigen::MatrixXd> R(row_blocks.data() + static_cast<size_t>(k) * rows * 3 * nv, rows, 3 * nv);
    torqueRowAdjoint(model, s, link, cmtm, dgc, R);
    values[k] = dgcGradient(model, s, cost, cmtm, dgc);
    gradients.col(k) = dgc.gradient;
    hvp_values[k] = costHessianVector(model, s, cost, V.col(k), hessian);
    products.col(k) = hessian.hessian_vector;
  }
  for (int threads : {1, 2, 3}) {
    SCOPED_TRACE(threads);
    BatchDerivatives batch(model, threads);
    EXPECT_EQ(batch.threads(), threads);
    Eigen::MatrixXd tau_b(nv, B), gradients_b(3 * nv, B);
    VectorXd values_b(B);
    std::vector<double> jacobians_b(jacobians.size()), rows_b(row_blocks.size());
    batch.inverseDynamics(in.Q, in.DQ, in.DDQ, tau_b);
    batch.torqueJacobians(in.Q, in.DQ, in.DDQ, jacobians_b.data());
    batch.torqueRows(in.Q, in.DQ, in.DDQ, link, rows_b.data());
    batch.costGradients(in.Q, in.DQ, in.DDQ, cost, values_b, gradients_b);
    Eigen::MatrixXd products_b(3 * nv, B);
    VectorXd hvp_values_b(B);
    batch.costHessianVectors(in.Q, in.DQ, in.DDQ, cost, V, hvp_values_b, products_b);
    EXPECT_TRUE(products_b == products);
    EXPECT_TRUE(hvp_values_b == hvp_values);
    EXPECT_TRUE(tau_b == tau);
    EXPECT_TRUE(jacobians_b == jacobians);
    EXPECT_TRUE(rows_b == row_blocks);
    EXPECT_TRUE(values_b == values);
    EXPECT_TRUE(gradients_b == gradients);
    // Negative control: the comparison sees one changed state.
    Batch moved = in;
    moved.DQ(0, B - 1) += 1e-9;
    batch.inverseDynamics(moved.Q, moved.DQ, moved.DDQ, tau_b);
    EXPECT_FALSE(tau_b == tau);
  }
}

INSTANTIATE_TEST_SUITE_P(Models, BatchOnEveryModel, ::testing::ValuesIn(test::allModelSpecs()),
                         [](const auto& info) { return test::paramName(info.param); });

TEST(Batch, BadStatesAreErrorsNamingTheFirstIndexBeforeAnyWork) {
  const Model model = loadModel("humanoid:tangent");
  const int nv = model.nv(), B = 9;
  Batch in = randomBatch(model, B, 3);
  in.DQ(2, 6) = std::numeric_limits<double>::quiet_NaN();
  in.Q.col(7).setZero();  // a zero quaternion: not a rotation
  BatchDerivatives batch(model, 2);
  Eigen::MatrixXd tau = Eigen::MatrixXd::Constant(nv, B, 7.0);
  try {
    batch.inverseDynamics(in.Q, in.DQ, in.DDQ, tau);
    ADD_FAILURE() << "a NaN velocity was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("state 6: "), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("dq"), std::string::npos) << e.what();
  }
  EXPECT_TRUE((tau.array() == 7.0).all()) << "a state was evaluated before the check";
  EXPECT_THROW(batch.inverseDynamics(in.Q.leftCols(3), in.DQ, in.DDQ, tau), Error);  // B differs
  EXPECT_THROW(batch.torqueRows(in.Q, in.DQ, in.DDQ, 16, nullptr), Error);          // a fixed joint (camera)
  const Cost other = parseCost(loadModel("serial:3"), "torque");
  VectorXd values(B);
  Eigen::MatrixXd gradients(3 * nv, B);
  EXPECT_THROW(batch.costGradients(in.Q, in.DQ, in.DDQ, other, values, gradients), Error);  // another model's cost
  // A non-finite direction names its state, before any work.
  Batch good = randomBatch(model, B, 3);
  Eigen::MatrixXd V = Eigen::MatrixXd::Zero(3 * nv, B), products(3 * nv, B);
  V(1, 5) = std::numeric_limits<double>::infinity();
  try {
    batch.costHessianVectors(good.Q, good.DQ, good.DDQ, parseCost(model, "torque"), V, values, products);
    ADD_FAILURE() << "a non-finite direction was accepted";
  } catch (const BatchStateError& e) {
    EXPECT_EQ(e.state, 5);
  }
}

TEST(Batch, NonFiniteResultNamesTheLowestFailingState) {
  const Model model = loadModel("serial:6");
  const int nv = model.nv(), B = 12;
  Batch in = randomBatch(model, B, 5);
  in.DQ.col(9).setConstant(1e200);  // finite, but its velocity products overflow
  in.DQ.col(4).setConstant(1e200);
  for (int threads : {1, 2, 4}) {
    BatchDerivatives batch(model, threads);
    Eigen::MatrixXd tau(nv, B);
    try {
      batch.inverseDynamics(in.Q, in.DQ, in.DDQ, tau);
      ADD_FAILURE() << "an overflowing state gave a finite result";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("state 4: the result is not finite"), std::string::npos)
          << threads << " threads: " << e.what();
    }
  }
}
