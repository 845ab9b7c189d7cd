// One semi-implicit Euler step, its Jacobians A and B and the discrete adjoint of a rollout against independent
// references: central finite differences of the step by the reference forward dynamics (mass matrix from the
// reference RNEA, dense Cholesky), ceres::Jet autodiff of the reference forward dynamics for the velocity rows, and
// finite differences of a whole rollout's cost. Every model covers every joint type and both parameterizations;
// spherical:5 adds joints at |phi| = 1e-3 and tangent joints at rotations near the identity.
#include <gtest/gtest.h>

#include "cmtm/core/error.hpp"
#include "cmtm/core/random.hpp"
#include "cmtm/derivatives/step_derivatives.hpp"
#include "cmtm/dynamics/inverse_dynamics.hpp"
#include "cmtm/io/model_source.hpp"
#include "cmtm/reference/autodiff.hpp"
#include "cmtm/reference/finite_difference.hpp"
#include "cmtm/multibody/configuration.hpp"
#include "cmtm/spatial/so3.hpp"
#include "test_support.hpp"

using namespace cmtm;
using cmtm::test::relativeError;

namespace {

constexpr double kStep = 0.01;  // the simulation's h: large enough that the h^2 terms of A matter

struct StepInput {
  VectorXd q, v, tau;
};
// A random state with torques near the model's own (RNEA of the random state plus noise); with small_angles every
// rotation sits 1e-3 from the identity (rotation vectors on J_r's series branch, quaternions near [0, 0, 0, 1]).
StepInput randomStepInput(const Model& model, std::uint64_t seed, bool small_angles = false) {
  State s = randomState(model, seed);
  if (small_angles)
    for (const Link& L : model.links()) {
      const bool rotation = L.type == JointType::Spherical || L.type == JointType::Free;
      if (!rotation) continue;
      const int at = L.q_index + (L.type == JointType::Free ? 3 : 0);
      const Vector3d phi = Vector3d(0.6, -0.48, 0.64).normalized() * 1e-3;
      if (L.param == Parameterization::Coordinates) {
        s.q.segment<3>(at) = phi;
      } else {
        const Eigen::Quaterniond r(Eigen::AngleAxisd(phi.norm(), phi.normalized()));
        s.q.segment<4>(at) << r.x(), r.y(), r.z(), r.w();
      }
    }
  RneaData<double> rnea(model);
  VectorXd tau = inverseDynamics(model, s, rnea);
  Rng rng(seed + 77);
  for (int k = 0; k < tau.size(); ++k) tau[k] += rng.uniform(-1, 1);
  return {s.q, s.dq, tau};
}

VectorXd randomVector(int n, std::uint64_t seed, double scale = 1.0) {
  Rng rng(seed);
  VectorXd x(n);
  for (int k = 0; k < n; ++k) x[k] = scale * rng.uniform(-1, 1);
  return x;
}

// The maps as nv x nv block-diagonal matrices.
struct DenseStepMaps {
  Eigen::MatrixXd Pq, Qv, Qa, Vv, Va;
};
DenseStepMaps densify(const Model& model, const EulerStepMaps& maps) {
  const int nv = model.nv();
  DenseStepMaps d;
  for (Eigen::MatrixXd* m : {&d.Pq, &d.Qv, &d.Qa, &d.Vv, &d.Va}) m->setZero(nv, nv);
  for (int i = 0; i < model.numLinks(); ++i) {
    const Link& L = model.link(i);
    const size_t u = static_cast<size_t>(i);
    const int k = L.v_index, n = L.nv;
    if (n == 0) continue;
    d.Pq.block(k, k, n, n) = maps.Pq[u].topLeftCorner(n, n);
    d.Qv.block(k, k, n, n) = maps.Qv[u].topLeftCorner(n, n);
    d.Qa.block(k, k, n, n) = maps.Qa[u].topLeftCorner(n, n);
    d.Vv.block(k, k, n, n) = maps.Vv[u].topLeftCorner(n, n);
    d.Va.block(k, k, n, n) = maps.Va[u].topLeftCorner(n, n);
  }
  return d;
}

}  // namespace

class StepOnEveryModel : public ::testing::TestWithParam<std::string> {};

