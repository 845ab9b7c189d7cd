// The cost evaluated from the reference dynamics, templated on the scalar, for the finite-difference and
// autodiff gradient references.
#pragma once

#include "cmtm/gradient/cost.hpp"
#include "reference/quantity_reference.hpp"

namespace cmtm {

template <class S>
S referenceCostValue(const Model& model, const Cost& cost, const RneaData<S>& ws) {
  S h = S(0);
  for (const CostTerm& t : cost.terms) {
    const S w = S(t.weight);
    const size_t u = static_cast<size_t>(t.link);
    switch (t.kind) {
      case CostKind::Torque: h += S(0.5) * w * ws.tau.squaredNorm(); break;
      case CostKind::TorqueJoint: {
        const Link& L = model.link(t.link);
        h += S(0.5) * w * ws.tau.segment(L.v_index, L.nv).squaredNorm();
        break;
      }
      case CostKind::JointForce: h += S(0.5) * w * ws.fJ[u].squaredNorm(); break;
      case CostKind::Position:
      case CostKind::Orientation:
      case CostKind::Velocity:
      case CostKind::Acceleration: {
        const Pose<S> off = t.frame.offset.template cast<S>();
        const Pose<S> T = ws.oMi[u] * off;
        if (t.kind == CostKind::Position) {
          h += S(0.5) * w * (T.p - t.target3.cast<S>()).squaredNorm();
        } else if (t.kind == CostKind::Orientation) {
          h += S(0.5) * w * (T.R - t.target_rotation.cast<S>()).squaredNorm();
        } else {
          const Vec6<S> x = off.actMotionInverse(t.kind == CostKind::Velocity ? ws.v[u] : ws.a[u]);
          h += S(0.5) * w * (x - t.target6.cast<S>()).squaredNorm();
        }
        break;
      }
      case CostKind::Zmp: {
        Quantity q;
        q.kind = QuantityKind::Zmp;
        q.zmp_height = t.zmp_height;
        VecX<S> p;
        referenceQuantityValue<S>(model, q, ws, p);
        h += S(0.5) * w * ((p[0] - S(t.zmp_target.x())) * (p[0] - S(t.zmp_target.x())) +
                           (p[1] - S(t.zmp_target.y())) * (p[1] - S(t.zmp_target.y())));
        break;
      }
    }
  }
  return h;
}

}  // namespace cmtm
