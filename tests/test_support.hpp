// Shared helpers of the test suite: the models every property is checked on, and small numeric utilities.
#pragma once

#include <cctype>

#include <string>
#include <vector>

#include "cmtm/dynamics/inverse_dynamics.hpp"
#include "cmtm/io/model_source.hpp"

namespace cmtm::test {

// Whether this is the sanitizer build (scripts/sanitize.sh): there an evaluation runs about ten times slower, so the
// long finite-difference sweeps check every 8th of the coordinates they check here (the same code paths, which is
// what the sanitizers look at; the normal build checks the numbers in full).
#ifdef CMTM_SANITIZED
inline constexpr bool kSanitized = true;
#else
inline constexpr bool kSanitized = false;
#endif
inline constexpr int sweepStride(int stride) { return kSanitized ? 8 * stride : stride; }

inline std::string fixture(const std::string& name) { return std::string(CMTM_FIXTURES_DIR) + "/" + name; }

// Model names covering every joint type and both parameterizations.
inline std::vector<std::string> allModelSpecs() {
  return {"serial:7",          "tree:12",           "tree:12:tangent",     "spherical:5",
          "spherical:5:tangent", "humanoid",        "humanoid:tangent",
          fixture("serial_arm.urdf"), fixture("branching_tree.urdf"), fixture("floating_quadruped.urdf"),
          fixture("branching_tree.json")};
}

// Max |a - b| / max(1, max |b|).
// A GoogleTest parameter name for a model spec or path: its file name with every non-alphanumeric character as '_'.
inline std::string paramName(const std::string& spec) {
  std::string n = spec.substr(spec.find_last_of('/') + 1);
  for (char& ch : n)
    if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
  return n;
}

inline double relativeError(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).cwiseAbs().maxCoeff() / std::max(1.0, b.cwiseAbs().maxCoeff());
}

// Joint-space mass matrix from unit accelerations: column k = tau(q, 0, e_k) - tau(q, 0, 0).
inline Eigen::MatrixXd massMatrixFromRnea(const Model& model, const VectorXd& q) {
  RneaData<double> data(model);
  State s{q, VectorXd::Zero(model.nv()), VectorXd::Zero(model.nv())};
  const VectorXd bias = inverseDynamics(model, s, data);
  Eigen::MatrixXd M(model.nv(), model.nv());
  for (int k = 0; k < model.nv(); ++k) {
    s.ddq.setZero();
    s.ddq[k] = 1.0;
    M.col(k) = inverseDynamics(model, s, data) - bias;
  }
  return M;
}

}  // namespace cmtm::test
