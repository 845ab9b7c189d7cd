// M_j^T z, the transpose of the inertial-force operator of docs/theory.md §5.2 applied to a co-force: one per link in
// DGC's root-to-leaf pass. Templated on the scalar: dgc.cpp uses it on double, the code generator
// (codegen/cmtm_codegen.cpp) on its expression type, so that the generated code is this formula with the model's
// constants folded. Private header.
#pragma once

#include "cmtm/spatial/spatial_algebra.hpp"

namespace cmtm {

template <class S>
using Vec18 = Eigen::Matrix<S, 18, 1>;

// Structured (no 6x18 matrix), with the link's body velocity v, acceleration a, momentum h = M v of the light pass
// and body-frame gravity gB: A_a^T z = M z, A_v^T z = bar(h) z - M (v x z), A_x^T z = g_B x* (M z), and
// M^T z = [A_x^T z - v x* (A_v^T z) - a x* (M z); A_v^T z - v x* (M z); 2 M z] (derivations.md). Written on
// 3-vectors (linear parts F, angular parts n) to keep the 19 cross products free of 6-vector temporaries.
template <class S>
CMTM_INLINE Vec18<S> inertialOperatorTranspose(const RigidInertia& in, const Vec6<S>& v, const Vec6<S>& a,
                                               const Vec6<S>& h, const Vec3<S>& gB, const Vec6<S>& z) {
  const Vec3<S> zv = linear(z), zw = angular(z), nu = linear(v), w = angular(v);
  const Vec3<S> al = linear(a), aw = angular(a), hF = linear(h), hn = angular(h);
  const Vec3<S> c = in.com.cast<S>();
  const Mat3<S> Ic = in.inertia_com.cast<S>();
  const S m(in.mass);
  // M z and M (v x z), M y = [m (y_v + y_w x c); I_c y_w + c x m (y_v + y_w x c)]
  const Vec3<S> MzF = m * (zv + zw.cross(c));
  const Vec3<S> Mzn = Ic * zw + c.cross(MzF);
  const Vec3<S> uv = w.cross(zv) + nu.cross(zw), uw = w.cross(zw);
  const Vec3<S> MuF = m * (uv + uw.cross(c));
  const Vec3<S> Mun = Ic * uw + c.cross(MuF);
  // A_v^T z = bar(h) z - M (v x z)
  const Vec3<S> AF = hF.cross(zw) - MuF;
  const Vec3<S> An = hF.cross(zv) + hn.cross(zw) - Mun;
  Vec18<S> r;
  r.template segment<3>(0) = -w.cross(AF) - aw.cross(MzF);
  r.template segment<3>(3) = -nu.cross(AF) - w.cross(An) + (gB - al).cross(MzF) - aw.cross(Mzn);
  r.template segment<3>(6) = AF - w.cross(MzF);
  r.template segment<3>(9) = An - nu.cross(MzF) - w.cross(Mzn);
  r.template segment<3>(12) = S(2.0) * MzF;
  r.template segment<3>(15) = S(2.0) * Mzn;
  return r;
}

}  // namespace cmtm
