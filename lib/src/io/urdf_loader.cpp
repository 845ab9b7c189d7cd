#include "cmtm/io/urdf_loader.hpp"

#include <algorithm>
#include <cmath>
#include <console_bridge/console.h>
#include <fstream>
#include <sstream>
#include <unordered_set>
#include <urdf_parser/urdf_parser.h>

#include "cmtm/core/error.hpp"
#include "io/json_read.hpp"
#include "cmtm/spatial/so3.hpp"

namespace cmtm {
namespace {

// Collects urdfdom's console_bridge messages while parsing, so that they become our error text instead of
// lines on the user's terminal.
class CapturedLog : public console_bridge::OutputHandler {
 public:
  CapturedLog() { console_bridge::useOutputHandler(this); }
  ~CapturedLog() override { console_bridge::restorePreviousOutputHandler(); }
  CapturedLog(const CapturedLog&) = delete;
  CapturedLog& operator=(const CapturedLog&) = delete;
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR) errors.push_back(text);
    else if (level == console_bridge::CONSOLE_BRIDGE_LOG_WARN) warnings.push_back(text);
  }
  std::string joined() const {
    std::string s;
    for (const std::string& m : errors) s += (s.empty() ? "" : "; ") + m;
    return s.empty() ? "urdfdom rejected the file" : s;
  }
  std::vector<std::string> errors, warnings;
};

Pose3d toPose(const urdf::Pose& p) {
  const Eigen::Vector4d q(p.rotation.x, p.rotation.y, p.rotation.z, p.rotation.w);
  return Pose3d{quaternionToRotation<double>(q / q.norm()), Vector3d(p.position.x, p.position.y, p.position.z)};
}

// The URDF <inertial> of a link, in the link frame; massless when absent.
RigidInertia toInertia(const urdf::Link& link) {
  if (!link.inertial) return RigidInertia{};
  const urdf::Inertial& in = *link.inertial;
  Matrix3d I;
  I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
  const RigidInertia local{in.mass, Vector3d::Zero(), I};
  try {
    validateInertia(local);
  } catch (const Error& e) {
    rethrowWithContext("link '" + link.name + "'", e);
  }
  return transformInertia(local, toPose(in.origin));
}

// One body of our model: a URDF link with a moving joint plus every link welded to it by fixed joints.
struct Body {
  LinkSpec spec;
  std::vector<std::pair<std::string, Pose3d>> frames;  // merged URDF links and their pose in this body
};

struct Builder {
  std::vector<Body> bodies;
  std::vector<std::string>* warnings;

