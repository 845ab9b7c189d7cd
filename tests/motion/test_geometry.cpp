// Collision geometry: signed point distances against hand-computed values, capsule distances against a brute-force
// scan of the segment, and their gradients against finite differences, in separated, touching and deeply
// penetrating configurations of every shape kind.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <vector>

#include "cmtm/motion/geometry.hpp"
#include "cmtm/core/random.hpp"
#include "test_support.hpp"

using namespace cmtm;

namespace {

Shape sphere(const Vector3d& c, double r) {
  Shape s;
  s.kind = ShapeKind::Sphere;
  s.center = c;
  s.radius = r;
  return s;
}
Shape capsule(const Vector3d& a, const Vector3d& b, double r) {
  Shape s;
  s.kind = ShapeKind::Capsule;
  s.a = a, s.b = b, s.radius = r;
  return s;
}
Shape box(const Vector3d& c, const Matrix3d& R, const Vector3d& h) {
  Shape s;
  s.kind = ShapeKind::Box;
  s.center = c, s.rotation = R, s.half_extents = h;
  return s;
}

Matrix3d rotZ(double a) { return Eigen::AngleAxisd(a, Vector3d::UnitZ()).toRotationMatrix(); }

// min over 200001 points of the segment: an independent (slow) reference for the value.
double bruteForce(const Vector3d& a, const Vector3d& b, double r, const Shape& shape) {
  double best = 1e300;
  Vector3d n;
  for (int i = 0; i <= 200000; ++i) best = std::min(best, pointDistance(shape, a + (i / 200000.0) * (b - a), n));
  return best - r;
}

void expectGradientMatchesFd(const Vector3d& a, const Vector3d& b, double r, const Shape& shape, const char* what) {
  const CapsuleDistance d = capsuleDistance(a, b, r, shape);
  const double e = 1e-6;
  for (int k = 0; k < 3; ++k) {
    Vector3d ap = a, am = a, bp = b, bm = b;
    ap[k] += e, am[k] -= e, bp[k] += e, bm[k] -= e;
    const double ga = (capsuleDistance(ap, b, r, shape).distance - capsuleDistance(am, b, r, shape).distance) / (2 * e);
    const double gb = (capsuleDistance(a, bp, r, shape).distance - capsuleDistance(a, bm, r, shape).distance) / (2 * e);
    EXPECT_NEAR(d.grad_a[k], ga, 1e-5) << what << " a[" << k << "]";
    EXPECT_NEAR(d.grad_b[k], gb, 1e-5) << what << " b[" << k << "]";
  }
}

}  // namespace

TEST(PointDistance, HandComputedValues) {
  Vector3d n;
  const Shape B = box(Vector3d(1, 2, 3), Matrix3d::Identity(), Vector3d(1, 0.5, 0.25));
  EXPECT_NEAR(pointDistance(B, Vector3d(3, 2, 3), n), 1.0, 1e-15);  // in front of the +x face
  EXPECT_NEAR((n - Vector3d::UnitX()).norm(), 0.0, 1e-15);
  EXPECT_NEAR(pointDistance(B, Vector3d(3, 3.5, 3), n), std::sqrt(2.0), 1e-15);  // off the (+x, +y) edge
  EXPECT_NEAR(pointDistance(B, Vector3d(1, 2, 3.1), n), -0.15, 1e-15);          // inside, nearest the +z face
  EXPECT_NEAR((n - Vector3d::UnitZ()).norm(), 0.0, 1e-15);
  // The same box turned 90 degrees about z: its long axis now lies along world y.
  const Shape Bz = box(Vector3d(1, 2, 3), rotZ(M_PI / 2), Vector3d(1, 0.5, 0.25));
  EXPECT_NEAR(pointDistance(Bz, Vector3d(1, 3.5, 3), n), 0.5, 1e-14);
  EXPECT_NEAR(pointDistance(Bz, Vector3d(2, 2, 3), n), 0.5, 1e-14);
  EXPECT_NEAR(pointDistance(sphere(Vector3d(0, 0, 1), 0.5), Vector3d(0, 3, 5), n), 4.5, 1e-15);
  EXPECT_NEAR(pointDistance(capsule(Vector3d(0, 0, 0), Vector3d(0, 0, 2), 0.25), Vector3d(1, 0, 1), n), 0.75, 1e-15);
  EXPECT_NEAR(pointDistance(capsule(Vector3d(0, 0, 0), Vector3d(0, 0, 2), 0.25), Vector3d(0, 0, 3), n), 0.75, 1e-15);
}

