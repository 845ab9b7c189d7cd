// The double-precision RNEA with gravity folded into the root acceleration (docs/theory.md §4, "The RNEA unit").
#include "cmtm/dynamics/inverse_dynamics.hpp"

#include "dynamics/reference_dynamics_impl.hpp"

namespace cmtm {

namespace {

// One forward step of link j. Axis = K >= 0: the joint is revolute about +-e_K (joint_model.hpp's fast path); -1:
// any other joint. Resolved at compile time so that each kind of joint gets straight-line code (one function with
// run-time tests cost a general joint 50 instructions more per link, with GCC 12 at -O3).
template <int Axis>
CMTM_INLINE void forwardStep(const Model& model, const State& state, int j, const Vector6d& up, RneaData<double>& data,
                             const RneaOptions& options) {
  const Link& L = model.link(j);
  const size_t u = static_cast<size_t>(j);
  JointMotion<double>& m = data.joint[u];
  const double *q = state.q.data() + L.q_index, *dq = state.dq.data() + L.v_index, *ddq = state.ddq.data() + L.v_index;
  if constexpr (Axis >= 0) {
    coordinateAxisJointPlacement<Axis>(L, q, dq, ddq, m, data.liMi[u]);
  } else {
    computeJointMotion<double>(L, q, dq, ddq, nullptr, m);
    data.liMi[u] = L.offset * m.T;
  }
  const Pose3d& X = data.liMi[u];
  if (L.parent < 0) {
    data.v[u] = m.nu;
    data.a[u] = X.actMotionInverse(up) + m.nudot;  // v x nu = nu x nu = 0
    if (options.world_poses) data.oMi[u] = X;
  } else {
    const size_t p = static_cast<size_t>(L.parent);
    data.v[u] = X.actMotionInverse(data.v[p]) + m.nu;
    if constexpr (Axis >= 0) {
      data.a[u] = X.actMotionInverse(data.a[p]) + m.nudot;
      addCoordinateAxisCross<Axis>(data.v[u], m.nu, data.a[u]);
    } else {
      data.a[u] = X.actMotionInverse(data.a[p]) + m.nudot + crossMotion<double>(data.v[u], m.nu);
    }
    if (options.world_poses) data.oMi[u] = data.oMi[p] * X;
  }
  const RigidInertia& M = L.inertia;
  data.f[u] = M.apply<double>(data.a[u]) + crossForce<double>(data.v[u], M.apply<double>(data.v[u]));
  data.fJ[u] = data.f[u];
}

}  // namespace

// Featherstone's trick: a uniform gravity field is an upward acceleration of the world, so the recursion starts at
// the roots with a_0 = -g (world) instead of adding -M_j g_j per link. Every link then carries a_j - g_j, and the
// world rotation R_j that g_j = R_j^T g needs per link is not formed: the forward step is one pose product (liMi)
// and two motion transforms per link, and the world poses are chained only when asked for.
// Everything it calls is inlined (flatten): with both kinds of step in one loop GCC otherwise leaves
// computeJointMotion out of line, 30 instructions more per general joint.
#if defined(__GNUC__)
__attribute__((flatten))
#endif
const VectorXd& inverseDynamics(const Model& model, const State& state, RneaData<double>& data,
                                const RneaOptions& options) {
  detail::checkSizes(model, state.q, state.dq, state.ddq, VectorXd());
  Vector6d up = Vector6d::Zero();
  up.head<3>() = -model.gravity();
  for (int j = 0; j < model.numLinks(); ++j) {
    switch (model.link(j).axis_coordinate) {
      case 0: forwardStep<0>(model, state, j, up, data, options); break;
      case 1: forwardStep<1>(model, state, j, up, data, options); break;
      case 2: forwardStep<2>(model, state, j, up, data, options); break;
      default: forwardStep<-1>(model, state, j, up, data, options);
    }
  }
  detail::forceBackwardPass<double>(model, data);
  return data.tau;
}

}  // namespace cmtm