  // Adds the subtree below URDF link `root` (the first body) in depth-first order, children in file order, with an
  // explicit stack (no recursion: a chain of any length cannot overflow the call stack). A link reached twice
  // (a cycle, or a link that is the child of two joints) is an error, not an endless walk.
  void build(const urdf::Link& root) {
    struct Frame {
      const urdf::Link* link;
      int body;
      Pose3d pose;  // of the link's frame in its body
      size_t next;  // next child joint to visit
    };
    std::unordered_set<const urdf::Link*> seen{&root};
    std::vector<Frame> stack{{&root, 0, Pose3d::identity(), 0}};
    while (!stack.empty()) {
      Frame& f = stack.back();
      if (f.next == f.link->child_joints.size()) {
        stack.pop_back();
        continue;
      }
      const urdf::Joint& j = *f.link->child_joints[f.next++];
      const urdf::Link& link = *f.link;
      const int body = f.body;
      const Pose3d pose = f.pose;  // copies: pushing onto the stack below invalidates f
      const urdf::LinkConstSharedPtr child = [&] {
        for (const urdf::LinkSharedPtr& c : link.child_links)
          if (c->name == j.child_link_name) return urdf::LinkConstSharedPtr(c);
        throw Error("joint '" + j.name + "': child link '" + j.child_link_name + "' not found");
      }();
      const std::string where = "joint '" + j.name + "'";
      if (!seen.insert(child.get()).second)
        throw Error(where + ": link '" + child->name + "' is reached a second time (the links form a cycle, or "
                    "the link is the child of two joints)");
      const Pose3d origin = toPose(j.parent_to_joint_origin_transform);
      if (!origin.p.allFinite() || !origin.R.allFinite()) throw Error(where + ": origin is not finite");
      if (j.mimic && warnings)
        warnings->push_back(where + " mimics '" + j.mimic->joint_name + "': loaded as an independent joint");
      const Pose3d child_pose = pose * origin;
      if (j.type == urdf::Joint::FIXED) {
        Body& b = bodies[static_cast<size_t>(body)];
        b.spec.inertia = combineInertia(b.spec.inertia, transformInertia(toInertia(*child), child_pose));
        b.frames.emplace_back(child->name, child_pose);
        stack.push_back({child.get(), body, child_pose, 0});
        continue;
      }
      Body nb;
      nb.spec.name = child->name;
      nb.spec.parent = bodies[static_cast<size_t>(body)].spec.name;
      nb.spec.joint_name = j.name;
      nb.spec.offset = child_pose;
      nb.spec.axis = Vector3d(j.axis.x, j.axis.y, j.axis.z);
      switch (j.type) {
        case urdf::Joint::REVOLUTE:
        case urdf::Joint::CONTINUOUS: nb.spec.type = JointType::Revolute; break;
        case urdf::Joint::PRISMATIC: nb.spec.type = JointType::Prismatic; break;
        case urdf::Joint::FLOATING:
          nb.spec.type = JointType::Free;
          nb.spec.param = Parameterization::Tangent;
          break;
        case urdf::Joint::PLANAR: throw Error(where + ": planar joints are not supported");
        default: throw Error(where + ": unknown joint type");
      }
      if ((nb.spec.type == JointType::Revolute || nb.spec.type == JointType::Prismatic) &&
          (!nb.spec.axis.allFinite() || nb.spec.axis.norm() < 1e-12))
        throw Error(where + ": axis is zero or not finite");
      if (j.limits && (j.type == urdf::Joint::REVOLUTE || j.type == urdf::Joint::CONTINUOUS ||
                       j.type == urdf::Joint::PRISMATIC)) {
        // A continuous joint has no position range; 0 for a velocity or an effort means "not given" in practice.
        const urdf::JointLimits& l = *j.limits;
        if (j.type != urdf::Joint::CONTINUOUS && l.lower < l.upper) nb.spec.limits.lower = l.lower, nb.spec.limits.upper = l.upper;
        if (l.velocity != 0.0) nb.spec.limits.velocity = l.velocity;
        if (l.effort != 0.0) nb.spec.limits.effort = l.effort;
      }
      nb.spec.inertia = toInertia(*child);
      bodies.push_back(nb);
      stack.push_back({child.get(), static_cast<int>(bodies.size()) - 1, Pose3d::identity(), 0});
    }
  }
};

// The offset of the first byte that breaks UTF-8 (a stray continuation byte, a truncated or overlong sequence, a
// NUL), or npos. tinyxml trusts a lead byte's length: a 4-byte lead at the end of the text made it read past the
// end of the buffer (found by fuzz_urdf; fixtures/fuzz/fuzz_urdf/).
size_t firstInvalidUtf8(const std::string& text) {
  const auto* s = reinterpret_cast<const unsigned char*>(text.data());
  const size_t n = text.size();
  for (size_t i = 0; i < n;) {
    const unsigned char c = s[i];
    if (c == 0) return i;
    size_t len = c < 0x80 ? 1 : (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xE ? 3 : (c >> 3) == 0x1E ? 4 : 0;
    if (len == 0 || (len == 2 && c < 0xC2) || (len == 4 && c > 0xF4) || i + len > n) return i;
    for (size_t k = 1; k < len; ++k)
      if ((s[i + k] >> 6) != 0x2) return i;
    if (len == 3 && ((c == 0xE0 && s[i + 1] < 0xA0) || (c == 0xED && s[i + 1] >= 0xA0))) return i;  // overlong, surrogate
    if (len == 4 && ((c == 0xF0 && s[i + 1] < 0x90) || (c == 0xF4 && s[i + 1] >= 0x90))) return i;  // overlong, > U+10FFFF
    i += len;
  }
  return std::string::npos;
}

// The deepest element nesting of an XML text, scanned without building it: comments, CDATA, processing
// instructions and declarations are skipped, quoted attribute values may contain '>'. tinyxml parses elements
// recursively and overflows the stack on a few ten thousand nested elements; a URDF needs fewer than ten.
size_t xmlNestingDepth(const std::string& xml) {
  size_t depth = 0, deepest = 0;
  const auto skipPast = [&xml](size_t from, const char* end) {
    const size_t at = xml.find(end, from);
    return at == std::string::npos ? xml.size() : at + std::char_traits<char>::length(end);
  };
  for (size_t i = xml.find('<'); i < xml.size(); i = xml.find('<', i)) {
    if (xml.compare(i, 4, "<!--") == 0) {
      i = skipPast(i + 4, "-->");
    } else if (xml.compare(i, 9, "<![CDATA[") == 0) {
      i = skipPast(i + 9, "]]>");
    } else if (xml.compare(i, 2, "<?") == 0) {
      i = skipPast(i + 2, "?>");
    } else if (xml.compare(i, 2, "<!") == 0) {
      i = skipPast(i + 2, ">");
    } else if (xml.compare(i, 2, "</") == 0) {
      if (depth > 0) --depth;
      i = skipPast(i + 2, ">");
    } else {
      char quote = 0;
      size_t j = i + 1;
      for (; j < xml.size(); ++j) {
        const char c = xml[j];
        if (quote) {
          if (c == quote) quote = 0;
        } else if (c == '"' || c == '\'') {
          quote = c;
        } else if (c == '>') {
          break;
        }
      }
      if (j >= xml.size() || xml[j - 1] != '/') deepest = std::max(deepest, ++depth);
      i = j + 1;
    }
  }
  return deepest;
}

}  // namespace

