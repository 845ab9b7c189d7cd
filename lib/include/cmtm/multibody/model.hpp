// Immutable robot model: links in parent-before-child order, each with the joint that connects it to its
// parent (docs/theory.md §3.1). Built once by ModelBuilder, which validates every field; evaluation buffers live in the data objects of each algorithm (RneaData, CmtmData, ...).
#pragma once

#include <cstdint>

#include <limits>
#include <optional>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "cmtm/spatial/spatial_algebra.hpp"

namespace cmtm {

enum class JointType { Revolute, Prismatic, Fixed, Spherical, Free };

// How a spherical or free joint is parameterized (docs/theory.md §3.2). Other joint types ignore it.
//  Coordinates: rotation vector phi (free: [p_world; phi]); q, dq, ddq are the vector and its time derivatives.
//  Tangent: q a unit quaternion [qx,qy,qz,qw] (free: [x,y,z,qx,qy,qz,qw]); dq the child-frame angular velocity
//           (free: body twist [nu; omega]); variations are right-multiplicative.
enum class Parameterization { Coordinates, Tangent };

const char* toString(JointType type);
const char* toString(Parameterization param);
// Parses "revolute", "continuous" (= revolute), "prismatic", "fixed", "spherical", "free"/"floating".
std::optional<JointType> parseJointType(const std::string& name);
// Parses "coordinates"/"coord" and "tangent".
std::optional<Parameterization> parseParameterization(const std::string& name);

// Sizes of the configuration (nq) and velocity (nv) of one joint.
int jointNq(JointType type, Parameterization param);
int jointNv(JointType type);

// Limits of a 1-DOF joint as its URDF gives them (<limit lower upper velocity effort>); infinite when absent, and
// always infinite for fixed, spherical and free joints. Read by scenarios that ask for the model's limits.
struct JointLimits {
  double lower = -std::numeric_limits<double>::infinity();   // position [rad or m]
  double upper = std::numeric_limits<double>::infinity();
  double velocity = std::numeric_limits<double>::infinity();  // |dq| [rad/s or m/s]
  double effort = std::numeric_limits<double>::infinity();    // |tau| [N m or N]
  bool any() const;  // some limit is finite
};

struct Link {
  std::string name;
  int parent = -1;  // -1: attached to the world
  std::vector<int> children;

  std::string joint_name;
  JointType type = JointType::Fixed;
  Parameterization param = Parameterization::Coordinates;
  Pose3d offset;                  // constant T_off from the parent frame to the joint frame
  Vector3d axis = Vector3d::UnitZ();  // unit axis of a revolute or prismatic joint (child frame)
  // k when a revolute joint's axis is exactly +-e_k (then axis[k] is its sign), else -1; set by ModelBuilder. The
  // fast passes rotate two columns of the offset for such a joint instead of composing poses (joint_model.hpp).
  int axis_coordinate = -1;
  JointLimits limits;                 // of a revolute or prismatic joint

  RigidInertia inertia;  // mass, COM and rotational inertia about the COM, in the link frame

  int q_index = 0, nq = 0;  // slice of the configuration vector
  int v_index = 0, nv = 0;  // slice of the velocity / acceleration vectors
};

// A named frame rigidly attached to a link (e.g. a URDF link merged away through a fixed joint).
struct Frame {
  std::string name;
  int link = 0;
  Pose3d offset;  // pose of the frame in the link frame
};

class Model {
 public:
  const std::string& name() const { return name_; }
  const std::vector<Link>& links() const { return links_; }
  const Link& link(int i) const { return links_[static_cast<size_t>(i)]; }
  int numLinks() const { return static_cast<int>(links_.size()); }
  const std::vector<Frame>& frames() const { return frames_; }
  const Vector3d& gravity() const { return gravity_; }
  int nq() const { return nq_; }
  int nv() const { return nv_; }
  double totalMass() const;
  // Links with parent -1, in order.
  const std::vector<int>& roots() const { return roots_; }
  // Whether link i is in sub(j), the subtree of link j including j (docs/theory.md §3.1). O(1): compares the
  // entry/exit times of a depth-first tour made once by ModelBuilder::build (links need not be in DFS order).
  bool inSubtree(int i, int j) const {
    const size_t a = static_cast<size_t>(i), b = static_cast<size_t>(j);
    return tour_enter_[b] <= tour_enter_[a] && tour_exit_[a] <= tour_exit_[b];
  }
  // The velocity indices of sub(i) as maximal runs [begin, end) in increasing order (fixed joints contribute none).
  // The first run starts at link i's own v_index when it moves. One run when the links are in depth-first order
  // (URDF and the generators): the torque Jacobian's O(N^2) part walks them as contiguous row and column blocks.
  struct VelocityRun {
    int begin, end;
  };
  const std::vector<VelocityRun>& subtreeVelocityRuns(int i) const { return subtree_runs_[static_cast<size_t>(i)]; }

