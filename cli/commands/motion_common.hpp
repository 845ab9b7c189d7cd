// Shared by the trajectory commands (optimize, identify): the --gradient route and the coordinate labels of the
// CSV columns.
#pragma once

#include <glog/logging.h>

#include <algorithm>
#include <chrono>
#include <sstream>

#include <fmt/format.h>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "cmtm/core/error.hpp"
#include "output/csv.hpp"
#include "cmtm/gradient/jacobian_route.hpp"
#include "cmtm/multibody/model.hpp"

namespace cmtm::cli {

// Ceres logs a warning whenever a Wolfe line search falls back to an Armijo step, which is routine here: errors only.
inline void quietCeresLogging() {
  if (!google::IsGoogleLoggingInitialized()) google::InitGoogleLogging("cmtm-bench");
  FLAGS_logtostderr = true;
  FLAGS_minloglevel = google::GLOG_ERROR;
}

inline GradientRoute parseRoute(const std::string& s) {
  if (s == "dgc") return GradientRoute::Dgc;
  if (s == "jacobian") return GradientRoute::Jacobian;
  throw Error("--gradient: unknown route '" + s + "' (expected dgc or jacobian)");
}

// Coordinate labels: the joint name for 1-DOF joints; "joint.x", ".y", ".z" for the rotation-vector components of
// a spherical joint; "joint.x" ... ".rz" for a free joint (position, then rotation vector).
// control_points.csv: a header "k,<coordinate labels>", then one row per B-spline control point, exact to the bit
// (what optimize and identify write, and simulate reads).
inline std::string controlPointsCsv(const Model& m, const Eigen::MatrixXd& control);

inline std::vector<std::string> coordinateLabels(const Model& m) {
  std::vector<std::string> out;
  const char* axes[] = {"x", "y", "z", "rx", "ry", "rz"};
  for (const Link& L : m.links())
    for (int k = 0; k < L.nv; ++k)
      out.push_back(L.nv == 1 ? L.joint_name : L.joint_name + "." + axes[k]);
  return out;
}

// The header line of control_points.csv (without its line break), shared by its writer and simulate's reader.
inline std::string controlPointsHeader(const Model& m) {
  std::string header = "k";
  for (const std::string& l : coordinateLabels(m)) header += "," + csvField(l);
  return header;
}

inline std::string controlPointsCsv(const Model& m, const Eigen::MatrixXd& control) {
  std::ostringstream cp;
  cp << controlPointsHeader(m) << "\n";
  for (int k = 0; k < control.rows(); ++k) {
    cp << k;
    for (int i = 0; i < control.cols(); ++i) cp << fmt::format(",{:.17g}", control(k, i));
    cp << "\n";
  }
  return cp.str();
}

// The thread speed-up of a trajectory problem, measured side by side: median seconds of `reps` DGC gradient
// evaluations at x with 1 thread and with `threads`, and whether the two gradients are bitwise equal.
struct ThreadTiming {
  int threads = 1;
  double seconds_1 = 0, seconds_n = 0;
  bool bitwise = false;
};
template <class Problem, class Scenario>
ThreadTiming timeThreads(const Scenario& scenario, int threads, const VectorXd& x, int reps = 5) {
  ThreadTiming t;
  VectorXd g[2];
  for (int k = 0; k < 2; ++k) {
    Problem p(scenario, k == 0 ? 1 : threads);
    if (k == 1) t.threads = p.threads();
    g[k].resize(p.numParameters());
    std::vector<double> s;
    for (int r = 0; r < reps; ++r) {
      const auto t0 = std::chrono::steady_clock::now();
      p.evaluate(x.data(), g[k].data(), GradientRoute::Dgc);
      s.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
    std::sort(s.begin(), s.end());
    (k == 0 ? t.seconds_1 : t.seconds_n) = s[s.size() / 2];
  }
  t.bitwise = g[0].size() == g[1].size() && std::equal(g[0].data(), g[0].data() + g[0].size(), g[1].data());
  return t;
}

}  // namespace cmtm::cli
