// The comprehensive motion transformation matrix (docs/theory.md §2): an 18x18 block-Toeplitz matrix
//   X = [X 0 0; X[v x] X 0; 1/2 X([a x] + [v x]^2) X[v x] X]
// stored as its triple (pose, velocity, acceleration). Computation paths use only the structured operations here;
// dense() exists for tests.
#pragma once

#include "cmtm/spatial/spatial_algebra.hpp"

namespace cmtm {

using Vector18d = Eigen::Matrix<double, 18, 1>;
using Matrix18d = Eigen::Matrix<double, 18, 18>;
using Matrix6x18d = Eigen::Matrix<double, 6, 18>;

// Motion cross matrix [v x] = [w^ nu^; 0 w^] and force cross matrix [v x]* = -[v x]^T.
Matrix6d motionCrossMatrix(const Vector6d& v);
Matrix6d forceCrossMatrix(const Vector6d& v);
// Force "swap" operator: [a x]* h = -bar(h) a, bar(h) = [0 F^; F^ n^] for h = [F; n] (docs/theory.md §1).
Matrix6d forceBar(const Vector6d& h);
// bar(h) z = [F x z_w; F x z_v + n x z_w] without forming the matrix.
CMTM_INLINE Vector6d applyForceBar(const Vector6d& h, const Vector6d& z) { return applyForceBar<double>(h, z); }
// Ad_T = [R p^R; 0 R] (B-motion to A-motion), as a matrix.
Matrix6d motionTransform(const Pose3d& T);

struct Cmtm {
  Pose3d T;                          // pose
  Vector6d v = Vector6d::Zero();     // body velocity
  Vector6d a = Vector6d::Zero();     // body acceleration

  static Cmtm identity() { return Cmtm(); }
  // Closure (docs/theory.md §2.2): (T1 T2, X2^-1 v1 + v2, X2^-1 a1 + a2 + (X2^-1 v1) x v2).
  Cmtm operator*(const Cmtm& o) const;
  // Inverse triple (T^-1, -X v, -X a).
  Cmtm inverse() const;
  // X u for a motion jet u = [u0; u1; u2].
  Vector18d apply(const Vector18d& u) const;
  // X u for a jet whose first block is zero (u0 = 0), and for one with only the last block (u0 = u1 = 0).
  Vector18d applyLowerBlocks(const Vector18d& u) const;
  // X [s; 0; 0] = [X s; X (v x s); X (a x s + v x (v x s)) / 2] for a motion s: the world jet of a constant-axis
  // joint's coordinate (the three motion transforms share one 3x3 by 3x6 product with R).
  Vector18d applyFirstBlock(const Vector6d& s) const;
  Vector18d applyLastBlock(const Vector18d& u) const;
  // X^T g for a co-jet g (X^T is block upper triangular and not a CMTM).
  Vector18d applyTranspose(const Vector18d& g) const;
  // (X^-1)^T g without forming the inverse: [X^*(g0 + v x* g1 + 1/2 (a x* g2 + v x* (v x* g2))); X^*(g1 + v x* g2);
  // X^* g2] (docs/theory.md §2.2). The DGC backward pass applies it once per link.
  Vector18d applyInverseTranspose(const Vector18d& g) const;
  // [X^* c0; X^* c1; X^* c2] for the pose's force transform X^* = [R 0; p^ R R]: applyInverseTranspose's last step,
  // for callers that form c0, c1 from a sparser v and a (the DGC backward pass at a coordinate-axis joint).
  Vector18d applyForceTransforms(const Vector6d& c0, const Vector6d& c1, const Vector6d& c2) const;
  // Right product B X for a 6x18 row operator B = [B0 B1 B2]: [B0 X0 + B1 X1 + B2 X2, B1 X0 + B2 X1, B2 X0].
  Matrix6x18d rightMultiply(const Matrix6x18d& B) const;
  // The dense 18x18 matrix (tests only).
  Matrix18d dense() const;
};

// Dense 18-D cross operator [u x] = T([u0 x], [u1 x], [u2 x]) (tests only).
Matrix18d cross18(const Vector18d& u);
// Variation map L(v, a): [dx; dv; da] -> jet of the pose variation, and its inverse (docs/theory.md §2.3), dense (tests).
Matrix18d variationMap(const Vector6d& v, const Vector6d& a);
Matrix18d variationMapInverse(const Vector6d& v, const Vector6d& a);
// Structured L^-1 applied to a jet column: [d0; v x d0 + d1; a x d0 + v x d1 + 2 d2].
Vector18d applyVariationMapInverse(const Vector6d& v, const Vector6d& a, const Vector18d& d);
// Structured L applied to [dx; dv; da].
Vector18d applyVariationMap(const Vector6d& v, const Vector6d& a, const Vector18d& x);

}  // namespace cmtm
