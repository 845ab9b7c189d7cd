// Reading a quantity out of the reference dynamics, for the finite-difference and autodiff references. Templated
// on the scalar; `raw` is the quantity's value vector (see quantity.hpp), and rowsFromRawDerivative turns a
// derivative of the raw value into Jacobian rows (pose outputs become body-frame variations, docs/theory.md §9).
#pragma once

#include "cmtm/core/error.hpp"
#include "cmtm/derivatives/quantity.hpp"
#include "cmtm/dynamics/reference_dynamics.hpp"

namespace cmtm {

// The value of a double, a Jet or a dual of Jets (the value of the value, for nested types).
inline double scalarPart(double x) { return x; }
template <class J>
double scalarPart(const J& x) {
  return scalarPart(x.a);
}

template <class S>
void referenceQuantityValue(const Model& model, const Quantity& q, const RneaData<S>& ws, VecX<S>& raw) {
  raw.resize(valueSize(model, q));
  const auto put6 = [&](const Vec6<S>& v) { raw = v; };
  switch (q.kind) {
    case QuantityKind::Torque: raw = ws.tau; return;
    case QuantityKind::TorqueRow: {
      const Link& L = model.link(q.link);
      raw = ws.tau.segment(L.v_index, L.nv);
      return;
    }
    case QuantityKind::JointForce: put6(ws.fJ[static_cast<size_t>(q.link)]); return;
    case QuantityKind::InertialForce: put6(ws.f[static_cast<size_t>(q.link)]); return;
    case QuantityKind::Wrench: put6(ws.fw); return;
    case QuantityKind::Link:
    case QuantityKind::LinkWorld: {
      const size_t u = static_cast<size_t>(q.frame.link);
      const Pose<S> off = q.frame.offset.template cast<S>();
      const Pose<S> T = ws.oMi[u] * off;
      const Vec6<S> v = off.actMotionInverse(ws.v[u]), a = off.actMotionInverse(ws.a[u]);
      if (q.kind == QuantityKind::Link) {
        raw.template head<3>() = T.p;
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 3; ++c) raw[3 + 3 * r + c] = T.R(r, c);
        raw.template segment<6>(12) = v;
        raw.template segment<6>(18) = a;
      } else {
        const Vec3<S> nu = linear(v), w = angular(v);
        raw.template head<3>() = T.p;
        raw.template segment<3>(3) = T.R * nu;
        raw.template segment<3>(6) = T.R * Vec3<S>(linear(a) + w.cross(nu));
      }
      return;
    }
    case QuantityKind::ForwardDynamics:
    case QuantityKind::ForwardDynamicsRow:  // not a function of one RNEA: see referenceForwardDynamicsQuantity
      throw Error("quantity '" + q.name + "' is not read out of the reference inverse dynamics");
    case QuantityKind::Zmp: {
      const S Fz = ws.fw[2];
      const double min_fz = zmpMinVerticalForce(model);
      if (!(std::abs(scalarPart(Fz)) >= min_fz))
        throw Error("ZMP undefined: vertical force |Fz| = " + std::to_string(std::abs(scalarPart(Fz))) +
                    " N is below the threshold " + std::to_string(min_fz) + " N");
      const S h = S(q.zmp_height);
      raw[0] = (h * ws.fw[0] - ws.fw[4]) / Fz;
      raw[1] = (ws.fw[3] + h * ws.fw[1]) / Fz;
      return;
    }
  }
}

// Jacobian rows from the derivative d of the raw value at the base value `raw0`.
inline void rowsFromRawDerivative(const Model& model, const Quantity& q, const VectorXd& raw0, const VectorXd& d,
                                  Eigen::Ref<VectorXd> rows) {
  if (q.kind != QuantityKind::Link) {
    rows = d;
    return;
  }
  (void)model;
  Matrix3d R, dR;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      R(r, c) = raw0[3 + 3 * r + c];
      dR(r, c) = d[3 + 3 * r + c];
    }
  const Matrix3d B = R.transpose() * dR;
  rows.head<3>() = R.transpose() * d.head<3>();
  rows.segment<3>(3) = 0.5 * Vector3d(B(2, 1) - B(1, 2), B(0, 2) - B(2, 0), B(1, 0) - B(0, 1));
  rows.tail<12>() = d.tail<12>();
}

}  // namespace cmtm
