#include "cmtm/motion/geometry.hpp"

#include <algorithm>
#include <cmath>

namespace cmtm {
namespace {

// Closest-point parameter of x on the segment a + s (b - a).
double segmentParameter(const Vector3d& a, const Vector3d& b, const Vector3d& x) {
  const Vector3d d = b - a;
  const double dd = d.squaredNorm();
  return dd > 0 ? std::clamp((x - a).dot(d) / dd, 0.0, 1.0) : 0.0;
}

// Unit vector from y to x; at coincidence (the centre of a sphere, a point on a capsule's axis) any direction is a
// valid subgradient: take one that is perpendicular to `axis` if given.
Vector3d unitFrom(const Vector3d& y, const Vector3d& x, const Vector3d& axis = Vector3d::Zero()) {
  const Vector3d d = x - y;
  const double n = d.norm();
  if (n > 1e-300) return d / n;
  const Vector3d e = std::abs(axis.x()) < 0.9 * axis.norm() ? Vector3d::UnitX() : Vector3d::UnitY();
  return axis.isZero(0.0) ? Vector3d::UnitZ() : Vector3d(axis.cross(e).normalized());
}

// Inside a box the signed distance is the max of the six face depths +-x_k - h_k (box frame), so along a segment
// that crosses the interior its minimum usually sits where two faces tie: opposite faces of one axis (the
// mid-plane, where the distance is locally constant) or faces of two axes. There the envelope gradient is not
// either face's normal but the combination lambda n_down + (1 - lambda) n_up whose slope along the segment is zero
// (`tie`); otherwise the face with the smaller slope.
struct BoxInteriorNormal {
  Vector3d normal, down, up;  // the envelope normal, and at a tie the two faces' normals
  double slope_down = 0.0, slope_up = 0.0;  // n_f . d of the two faces
  bool tie = false;
};
BoxInteriorNormal boxInteriorNormal(const Shape& box, const Vector3d& x, const Vector3d& d) {
  const Vector3d xl = box.rotation.transpose() * (x - box.center);
  const Vector3d dl = box.rotation.transpose() * d;
  double depth[6], slope[6];
  for (int f = 0; f < 6; ++f) {
    const int k = f / 2;
    const double sg = f % 2 ? -1.0 : 1.0;
    depth[f] = sg * xl[k] - box.half_extents[k];
    slope[f] = sg * dl[k];
  }
  const double top = *std::max_element(depth, depth + 6);
  int down = -1, up = -1;  // the active faces with the most negative and the most positive slope
  for (int f = 0; f < 6; ++f) {
    if (depth[f] < top - 1e-8) continue;
    if (down < 0 || slope[f] < slope[down]) down = f;
    if (up < 0 || slope[f] > slope[up]) up = f;
  }
  const auto normal = [&](int f) { return Vector3d(box.rotation.col(f / 2) * (f % 2 ? -1.0 : 1.0)); };
  BoxInteriorNormal r;
  r.tie = slope[down] < 0 && slope[up] > 0;
  if (!r.tie) {
    r.normal = normal(slope[down] >= 0 ? down : up);
    return r;
  }
  r.down = normal(down), r.up = normal(up);
  r.slope_down = slope[down], r.slope_up = slope[up];
  const double lambda = slope[up] / (slope[up] - slope[down]);
  r.normal = lambda * r.down + (1.0 - lambda) * r.up;
  return r;
}

// Whether capsuleDistance takes the box-interior normal at parameter s.
bool insideBox(const Shape& shape, double s, double point_distance) {
  return shape.kind == ShapeKind::Box && s > 0 && s < 1 && point_distance < 0;
}

// G xdot: the derivative of pointDistance's gradient n(x) along xdot, G the Hessian of the signed distance (zero
// inside a box and on its faces' regions, where the distance is affine).
Vector3d normalTangent(const Shape& shape, const Vector3d& x, const Vector3d& xdot) {
  // n = r / |r| with r the offset from the closest point: dn = (dr - n (n . dr)) / |r|.
  const auto unitTangent = [](const Vector3d& r, const Vector3d& rdot) {
    const double len = r.norm();
    if (!(len > 1e-300)) return Vector3d(Vector3d::Zero());  // at the centre or on the axis: no curvature defined
    const Vector3d n = r / len;
    return Vector3d((rdot - n * n.dot(rdot)) / len);
  };
  switch (shape.kind) {
    case ShapeKind::Sphere: return unitTangent(x - shape.center, xdot);
    case ShapeKind::Capsule: {
      const Vector3d axis = shape.b - shape.a;
      const double s = segmentParameter(shape.a, shape.b, x);
      // The closest point slides along the axis when it is interior: dr = xdot minus its axial part.
      const Vector3d rdot = s > 0 && s < 1 ? Vector3d(xdot - axis * (axis.dot(xdot) / axis.squaredNorm())) : xdot;
      return unitTangent(x - (shape.a + s * axis), rdot);
    }
    case ShapeKind::Box: {
      const Vector3d xl = shape.rotation.transpose() * (x - shape.center);
      const Vector3d xl_dot = shape.rotation.transpose() * xdot;
      const Vector3d q = xl.cwiseAbs() - shape.half_extents;
      if (!(q.maxCoeff() > 0)) return Vector3d::Zero();  // inside: a face normal, constant
      Vector3d w, w_dot;  // sign(x) max(q, 0): the offset from the clamped point, box frame
      for (int k = 0; k < 3; ++k) {
        const bool out = q[k] > 0;
        w[k] = out ? (xl[k] < 0 ? -q[k] : q[k]) : 0.0;
        w_dot[k] = out ? xl_dot[k] : 0.0;
      }
      return shape.rotation * unitTangent(w, w_dot);
    }
  }
  return Vector3d::Zero();
}

}  // namespace

Vector3d Shape::boundCenter() const { return kind == ShapeKind::Capsule ? Vector3d(0.5 * (a + b)) : center; }

double Shape::boundRadius() const {
  switch (kind) {
    case ShapeKind::Sphere: return radius;
    case ShapeKind::Capsule: return 0.5 * (b - a).norm() + radius;
    case ShapeKind::Box: return half_extents.norm();
  }
  return 0.0;
}

double pointDistance(const Shape& shape, const Vector3d& x, Vector3d& gradient) {
  switch (shape.kind) {
    case ShapeKind::Sphere:
      gradient = unitFrom(shape.center, x);
      return (x - shape.center).norm() - shape.radius;
    case ShapeKind::Capsule: {
      const Vector3d c = shape.a + segmentParameter(shape.a, shape.b, x) * (shape.b - shape.a);
      gradient = unitFrom(c, x, shape.b - shape.a);
      return (x - c).norm() - shape.radius;
    }
    case ShapeKind::Box: {
      // Box frame: q = |x_local| - h. Outside: distance to the clamped point; inside: minus the nearest face depth.
      const Vector3d xl = shape.rotation.transpose() * (x - shape.center);
      const Vector3d q = xl.cwiseAbs() - shape.half_extents;
      const Vector3d sign = xl.unaryExpr([](double v) { return v < 0 ? -1.0 : 1.0; });
      const Vector3d outside = q.cwiseMax(0.0);
      const double out = outside.norm();
      if (out > 0) {
        gradient = shape.rotation * (sign.cwiseProduct(outside) / out);
        return out;
      }
      int k = 0;
      const double depth = q.maxCoeff(&k);
      gradient = shape.rotation.col(k) * sign[k];
      return depth;
    }
  }
  return 0.0;
}

double capsuleDistanceLowerBound(const Vector3d& a, const Vector3d& b, double radius, const Shape& shape) {
  const Vector3d c = shape.boundCenter();
  return (a + segmentParameter(a, b, c) * (b - a) - c).norm() - shape.boundRadius() - radius;
}

CapsuleDistance capsuleDistance(const Vector3d& a, const Vector3d& b, double radius, const Shape& shape) {
  const Vector3d d = b - a;
  const auto f = [&](double s) {
    Vector3d n;
    return pointDistance(shape, a + s * d, n);
  };
  double s = 0.0;
  if (shape.kind == ShapeKind::Sphere) {
    s = segmentParameter(a, b, shape.center);
  } else {
    // Golden-section search of the convex f on [0, 1] to |interval| < 1e-11, then the better end point if that
    // wins (so minima at s = 0 or 1 are found exactly).
    const double r = 0.5 * (std::sqrt(5.0) - 1.0);
    double lo = 0.0, hi = 1.0, x1 = hi - r * (hi - lo), x2 = lo + r * (hi - lo), f1 = f(x1), f2 = f(x2);
    while (hi - lo > 1e-11) {
      if (f1 <= f2) {
        hi = x2, x2 = x1, f2 = f1, x1 = hi - r * (hi - lo), f1 = f(x1);
      } else {
        lo = x1, x1 = x2, f1 = f2, x2 = lo + r * (hi - lo), f2 = f(x2);
      }
    }
    s = 0.5 * (lo + hi);
    double best = f(s);
    for (double end : {0.0, 1.0})
      if (const double fe = f(end); fe <= best) best = fe, s = end;
  }
  CapsuleDistance r;
  Vector3d n;
  r.s = s;
  r.distance = pointDistance(shape, a + s * d, n) - radius;
  if (insideBox(shape, s, r.distance + radius)) n = boxInteriorNormal(shape, a + s * d, d).normal;
  r.grad_a = (1.0 - s) * n;
  r.grad_b = s * n;
  return r;
}


CapsuleDistanceTangent capsuleDistanceTangent(const Vector3d& a, const Vector3d& b, const Shape& shape,
                                              const CapsuleDistance& at, const Vector3d& da, const Vector3d& db) {
  const Vector3d d = b - a, dd = db - da;
  const double s = at.s;
  const Vector3d x = a + s * d, x_dot = (1.0 - s) * da + s * db;  // the closest point, and its motion at fixed s
  Vector3d n, n_dot;
  double s_dot = 0.0;  // at s = 0 or 1 the minimizer stays at the end (the active set is kept)
  const double point_distance = pointDistance(shape, x, n);
  if (insideBox(shape, s, point_distance)) {
    const BoxInteriorNormal box = boxInteriorNormal(shape, x, d);
    n = box.normal;
    n_dot.setZero();
    if (box.tie) {
      // The minimizer follows the tie (n_down - n_up) . x = const; lambda = sigma_up / (sigma_up - sigma_down) with
      // sigma_f = n_f . d follows d.
      const double gap = box.slope_down - box.slope_up;
      s_dot = -(box.down - box.up).dot(x_dot) / gap;
      const double sd_dot = box.down.dot(dd), su_dot = box.up.dot(dd);
      const double lambda_dot = (box.slope_up * sd_dot - box.slope_down * su_dot) / (gap * gap);
      n_dot = lambda_dot * (box.down - box.up);
    }
  } else {
    n_dot = normalTangent(shape, x, x_dot);
    if (s > 0 && s < 1) {
      // The minimizer keeps n(x(s)) . d = 0: s_dot = -(d . G x_dot + n . dd) / (d . G d), unless f is flat along d.
      const Vector3d n_along = normalTangent(shape, x, d);
      const double curvature = d.dot(n_along);
      if (curvature > 1e-12 * d.squaredNorm()) {
        s_dot = -(d.dot(n_dot) + n.dot(dd)) / curvature;
        n_dot += s_dot * n_along;
      }
    }
  }
  CapsuleDistanceTangent r;
  r.distance = n.dot(x_dot);  // the envelope theorem: s's motion does not change the value to first order
  r.grad_a = (1.0 - s) * n_dot - s_dot * n;
  r.grad_b = s * n_dot + s_dot * n;
  return r;
}

CapsulePairDistance capsulePairDistance(const Vector3d& a1, const Vector3d& b1, double r1, const Vector3d& a2,
                                        const Vector3d& b2, double r2) {
  // Minimize |a1 + s d1 - a2 - t d2|^2 over [0, 1]^2: s from t in closed form, t from s, clamped; the standard
  // case analysis (a point segment, parallel segments, then the unconstrained minimizer clamped twice).
  const Vector3d d1 = b1 - a1, d2 = b2 - a2, w = a1 - a2;
  const double A = d1.squaredNorm(), E = d2.squaredNorm(), F = d2.dot(w);
  const double eps = 1e-24;
  const auto clamp01 = [](double x) { return x < 0.0 ? 0.0 : (x > 1.0 ? 1.0 : x); };
  double s = 0.0, t = 0.0;
  if (A <= eps && E <= eps) {
    s = t = 0.0;
  } else if (A <= eps) {
    t = clamp01(F / E);
  } else {
    const double C = d1.dot(w);
    if (E <= eps) {
      s = clamp01(-C / A);
    } else {
      const double B = d1.dot(d2), den = A * E - B * B;
      s = den > eps * A * E ? clamp01((B * F - C * E) / den) : 0.0;
      t = (B * s + F) / E;
      if (t < 0.0) {
        t = 0.0, s = clamp01(-C / A);
      } else if (t > 1.0) {
        t = 1.0, s = clamp01((B - C) / A);
      }
    }
  }
  CapsulePairDistance r;
  r.s = s, r.t = t;
  const Vector3d gap = (a1 + s * d1) - (a2 + t * d2);
  const double len = gap.norm();
  r.distance = len - r1 - r2;
  if (len > 1e-300) {
    const Vector3d n = gap / len;
    r.grad_a1 = (1.0 - s) * n, r.grad_b1 = s * n;
    r.grad_a2 = -(1.0 - t) * n, r.grad_b2 = -t * n;
  }
  return r;
}

}  // namespace cmtm