TEST_P(StepOnEveryModel, ConfigurationDifferenceInvertsIntegration) {
  const Model model = loadModel(GetParam());
  const State s = randomState(model, 3);
  const VectorXd delta = randomVector(model.nv(), 4, 0.7);
  const VectorXd q1 = integrateConfiguration(model, s.q, delta);
  EXPECT_LT(relativeError(differenceConfiguration(model, s.q, q1), delta), 1e-12);
  EXPECT_NO_THROW(validateState(model, State{q1, s.dq, s.ddq}));  // quaternions stay unit
}

TEST_P(StepOnEveryModel, StepMapsMatchFiniteDifferencesOfTheKinematicHalf) {
  const Model model = loadModel(GetParam());
  const int nv = model.nv();
  for (bool small : {false, true}) {
    const StepInput in = randomStepInput(model, 6, small);
    const VectorXd ddq = randomVector(nv, 7, small ? 1e-1 : 30.0);
    EulerStepMaps maps;
    eulerStepMaps(model, in.v, ddq, kStep, maps);
    const DenseStepMaps M = densify(model, maps);
    VectorXd q_next, v_next;
    eulerStepKinematics(model, in.q, in.v, ddq, kStep, q_next, v_next);
    // Columns of [delta q | v | ddq] -> rows of [delta q' | v'], central differences.
    Eigen::MatrixXd fd(2 * nv, 3 * nv);
    const double e = 1e-6;
    for (int c = 0; c < 3 * nv; ++c) {
      const auto moved = [&](double sign) {
        const VectorXd d = VectorXd::Unit(nv, c % nv) * (sign * e);
        const VectorXd zero = VectorXd::Zero(nv);
        const int part = c / nv;
        VectorXd qn, vn;
        eulerStepKinematics(model, integrateConfiguration(model, in.q, part == 0 ? d : zero),
                            in.v + (part == 1 ? d : zero), ddq + (part == 2 ? d : zero), kStep, qn, vn);
        VectorXd out(2 * nv);
        out << differenceConfiguration(model, q_next, qn), vn;
        return out;
      };
      fd.col(c) = (moved(1) - moved(-1)) / (2 * e);
    }
    Eigen::MatrixXd analytic = Eigen::MatrixXd::Zero(2 * nv, 3 * nv);
    analytic.topLeftCorner(nv, nv) = M.Pq;
    analytic.block(0, nv, nv, nv) = M.Qv;
    analytic.block(0, 2 * nv, nv, nv) = M.Qa;
    analytic.block(nv, nv, nv, nv) = M.Vv;
    analytic.block(nv, 2 * nv, nv, nv) = M.Va;
    EXPECT_LT(relativeError(analytic, fd), 1e-8) << "small " << small;
    // Negative control: the free joint's transport term nu'^ J of dv'/domega' left out must be caught.
    bool has_tangent_free = false;
    EulerStepMaps wrong = maps;
    for (int i = 0; i < model.numLinks(); ++i) {
      const Link& L = model.link(i);
      if (L.type != JointType::Free || L.param != Parameterization::Tangent) continue;
      has_tangent_free = true;
      const VectorXd vn = v_next.segment(L.v_index, 6);
      wrong.Vv[static_cast<size_t>(i)].block<3, 3>(0, 3) -=
          kStep * skew<double>(Vector3d(vn.head<3>())) * rightJacobian<double>(Vector3d(kStep * vn.tail<3>()));
    }
    if (has_tangent_free) {
      const DenseStepMaps W = densify(model, wrong);
      EXPECT_GT(relativeError(W.Vv, fd.block(nv, nv, nv, nv)), 1e-4) << "small " << small;
    }
    // The transposed products are the transposes' products.
    const VectorXd gq = randomVector(nv, 8), gv = randomVector(nv, 9);
    VectorXd out_q(nv), out_v(nv), out_ddq(nv);
    eulerStepTransposedProducts(model, maps, gq, gv, out_q, out_v, out_ddq);
    EXPECT_LT(relativeError(out_q, M.Pq.transpose() * gq), 1e-13);
    EXPECT_LT(relativeError(out_v, M.Qv.transpose() * gq + M.Vv.transpose() * gv), 1e-13);
    EXPECT_LT(relativeError(out_ddq, M.Qa.transpose() * gq + M.Va.transpose() * gv), 1e-13);
  }
}

