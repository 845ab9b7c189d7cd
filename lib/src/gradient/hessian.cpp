// Second-order derivatives by forward mode over the reverse pass (docs/theory.md §15). The light pass is the
// reference recursion of §4 on Dual<double> (reference_dynamics_impl.hpp, instantiated here), the cost's seeds are
// those of cost.cpp written on its quantities, and the reverse pass is the adjoint of the light pass of §12 for every
// seed of §6 (torques, joint forces, link poses, velocities, accelerations, the world wrench), written once on the
// scalar. With the tangent of every input set to the direction v, the value part of the reverse pass is the
// gradient and its tangent the derivative of the gradient along v, H v after the chart term of the tangent joints.
#include "cmtm/gradient/hessian.hpp"

#include <array>

#include "cmtm/core/error.hpp"
#include "cmtm/core/finite.hpp"
#include "cmtm/multibody/joint_jet.hpp"
#include "dynamics/reference_dynamics_impl.hpp"
#include "gradient/second_order_pass.hpp"

namespace cmtm {

namespace {

using D = Dual<double>;

template <class S>
using Subspace = Eigen::Matrix<S, 6, Eigen::Dynamic, 0, 6, 6>;

// S(q) of the joint (docs/theory.md §3.2) from its motion: the axis, [0; I] and I for tangent joints, [0; J_r(phi)]
// and blkdiag(R^T, J_r(phi)) in rotation-vector coordinates.
template <class S>
Subspace<S> motionSubspace(const Link& L, const JointMotion<S>& m) {
  Subspace<S> s = Subspace<S>::Zero(6, L.nv);
  switch (L.type) {
    case JointType::Fixed: break;
    case JointType::Revolute: s.template block<3, 1>(3, 0) = L.axis.cast<S>(); break;
    case JointType::Prismatic: s.template block<3, 1>(0, 0) = L.axis.cast<S>(); break;
    case JointType::Spherical:
      if (L.param == Parameterization::Tangent)
        s.template bottomRows<3>().setIdentity();
      else
        s.template bottomRows<3>() = m.Jr;
      break;
    case JointType::Free:
      if (L.param == Parameterization::Tangent) {
        s.setIdentity();
      } else {
        s.template topLeftCorner<3, 3>() = m.T.R.transpose();
        s.template bottomRightCorner<3, 3>() = m.Jr;
      }
      break;
  }
  return s;
}

// S x for the joint's coordinates x (x of size L.nv, at out[0..]), and S^T f written to out[0 .. L.nv): the axis
// of a revolute or prismatic joint (three products, not a 6 x n product), the general S otherwise.
template <class S>
Vec6<S> applySubspace(const Link& L, const JointMotion<S>& m, const S* x) {
  Vec6<S> r = Vec6<S>::Zero();
  if (L.type == JointType::Revolute || L.type == JointType::Prismatic) {
    const int o = L.type == JointType::Revolute ? 3 : 0;
    for (int c = 0; c < 3; ++c) r[o + c] = S(L.axis[c]) * x[0];
    return r;
  }
  const Subspace<S> sub = motionSubspace<S>(L, m);
  for (int k = 0; k < L.nv; ++k) r += sub.col(k) * x[k];
  return r;
}
template <class S>
void projectOnSubspace(const Link& L, const Subspace<S>& sub, const Vec6<S>& f, S* out) {
  if (L.type == JointType::Revolute || L.type == JointType::Prismatic) {
    const int o = L.type == JointType::Revolute ? 3 : 0;
    out[0] = S(L.axis[0]) * f[o] + S(L.axis[1]) * f[o + 1] + S(L.axis[2]) * f[o + 2];
    return;
  }
  for (int k = 0; k < L.nv; ++k) out[k] = sub.col(k).dot(f);
}

// h(state) and its seeds from the reference light pass: cost.cpp's evaluateCost on these quantities (the same
// partials: pointPositionSeed, the 2 vee(R^T R*) of an orientation, a frame's twist mapped to its link by X*(off),
// the ZMP's partials w.r.t. the wrench). Throws cmtm::Error where the ZMP is undefined, as evaluateCost does.
template <class S>
S costSeeds(const Model& model, const Cost& cost, const RneaData<S>& ws, Seeds<S>& s) {
  S h(0);
  for (const CostTerm& t : cost.terms) {
    const S w(t.weight);
    const size_t u = static_cast<size_t>(t.link);
    switch (t.kind) {
      case CostKind::Torque:
        h += S(0.5) * w * ws.tau.squaredNorm();
        s.lambda += w * ws.tau;
        break;
      case CostKind::TorqueJoint: {
        const Link& L = model.link(t.link);
        h += S(0.5) * w * ws.tau.segment(L.v_index, L.nv).squaredNorm();
        s.lambda.segment(L.v_index, L.nv) += w * ws.tau.segment(L.v_index, L.nv);
        break;
      }
      case CostKind::JointForce:
        h += S(0.5) * w * ws.fJ[u].squaredNorm();
        s.gJ[u] += w * ws.fJ[u];
        break;
      case CostKind::Position:
      case CostKind::Orientation:
      case CostKind::Velocity:
      case CostKind::Acceleration: {
        const Pose<S> off = t.frame.offset.template cast<S>();
        if (t.kind == CostKind::Position) {
          const Mat3<S>& R = ws.oMi[u].R;
          const Vec3<S> e = R * off.p + ws.oMi[u].p - t.target3.cast<S>();
          h += S(0.5) * w * e.squaredNorm();
          const Vec3<S> f = R.transpose() * (w * e);
          s.gx[u] += stack<S>(f, off.p.cross(f));
        } else if (t.kind == CostKind::Orientation) {
          const Mat3<S> RF = ws.oMi[u].R * off.R;
          h += S(0.5) * w * (RF - t.target_rotation.cast<S>()).squaredNorm();
          const Mat3<S> B = RF.transpose() * t.target_rotation.cast<S>();
          const Vec3<S> vee(B(2, 1) - B(1, 2), B(0, 2) - B(2, 0), B(1, 0) - B(0, 1));
          s.gx[u] += off.actForce(stack<S>(Vec3<S>::Zero(), Vec3<S>(-w * vee)));
        } else {
          const Vec6<S> e = off.actMotionInverse(t.kind == CostKind::Velocity ? ws.v[u] : ws.a[u]) -
                            t.target6.cast<S>();
          h += S(0.5) * w * e.squaredNorm();
          (t.kind == CostKind::Velocity ? s.gv : s.ga)[u] += off.actForce(Vec6<S>(w * e));
        }
        break;
      }
      case CostKind::Zmp: {
        const double min_fz = zmpMinVerticalForce(model);
        Vector6d fw_value;
        for (int c = 0; c < 6; ++c) fw_value[c] = valueOf(ws.fw[c]);
        zmpOnPlane(fw_value, t.zmp_height, min_fz);  // throws where the ZMP is undefined
        const S Fz = ws.fw[2], z(t.zmp_height);
        const S px = (z * ws.fw[0] - ws.fw[4]) / Fz, py = (ws.fw[3] + z * ws.fw[1]) / Fz;
        const S ex = px - S(t.zmp_target.x()), ey = py - S(t.zmp_target.y());
        h += S(0.5) * w * (ex * ex + ey * ey);
        const S gx = w * ex / Fz, gy = w * ey / Fz;  // (w e)^T dp/dfw, dp/dfw as zmpPartial
        s.gw[0] += z * gx;
        s.gw[1] += z * gy;
        s.gw[2] -= gx * px + gy * py;
        s.gw[3] += gy;
        s.gw[4] -= gx;
        break;
      }
    }
  }
  return h;
}

// The co-vectors of the reverse pass, per link: eta (joint forces, root to leaf), gJ = S lambda + g^J, and leaf to
// root vbar, abar (velocity, acceleration), gbar (body gravity), W (pose-seed subtree sums); grad is 3 nv.
template <class S>
struct Adjoint {
  explicit Adjoint(const Model& m)
      : eta(static_cast<size_t>(m.numLinks()), Vec6<S>::Zero()), gJ(eta), vbar(eta), abar(eta), W(eta),
        gbar(eta.size(), Vec3<S>::Zero()), grad(VecX<S>::Zero(3 * m.nv())) {}
  std::vector<Vec6<S>> eta, gJ, vbar, abar, W;
  std::vector<Vec3<S>> gbar;
  VecX<S> grad;
};

// The gradient of the seeded cost (3 nv) by the adjoint of the light pass (docs/theory.md §12, §15), for every joint
// type: root to leaf eta_j = S_j lambda_j + g^J_j + jX_p eta_p (a root's parent co-vector is X_r^-1 g^w); leaf to
// root, with u = jX_p v_p, y = jX_p a_p and ubar = vbar + nu x* abar,
//   ddq: S^T abar,  dq: S^T (vbar - u x* abar),
//   q:   S^T (bar(fJ)(eta - gJ) - u x* ubar - y x* abar + [0; gbar x g_B] + W),
// then vbar_p += X^T ubar, abar_p += X^T abar, gbar_p += R gbar, W_p += X^T W. Joints whose S depends on q add the
// partials of their own nu, nudot and S (`correction`). Uses ws (the light pass) and s; fills a.
template <class S, class Correction>
void lightPassAdjoint(const Model& m, const RneaData<S>& ws, const Seeds<S>& s, Adjoint<S>& a,
                      const Correction& correction) {
  const int N = m.numLinks(), nv = m.nv();
  const Vec3<S> g = m.gravity().cast<S>();
  for (int j = 0; j < N; ++j) {
    const size_t u = static_cast<size_t>(j);
    const Link& L = m.link(j);
    a.gJ[u] = s.gJ[u];
    if (L.nv) a.gJ[u] += applySubspace<S>(L, ws.joint[u], s.lambda.data() + L.v_index);
    const Vec6<S>& above = L.parent >= 0 ? a.eta[static_cast<size_t>(L.parent)] : s.gw;
    a.eta[u] = a.gJ[u] + ws.liMi[u].actMotionInverse(above);
    a.vbar[u] = s.gv[u];
    a.abar[u] = s.ga[u];
    a.W[u] = s.gx[u];
    a.gbar[u].setZero();
  }
  for (int j = N - 1; j >= 0; --j) {
    const size_t i = static_cast<size_t>(j);
    const Link& L = m.link(j);
    const RigidInertia& in = L.inertia;
    const Vec6<S> Meta = in.apply<S>(a.eta[i]);
    a.abar[i] += Meta;
    a.vbar[i] += applyForceBar<S>(in.apply<S>(ws.v[i]), a.eta[i]) - in.apply<S>(Vec6<S>(crossMotion<S>(ws.v[i], a.eta[i])));
    a.gbar[i] -= linear(Meta);
    const bool child = L.parent >= 0;
    const size_t p = child ? static_cast<size_t>(L.parent) : 0;
    // u = jX_p v_p and y = jX_p a_p from the light pass's v = u + nu and a = y + nudot + v x nu (no transform).
    const Vec6<S> uv = child ? Vec6<S>(ws.v[i] - ws.joint[i].nu) : Vec6<S>::Zero();
    const Vec6<S> ubar = a.vbar[i] + crossForce<S>(ws.joint[i].nu, a.abar[i]);
    if (L.nv > 0) {
      const Vec6<S> ya = child ? Vec6<S>(ws.a[i] - ws.joint[i].nudot - crossMotion<S>(ws.v[i], ws.joint[i].nu))
                               : Vec6<S>::Zero();
      const Vec6<S> nubar = a.vbar[i] - crossForce<S>(uv, a.abar[i]);
      Vec6<S> pose = applyForceBar<S>(ws.fJ[i], Vec6<S>(a.eta[i] - a.gJ[i])) - crossForce<S>(uv, ubar) -
                     crossForce<S>(ya, a.abar[i]) + a.W[i];
      pose.template tail<3>() += a.gbar[i].cross(Vec3<S>(ws.oMi[i].R.transpose() * g));
      const Subspace<S> sub = isConstantAxisJoint(L) ? Subspace<S>() : motionSubspace<S>(L, ws.joint[i]);
      projectOnSubspace<S>(L, sub, pose, a.grad.data() + L.v_index);
      projectOnSubspace<S>(L, sub, nubar, a.grad.data() + nv + L.v_index);
      projectOnSubspace<S>(L, sub, a.abar[i], a.grad.data() + 2 * nv + L.v_index);
      if (hasTorqueCorrection(L)) correction(L, i, nubar, a.abar[i], ws.fJ[i], s.lambda, a.grad);
    }
    if (child) {
      a.vbar[p] += ws.liMi[i].actForce(ubar);
      a.abar[p] += ws.liMi[i].actForce(a.abar[i]);
      a.gbar[p] += ws.liMi[i].R * a.gbar[i];
      a.W[p] += ws.liMi[i].actForce(a.W[i]);
    }
  }
}


// The buffers of one pass: the dual light pass, the seeds and the reverse pass's co-vectors. (A dual of K tangents
// per pass was measured and dropped: docs/derivations.md, "Profile of the second-order derivatives".)
struct PassBuffers {
  explicit PassBuffers(const Model& m) : ws(m), delta(m.nv()), dq(m.nv()), ddq(m.nv()), seeds(m), adjoint(m) {}
  RneaData<D> ws;
  VecX<D> delta, dq, ddq;
  Seeds<D> seeds;
  Adjoint<D> adjoint;
};

// The velocity coordinates by depth, the number of coordinates on the path from the root to one, itself included
// (a joint's own coordinates count in order): two coordinates of one depth belong to joints neither of which is an
// ancestor of the other (docs/theory.md §15, the compressed torque Hessian).
std::vector<std::vector<int>> coordinatesByDepth(const Model& m) {
  std::vector<int> above(static_cast<size_t>(m.numLinks()), 0);  // coordinates on the path above each link
  std::vector<std::vector<int>> classes;
  for (int j = 0; j < m.numLinks(); ++j) {
    const Link& L = m.link(j);
    const int base = L.parent >= 0 ? above[static_cast<size_t>(L.parent)] + m.link(L.parent).nv : 0;
    above[static_cast<size_t>(j)] = base;
    for (int r = 0; r < L.nv; ++r) {
      if (static_cast<int>(classes.size()) <= base + r) classes.resize(static_cast<size_t>(base + r + 1));
      classes[static_cast<size_t>(base + r)].push_back(L.v_index + r);
    }
  }
  return classes;
}

}  // namespace

struct HessianData::Passes {
  explicit Passes(const Model& m)
      : fingerprint(m.structureFingerprint()), one(m), direction(VectorXd::Zero(3 * m.nv())),
        depth_classes(coordinatesByDepth(m)), link_of(static_cast<size_t>(m.nv())) {
    for (int j = 0; j < m.numLinks(); ++j)
      for (int r = 0; r < m.link(j).nv; ++r) link_of[static_cast<size_t>(m.link(j).v_index + r)] = j;
  }
  std::uint64_t fingerprint;
  PassBuffers one;
  VectorXd direction;  // the unit or class direction of a Hessian's product
  std::vector<std::vector<int>> depth_classes;  // coordinatesByDepth
  std::vector<int> link_of;                     // the link of each velocity coordinate
};

HessianData::HessianData(const Model& model)
    : gradient(VectorXd::Zero(3 * model.nv())),
      hessian_vector(VectorXd::Zero(3 * model.nv())),
      passes(std::make_unique<Passes>(model)) {}
HessianData::~HessianData() = default;
HessianData::HessianData(HessianData&&) noexcept = default;
HessianData& HessianData::operator=(HessianData&&) noexcept = default;

namespace {

// The rotation-vector joints' terms (docs/theory.md §12) along the directions: with nubar and abar held fixed,
// d/dq_k += nubar . dnu/dq_k + abar . dnudot/dq_k + fJ . (dS/dq_k lambda_j) and d/ddq_k = nubar . dnu/ddq_k +
// abar . dnudot/ddq_k (which replaces S^T nubar). The partials of the joint's own expressions are the second level of
// a nested dual through computeJointMotion, whose first level carries the direction v like the rest of the pass.
struct RotationVectorCorrection {
  using S = D;
  using S2 = Dual<D>;
  const Model& model;
  const State& state;
  const VectorXd& v;
  void operator()(const Link& L, size_t, const Vec6<S>& nubar, const Vec6<S>& abar, const Vec6<S>& fJ,
                  const VecX<S>& lambda, VecX<S>& grad) const {
    const int n = L.nv, nv = model.nv();
    std::array<S2, 6> delta, dq, ddq;
    JointMotion<S2> m;
    for (int k = 0; k < n; ++k) {
      for (int z = 0; z < 2; ++z) {  // z = 0: d/dq_k, z = 1: d/ddq_k
        for (int i = 0; i < n; ++i) {
          const int c = L.v_index + i;
          const double unit = i == k ? 1.0 : 0.0;
          delta[static_cast<size_t>(i)] = S2(D(0.0, v[c]), S(z == 0 ? unit : 0.0));
          dq[static_cast<size_t>(i)] = S2(D(state.dq[c], v[nv + c]), S(z == 1 ? unit : 0.0));
          ddq[static_cast<size_t>(i)] = S2(D(state.ddq[c], v[2 * nv + c]));
        }
        computeJointMotion<S2>(L, state.q.data() + L.q_index, dq.data(), ddq.data(), delta.data(), m);
        S contraction(0.0);
        for (int c = 0; c < 6; ++c) contraction += nubar[c] * m.nu[c].e + abar[c] * m.nudot[c].e;
        if (z == 1) {
          grad[nv + L.v_index + k] = contraction;
          continue;
        }
        const Subspace<S2> Sq = motionSubspace<S2>(L, m);
        S dtau(0.0);
        for (int c = 0; c < 6; ++c)
          for (int r = 0; r < n; ++r) dtau += fJ[c] * Sq(c, r).e * lambda[L.v_index + r];
        grad[L.v_index + k] += contraction + dtau;
      }
    }
  }
};

// One pass along v (3 nv): the light pass, the seeds `fill` writes, the reverse pass; then the chart term. Fills
// `gradient` (the value part) and Hv. Returns h.
template <class Fill>
double secondOrderPass(const Model& model, const State& state, const VectorXd& v, PassBuffers& P, const Fill& fill,
                       VectorXd& gradient, VectorXd& Hv) {
  const int nv = model.nv();
  for (int k = 0; k < nv; ++k) {
    P.delta[k] = D(0.0, v[k]);
    P.dq[k] = D(state.dq[k], v[nv + k]);
    P.ddq[k] = D(state.ddq[k], v[2 * nv + k]);
  }
  referenceInverseDynamics<D>(model, state.q, P.dq, P.ddq, P.delta, P.ws);
  P.seeds.clear();
  const D h = fill(P.ws, P.seeds);
  lightPassAdjoint<D>(model, P.ws, P.seeds, P.adjoint, RotationVectorCorrection{model, state, v});
  for (int i = 0; i < 3 * nv; ++i) {
    gradient[i] = P.adjoint.grad[i].a;
    Hv[i] = P.adjoint.grad[i].e;
  }
  // The chart term (docs/theory.md §15): at a tangent joint the reverse pass differentiates in the frame moved along
  // q (+) eps v, whose gradient is J_r(eps v)^T times the fixed chart's; d/d eps J_r(eps v)^T g = 1/2 v x* g.
  for (int j = 0; j < model.numLinks(); ++j) {
    const Link& L = model.link(j);
    if (!isTangentJoint(L)) continue;
    Vector6d g = Vector6d::Zero(), vq = Vector6d::Zero();
    g.tail(L.nv) = gradient.segment(L.v_index, L.nv);
    vq.tail(L.nv) = v.segment(L.v_index, L.nv);
    Hv.segment(L.v_index, L.nv) += 0.5 * crossForce<double>(vq, g).tail(L.nv);
  }
  return h.a;
}

void checkState(const Model& model, const State& state, const HessianData& data) {
  validateState(model, state);
  model.requireOwnFingerprint(data.passes->fingerprint, "HessianData");
}

// One product along v: checks v, runs the single-direction pass.
template <class Fill>
double productAlong(const Model& model, const State& state, const VectorXd& v, HessianData& data, const Fill& fill) {
  checkState(model, state, data);
  const int nv = model.nv();
  if (v.size() != 3 * nv)
    throw Error("Hessian-vector product: the direction must have 3 nv = " + std::to_string(3 * nv) + " entries, not " +
                std::to_string(v.size()));
  if (!allEntriesFinite(v)) throw Error("Hessian-vector product: the direction has a non-finite entry");
  return secondOrderPass(model, state, v, data.passes->one, fill, data.gradient, data.hessian_vector);
}

// Columns first .. first + count - 1 of the Hessian into out, one product per unit direction.
template <class Fill>
void hessianColumns(const Model& model, const State& state, int first, int count, HessianData& data, const Fill& fill,
                    Eigen::Ref<Eigen::MatrixXd> out) {
  HessianData::Passes& P = *data.passes;
  for (int c = first; c < first + count; ++c) {
    P.direction.setZero();
    P.direction[c] = 1.0;
    secondOrderPass(model, state, P.direction, P.one, fill, data.gradient, data.hessian_vector);
    out.col(c) = data.hessian_vector;
  }
}

void checkHessianOut(const Model& model, const Eigen::Ref<Eigen::MatrixXd>& out, const char* what) {
  const int n = 3 * model.nv();
  if (out.rows() != n || out.cols() != n)
    throw Error(std::string(what) + ": output must be " + std::to_string(n) + " x " + std::to_string(n));
}

// (H + H^T) / 2 in place.
void symmetrize(Eigen::Ref<Eigen::MatrixXd> H) {
  for (int c = 0; c < H.cols(); ++c)
    for (int r = c + 1; r < H.rows(); ++r) H(r, c) = H(c, r) = 0.5 * (H(r, c) + H(c, r));
}

void checkLambda(const Model& model, const VectorXd& lambda) {
  if (lambda.size() != model.nv())
    throw Error("torque Hessian: lambda must have nv = " + std::to_string(model.nv()) + " entries, not " +
                std::to_string(lambda.size()));
  if (!allEntriesFinite(lambda)) throw Error("torque Hessian: lambda has a non-finite entry");
}

// The seeds of a cost, and those of lambda^T tau, on any scalar.
struct CostFill {
  const Model& model;
  const Cost& cost;
  template <class S>
  S operator()(const RneaData<S>& ws, Seeds<S>& s) const {
    return costSeeds<S>(model, cost, ws, s);
  }
};
struct TorqueFill {
  const Model& model;
  const VectorXd& lambda;
  template <class S>
  S operator()(const RneaData<S>& ws, Seeds<S>& s) const {
    S h(0.0);
    for (int k = 0; k < model.nv(); ++k) {
      s.lambda[k] = S(lambda[k]);
      h += s.lambda[k] * ws.tau[k];
    }
    return h;
  }
};

// A DualSampleCost as a fill.
struct SampleCostFill {
  const DualSampleCost& cost;
  D operator()(const RneaData<D>& ws, Seeds<D>& s) const { return cost(ws, s); }
};

}  // namespace

double sampleCostHessianVector(const Model& model, const State& state, const DualSampleCost& cost, const VectorXd& v,
                               HessianData& data) {
  return productAlong(model, state, v, data, SampleCostFill{cost});
}

double costHessianVector(const Model& model, const State& state, const Cost& cost, const VectorXd& v,
                         HessianData& data) {
  checkCostModel(model, cost);
  return productAlong(model, state, v, data, CostFill{model, cost});
}

double torqueHessianVector(const Model& model, const State& state, const VectorXd& lambda, const VectorXd& v,
                           HessianData& data) {
  checkLambda(model, lambda);
  return productAlong(model, state, v, data, TorqueFill{model, lambda});
}

void costHessian(const Model& model, const State& state, const Cost& cost, HessianData& data,
                 Eigen::Ref<Eigen::MatrixXd> out) {
  checkHessianOut(model, out, "costHessian");
  checkCostModel(model, cost);
  checkState(model, state, data);
  hessianColumns(model, state, 0, 3 * model.nv(), data, CostFill{model, cost}, out);
  symmetrize(out);
}

void torqueHessian(const Model& model, const State& state, const VectorXd& lambda, HessianData& data,
                   Eigen::Ref<Eigen::MatrixXd> out) {
  checkHessianOut(model, out, "torqueHessian");
  checkLambda(model, lambda);
  checkState(model, state, data);
  const int nv = model.nv();
  const TorqueFill fill{model, lambda};
  HessianData::Passes& P = *data.passes;
  const int depth = static_cast<int>(P.depth_classes.size());
  if (3 * depth < 2 * nv) {
    // Compressed (docs/theory.md §15): one product per depth class and block of directions (q, dq, ddq) gives each
    // column's rows in its joint's subtree, exactly, because lambda^T tau adds the branches' contributions and so
    // has no term mixing two branches; the rows above the joint follow by symmetry.
    out.setZero();
    for (int block = 0; block < 3; ++block)
      for (const std::vector<int>& coordinates : P.depth_classes) {
        P.direction.setZero();
        for (int k : coordinates) P.direction[block * nv + k] = 1.0;
        secondOrderPass(model, state, P.direction, P.one, fill, data.gradient, data.hessian_vector);
        for (int k : coordinates)
          for (const Model::VelocityRun& run : model.subtreeVelocityRuns(P.link_of[static_cast<size_t>(k)]))
            for (int rb = 0; rb < 3; ++rb)
              out.col(block * nv + k).segment(rb * nv + run.begin, run.end - run.begin) =
                  data.hessian_vector.segment(rb * nv + run.begin, run.end - run.begin);
      }
    for (int c = 0; c < 3 * nv; ++c) {
      const int link_c = P.link_of[static_cast<size_t>(c % nv)];
      for (int r = 0; r < 3 * nv; ++r) {
        const int link_r = P.link_of[static_cast<size_t>(r % nv)];
        if (link_r != link_c && model.inSubtree(link_c, link_r)) out(r, c) = out(c, r);  // r's joint above c's
      }
    }
    symmetrize(out);
    return;
  }
  hessianColumns(model, state, 0, 2 * nv, data, fill, out);
  // tau = M(q) ddq + b(q, dq): column ddq_m is row ddq_m of the q columns, zero elsewhere.
  for (int m = 0; m < nv; ++m) {
    out.col(2 * nv + m).setZero();
    out.col(2 * nv + m).head(nv) = out.row(2 * nv + m).head(nv).transpose();
  }
  symmetrize(out);
}

void toLocalFrameHessian(const Model& model, const VectorXd& gradient, Eigen::Ref<Eigen::MatrixXd> hessian) {
  checkHessianOut(model, hessian, "toLocalFrameHessian");
  if (gradient.size() != 3 * model.nv()) throw Error("toLocalFrameHessian: the gradient must have 3 nv entries");
  for (int j = 0; j < model.numLinks(); ++j) {
    const Link& L = model.link(j);
    if (!isTangentJoint(L)) continue;
    Vector6d g = Vector6d::Zero();
    g.tail(L.nv) = gradient.segment(L.v_index, L.nv);
    for (int k = 0; k < L.nv; ++k) {
      Vector6d e = Vector6d::Zero();
      e[6 - L.nv + k] = 1.0;
      hessian.block(L.v_index, L.v_index + k, L.nv, 1) -= 0.5 * crossForce<double>(e, g).tail(L.nv);
    }
  }
}

void torqueSecondDerivatives(const Model& model, const State& state, HessianData& data, TorqueTensors& out,
                             bool local_frame) {
  const int nv = model.nv();
  for (Eigen::MatrixXd* m : {&out.dqdq, &out.dvdv, &out.dqdv, &out.dadq}) m->resize(nv, nv * nv);
  Eigen::MatrixXd H(3 * nv, 3 * nv);
  VectorXd e = VectorXd::Zero(nv);
  for (int i = 0; i < nv; ++i) {
    e.setZero();
    e[i] = 1.0;
    torqueHessian(model, state, e, data, H);
    if (local_frame) toLocalFrameHessian(model, data.gradient, H);  // data.gradient: row i of dtau/dx
    for (int k = 0; k < nv; ++k)
      for (int j = 0; j < nv; ++j) {
        out.dqdq(i, j + nv * k) = H(j, k);
        out.dvdv(i, j + nv * k) = H(nv + j, nv + k);
        out.dqdv(i, j + nv * k) = H(j, nv + k);
        out.dadq(i, j + nv * k) = H(2 * nv + j, k);
      }
  }
}

}  // namespace cmtm
