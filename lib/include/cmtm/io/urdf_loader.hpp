// URDF loader (urdfdom). Revolute, continuous, prismatic, fixed and floating joints; fixed joints are merged into
// their parent body (inertia combined) and the merged link stays addressable as a Frame of the same name.
// The root link becomes link 0, attached to the world by a fixed joint, or by a free joint with floating_base.
#pragma once

#include <string>
#include <vector>

#include "cmtm/multibody/model.hpp"

namespace cmtm {

struct UrdfOptions {
  bool floating_base = false;  // put a free joint (tangent, Pinocchio's free-flyer convention) at the root
};

// Loads a URDF file. Throws cmtm::Error naming the file, the link or joint and the problem (malformed XML,
// missing <limit>, planar/unknown joints, negative mass, non-PSD inertia, NaN/Inf). Non-fatal notes (mimic joints
// loaded as independent joints) are appended to `warnings` when given.
Model loadUrdf(const std::string& path, const UrdfOptions& options = {}, std::vector<std::string>* warnings = nullptr);

// The same from a URDF string; `source` names it in messages.
Model parseUrdf(const std::string& xml, const std::string& source, const UrdfOptions& options = {},
                std::vector<std::string>* warnings = nullptr);

}  // namespace cmtm