// A tangent free joint's step restated in world-frame quantities, MuJoCo's own variables (world linear velocity of
// the joint origin, body angular velocity): v_w = R nu, a_w = R (nudot + omega x nu) (the derivative of R nu),
// v_w' = v_w + h a_w, p' = p + h v_w', R' = R exp(h omega'^), nu' = R'^T v_w'.
TEST(SimulationStep, TangentFreeJointStepsLikeTheWorldFrameRule) {
  const Model model = loadModel("humanoid:tangent");
  const StepInput in = randomStepInput(model, 12);
  const VectorXd ddq = randomVector(model.nv(), 13, 5.0);
  VectorXd q_next, v_next;
  eulerStepKinematics(model, in.q, in.v, ddq, kStep, q_next, v_next);
  int checked = 0;
  for (const Link& L : model.links()) {
    if (L.type != JointType::Free || L.param != Parameterization::Tangent) continue;
    const int iq = L.q_index, k = L.v_index;
    const Eigen::Quaterniond r(in.q[iq + 6], in.q[iq + 3], in.q[iq + 4], in.q[iq + 5]);
    const Matrix3d R = r.normalized().toRotationMatrix();
    const Vector3d nu = in.v.segment<3>(k), omega = in.v.segment<3>(k + 3);
    const Vector3d v_world = R * nu, a_world = R * (ddq.segment<3>(k) + omega.cross(nu));
    const Vector3d omega_next = omega + kStep * ddq.segment<3>(k + 3);
    const Vector3d v_world_next = v_world + kStep * a_world;
    const Vector3d p_next = in.q.segment<3>(iq) + kStep * v_world_next;
    const double angle = kStep * omega_next.norm();
    const Matrix3d R_next = R * Eigen::AngleAxisd(angle, omega_next.normalized()).toRotationMatrix();
    const Eigen::Quaterniond r_next(q_next[iq + 6], q_next[iq + 3], q_next[iq + 4], q_next[iq + 5]);
    EXPECT_LT((q_next.segment<3>(iq) - p_next).norm(), 1e-14);
    EXPECT_LT((r_next.toRotationMatrix() - R_next).norm(), 1e-14);
    EXPECT_LT((v_next.segment<3>(k) - R_next.transpose() * v_world_next).norm(), 1e-12);
    EXPECT_LT((v_next.segment<3>(k + 3) - omega_next).norm(), 1e-14);
    ++checked;
  }
  EXPECT_EQ(checked, 1);
}

TEST_P(StepOnEveryModel, StepJacobiansMatchFiniteDifferencesAndAutodiff) {
  const Model model = loadModel(GetParam());
  const int nv = model.nv();
  StepDerivativesData data(model);
  for (bool small : {false, true}) {
    const StepInput in = randomStepInput(model, 11, small);
    computeStepDerivatives(model, in.q, in.v, in.tau, kStep, data);
    const JacobianResult fd = finiteDifferenceStepJacobian(model, in.q, in.v, in.tau, kStep);
    EXPECT_LT(relativeError(data.q_next, fd.value.head(model.nq())), 1e-12) << "small " << small;
    EXPECT_LT(relativeError(data.v_next, fd.value.tail(nv)), 1e-10) << "small " << small;
    Eigen::MatrixXd AB(2 * nv, 3 * nv);
    AB << data.A, data.B;
    EXPECT_LT(relativeError(AB, fd.jacobian), 1e-6) << "small " << small;
    // The velocity rows against autodiff of the reference forward dynamics through the step maps (themselves
    // checked by finite differences above): Va dFD + [0 Vv 0].
    const JacobianResult ad = autodiffForwardDynamicsJacobian(model, in.q, in.v, in.tau);
    const DenseStepMaps M = densify(model, data.maps);
    Eigen::MatrixXd velocity_rows = M.Va * ad.jacobian;
    velocity_rows.middleCols(nv, nv) += M.Vv;
    EXPECT_LT(relativeError(AB.bottomRows(nv), velocity_rows), 1e-11) << "small " << small;
    // Negative control: dropping the velocity's own identity (dv'/dv = h F_v, an explicit-rate confusion) must
    // fail the finite differences.
    Eigen::MatrixXd wrong = AB;
    wrong.bottomRows(nv).middleCols(nv, nv).diagonal().array() -= 1.0;
    EXPECT_GT(relativeError(wrong, fd.jacobian), 1e-3);
  }
}

