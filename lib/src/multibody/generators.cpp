#include "cmtm/multibody/generators.hpp"

#include <string>

#include "cmtm/core/error.hpp"
#include "cmtm/core/random.hpp"

namespace cmtm {
namespace {

// Inertia of a solid box of the given mass and edge lengths, centred at `com`, rotated by R.
RigidInertia boxInertia(double mass, const Vector3d& size, const Vector3d& com, const Matrix3d& R = Matrix3d::Identity()) {
  const Vector3d s2 = size.cwiseProduct(size);
  const Vector3d d(s2.y() + s2.z(), s2.x() + s2.z(), s2.x() + s2.y());
  RigidInertia in;
  in.mass = mass;
  in.com = com;
  in.inertia_com = R * (mass / 12.0 * d).asDiagonal() * R.transpose();
  return in;
}

// Every draw is a statement of its own, in the order GCC's right-to-left argument evaluation gave (so that the
// committed models keep their numbers): two draws in the arguments of one call come in an unspecified order, and a
// clang build made other models for the same seed (tree:5 had nv 4 there, 7 here).
RigidInertia randomInertia(Rng& rng) {
  const double mass = rng.uniform(0.5, 3.0);
  const Vector3d size = rng.vector3(0.05, 0.3);
  const Matrix3d rotation = rng.rotation();
  const Vector3d com = rng.vector3(-0.1, 0.1);
  return boxInertia(mass, size, com, rotation);
}

Pose3d randomOffset(Rng& rng) {
  const Matrix3d rotation = rng.rotation();  // a braced initializer's elements are evaluated in order
  const double length = rng.uniform(0.1, 0.4);
  const Vector3d direction = rng.unitVector();
  return Pose3d{rotation, direction * length};
}

void checkCount(int n, const char* what) {
  if (n < 1 || n > 100000) throw Error(std::string(what) + ": number of links must be in [1, 100000], got " + std::to_string(n));
}

LinkSpec joint(const std::string& name, const std::string& parent, JointType type, const Pose3d& offset,
               const Vector3d& axis, const RigidInertia& inertia, Parameterization param = Parameterization::Coordinates) {
  LinkSpec s;
  s.name = name;
  s.parent = parent;
  s.joint_name = name + "_joint";
  s.type = type;
  s.param = param;
  s.offset = offset;
  s.axis = axis;
  s.inertia = inertia;
  return s;
}

Pose3d at(double x, double y, double z) { return Pose3d{Matrix3d::Identity(), Vector3d(x, y, z)}; }

}  // namespace

Model makeSerialArm(int n, std::uint64_t seed) {
  checkCount(n, "serial");
  Rng rng(seed);
  ModelBuilder b("serial:" + std::to_string(n));
  for (int j = 0; j < n; ++j) {
    const std::string parent = j == 0 ? "" : "link" + std::to_string(j);
    const Pose3d offset = j == 0 ? Pose3d::identity() : randomOffset(rng);
    const RigidInertia inertia = randomInertia(rng);
    const Vector3d axis = rng.unitVector();
    b.addLink(joint("link" + std::to_string(j + 1), parent, JointType::Revolute, offset, axis, inertia));
  }
  return std::move(b).build();
}

Model makeSphericalArm(int n, std::uint64_t seed, Parameterization param) {
  checkCount(n, "spherical");
  Rng rng(seed);
  ModelBuilder b("spherical:" + std::to_string(n) + (param == Parameterization::Tangent ? ":tangent" : ""));
  for (int j = 0; j < n; ++j) {
    const double length = rng.uniform(0.25, 0.35);
    const std::string parent = j == 0 ? "" : "link" + std::to_string(j);
    const Pose3d offset = j == 0 ? Pose3d::identity() : at(0, 0, 0.3);
    const RigidInertia in = boxInertia(rng.uniform(0.8, 1.2), Vector3d(0.06, 0.06, length), Vector3d(0, 0, length / 2));
    b.addLink(joint("link" + std::to_string(j + 1), parent, JointType::Spherical, offset, Vector3d::UnitZ(), in, param));
  }
  b.addFrame("tool", "link" + std::to_string(n), at(0, 0, 0.3));
  return std::move(b).build();
}

Model makeHumanoid(std::uint64_t seed, Parameterization param) {
  Rng rng(seed);
  const auto box = [&](double mass, Vector3d size, Vector3d com) {
    return boxInertia(mass * rng.uniform(0.95, 1.05), size, com);
  };
  const Vector3d X = Vector3d::UnitX(), Y = Vector3d::UnitY(), Z = Vector3d::UnitZ();
  const auto R = JointType::Revolute;
  ModelBuilder b(param == Parameterization::Tangent ? "humanoid:tangent" : "humanoid");
  b.addLink(joint("pelvis", "", JointType::Free, at(0, 0, 0.75), Z, box(6.0, {0.2, 0.3, 0.15}, {0, 0, 0}), param));
  for (const char* side : {"l", "r"}) {
    const double s = side[0] == 'l' ? 1.0 : -1.0;
    const std::string p = side;
    const auto small = [&]() { return box(0.5, {0.08, 0.08, 0.08}, {0, 0, 0}); };
    b.addLink(joint(p + "_hip_yaw", "pelvis", R, at(0, s * 0.09, -0.05), Z, small()));
    b.addLink(joint(p + "_hip_roll", p + "_hip_yaw", R, at(0, 0, 0), X, small()));
    b.addLink(joint(p + "_thigh", p + "_hip_roll", R, at(0, 0, 0), Y, box(3.0, {0.1, 0.1, 0.3}, {0, 0, -0.15})));
    b.addLink(joint(p + "_shank", p + "_thigh", R, at(0, 0, -0.3), Y, box(2.0, {0.08, 0.08, 0.3}, {0, 0, -0.15})));
    b.addLink(joint(p + "_ankle", p + "_shank", R, at(0, 0, -0.3), Y, box(0.3, {0.05, 0.05, 0.05}, {0, 0, 0})));
    b.addLink(joint(p + "_foot", p + "_ankle", R, at(0, 0, 0), X, box(1.0, {0.22, 0.1, 0.05}, {0.03, 0, -0.05})));
    b.addFrame(p + "_sole", p + "_foot", at(0.03, 0, -0.08));
  }
  b.addLink(joint("chest", "pelvis", R, at(0, 0, 0.1), Z, box(10.0, {0.25, 0.3, 0.35}, {0, 0, 0.2})));
  b.addLink(joint("neck", "chest", R, at(0, 0, 0.45), Z, box(0.3, {0.05, 0.05, 0.05}, {0, 0, 0})));
  b.addLink(joint("head", "neck", R, at(0, 0, 0), Y, box(2.0, {0.15, 0.15, 0.2}, {0, 0, 0.1})));
  b.addLink(joint("camera", "head", JointType::Fixed, at(0.08, 0, 0.1), Z, box(0.1, {0.03, 0.05, 0.03}, {0, 0, 0})));
  for (const char* side : {"l", "r"}) {
    const double s = side[0] == 'l' ? 1.0 : -1.0;
    const std::string p = side;
    b.addLink(joint(p + "_upper_arm", "chest", JointType::Spherical, at(0, s * 0.2, 0.35), Z,
                    box(1.5, {0.08, 0.08, 0.24}, {0, 0, -0.12}), param));
    b.addLink(joint(p + "_forearm", p + "_upper_arm", R, at(0, 0, -0.25), Y, box(1.0, {0.06, 0.06, 0.2}, {0, 0, -0.1})));
    b.addLink(joint(p + "_wrist_yaw", p + "_forearm", R, at(0, 0, -0.22), Z, box(0.2, {0.04, 0.04, 0.04}, {0, 0, 0})));
    b.addLink(joint(p + "_wrist_pitch", p + "_wrist_yaw", R, at(0, 0, 0), Y, box(0.2, {0.04, 0.04, 0.04}, {0, 0, 0})));
    b.addLink(joint(p + "_hand", p + "_wrist_pitch", R, at(0, 0, 0), X, box(0.4, {0.08, 0.03, 0.1}, {0, 0, -0.06})));
  }
  return std::move(b).build();
}

Model makeRandomTree(int n, std::uint64_t seed, Parameterization param) {
  checkCount(n, "tree");
  Rng rng(seed);
  ModelBuilder b("tree:" + std::to_string(n) + (param == Parameterization::Tangent ? ":tangent" : ""));
  for (int j = 0; j < n; ++j) {
    const std::string parent = j == 0 ? "" : "link" + std::to_string(rng.integer(0, j - 1) + 1);
    JointType type = JointType::Revolute;
    if (j > 0) {
      const double r = rng.uniform();
      type = r < 0.45 ? JointType::Revolute
             : r < 0.65 ? JointType::Prismatic
             : r < 0.85 ? JointType::Spherical
                        : JointType::Fixed;
    }
    const Pose3d offset = j == 0 ? Pose3d::identity() : randomOffset(rng);
    const RigidInertia inertia = randomInertia(rng);
    const Vector3d axis = rng.unitVector();
    b.addLink(joint("link" + std::to_string(j + 1), parent, type, offset, axis, inertia, param));
  }
  return std::move(b).build();
}

}  // namespace cmtm
