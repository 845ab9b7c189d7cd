// Shared by the trajectory commands (optimize, identify): the --gradient route and the coordinate labels of the
// CSV columns.
#pragma once

#include <string>
#include <vector>

#include "cmtm/core/error.hpp"
#include "cmtm/gradient/jacobian_route.hpp"
#include "cmtm/multibody/model.hpp"

namespace cmtm::cli {

inline GradientRoute parseRoute(const std::string& s) {
  if (s == "dgc") return GradientRoute::Dgc;
  if (s == "jacobian") return GradientRoute::Jacobian;
  throw Error("--gradient: unknown route '" + s + "' (expected dgc or jacobian)");
}

// Coordinate labels: the joint name for 1-DOF joints; "joint.x", ".y", ".z" for the rotation-vector components of
// a spherical joint; "joint.x" ... ".rz" for a free joint (position, then rotation vector).
inline std::vector<std::string> coordinateLabels(const Model& m) {
  std::vector<std::string> out;
  const char* axes[] = {"x", "y", "z", "rx", "ry", "rz"};
  for (const Link& L : m.links())
    for (int k = 0; k < L.nv; ++k)
      out.push_back(L.nv == 1 ? L.joint_name : L.joint_name + "." + axes[k]);
  return out;
}

}  // namespace cmtm::cli