static void checkRolloutAdjoint(const std::string& spec, Integrator integrator) {
  SCOPED_TRACE(integratorName(integrator));
  const Model model = loadModel(spec);
  const int nv = model.nv(), K = 4;
  const StepInput in = randomStepInput(model, 21);
  Eigen::MatrixXd taus(nv, K);
  for (int k = 0; k < K; ++k) taus.col(k) = in.tau + randomVector(nv, 30 + static_cast<std::uint64_t>(k));
  // l_k = 1/2 w_k |v_k|^2 + 1/2 sum over coordinate joints (q - 0.3)^2: exact in the delta convention, which is
  // additive there; tangent joints enter through the velocities.
  const RolloutStateCost cost = [&](int k, const VectorXd& q, const VectorXd& v, Eigen::Ref<VectorXd> gq,
                                    Eigen::Ref<VectorXd> gv) {
    const double w = 1.0 + k;
    double c = 0.5 * w * v.squaredNorm();
    gv = w * v;
    for (const Link& L : model.links())
      if (L.nv > 0 && L.param == Parameterization::Coordinates)
        for (int j = 0; j < L.nv; ++j) {
          const double e = q[L.q_index + j] - 0.3;
          c += 0.5 * e * e;
          gq[L.v_index + j] = e;
        }
    return c;
  };
  RolloutData data(model);
  VectorXd grad_start;
  Eigen::MatrixXd grad_taus;
  const double c = rolloutCostGradient(model, in.q, in.v, taus, kStep, cost, data, grad_start, grad_taus, integrator);
  // Finite differences of the rollout's cost, by the reference forward dynamics (simulateRollout uses ABA: its
  // agreement with the reference route is the forward-dynamics tests').
  AbaData aba(model);
  const auto rolloutCost = [&](const VectorXd& q0, const VectorXd& v0, const Eigen::MatrixXd& t) {
    Eigen::MatrixXd qs, vs, accelerations;
    simulateRollout(model, q0, v0, t, kStep, aba, qs, vs, accelerations, integrator);
    double total = 0;
    VectorXd gq(nv), gv(nv);
    for (int k = 1; k <= K; ++k) total += cost(k, qs.col(k), vs.col(k), gq, gv);
    return total;
  };
  EXPECT_NEAR(c, rolloutCost(in.q, in.v, taus), 1e-12 * std::max(1.0, std::abs(c)));
  const double e = 1e-6;
  VectorXd fd_start(2 * nv);
  Eigen::MatrixXd fd_taus(nv, K);
  for (int j = 0; j < nv; ++j) {
    const VectorXd d = VectorXd::Unit(nv, j) * e;
    fd_start[j] = (rolloutCost(integrateConfiguration(model, in.q, d), in.v, taus) -
                   rolloutCost(integrateConfiguration(model, in.q, -d), in.v, taus)) / (2 * e);
    fd_start[nv + j] = (rolloutCost(in.q, in.v + d, taus) - rolloutCost(in.q, in.v - d, taus)) / (2 * e);
    for (int k = 0; k < K; ++k) {
      Eigen::MatrixXd plus = taus, minus = taus;
      plus(j, k) += e;
      minus(j, k) -= e;
      fd_taus(j, k) = (rolloutCost(in.q, in.v, plus) - rolloutCost(in.q, in.v, minus)) / (2 * e);
    }
  }
  const double scale = std::max(1.0, fd_start.cwiseAbs().maxCoeff());
  EXPECT_LT((grad_start - fd_start).cwiseAbs().maxCoeff() / scale, 1e-6);
  EXPECT_LT((grad_taus - fd_taus).cwiseAbs().maxCoeff() / scale, 1e-6);
  // The same gradient by the chain of step Jacobians (lambda_k = A_k^T lambda_{k+1} + grad l_k): the adjoint sweep
  // must equal the product of the matrices it never forms.
  StepDerivativesData step(model);
  RungeKutta4DerivativesData rk4(model);
  VectorXd lq = VectorXd::Zero(nv), lv = VectorXd::Zero(nv), gq(nv), gv(nv);
  std::vector<VectorXd> lambdas(static_cast<size_t>(K + 1));
  Eigen::MatrixXd chain_taus(nv, K);
  VectorXd lambda(2 * nv);
  gq.setZero(), gv.setZero();
  cost(K, data.qs.col(K), data.vs.col(K), gq, gv);
  lambda << gq, gv;
  for (int k = K - 1; k >= 0; --k) {
    const Eigen::MatrixXd *A = &step.A, *B = &step.B;
    if (integrator == Integrator::RungeKutta4) {
      computeRungeKutta4Derivatives(model, data.qs.col(k), data.vs.col(k), taus.col(k), kStep, rk4);
      A = &rk4.A, B = &rk4.B;
    } else {
      computeStepDerivatives(model, data.qs.col(k), data.vs.col(k), taus.col(k), kStep, step);
    }
    chain_taus.col(k) = B->transpose() * lambda;
    lambda = (A->transpose() * lambda).eval();
    if (k > 0) {
      gq.setZero(), gv.setZero();
      cost(k, data.qs.col(k), data.vs.col(k), gq, gv);
      lambda.head(nv) += gq;
      lambda.tail(nv) += gv;
    }
  }
  EXPECT_LT(relativeError(grad_start, lambda), 1e-10);
  EXPECT_LT(relativeError(grad_taus, chain_taus), 1e-10);
}