TEST(CapsuleDistance, SegmentAgainstSegmentClosedForm) {
  // Two perpendicular skew segments one unit apart (x axis at z = 0, y axis at z = 1): distance 1 - 0.1 - 0.2.
  const CapsuleDistance d =
      capsuleDistance(Vector3d(-1, 0, 0), Vector3d(1, 0, 0), 0.1, capsule(Vector3d(0, -1, 1), Vector3d(0, 1, 1), 0.2));
  EXPECT_NEAR(d.distance, 0.7, 1e-12);
  EXPECT_NEAR(d.s, 0.5, 1e-7);  // a smooth minimum is located to ~sqrt(eps)
  EXPECT_NEAR((d.grad_a - Vector3d(0, 0, -0.5)).norm(), 0.0, 1e-7);
}

TEST(CapsuleDistance, MatchesBruteForceScan) {
  Rng rng(11);
  for (int trial = 0; trial < 60; trial += test::sweepStride(1)) {
    const Vector3d a = rng.vector3(-1, 1), b = rng.vector3(-1, 1);
    const double r = rng.uniform(0.0, 0.1);
    const Shape shapes[] = {sphere(rng.vector3(-0.5, 0.5), rng.uniform(0.05, 0.4)),
                            capsule(rng.vector3(-0.5, 0.5), rng.vector3(-0.5, 0.5), rng.uniform(0.05, 0.3)),
                            box(rng.vector3(-0.5, 0.5), rng.rotation(), rng.vector3(0.05, 0.4))};
    for (const Shape& s : shapes) {
      const double fast = capsuleDistance(a, b, r, s).distance;
      const double slow = bruteForce(a, b, r, s);
      EXPECT_LE(fast, slow + 1e-12) << trial;  // the scan can only be above the true minimum
      EXPECT_NEAR(fast, slow, 2e-5) << trial;
    }
  }
}

TEST(CapsuleDistance, GradientMatchesFiniteDifferences) {
  Rng rng(12);
  for (int trial = 0; trial < 40; ++trial) {
    const Vector3d a = rng.vector3(-1, 1), b = rng.vector3(-1, 1);
    expectGradientMatchesFd(a, b, 0.05, sphere(rng.vector3(-0.5, 0.5), 0.3), "sphere");
    expectGradientMatchesFd(a, b, 0.05, capsule(rng.vector3(-0.5, 0.5), rng.vector3(-0.5, 0.5), 0.2), "capsule");
    expectGradientMatchesFd(a, b, 0.05, box(rng.vector3(-0.5, 0.5), rng.rotation(), rng.vector3(0.1, 0.5)), "box");
  }
}

TEST(CapsuleDistance, TouchingAndDeepPenetration) {
  const double r = 0.05;
  const Vector3d n = Vector3d(1, 2, -0.5).normalized(), t = n.unitOrthogonal();
  // Touching: the capsule's end cap rests on the surface (distance 0), the segment pointing away.
  const Shape S = sphere(Vector3d(0.1, 0.2, 0.3), 0.4);
  const Vector3d a = S.center + (0.4 + r) * n;
  const CapsuleDistance touch = capsuleDistance(a, a + 0.5 * n + 0.1 * t, r, S);
  EXPECT_NEAR(touch.distance, 0.0, 1e-14);
  expectGradientMatchesFd(a, a + 0.5 * n + 0.1 * t, r, S, "sphere touching");
  const Shape B = box(Vector3d(0.2, -0.1, 0.4), rotZ(0.3), Vector3d(0.3, 0.2, 0.5));
  const Vector3d top = B.center + Vector3d(0.05, 0.02, 0.5 + r);  // capsule lying flat on the box's top face
  EXPECT_NEAR(capsuleDistance(top, top + rotZ(0.3) * Vector3d(0.1, 0.05, 0), r, B).distance, 0.0, 1e-12);
  expectGradientMatchesFd(top + Vector3d(0, 0, 1e-3), top + Vector3d(0.1, 0.05, 2e-3), r, B, "box touching");
  // Deep penetration: segments that cross the inside of each shape, off its centre and axis (the distance is
  // smooth there); in the box the minimum sits where two face depths tie.
  const Vector3d d = Vector3d(0.3, -0.7, 0.2).normalized();
  const Vector3d p = S.center + 0.05 * t;
  const CapsuleDistance deep = capsuleDistance(p - 0.6 * d, p + 0.7 * d, r, S);
  EXPECT_LT(deep.distance, -0.3);
  expectGradientMatchesFd(p - 0.6 * d, p + 0.7 * d, r, S, "sphere deep");
  const Vector3d q = B.center + Vector3d(0.04, -0.03, 0.1);
  const CapsuleDistance inside = capsuleDistance(q - 0.8 * d, q + 0.9 * d, r, B);
  EXPECT_LT(inside.distance, -0.15);
  EXPECT_NEAR(inside.distance, bruteForce(q - 0.8 * d, q + 0.9 * d, r, B), 2e-5);
  expectGradientMatchesFd(q - 0.8 * d, q + 0.9 * d, r, B, "box deep");
  const Shape C = capsule(Vector3d(-0.5, 0, 0), Vector3d(0.5, 0.1, 0), 0.2);
  expectGradientMatchesFd(Vector3d(0.1, -0.5, 0.03), Vector3d(-0.1, 0.6, 0.08), r, C, "capsule deep");
  EXPECT_LT(capsuleDistance(Vector3d(0.1, -0.5, 0.03), Vector3d(-0.1, 0.6, 0.08), r, C).distance, -0.15);
}

