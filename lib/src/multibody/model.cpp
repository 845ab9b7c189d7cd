#include "cmtm/multibody/model.hpp"

#include <algorithm>

#include <Eigen/Eigenvalues>
#include <cmath>

#include "cmtm/core/error.hpp"
#include "cmtm/core/parse.hpp"
#include "core/utf8.hpp"

namespace cmtm {

const char* toString(JointType type) {
  switch (type) {
    case JointType::Revolute: return "revolute";
    case JointType::Prismatic: return "prismatic";
    case JointType::Fixed: return "fixed";
    case JointType::Spherical: return "spherical";
    case JointType::Free: return "free";
  }
  return "unknown";
}

const char* toString(Parameterization param) {
  return param == Parameterization::Tangent ? "tangent" : "coordinates";
}

std::optional<JointType> parseJointType(const std::string& name) {
  if (name == "revolute" || name == "continuous") return JointType::Revolute;
  if (name == "prismatic") return JointType::Prismatic;
  if (name == "fixed") return JointType::Fixed;
  if (name == "spherical") return JointType::Spherical;
  if (name == "free" || name == "floating") return JointType::Free;
  return std::nullopt;
}

std::optional<Parameterization> parseParameterization(const std::string& name) {
  if (name == "coordinates" || name == "coord") return Parameterization::Coordinates;
  if (name == "tangent") return Parameterization::Tangent;
  return std::nullopt;
}

int jointNv(JointType type) {
  switch (type) {
    case JointType::Revolute:
    case JointType::Prismatic: return 1;
    case JointType::Fixed: return 0;
    case JointType::Spherical: return 3;
    case JointType::Free: return 6;
  }
  return 0;
}

int jointNq(JointType type, Parameterization param) {
  const bool tangent = param == Parameterization::Tangent;
  switch (type) {
    case JointType::Spherical: return tangent ? 4 : 3;
    case JointType::Free: return tangent ? 7 : 6;
    default: return jointNv(type);
  }
}

double Model::totalMass() const {
  double m = 0.0;
  for (const Link& l : links_) m += l.inertia.mass;
  return m;
}

int Model::findLink(const std::string& name) const {
  const auto it = link_by_name_.find(name);
  return it == link_by_name_.end() ? -1 : it->second;
}

int Model::findJoint(const std::string& name) const {
  const auto it = joint_by_name_.find(name);
  return it == joint_by_name_.end() ? findLink(name) : it->second;
}

Frame Model::frame(const std::string& name) const {
  const int i = findLink(name);
  if (i >= 0) return Frame{name, i, Pose3d::identity()};
  for (const Frame& f : frames_)
    if (f.name == name) return f;
  throw Error("no link or frame named '" + name + "' in model '" + name_ + "'");
}

namespace {

// Names reach JSON output, whose writer throws on invalid UTF-8 (a URDF's &#233; once became a Latin-1 byte).
void requireUtf8Name(const std::string& name, const std::string& what) {
  if (const size_t at = firstInvalidUtf8(name); at != std::string::npos)
    throw Error(what + " is not valid UTF-8 text (byte " + std::to_string(at) + ")");
}

}  // namespace

void Model::requireOwnFingerprint(std::uint64_t fingerprint, const char* what) const {
  if (fingerprint != 0 && fingerprint != fingerprint_)
    throw Error(std::string(what) + " was made for another model than '" + name_ +
                "' (it holds that model's sizes and link indices: make it again for this model)");
}

void validateInertia(const RigidInertia& in) {
  if (!std::isfinite(in.mass) || !in.com.allFinite() || !in.inertia_com.allFinite())
    throw Error("inertial values must be finite (found NaN or Inf)");
  if (in.mass < 0.0) throw Error("negative mass " + std::to_string(in.mass));
  const Matrix3d& I = in.inertia_com;
  const double scale = std::max(1.0, I.cwiseAbs().maxCoeff());
  if ((I - I.transpose()).cwiseAbs().maxCoeff() > 1e-9 * scale)
    throw Error("inertia matrix is not symmetric");
  const Vector3d eig = Eigen::SelfAdjointEigenSolver<Matrix3d>(I, Eigen::EigenvaluesOnly).eigenvalues();  // ascending
  if (eig[0] < -1e-12 * scale)
    throw Error("inertia matrix is not positive semi-definite (smallest eigenvalue " + std::to_string(eig[0]) + ")");
}

std::string inertiaConsistencyWarning(const RigidInertia& in) {
  const Matrix3d& I = in.inertia_com;
  const double scale = std::max(1.0, I.cwiseAbs().maxCoeff());
  const Vector3d eig = Eigen::SelfAdjointEigenSolver<Matrix3d>(I, Eigen::EigenvaluesOnly).eigenvalues();  // ascending
  if (eig[0] + eig[1] >= eig[2] - 1e-12 * scale) return "";
  return "inertia violates the triangle inequality (principal moments " + formatNumber(eig[0]) + " + " +
         formatNumber(eig[1]) + " < " + formatNumber(eig[2]) + "): no rigid body has it";
}

void validatePose(const Pose3d& pose) {
  if (!pose.R.allFinite() || !pose.p.allFinite()) throw Error("origin must be finite (found NaN or Inf)");
  if ((pose.R.transpose() * pose.R - Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-9 || pose.R.determinant() < 0)
    throw Error("origin rotation is not a proper rotation matrix");
}

ModelBuilder::ModelBuilder(std::string name) { model_.name_ = std::move(name); }

ModelBuilder& ModelBuilder::setGravity(const Vector3d& g) {
  if (!g.allFinite()) throw Error("gravity must be finite");
  model_.gravity_ = g;
  return *this;
}

bool JointLimits::any() const {
  return !(lower == -std::numeric_limits<double>::infinity() && upper == std::numeric_limits<double>::infinity() &&
           velocity == std::numeric_limits<double>::infinity() && effort == std::numeric_limits<double>::infinity());
}

ModelBuilder& ModelBuilder::addLink(const LinkSpec& spec) {
  const std::string where = "link '" + spec.name + "'";
  if (spec.name.empty()) throw Error("link #" + std::to_string(model_.numLinks()) + ": empty name");
  requireUtf8Name(spec.name, "link #" + std::to_string(model_.numLinks()) + " name");
  requireUtf8Name(spec.joint_name, where + ": joint name");
  if (model_.findLink(spec.name) >= 0) throw Error(where + ": duplicate link name");
  if (model_.frame_names_.count(spec.name)) throw Error(where + ": name already used by a frame");
  Link link;
  link.name = spec.name;
  link.joint_name = spec.joint_name.empty() ? spec.name + "_joint" : spec.joint_name;
  // Fixed joints may share a name (they are not addressable as joints); a moving joint's name must be unique,
  // or torque:JOINT would silently pick one of them.
  if (model_.joint_by_name_.count(link.joint_name) &&
      (spec.type != JointType::Fixed || model_.moving_joint_names_.count(link.joint_name)))
    throw Error(where + ": duplicate joint name '" + link.joint_name + "'");
  if (!spec.parent.empty()) {
    link.parent = model_.findLink(spec.parent);
    if (link.parent < 0) throw Error(where + ": parent '" + spec.parent + "' is not defined before it");
  }
  link.type = spec.type;
  link.param = (spec.type == JointType::Spherical || spec.type == JointType::Free) ? spec.param
                                                                                    : Parameterization::Coordinates;
  try {
    validatePose(spec.offset);
    validateInertia(spec.inertia);
  } catch (const Error& e) {
    rethrowWithContext(where, e);
  }
  link.offset = spec.offset;
  if (spec.type == JointType::Revolute || spec.type == JointType::Prismatic) {
    // Normalized through its largest component, so that a huge but finite axis ([1e200, 1e200, 0]) does not
    // overflow the norm and silently become zero.
    const double scale = spec.axis.allFinite() ? spec.axis.cwiseAbs().maxCoeff() : 0.0;
    if (!(scale > 0.0) || (spec.axis / scale).norm() * scale < 1e-12)
      throw Error(where + ": joint '" + link.joint_name + "' has a zero or non-finite axis");
    link.axis = std::isfinite(spec.axis.squaredNorm()) ? spec.axis.normalized() : (spec.axis / scale).normalized();
    if (spec.type == JointType::Revolute)
      for (int k = 0; k < 3; ++k)
        if (link.axis[(k + 1) % 3] == 0.0 && link.axis[(k + 2) % 3] == 0.0) {
          link.axis_coordinate = k;
          link.axis = (link.axis[k] > 0 ? 1.0 : -1.0) * Vector3d::Unit(k);  // exactly +-1, whatever the rounding
        }
  }
  if (spec.limits.any()) {
    const JointLimits& l = spec.limits;
    const double inf = std::numeric_limits<double>::infinity();
    if (spec.type != JointType::Revolute && spec.type != JointType::Prismatic)
      throw Error(where + ": joint '" + link.joint_name + "': only revolute and prismatic joints have limits");
    if (std::isnan(l.lower) || std::isnan(l.upper) || !(l.lower <= l.upper) || l.lower == inf || l.upper == -inf)
      throw Error(where + ": joint '" + link.joint_name + "': limits need lower <= upper");
    if (!(l.velocity > 0) || !(l.effort > 0))
      throw Error(where + ": joint '" + link.joint_name + "': velocity and effort limits must be positive");
    link.limits = l;
  }
  link.inertia = spec.inertia;
  link.nq = jointNq(link.type, link.param);
  link.nv = jointNv(link.type);
  link.q_index = model_.nq_;
  link.v_index = model_.nv_;
  model_.nq_ += link.nq;
  model_.nv_ += link.nv;
  const int index = model_.numLinks();
  model_.link_by_name_.emplace(link.name, index);
  model_.joint_by_name_.emplace(link.joint_name, index);  // keeps the first link of a shared (fixed) joint name
  if (link.type != JointType::Fixed) model_.moving_joint_names_.insert(link.joint_name);
  if (link.parent >= 0)
    model_.links_[static_cast<size_t>(link.parent)].children.push_back(index);
  else
    model_.roots_.push_back(index);
  model_.links_.push_back(std::move(link));
  return *this;
}

ModelBuilder& ModelBuilder::addFrame(const std::string& name, const std::string& link, const Pose3d& offset) {
  const std::string where = "frame '" + name + "'";
  if (name.empty()) throw Error("frame with an empty name");
  requireUtf8Name(name, "frame name");
  if (model_.findLink(name) >= 0) throw Error(where + ": name already used by a link");
  if (model_.frame_names_.count(name)) throw Error(where + ": duplicate frame name");
  const int index = model_.findLink(link);
  if (index < 0) throw Error(where + ": unknown link '" + link + "'");
  try {
    validatePose(offset);
  } catch (const Error& e) {
    rethrowWithContext(where, e);
  }
  model_.frames_.push_back(Frame{name, index, offset});
  model_.frame_names_.insert(name);
  return *this;
}

Model ModelBuilder::build() && {
  if (model_.links_.empty()) throw Error("model '" + model_.name_ + "' has no links");
  // Depth-first tour with an explicit stack (no recursion, whatever the depth): enter time when a link is first
  // visited, exit time after its whole subtree.
  const size_t n = model_.links_.size();
  model_.tour_enter_.assign(n, 0);
  model_.tour_exit_.assign(n, 0);
  int clock = 0;
  std::vector<std::pair<int, size_t>> stack;  // (link, next child to visit)
  for (int root : model_.roots_) {
    model_.tour_enter_[static_cast<size_t>(root)] = clock++;
    stack.emplace_back(root, 0);
    while (!stack.empty()) {
      auto& [link, next] = stack.back();
      const std::vector<int>& children = model_.links_[static_cast<size_t>(link)].children;
      if (next < children.size()) {
        const int child = children[next++];
        model_.tour_enter_[static_cast<size_t>(child)] = clock++;
        stack.emplace_back(child, 0);
      } else {
        model_.tour_exit_[static_cast<size_t>(link)] = clock++;
        stack.pop_back();
      }
    }
  }
  // Subtree velocity runs leaf to root (children have larger indices): the own range and the children's runs,
  // sorted and merged where they touch.
  model_.subtree_runs_.assign(n, {});
  for (size_t i = n; i-- > 0;) {
    const Link& L = model_.links_[i];
    std::vector<Model::VelocityRun> runs;
    if (L.nv > 0) runs.push_back({L.v_index, L.v_index + L.nv});
    for (const int c : L.children) {
      const std::vector<Model::VelocityRun>& child = model_.subtree_runs_[static_cast<size_t>(c)];
      runs.insert(runs.end(), child.begin(), child.end());
    }
    std::sort(runs.begin(), runs.end(), [](const Model::VelocityRun& a, const Model::VelocityRun& b) { return a.begin < b.begin; });
    std::vector<Model::VelocityRun>& merged = model_.subtree_runs_[i];
    for (const Model::VelocityRun& r : runs) {
      if (!merged.empty() && merged.back().end == r.begin)
        merged.back().end = r.end;
      else
        merged.push_back(r);
    }
  }
  // FNV-1a over the structure, each field followed by a separator byte so that concatenations cannot collide.
  std::uint64_t h = 1469598103934665603ull;
  const auto mix = [&h](const std::string& bytes) {
    for (const char c : bytes) h = (h ^ static_cast<unsigned char>(c)) * 1099511628211ull;
    h = (h ^ 0xffu) * 1099511628211ull;
  };
  mix(model_.name_);
  for (const Link& L : model_.links_) {
    mix(L.name);
    mix(L.joint_name);
    mix(std::to_string(L.parent) + "/" + std::to_string(static_cast<int>(L.type)) + "/" +
        std::to_string(static_cast<int>(L.param)) + "/" + std::to_string(L.nq) + "/" + std::to_string(L.nv));
  }
  for (const Frame& f : model_.frames_) mix(f.name + "@" + std::to_string(f.link));
  model_.fingerprint_ = h;
  return std::move(model_);
}

}  // namespace cmtm

namespace cmtm {

RigidInertia transformInertia(const RigidInertia& in, const Pose3d& T) {
  return RigidInertia{in.mass, T.R * in.com + T.p, T.R * in.inertia_com * T.R.transpose()};
}

RigidInertia combineInertia(const RigidInertia& a, const RigidInertia& b) {
  const double m = a.mass + b.mass;
  if (m <= 0.0) return RigidInertia{0.0, Vector3d::Zero(), a.inertia_com + b.inertia_com};
  const Vector3d c = (a.mass * a.com + b.mass * b.com) / m;
  // Parallel-axis theorem for each part about the common COM: I + m (|d|^2 1 - d d^T) = I - m d^ d^.
  const Matrix3d Da = skew<double>(Vector3d(a.com - c)), Db = skew<double>(Vector3d(b.com - c));
  return RigidInertia{m, c, a.inertia_com - a.mass * Da * Da + b.inertia_com - b.mass * Db * Db};
}

LinkSpec linkSpec(const Model& model, int index) {
  const Link& L = model.link(index);
  LinkSpec s;
  s.name = L.name;
  s.parent = L.parent >= 0 ? model.link(L.parent).name : "";
  s.joint_name = L.joint_name;
  s.type = L.type;
  s.param = L.param;
  s.offset = L.offset;
  s.axis = L.axis;
  s.limits = L.limits;
  s.inertia = L.inertia;
  return s;
}

Model withFloatingBase(const Model& model, Parameterization param) {
  for (int r : model.roots())
    if (model.link(r).type == JointType::Free)
      throw Error("model '" + model.name() + "' is already free-floating (link '" + model.link(r).name + "')");
  ModelBuilder b(model.name());
  b.setGravity(model.gravity());
  const bool convert_root = model.roots().size() == 1 && model.link(model.roots()[0]).type == JointType::Fixed;
  std::string base;
  if (!convert_root) {
    LinkSpec s;
    s.name = base = "floating_base";
    s.joint_name = "root_joint";
    s.type = JointType::Free;
    s.param = param;
    b.addLink(s);
  }
  for (int i = 0; i < model.numLinks(); ++i) {
    LinkSpec s = linkSpec(model, i);
    if (s.parent.empty() && convert_root) {
      s.type = JointType::Free;
      s.param = param;
      s.joint_name = "root_joint";
    } else if (s.parent.empty()) {
      s.parent = base;
    }
    b.addLink(s);
  }
  for (const Frame& f : model.frames()) b.addFrame(f.name, model.link(f.link).name, f.offset);
  return std::move(b).build();
}

}  // namespace cmtm
