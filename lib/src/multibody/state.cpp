#include "cmtm/multibody/state.hpp"

#include <cmath>

#include "cmtm/core/error.hpp"
#include "cmtm/core/random.hpp"
#include "cmtm/spatial/so3.hpp"

namespace cmtm {

State neutralState(const Model& model) {
  State s{VectorXd::Zero(model.nq()), VectorXd::Zero(model.nv()), VectorXd::Zero(model.nv())};
  for (const Link& L : model.links()) {
    if (L.param != Parameterization::Tangent) continue;
    if (L.type == JointType::Spherical) s.q[L.q_index + 3] = 1.0;
    if (L.type == JointType::Free) s.q[L.q_index + 6] = 1.0;
  }
  return s;
}

namespace {

// A rotation vector of angle up to 3 rad. The angle is drawn before the direction, as GCC evaluated
// `unitVector() * uniform()` (right to left): the committed random states keep their numbers, and a clang build
// (which evaluated left to right) now draws the same ones.
Vector3d rotationVector(Rng& rng) {
  const double angle = rng.uniform(0.0, 3.0);
  const Vector3d axis = rng.unitVector();
  return axis * angle;
}

}  // namespace

State randomState(const Model& model, std::uint64_t seed) {
  Rng rng(seed);
  State s = neutralState(model);
  for (const Link& L : model.links()) {
    const int i = L.q_index;
    const bool tangent = L.param == Parameterization::Tangent;
    switch (L.type) {
      case JointType::Fixed: break;
      case JointType::Revolute: s.q[i] = rng.uniform(-M_PI, M_PI); break;
      case JointType::Prismatic: s.q[i] = rng.uniform(-0.5, 0.5); break;
      case JointType::Spherical:
        if (tangent)
          s.q.segment<4>(i) = rng.quaternion();
        else
          s.q.segment<3>(i) = rotationVector(rng);
        break;
      case JointType::Free:
        s.q.segment<3>(i) = rng.vector3(-1.0, 1.0);
        if (tangent)
          s.q.segment<4>(i + 3) = rng.quaternion();
        else
          s.q.segment<3>(i + 3) = rotationVector(rng);
        break;
    }
  }
  for (int k = 0; k < model.nv(); ++k) s.dq[k] = rng.uniform(-1.0, 1.0);
  for (int k = 0; k < model.nv(); ++k) s.ddq[k] = rng.uniform(-1.0, 1.0);
  return s;
}

namespace {
void checkVector(const VectorXd& x, const char* field, long expected) {
  if (x.size() != expected)
    throw Error(std::string("field '") + field + "': expected " + std::to_string(expected) + " values, got " +
                std::to_string(x.size()));
  for (long k = 0; k < x.size(); ++k)
    if (!std::isfinite(x[k])) throw Error(std::string("field '") + field + "[" + std::to_string(k) + "]' is not finite");
}

void checkConfiguration(const Model& model, const VectorXd& q) {
  checkVector(q, "q", model.nq());
  for (const Link& L : model.links()) {
    if (L.param != Parameterization::Tangent) continue;
    const int at = L.q_index + (L.type == JointType::Free ? 3 : 0);
    const double norm = q.segment<4>(at).norm();
    if (std::abs(norm - 1.0) > 1e-9)
      throw Error("field 'q[" + std::to_string(at) + ".." + std::to_string(at + 3) + "]': quaternion of joint '" +
                  L.joint_name + "' has norm " + std::to_string(norm) + ", not 1 (tolerance 1e-9)");
  }
}
}  // namespace

void validateState(const Model& model, const State& s) {
  checkVector(s.q, "q", model.nq());
  checkVector(s.dq, "dq", model.nv());
  checkVector(s.ddq, "ddq", model.nv());
  checkConfiguration(model, s.q);
}

void validateForwardDynamicsInput(const Model& model, const VectorXd& q, const VectorXd& dq, const VectorXd& tau) {
  checkVector(q, "q", model.nq());
  checkVector(dq, "dq", model.nv());
  checkVector(tau, "tau", model.nv());
  checkConfiguration(model, q);
}

}  // namespace cmtm