  // Index of the link with this name, or -1.
  int findLink(const std::string& name) const;
  // The link whose parent joint has this name, else the link of this name (a joint is also addressed by its child
  // link), else -1.
  int findJoint(const std::string& name) const;
  // A link or an extra frame by name, as (link index, pose in the link frame). Throws cmtm::Error if absent.
  Frame frame(const std::string& name) const;
  // A hash of the model's structure (its name, every link's name, parent, joint name, type, parameterization and
  // sizes, the frames): objects parsed against a model (a Cost) carry it and are refused on a model of another
  // structure, whose link indices they would read out of bounds. Equal for two copies or two builds of one model.
  std::uint64_t structureFingerprint() const { return fingerprint_; }
  // Throws cmtm::Error "WHAT was made for another model than 'NAME' ..." unless `fingerprint` is this model's:
  // the check every per-model object (CmtmData, DgcData, JacobianRouteData, a Quantity, a Cost) gets at the entry
  // of the functions that take it with a model. 0 (a default-made object) passes.
  void requireOwnFingerprint(std::uint64_t fingerprint, const char* what) const;

 private:
  friend class ModelBuilder;
  std::string name_;
  std::vector<Link> links_;
  std::vector<Frame> frames_;
  std::vector<int> roots_;
  std::vector<int> tour_enter_, tour_exit_;  // depth-first tour times of each link, for inSubtree
  std::vector<std::vector<VelocityRun>> subtree_runs_;  // per link, for subtreeVelocityRuns
  // Name look-ups in O(1), kept by ModelBuilder (a linear search per added link made big models O(N^2)).
  std::unordered_map<std::string, int> link_by_name_, joint_by_name_;  // joint: its first link in index order
  std::unordered_set<std::string> frame_names_, moving_joint_names_;
  Vector3d gravity_ = Vector3d(0, 0, -9.81);
  int nq_ = 0, nv_ = 0;
  std::uint64_t fingerprint_ = 0;
};

// What a caller supplies for one link; ModelBuilder checks it and fills the derived fields.
struct LinkSpec {
  std::string name;
  std::string parent;  // empty: attached to the world
  std::string joint_name;
  JointType type = JointType::Fixed;
  Parameterization param = Parameterization::Coordinates;
  Pose3d offset;
  Vector3d axis = Vector3d::UnitZ();
  JointLimits limits;  // only for revolute and prismatic joints; lower <= upper, velocity and effort > 0
  RigidInertia inertia;
};

// Assembles a Model link by link (parents first). Every add* validates its input and throws cmtm::Error naming
// the link or frame and the problem: duplicate or unknown names, a zero axis, NaN/Inf, a negative mass, an
// inertia that is not symmetric positive semi-definite, a rotation that is not orthonormal.
class ModelBuilder {
 public:
  explicit ModelBuilder(std::string name = "robot");
  ModelBuilder& setGravity(const Vector3d& g);
  ModelBuilder& addLink(const LinkSpec& spec);
  ModelBuilder& addFrame(const std::string& name, const std::string& link, const Pose3d& offset);
  int numLinks() const { return model_.numLinks(); }
  Model build() &&;

 private:
  Model model_;
};

// Checks that (mass, inertia about the COM) is physical: finite, mass >= 0, inertia symmetric PSD.
// Throws cmtm::Error with a message naming the problem (no context prefix).
void validateInertia(const RigidInertia& inertia);
// Empty, or why a valid inertia is no rigid body's: the principal moments of a body are sums over its mass of
// squared distances, so each is at most the sum of the other two (I_xx + I_yy = Σ m (x² + y² + 2 z²) >= I_zz =
// Σ m (x² + y²)). Published URDFs break it (anymal's depth camera, pr2's sensor mount): their dynamics stay well
// defined, so loadModel warns instead of refusing.
std::string inertiaConsistencyWarning(const RigidInertia& inertia);
// Checks that R is a rotation to 1e-9 and all entries finite.
void validatePose(const Pose3d& pose);

}  // namespace cmtm

namespace cmtm {

// The same rigid body described in another frame: `in` is given in frame B, T is the pose of B in frame A.
RigidInertia transformInertia(const RigidInertia& in, const Pose3d& T);
// Two rigid bodies welded together, both described in the same frame.
RigidInertia combineInertia(const RigidInertia& a, const RigidInertia& b);

// The LinkSpec that reproduces link `index` of `model` (used to rebuild or re-export a model).
LinkSpec linkSpec(const Model& model, int index);

// The model with a free joint at the root (tangent by default, Pinocchio's free-flyer convention; coordinates for
// splined trajectories): a fixed root joint becomes
// free; otherwise a massless link "floating_base" is inserted above the roots. Throws if already free-floating.
Model withFloatingBase(const Model& model, Parameterization param = Parameterization::Tangent);

}  // namespace cmtm
