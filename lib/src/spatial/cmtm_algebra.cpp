#include "cmtm/spatial/cmtm_algebra.hpp"

namespace cmtm {

Matrix6d motionCrossMatrix(const Vector6d& v) {
  Matrix6d m = Matrix6d::Zero();
  const Matrix3d W = skew<double>(angular(v));
  m.topLeftCorner<3, 3>() = W;
  m.topRightCorner<3, 3>() = skew<double>(linear(v));
  m.bottomRightCorner<3, 3>() = W;
  return m;
}

Matrix6d forceCrossMatrix(const Vector6d& v) { return -motionCrossMatrix(v).transpose(); }

Matrix6d forceBar(const Vector6d& h) {
  Matrix6d m = Matrix6d::Zero();
  const Matrix3d F = skew<double>(linear(h));
  m.topRightCorner<3, 3>() = F;
  m.bottomLeftCorner<3, 3>() = F;
  m.bottomRightCorner<3, 3>() = skew<double>(angular(h));
  return m;
}

Matrix6d motionTransform(const Pose3d& T) {
  Matrix6d X = Matrix6d::Zero();
  X.topLeftCorner<3, 3>() = T.R;
  X.topRightCorner<3, 3>() = skew<double>(T.p) * T.R;
  X.bottomRightCorner<3, 3>() = T.R;
  return X;
}

Cmtm Cmtm::operator*(const Cmtm& o) const {
  const Vector6d v1 = o.T.actMotionInverse(v);
  return Cmtm{T * o.T, v1 + o.v, o.T.actMotionInverse(a) + o.a + crossMotion<double>(v1, o.v)};
}

Cmtm Cmtm::inverse() const { return Cmtm{T.inverse(), -T.actMotion(v), -T.actMotion(a)}; }

namespace {
// Three 6-vectors as one 3x6 block [linear parts | angular parts], so that one product with R rotates all six.
Eigen::Matrix<double, 3, 6> splitParts(const Vector6d& c0, const Vector6d& c1, const Vector6d& c2) {
  Eigen::Matrix<double, 3, 6> c;
  c.col(0) = linear(c0);
  c.col(1) = linear(c1);
  c.col(2) = linear(c2);
  c.col(3) = angular(c0);
  c.col(4) = angular(c1);
  c.col(5) = angular(c2);
  return c;
}
}  // namespace

Vector18d Cmtm::apply(const Vector18d& u) const {
  const Vector6d u0 = u.segment<6>(0), u1 = u.segment<6>(6), u2 = u.segment<6>(12);
  const Vector6d vu0 = crossMotion<double>(v, u0);
  Vector18d r;
  r.segment<6>(0) = T.actMotion(u0);
  r.segment<6>(6) = T.actMotion(Vector6d(u1 + vu0));
  r.segment<6>(12) = T.actMotion(Vector6d(u2 + crossMotion<double>(v, u1) +
                                          0.5 * (crossMotion<double>(a, u0) + crossMotion<double>(v, vu0))));
  return r;
}

Vector18d Cmtm::applyLowerBlocks(const Vector18d& u) const {
  const Vector6d u1 = u.segment<6>(6);
  Vector18d r;
  r.segment<6>(0).setZero();
  r.segment<6>(6) = T.actMotion(u1);
  r.segment<6>(12) = T.actMotion(Vector6d(u.segment<6>(12) + crossMotion<double>(v, u1)));
  return r;
}

Vector18d Cmtm::applyFirstBlock(const Vector6d& s) const {
  const Vector6d vs = crossMotion<double>(v, s);
  const Vector6d c2 = 0.5 * (crossMotion<double>(a, s) + crossMotion<double>(v, vs));
  const Eigen::Matrix<double, 3, 6> Rc = T.R * splitParts(s, vs, c2);
  Vector18d r;
  for (int k = 0; k < 3; ++k) {
    r.segment<3>(6 * k) = Rc.col(k) + T.p.cross(Vector3d(Rc.col(3 + k)));
    r.segment<3>(6 * k + 3) = Rc.col(3 + k);
  }
  return r;
}

Vector18d Cmtm::applyLastBlock(const Vector18d& u) const {
  Vector18d r = Vector18d::Zero();
  r.segment<6>(12) = T.actMotion(Vector6d(u.segment<6>(12)));
  return r;
}

Vector18d Cmtm::applyTranspose(const Vector18d& g) const {
  // X^T maps co-vectors like a force from frame A back to frame B: actForceInverse.
  const Vector6d b0 = T.actForceInverse(g.segment<6>(0)), b1 = T.actForceInverse(g.segment<6>(6)),
                 b2 = T.actForceInverse(g.segment<6>(12));
  const Vector6d vb2 = crossForce<double>(v, b2);
  Vector18d r;
  r.segment<6>(0) = b0 - crossForce<double>(v, b1) + 0.5 * (-crossForce<double>(a, b2) + crossForce<double>(v, vb2));
  r.segment<6>(6) = b1 - vb2;
  r.segment<6>(12) = b2;
  return r;
}

Vector18d Cmtm::applyInverseTranspose(const Vector18d& g) const {
  const Vector6d g1 = g.segment<6>(6), g2 = g.segment<6>(12);
  const Vector6d vg2 = crossForce<double>(v, g2);
  const Vector6d c0 = g.segment<6>(0) + crossForce<double>(v, g1) +
                      0.5 * (crossForce<double>(a, g2) + crossForce<double>(v, vg2));
  const Vector6d c1 = g1 + vg2;
  return applyForceTransforms(c0, c1, g2);
}

Vector18d Cmtm::applyForceTransforms(const Vector6d& c0, const Vector6d& c1, const Vector6d& c2) const {
  // The three force transforms share R: one 3x3 by 3x6 product for the forces and moments of all three.
  const Eigen::Matrix<double, 3, 6> Rc = T.R * splitParts(c0, c1, c2);
  Vector18d r;
  for (int k = 0; k < 3; ++k) {
    r.segment<3>(6 * k) = Rc.col(k);
    r.segment<3>(6 * k + 3) = T.p.cross(Vector3d(Rc.col(k))) + Rc.col(3 + k);
  }
  return r;
}

Matrix6x18d Cmtm::rightMultiply(const Matrix6x18d& B) const {
  // Blocks of this CMTM: X0 = X, X1 = X[v x], X2 = 1/2 X([a x] + [v x]^2).
  const Matrix6d X0 = motionTransform(T), V = motionCrossMatrix(v);
  const Matrix6d X1 = X0 * V, X2 = 0.5 * X0 * (motionCrossMatrix(a) + V * V);
  const auto B0 = B.leftCols<6>(), B1 = B.middleCols<6>(6), B2 = B.rightCols<6>();
  Matrix6x18d r;
  r.leftCols<6>().noalias() = B0 * X0 + B1 * X1 + B2 * X2;
  r.middleCols<6>(6).noalias() = B1 * X0 + B2 * X1;
  r.rightCols<6>().noalias() = B2 * X0;
  return r;
}

namespace {
Matrix18d toeplitz(const Matrix6d& B0, const Matrix6d& B1, const Matrix6d& B2) {
  Matrix18d m = Matrix18d::Zero();
  for (int k = 0; k < 3; ++k) m.block<6, 6>(6 * k, 6 * k) = B0;
  m.block<6, 6>(6, 0) = B1;
  m.block<6, 6>(12, 6) = B1;
  m.block<6, 6>(12, 0) = B2;
  return m;
}
}  // namespace

Matrix18d Cmtm::dense() const {
  const Matrix6d X = motionTransform(T), V = motionCrossMatrix(v);
  return toeplitz(X, X * V, 0.5 * X * (motionCrossMatrix(a) + V * V));
}

Matrix18d cross18(const Vector18d& u) {
  return toeplitz(motionCrossMatrix(u.segment<6>(0)), motionCrossMatrix(u.segment<6>(6)),
                  motionCrossMatrix(u.segment<6>(12)));
}

Matrix18d variationMap(const Vector6d& v, const Vector6d& a) {
  const Matrix6d V = motionCrossMatrix(v), I = Matrix6d::Identity();
  Matrix18d L = Matrix18d::Zero();
  L.block<6, 6>(0, 0) = I;
  L.block<6, 6>(6, 0) = -V;
  L.block<6, 6>(6, 6) = I;
  L.block<6, 6>(12, 0) = 0.5 * (-motionCrossMatrix(a) + V * V);
  L.block<6, 6>(12, 6) = -0.5 * V;
  L.block<6, 6>(12, 12) = 0.5 * I;
  return L;
}

Matrix18d variationMapInverse(const Vector6d& v, const Vector6d& a) {
  const Matrix6d V = motionCrossMatrix(v), I = Matrix6d::Identity();
  Matrix18d L = Matrix18d::Zero();
  L.block<6, 6>(0, 0) = I;
  L.block<6, 6>(6, 0) = V;
  L.block<6, 6>(6, 6) = I;
  L.block<6, 6>(12, 0) = motionCrossMatrix(a);
  L.block<6, 6>(12, 6) = V;
  L.block<6, 6>(12, 12) = 2 * I;
  return L;
}

Vector18d applyVariationMapInverse(const Vector6d& v, const Vector6d& a, const Vector18d& d) {
  const Vector6d d0 = d.segment<6>(0), d1 = d.segment<6>(6), d2 = d.segment<6>(12);
  Vector18d r;
  r.segment<6>(0) = d0;
  r.segment<6>(6) = crossMotion<double>(v, d0) + d1;
  r.segment<6>(12) = crossMotion<double>(a, d0) + crossMotion<double>(v, d1) + 2.0 * d2;
  return r;
}

Vector18d applyVariationMap(const Vector6d& v, const Vector6d& a, const Vector18d& x) {
  const Vector6d x0 = x.segment<6>(0), x1 = x.segment<6>(6), x2 = x.segment<6>(12);
  const Vector6d d1 = x1 - crossMotion<double>(v, x0);
  Vector18d r;
  r.segment<6>(0) = x0;
  r.segment<6>(6) = d1;
  r.segment<6>(12) = 0.5 * (x2 - crossMotion<double>(a, x0) - crossMotion<double>(v, d1));
  return r;
}

}  // namespace cmtm
