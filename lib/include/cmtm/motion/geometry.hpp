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
// The derivative of capsuleDistance (`at`, its result at a, b) along a motion (da, db) of the end points: the
// tangents of the distance and of its gradient, for second-order derivatives of clearance costs (the motion
// problem's Hessian-vector product). With x = a + s (b - a) the closest point, n its normal and G the Hessian of the
// shape's signed distance at x (docs/theory.md §15, "The clearance terms"):
//   distance:  n . ((1 - s) da + s db)                                  (the envelope theorem)
//   grad_a:    (1 - s) dn - ds n,   grad_b: s dn + ds n,   dn = G ((1 - s) da + s db + ds (b - a))
// where ds = 0 at s = 0 or 1 and otherwise keeps the minimum's condition n . (b - a) = 0 (implicit differentiation);
// inside a box, where G = 0, it keeps the tie of the two active faces instead, and the envelope normal's weight
// follows the faces' slopes. Where the minimizer is not unique (f flat along the segment) ds = 0: one of the
// one-sided derivatives, a set of measure zero.
struct CapsuleDistanceTangent {
  double distance = 0.0;
  Vector3d grad_a = Vector3d::Zero(), grad_b = Vector3d::Zero();
};
CapsuleDistanceTangent capsuleDistanceTangent(const Vector3d& a, const Vector3d& b, const Shape& shape,
                                              const CapsuleDistance& at, const Vector3d& da, const Vector3d& db);
// A cheap lower bound of capsuleDistance(...).distance from the shape's bounding sphere, to skip far pairs.
double capsuleDistanceLowerBound(const Vector3d& a, const Vector3d& b, double radius, const Shape& shape);

// Signed distance between two capsules {a1 + s (b1 - a1)} (+) r1 and {a2 + t (b2 - a2)} (+) r2: |c1 - c2| - r1 - r2
// at the closest points c1, c2 of the segments, found in closed form (the clamped minimizer of a convex quadratic
// in (s, t)); for parallel segments, one of the closest pairs (s = 0 unless clamped). Gradients by the envelope
// theorem with n = (c1 - c2) / |c1 - c2|: dd/da1 = (1 - s) n, dd/db1 = s n, dd/da2 = -(1 - t) n, dd/db2 = -t n.
// Segments that touch have no normal: the gradient is zero there (a measure-zero set for the optimizer).
struct CapsulePairDistance {
  double distance = 0.0;
  double s = 0.0, t = 0.0;
  Vector3d grad_a1 = Vector3d::Zero(), grad_b1 = Vector3d::Zero(), grad_a2 = Vector3d::Zero(), grad_b2 = Vector3d::Zero();
};
CapsulePairDistance capsulePairDistance(const Vector3d& a1, const Vector3d& b1, double r1, const Vector3d& a2,
                                        const Vector3d& b2, double r2);

}  // namespace cmtm