// For both integrators: RK4's sweep is rungeKutta4VectorJacobian, reverse mode through the stages.
TEST_P(StepOnEveryModel, RolloutAdjointMatchesFiniteDifferencesAndTheStepJacobians) {
  for (Integrator integrator : {Integrator::SemiImplicitEuler, Integrator::RungeKutta4})
    checkRolloutAdjoint(GetParam(), integrator);
}

// The RK4 step and its forward-mode Jacobians against central finite differences of the same rule by the reference
// forward dynamics (four reference solves per evaluation), at random and near-identity rotations.
TEST_P(StepOnEveryModel, RungeKutta4JacobiansMatchFiniteDifferences) {
  const Model model = loadModel(GetParam());
  const int nv = model.nv();
  RungeKutta4DerivativesData data(model);
  StepDerivativesData euler(model);
  for (bool small : {false, true}) {
    const StepInput in = randomStepInput(model, 12, small);
    computeRungeKutta4Derivatives(model, in.q, in.v, in.tau, kStep, data);
    const JacobianResult fd =
        finiteDifferenceStepJacobian(model, in.q, in.v, in.tau, kStep, 1e-6, Integrator::RungeKutta4);
    EXPECT_LT(relativeError(data.q_next, fd.value.head(model.nq())), 1e-12) << "small " << small;
    EXPECT_LT(relativeError(data.v_next, fd.value.tail(nv)), 1e-10) << "small " << small;
    // The value path of the derivatives is the plain step's.
    AbaData aba(model);
    RungeKutta4Stages stages;
    VectorXd q_plain, v_plain;
    rungeKutta4Step(model, in.q, in.v, in.tau, kStep, aba, stages, q_plain, v_plain);
    EXPECT_EQ(q_plain, data.q_next);
    EXPECT_EQ(v_plain, data.v_next);
    Eigen::MatrixXd AB(2 * nv, 3 * nv);
    AB << data.A, data.B;
    EXPECT_LT(relativeError(AB, fd.jacobian), 1e-6) << "small " << small;
    // Negative controls: the Euler step's Jacobians at the same point (a first-order rule), and RK4's with the
    // velocity's own identity dropped, must both fail.
    computeStepDerivatives(model, in.q, in.v, in.tau, kStep, euler);
    Eigen::MatrixXd euler_AB(2 * nv, 3 * nv);
    euler_AB << euler.A, euler.B;
    EXPECT_GT(relativeError(euler_AB, fd.jacobian), 1e2 * relativeError(AB, fd.jacobian)) << "small " << small;
    Eigen::MatrixXd wrong = AB;
    wrong.bottomRows(nv).middleCols(nv, nv).diagonal().array() -= 1.0;
    EXPECT_GT(relativeError(wrong, fd.jacobian), 1e-3);
  }
}