Model parseUrdf(const std::string& xml, const std::string& source, const UrdfOptions& options,
                std::vector<std::string>* warnings) {
  if (const size_t at = firstInvalidUtf8(xml); at != std::string::npos)
    throw Error(source + ": invalid URDF: not UTF-8 text (byte " + std::to_string(at) + " is " +
                (xml[at] == '\0' ? std::string("a NUL") : "not part of a valid UTF-8 sequence") + ")");
  constexpr size_t kMaxXmlDepth = 100;
  if (const size_t depth = xmlNestingDepth(xml); depth > kMaxXmlDepth)
    throw Error(source + ": invalid URDF: elements nested " + std::to_string(depth) + " deep (at most " +
                std::to_string(kMaxXmlDepth) + " accepted; a URDF needs fewer than ten)");
  urdf::ModelInterfaceSharedPtr urdf_model;
  {
    CapturedLog log;
    try {
      urdf_model = urdf::parseURDF(xml);
    } catch (const std::exception& e) {
      throw Error(source + ": invalid URDF: " + e.what());
    }
    // urdfdom sometimes logs an error yet returns a model (e.g. an unparsable mass becomes 0): never accept that.
    if (!urdf_model || !log.errors.empty()) throw Error(source + ": invalid URDF: " + log.joined());
    if (warnings)
      for (const std::string& w : log.warnings) warnings->push_back("urdfdom: " + w);
  }
  try {
    const urdf::LinkConstSharedPtr root = urdf_model->getRoot();
    if (!root) throw Error("no root link");
    Builder builder{{}, warnings};
    Body base;
    base.spec.name = root->name;
    base.spec.joint_name = "root_joint";
    base.spec.type = JointType::Fixed;
    base.spec.inertia = toInertia(*root);
    builder.bodies.push_back(base);
    builder.build(*root);

    ModelBuilder b(urdf_model->getName().empty() ? source : urdf_model->getName());
    for (const Body& body : builder.bodies) {
      try {
        b.addLink(body.spec);
      } catch (const Error& e) {
        rethrowWithContext("joint '" + body.spec.joint_name + "'", e);
      }
    }
    for (const Body& body : builder.bodies)
      for (const auto& [name, pose] : body.frames) b.addFrame(name, body.spec.name, pose);
    Model model = std::move(b).build();
    return options.floating_base ? withFloatingBase(model) : model;
  } catch (const Error& e) {
    rethrowWithContext(source, e);
  }
}

Model loadUrdf(const std::string& path, const UrdfOptions& options, std::vector<std::string>* warnings) {
  return parseUrdf(json_read::readTextFile(path, "URDF"), path, options, warnings);
}

}  // namespace cmtm
