// The tangent (Pinocchio) conventions of a state: the same robot built with rotation-vector joints and with
// quaternion joints must have the same torques at converted states (f = S^-T tau), and the conversion must come back.
#include <gtest/gtest.h>

#include "cmtm/core/error.hpp"
#include "cmtm/dynamics/inverse_dynamics.hpp"
#include "cmtm/multibody/generators.hpp"
#include "cmtm/multibody/tangent_state.hpp"

using namespace cmtm;

namespace {

struct Pair {
  const char* name;
  Model coordinates, tangent;
};

std::vector<Pair> pairs() {
  std::vector<Pair> out;
  out.push_back({"spherical:4", makeSphericalArm(4, 3), makeSphericalArm(4, 3, Parameterization::Tangent)});
  out.push_back({"humanoid", makeHumanoid(1), makeHumanoid(1, Parameterization::Tangent)});
  out.push_back({"tree:9", makeRandomTree(9, 5), makeRandomTree(9, 5, Parameterization::Tangent)});
  out.push_back({"spherical:3+free", withFloatingBase(makeSphericalArm(3, 2), Parameterization::Coordinates),
                 withFloatingBase(makeSphericalArm(3, 2, Parameterization::Tangent), Parameterization::Tangent)});
  return out;
}

double maxAbs(const VectorXd& x) { return x.cwiseAbs().maxCoeff(); }

}  // namespace

TEST(TangentState, TorquesOfTheQuaternionModelAtTheConvertedStateAreTheGeneralizedForces) {
  for (const Pair& p : pairs()) {
    SCOPED_TRACE(p.name);
    ASSERT_EQ(tangentNq(p.coordinates), p.tangent.nq());
    RneaData<double> rc(p.coordinates), rt(p.tangent);
    for (std::uint64_t seed : {1u, 2u, 3u}) {
      State s = randomState(p.coordinates, seed);
      if (seed == 3) s.q *= 1e-9;  // rotation vectors near zero
      const TangentState t = toTangentState(p.coordinates, s);
      const VectorXd tau = inverseDynamics(p.coordinates, s, rc);
      const VectorXd f = inverseDynamics(p.tangent, State{t.q, t.v, t.a}, rt);
      EXPECT_LE(maxAbs(toTangentTorque(p.coordinates, s.q, tau) - f), 1e-10 * (1 + maxAbs(f)));
      EXPECT_LE(maxAbs(fromTangentTorque(p.coordinates, s.q, f) - tau), 1e-10 * (1 + maxAbs(tau)));
    }
  }
}

TEST(TangentState, ComesBack) {
  for (const Pair& p : pairs()) {
    SCOPED_TRACE(p.name);
    const State s = randomState(p.coordinates, 7);  // |phi| < 3 < pi: the log gives the same rotation vectors
    const State back = fromTangentState(p.coordinates, toTangentState(p.coordinates, s));
    EXPECT_LE(maxAbs(back.q - s.q), 1e-12);
    EXPECT_LE(maxAbs(back.dq - s.dq), 1e-11);
    EXPECT_LE(maxAbs(back.ddq - s.ddq), 1e-10);
    // A tangent model's state is its own tangent state.
    const State st = randomState(p.tangent, 7);
    const TangentState tt = toTangentState(p.tangent, st);
    EXPECT_EQ(tt.q, st.q);
    EXPECT_EQ(tt.v, st.dq);
    EXPECT_EQ(tt.a, st.ddq);
  }
}

TEST(TangentState, BadInputNamesTheField) {
  const Model m = makeSphericalArm(2, 1);
  TangentState t = toTangentState(m, randomState(m, 1));
  t.q[1] += 0.1;
  try {
    fromTangentState(m, t);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("q: the quaternion of joint"), std::string::npos) << e.what();
  }
  t.q.conservativeResize(t.q.size() - 1);
  EXPECT_THROW(fromTangentState(m, t), Error);
}
