#include "cmtm/io/urdf_loader.hpp"

#include <algorithm>
#include <cmath>
#include <console_bridge/console.h>
#include <fstream>
#include <sstream>
#include <unordered_set>
#include <urdf_parser/urdf_parser.h>

#include "cmtm/core/error.hpp"
#include "cmtm/io/input_file.hpp"
#include "core/utf8.hpp"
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
        // urdfdom reads a missing lower or upper as 0, so lower == upper is "not given"; lower > upper is an error
        // (ModelBuilder refuses it from every source; it was dropped here without a word).
        if (j.type != urdf::Joint::CONTINUOUS && l.lower != l.upper) nb.spec.limits.lower = l.lower, nb.spec.limits.upper = l.upper;
        if (l.velocity != 0.0) nb.spec.limits.velocity = l.velocity;
        if (l.effort != 0.0) nb.spec.limits.effort = l.effort;
      }
      nb.spec.inertia = toInertia(*child);
      bodies.push_back(nb);
      stack.push_back({child.get(), static_cast<int>(bodies.size()) - 1, Pose3d::identity(), 0});
    }
  }
};

// The deepest element nesting of an XML text, scanned without building it. tinyxml parses elements recursively and
// overflows the stack on a few ten thousand nested elements; a URDF needs fewer than ten. The scan follows
// tinyxml 2.6's own rules for where a construct ends, and where they could be read two ways it ends the construct
// at the earliest point (so that elements are over-counted, never hidden): comments end at "-->" and CDATA at "]]>"
// (as in every XML parser); a processing instruction, a declaration, a DOCTYPE and anything else starting "<?" or
// "<!" at the first '>' (tinyxml's TiXmlUnknown; a scan to "?>" hid 50000 nested elements inside "<?p > ... ?>");
// in a start tag, a quote opens an attribute value only right after '=' and optional space.
size_t xmlNestingDepth(const std::string& xml) {
  size_t depth = 0, deepest = 0;
  const auto skipPast = [&xml](size_t from, const char* end) {
    const size_t at = xml.find(end, from);
    return at == std::string::npos ? xml.size() : at + std::char_traits<char>::length(end);
  };
  const auto isSpace = [](char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; };
  for (size_t i = xml.find('<'); i < xml.size(); i = xml.find('<', i)) {
    if (xml.compare(i, 4, "<!--") == 0) {
      i = skipPast(i + 4, "-->");
    } else if (xml.compare(i, 9, "<![CDATA[") == 0) {
      i = skipPast(i + 9, "]]>");
    } else if (xml.compare(i, 2, "<?") == 0 || xml.compare(i, 2, "<!") == 0) {
      i = skipPast(i + 2, ">");
    } else if (xml.compare(i, 2, "</") == 0) {
      if (depth > 0) --depth;
      i = skipPast(i + 2, ">");
    } else {
      char quote = 0;
      bool after_equals = false;
      size_t j = i + 1;
      for (; j < xml.size(); ++j) {
        const char c = xml[j];
        if (quote) {
          if (c == quote) quote = 0;
        } else if ((c == '"' || c == '\'') && after_equals) {
          quote = c, after_equals = false;
        } else if (c == '>') {
          break;
        } else if (c == '=') {
          after_equals = true;
        } else if (!isSpace(c)) {
          after_equals = false;
        }
      }
      if (j >= xml.size() || xml[j - 1] != '/') deepest = std::max(deepest, ++depth);
      i = j + 1;
    }
  }
  return deepest;
}

// Throws at the first numeric character reference that is not an XML character (XML 1.0 §2.2: #x9, #xA, #xD,
// #x20-#xD7FF, #xE000-#xFFFD, #x10000-#x10FFFF): tinyxml silently drops some (&#x110000;) and writes others as
// invalid UTF-8. Valid ones are decoded as UTF-8 (parseUrdf tells tinyxml the text is UTF-8).
void checkCharacterReferences(const std::string& xml, const std::string& source) {
  for (size_t i = xml.find("&#"); i != std::string::npos; i = xml.find("&#", i + 2)) {
    const size_t end = xml.find(';', i);
    const std::string ref = xml.substr(i, end == std::string::npos ? 12 : std::min<size_t>(end - i + 1, 24));
    const bool hex = i + 2 < xml.size() && (xml[i + 2] == 'x' || xml[i + 2] == 'X');
    const size_t first = i + (hex ? 3 : 2);
    unsigned long long code = 0;
    bool ok = end != std::string::npos && end > first && end - first <= 8;
    for (size_t k = first; ok && k < end; ++k) {
      const char c = xml[k];
      const int digit = c >= '0' && c <= '9' ? c - '0' : hex && c >= 'a' && c <= 'f' ? c - 'a' + 10 : hex && c >= 'A' && c <= 'F' ? c - 'A' + 10 : -1;
      if (digit < 0) ok = false;
      else code = code * (hex ? 16 : 10) + static_cast<unsigned>(digit);
    }
    ok = ok && (code == 0x9 || code == 0xA || code == 0xD || (code >= 0x20 && code <= 0xD7FF) ||
                (code >= 0xE000 && code <= 0xFFFD) || (code >= 0x10000 && code <= 0x10FFFF));
    if (!ok) {
      const size_t line = 1 + static_cast<size_t>(std::count(xml.begin(), xml.begin() + static_cast<std::ptrdiff_t>(i), '\n'));
      throw Error(source + ": invalid URDF: line " + std::to_string(line) + ": character reference '" + ref +
                  "' is not an XML character");
    }
  }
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
  checkCharacterReferences(xml, source);
  urdf::ModelInterfaceSharedPtr urdf_model;
  {
    CapturedLog log;
    try {
      // The text is UTF-8 (checked above); a byte-order mark tells tinyxml so even without an XML declaration,
      // which it otherwise reads as Latin-1 and writes &#233; as the single byte 0xE9.
      const char* bom = "\xEF\xBB\xBF";
      urdf_model = urdf::parseURDF(xml.compare(0, 3, bom) == 0 ? xml : bom + xml);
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
  return parseUrdf(readInputFile(path, "URDF"), path, options, warnings);
}

}  // namespace cmtm