// The tangent of the capsule distance along a motion (da, db) of the end points, against central differences of
// capsuleDistance's value and gradient (an independent path: the golden-section minimizer re-run at a +- e da,
// b +- e db), on random configurations of every shape kind, then on the deep-penetration cases of the test above:
// the sphere's interior, the box's two-face tie, the capsule's interior. Returns the largest error relative to the
// gradient's derivative, so that a caller can also check that a broken term is seen.
double tangentError(const Vector3d& a, const Vector3d& b, double r, const Shape& shape, const Vector3d& da,
                    const Vector3d& db, bool drop_minimizer_motion = false) {
  const CapsuleDistance at = capsuleDistance(a, b, r, shape);
  CapsuleDistanceTangent t = capsuleDistanceTangent(a, b, shape, at, da, db);
  if (drop_minimizer_motion) {  // the negative control: keep dn, drop the minimizer's motion ds n
    const Vector3d dn = t.grad_a + t.grad_b, ds_n = t.grad_b - at.s * dn;
    t.grad_a += ds_n, t.grad_b -= ds_n;
  }
  // The step: golden-section search locates s only to about sqrt(machine epsilon) relative (it compares values near a
  // flat minimum), so the gradient at a +- e da carries ~1e-8 of noise; 1e-3 keeps it below 1e-5 of the difference.
  const double e = 1e-3;
  const CapsuleDistance p = capsuleDistance(a + e * da, b + e * db, r, shape);
  const CapsuleDistance m = capsuleDistance(a - e * da, b - e * db, r, shape);
  // The value is not noisy (an error in s changes it to second order only): a small step for its derivative.
  const double ed = 1e-6;
  const double fd = (capsuleDistance(a + ed * da, b + ed * db, r, shape).distance -
                     capsuleDistance(a - ed * da, b - ed * db, r, shape).distance) / (2 * ed);
  const Vector3d fa = (p.grad_a - m.grad_a) / (2 * e), fb = (p.grad_b - m.grad_b) / (2 * e);
  EXPECT_NEAR(t.distance, fd, 1e-6);
  const double scale = std::max(1.0, std::max(fa.norm(), fb.norm()));
  return std::max((t.grad_a - fa).norm(), (t.grad_b - fb).norm()) / scale;
}

TEST(CapsuleDistanceTangent, MatchesFiniteDifferencesOfTheGradient) {
  Rng rng(21);
  int moving = 0;  // configurations with an interior minimizer, where ds matters
  for (int trial = 0; trial < 40; ++trial) {
    const Vector3d a = rng.vector3(-1, 1), b = rng.vector3(-1, 1), da = rng.vector3(-1, 1), db = rng.vector3(-1, 1);
    const Shape shapes[3] = {sphere(rng.vector3(-0.5, 0.5), 0.3),
                             capsule(rng.vector3(-0.5, 0.5), rng.vector3(-0.5, 0.5), 0.2),
                             box(rng.vector3(-0.5, 0.5), rng.rotation(), rng.vector3(0.1, 0.5))};
    for (const Shape& shape : shapes) {
      const double s = capsuleDistance(a, b, 0.05, shape).s;
      const double err = tangentError(a, b, 0.05, shape, da, db);
      if (s > 1e-3 && s < 1 - 1e-3) ++moving;
      EXPECT_LT(err, 1e-4) << "trial " << trial << " kind " << static_cast<int>(shape.kind) << " s " << s;
    }
  }
  EXPECT_GT(moving, 20);
  const double r = 0.05;
  const Vector3d d = Vector3d(0.3, -0.7, 0.2).normalized(), da(0.2, -0.4, 0.7), db(-0.5, 0.3, 0.1);
  const Shape S = sphere(Vector3d(0.1, 0.2, 0.3), 0.4);
  const Vector3d t = Vector3d(1, 2, -0.5).normalized().unitOrthogonal();
  const Vector3d p = S.center + 0.05 * t;
  EXPECT_LT(tangentError(p - 0.6 * d, p + 0.7 * d, r, S, da, db), 1e-4) << "sphere deep";
  const Shape B = box(Vector3d(0.2, -0.1, 0.4), rotZ(0.3), Vector3d(0.3, 0.2, 0.5));
  const Vector3d q = B.center + Vector3d(0.04, -0.03, 0.1);
  EXPECT_LT(tangentError(q - 0.8 * d, q + 0.9 * d, r, B, da, db), 1e-4) << "box, opposite faces tie";
  // Inside the box where a face of x and one of y tie (local frame: depths x - 0.3 and y - 0.2 meet at s = 0.28).
  const Vector3d corner_a = B.center + rotZ(0.3) * Vector3d(0.28, 0.0, 0.1);
  const Vector3d corner_b = B.center + rotZ(0.3) * Vector3d(-0.12, 0.25, 0.1);
  EXPECT_NEAR(capsuleDistance(corner_a, corner_b, r, B).s, 0.18 / 0.65, 1e-9);
  EXPECT_LT(tangentError(corner_a, corner_b, r, B, da, db), 1e-4) << "box, two axes tie";
  const Shape C = capsule(Vector3d(-0.5, 0, 0), Vector3d(0.5, 0.1, 0), 0.2);
  EXPECT_LT(tangentError(Vector3d(0.1, -0.5, 0.03), Vector3d(-0.1, 0.6, 0.08), r, C, da, db), 1e-4) << "capsule deep";
  // The control: without the minimizer's motion the tangent is wrong where the minimizer is interior.
  EXPECT_GT(tangentError(p - 0.6 * d, p + 0.7 * d, r, S, da, db, true), 1e-2) << "sphere deep, no ds";
  EXPECT_GT(tangentError(corner_a, corner_b, r, B, da, db, true), 1e-2) << "box, two axes tie, no ds";
  EXPECT_GT(tangentError(Vector3d(0.1, -0.5, 0.03), Vector3d(-0.1, 0.6, 0.08), r, C, da, db, true), 1e-2)
      << "capsule deep, no ds";
}