INSTANTIATE_TEST_SUITE_P(Models, StepOnEveryModel, ::testing::ValuesIn(test::allModelSpecs()),
                         [](const auto& info) { return test::paramName(info.param); });

// The tableau: on a chain of hinges (a vector space, where MuJoCo's rule is the classic RK4) one step's error against
// 64 steps of h/64 falls by about 2^5 when h halves (local error O(h^5)); Euler's by about 2^2.
TEST(SimulationStep, RungeKutta4IsFourthOrderOnCoordinates) {
  const Model model = loadModel("serial:5");
  const StepInput in = randomStepInput(model, 3);
  AbaData aba(model);
  RungeKutta4Stages stages;
  const auto error = [&](double h, Integrator integrator) {
    VectorXd q1, v1, q_fine = in.q, v_fine = in.v, qn, vn;
    if (integrator == Integrator::RungeKutta4)
      rungeKutta4Step(model, in.q, in.v, in.tau, h, aba, stages, q1, v1);
    else
      semiImplicitEulerStep(model, in.q, in.v, in.tau, h, aba, q1, v1);
    for (int k = 0; k < 64; ++k) {
      rungeKutta4Step(model, q_fine, v_fine, in.tau, h / 64, aba, stages, qn, vn);
      q_fine = qn;
      v_fine = vn;
    }
    return std::max((q1 - q_fine).cwiseAbs().maxCoeff(), (v1 - v_fine).cwiseAbs().maxCoeff());
  };
  const double rk_ratio = error(0.02, Integrator::RungeKutta4) / error(0.01, Integrator::RungeKutta4);
  const double euler_ratio = error(0.02, Integrator::SemiImplicitEuler) / error(0.01, Integrator::SemiImplicitEuler);
  EXPECT_GT(rk_ratio, 24.0);
  EXPECT_LT(rk_ratio, 40.0);
  EXPECT_GT(euler_ratio, 3.0);
  EXPECT_LT(euler_ratio, 5.0);
}

TEST(SimulationStep, BadStepSizeIsAnError) {
  const Model model = loadModel("serial:3");
  const StepInput in = randomStepInput(model, 1);
  AbaData aba(model);
  StepDerivativesData data(model);
  VectorXd qn, vn;
  for (double h : {0.0, -1e-3, std::nan(""), std::numeric_limits<double>::infinity()}) {
    EXPECT_THROW(semiImplicitEulerStep(model, in.q, in.v, in.tau, h, aba, qn, vn), Error) << h;
    EXPECT_THROW(computeStepDerivatives(model, in.q, in.v, in.tau, h, data), Error) << h;
    RungeKutta4Stages stages;
    RungeKutta4DerivativesData rk(model);
    EXPECT_THROW(rungeKutta4Step(model, in.q, in.v, in.tau, h, aba, stages, qn, vn), Error) << h;
    EXPECT_THROW(computeRungeKutta4Derivatives(model, in.q, in.v, in.tau, h, rk), Error) << h;
  }
  try {
    semiImplicitEulerStep(model, in.q, in.v, in.tau, 0.0, aba, qn, vn);
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("h:"), std::string::npos) << e.what();
  }
}

TEST(SimulationStep, RolloutErrorsNameTheStepAndTheField) {
  const Model model = loadModel("serial:3");
  const StepInput in = randomStepInput(model, 1);
  AbaData aba(model);
  Eigen::MatrixXd qs, vs, accelerations;
  Eigen::MatrixXd taus = Eigen::MatrixXd::Zero(model.nv(), 3);
  taus(1, 2) = std::nan("");
  try {
    simulateRollout(model, in.q, in.v, taus, kStep, aba, qs, vs, accelerations);
    ADD_FAILURE() << "a NaN torque was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("rollout step 2"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("tau"), std::string::npos) << e.what();
  }
  EXPECT_THROW(simulateRollout(model, in.q, in.v, Eigen::MatrixXd::Zero(2, 3), kStep, aba, qs, vs, accelerations), Error);
}
