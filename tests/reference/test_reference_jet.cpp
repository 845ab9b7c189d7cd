// The reference dynamics instantiate with ceres::Jet: dtau/dddq by forward-mode autodiff equals the mass matrix
// built from unit accelerations, and dtau/ddq by autodiff matches central differences.
#include <gtest/gtest.h>

#include <ceres/jet.h>

#include "dynamics/reference_dynamics_impl.hpp"
#include "test_support.hpp"
#include "cmtm/dynamics/inverse_dynamics.hpp"

using namespace cmtm;
using Jet = ceres::Jet<double, 4>;

namespace {

// Jacobian of tau w.r.t. dq (which = 0) or ddq (which = 1), seeding four coordinates per pass.
Eigen::MatrixXd jetJacobian(const Model& model, const State& s, int which) {
  RneaData<Jet> ws(model);
  const int nv = model.nv();
  Eigen::MatrixXd J(nv, nv);
  for (int k0 = 0; k0 < nv; k0 += 4) {
    VecX<Jet> dq = s.dq.cast<Jet>(), ddq = s.ddq.cast<Jet>();
    VecX<Jet>& seeded = which == 0 ? dq : ddq;
    for (int c = 0; c < 4 && k0 + c < nv; ++c) seeded[k0 + c].v[c] = 1.0;
    referenceInverseDynamics<Jet>(model, s.q, dq, ddq, VecX<Jet>(), ws);
    for (int i = 0; i < nv; ++i)
      for (int c = 0; c < 4 && k0 + c < nv; ++c) J(i, k0 + c) = ws.tau[i].v[c];
  }
  return J;
}

}  // namespace

TEST(ReferenceJet, AccelerationJacobianIsTheMassMatrix) {
  for (const char* spec : {"serial:6", "humanoid", "spherical:5:tangent"}) {
    const Model model = loadModel(spec);
    const State s = randomState(model, 91);
    EXPECT_LT(test::relativeError(jetJacobian(model, s, 1), test::massMatrixFromRnea(model, s.q)), 1e-13) << spec;
  }
}

TEST(ReferenceJet, VelocityJacobianMatchesCentralDifferences) {
  for (const char* spec : {"tree:10", "humanoid:tangent"}) {
    const Model model = loadModel(spec);
    const State s = randomState(model, 92);
    RneaData<double> data(model);
    Eigen::MatrixXd fd(model.nv(), model.nv());
    const double h = 1e-6;
    for (int k = 0; k < model.nv(); ++k) {
      State p = s, m = s;
      p.dq[k] += h;
      m.dq[k] -= h;
      const VectorXd tp = inverseDynamics(model, p, data);
      fd.col(k) = (tp - inverseDynamics(model, m, data)) / (2 * h);
    }
    EXPECT_LT(test::relativeError(jetJacobian(model, s, 0), fd), 1e-7) << spec;
  }
}