// The closed-form capsule pair: against a brute-force scan of both segments (a grid in s with the exact closest
// point on the other segment, from pointDistance of a zero-radius capsule), and its four end-point gradients
// against central differences; crossing, skew, parallel, collinear and point-like segments.
TEST(CapsulePairDistance, MatchesBruteForceAndFiniteDifferences) {
  Rng rng(13);
  std::vector<std::array<Vector3d, 4>> cases;
  for (int trial = 0; trial < 60; ++trial)
    cases.push_back({rng.vector3(-1, 1), rng.vector3(-1, 1), rng.vector3(-1, 1), rng.vector3(-1, 1)});
  const Vector3d u = Vector3d(0.3, -0.2, 0.9).normalized();
  cases.push_back({Vector3d::Zero(), u, Vector3d(0.1, 0.2, 0.0), Vector3d(0.1, 0.2, 0.0) + 0.5 * u});   // parallel
  cases.push_back({Vector3d::Zero(), u, 1.5 * u, 2.5 * u});                                                // collinear
  cases.push_back({Vector3d(0.2, 0.1, 0.3), Vector3d(0.2, 0.1, 0.3), Vector3d(-1, 0, 0), Vector3d(1, 0, 0)});  // a point
  for (size_t c = 0; c < cases.size(); ++c) {
    const auto& [a1, b1, a2, b2] = cases[c];
    const double r1 = 0.04, r2 = 0.07;
    const CapsulePairDistance d = capsulePairDistance(a1, b1, r1, a2, b2, r2);
    double slow = 1e300;
    Vector3d n;
    for (int i = 0; i <= 20000; ++i)
      slow = std::min(slow, pointDistance(capsule(a2, b2, 0.0), a1 + (i / 20000.0) * (b1 - a1), n) - r1 - r2);
    EXPECT_LE(d.distance, slow + 1e-12) << c;
    EXPECT_NEAR(d.distance, slow, 1e-7) << c;
    const Vector3d* ends[4] = {&a1, &b1, &a2, &b2};
    const Vector3d* grads[4] = {&d.grad_a1, &d.grad_b1, &d.grad_a2, &d.grad_b2};
    if (c >= cases.size() - 3) continue;  // non-unique closest points: the value is checked, not the gradient
    for (int e = 0; e < 4; ++e)
      for (int k = 0; k < 3; ++k) {
        std::array<Vector3d, 4> p = {a1, b1, a2, b2}, m = p;
        p[static_cast<size_t>(e)][k] += 1e-6, m[static_cast<size_t>(e)][k] -= 1e-6;
        const double fd = (capsulePairDistance(p[0], p[1], r1, p[2], p[3], r2).distance -
                           capsulePairDistance(m[0], m[1], r1, m[2], m[3], r2).distance) / 2e-6;
        EXPECT_NEAR((*grads[e])[k], fd, 1e-6) << c << " end " << e << "[" << k << "] of " << *ends[e];
      }
  }
}
