// Collision geometry for motion optimization: links are capsules (a segment with a radius, in the link frame),
// obstacles are unions of spheres, capsules and oriented boxes. Distances are signed (negative = penetration
// depth) so that a clearance penalty keeps a gradient inside an obstacle, and come with their gradient w.r.t.
// the capsule's segment end points, which motion_problem.hpp turns into a link-pose seed for DGC.
#pragma once

#include <string>
#include <vector>

#include "cmtm/spatial/spatial_algebra.hpp"

namespace cmtm {

enum class ShapeKind { Sphere, Capsule, Box };

struct Shape {
  ShapeKind kind = ShapeKind::Sphere;
  Vector3d center = Vector3d::Zero();  // sphere, box
  Vector3d a = Vector3d::Zero(), b = Vector3d::Zero();  // capsule segment
  double radius = 0.0;                 // sphere, capsule
  Matrix3d rotation = Matrix3d::Identity();  // box axes in the world
  Vector3d half_extents = Vector3d::Zero();  // box
  // Centre and radius of a sphere that contains the shape (to skip pairs that are far apart).
  Vector3d boundCenter() const;
  double boundRadius() const;
};

// An obstacle is the union of its shapes (so it may be non-convex); its distance is the minimum over them.
struct Obstacle {
  std::string name;
  std::vector<Shape> shapes;
};

// Signed distance of a point to a shape and its gradient (unit normal) w.r.t. the point.
double pointDistance(const Shape& shape, const Vector3d& x, Vector3d& gradient);

// Signed distance between the capsule {a + s (b - a), s in [0, 1]} (+) radius and a shape, i.e.
// min_s pointDistance(shape, a + s (b - a)) - radius, which is convex in s (the signed distance of a convex set
// is convex); the minimizer is found in closed form for spheres and by golden-section search otherwise. By the
// envelope theorem the gradient is dd/da = (1 - s*) n, dd/db = s* n with n the normal at the closest point.
struct CapsuleDistance {
  double distance = 0.0;
  double s = 0.0;  // closest point parameter on the capsule segment
  Vector3d grad_a = Vector3d::Zero(), grad_b = Vector3d::Zero();
};
CapsuleDistance capsuleDistance(const Vector3d& a, const Vector3d& b, double radius, const Shape& shape);
// A cheap lower bound of capsuleDistance(...).distance from the shape's bounding sphere, to skip far pairs.
double capsuleDistanceLowerBound(const Vector3d& a, const Vector3d& b, double radius, const Shape& shape);

}  // namespace cmtm
