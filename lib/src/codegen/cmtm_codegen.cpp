// The light pass of docs/theory.md §4 and its adjoint for torque seeds (§12) on the expression graph
// (expression_graph.hpp), per link in the model's order, then written as C. For every joint type of the library
// (spherical and free joints in both parameterizations: in rotation-vector coordinates S depends on q, and its
// partials are taken on the graph, jointCorrection), with two changes that only generated code can afford: gravity
// is carried as the body-frame vector g_B = R^T g link to link
// (the world rotations are never formed), and the seeds are constants where the function fixes them (the row's unit
// seeds), so that the zero parts of a seed fold away.
#include "cmtm/codegen/cmtm_codegen.hpp"

#include <string>

#include "cmtm/core/error.hpp"
#include "cmtm/multibody/joint_jet.hpp"
#include "cmtm/spatial/so3.hpp"
#include "codegen/expression_graph.hpp"

namespace cmtm {

using codegen::Argument;
using codegen::Expr;

// so3.hpp's coefficients on expressions: the branch on |phi|^2 cannot be taken while generating, so both the power
// series and the closed forms are written and the generated code selects per coefficient (Op::Select), at the same
// threshold as the library.
template <>
So3Coefficients<Expr> so3Coefficients<Expr>(const Expr& s) {
  const auto& c = detail::so3Series();
  const int n = detail::So3Series::kTerms;
  const Expr t = sqrt(s);
  const Expr ct = cos(t), st = sin(t);
  const Expr t3 = t * s, t5 = t3 * s, t7 = t5 * s;
  const Expr limit(kSo3SeriesAngle * kSo3SeriesAngle);
  const auto pick = [&](const double* series, const Expr& closed) {
    return codegen::selectLess(s, limit, detail::horner(series, n, s), closed);
  };
  So3Coefficients<Expr> k;
  k.sinc = pick(c.sinc, st / t);
  k.a = pick(c.a, (ct - Expr(1)) / s);
  k.b = pick(c.b, (t - st) / t3);
  k.da = pick(c.da, (Expr(1) - ct - Expr(0.5) * t * st) / (s * s));
  k.dda = pick(c.dda, (-s * ct + Expr(5) * t * st + Expr(8) * ct - Expr(8)) / (Expr(4) * s * s * s));
  k.db = pick(c.db, (Expr(3) * st - t * ct - Expr(2) * t) / (Expr(2) * t5));
  k.ddb = pick(c.ddb, (s * st + Expr(7) * t * ct + Expr(8) * t - Expr(15) * st) / (Expr(4) * t7));
  return k;
}

const char* toString(CodegenFunction f) {
  switch (f) {
    case CodegenFunction::Rnea: return "rnea";
    case CodegenFunction::Row: return "row";
    case CodegenFunction::GradientAll: return "gradient-all";
    case CodegenFunction::GradientOne: return "gradient-one";
    case CodegenFunction::TorqueVjp: return "torque-vjp";
    case CodegenFunction::Full: return "full";
    case CodegenFunction::PosesTorques: return "poses-torques";
    case CodegenFunction::SeedVjp: return "seed-vjp";
    case CodegenFunction::JetSeedVjp: return "jet-seed-vjp";
  }
  return "";
}

std::string codegenSymbol(CodegenFunction f) {
  switch (f) {
    case CodegenFunction::Rnea: return "cmtm_gen_rnea";
    case CodegenFunction::Row: return "cmtm_gen_row";
    case CodegenFunction::GradientAll: return "cmtm_gen_gradient_all";
    case CodegenFunction::GradientOne: return "cmtm_gen_gradient_one";
    case CodegenFunction::TorqueVjp: return "cmtm_gen_torque_vjp";
    case CodegenFunction::Full: return "cmtm_gen_full";
    case CodegenFunction::PosesTorques: return "cmtm_gen_poses_torques";
    case CodegenFunction::SeedVjp: return "cmtm_gen_seed_vjp";
    case CodegenFunction::JetSeedVjp: return "cmtm_gen_jet_seed_vjp";
  }
  return "";
}


namespace {

using E = Expr;
using V3 = Vec3<E>;
using V6 = Vec6<E>;
using PoseE = Pose<E>;

// The seeds of a cost beyond the torques' (CostSeeds' members of the same names): per link the body-frame
// partials w.r.t. its pose variation (g_x), velocity (g_v) and acceleration (g_a), and the world external wrench's
// (g_w). A function without a kind of seed has it zero (folded away).
struct Seeds {
  std::vector<V6> gx, gv, ga;
  V6 gw = V6::Zero();
};

// Which seeds a function reads as inputs.
enum class SeedInputs { None, Torques, TorquesPoses, TorquesJetsWrench };

// The function's inputs as graph inputs 0, 1, ...: q, dq, ddq, then with seeds lambda, then g_x (6 per link), then
// g_v, g_a (6 per link each) and g_w (6); `arguments` names them in that order for the C signature.
struct Inputs {
  std::vector<E> q, dq, ddq, lambda;
  Seeds seeds;
  std::vector<Argument> arguments;
  Inputs(const Model& m, SeedInputs kind) {
    int k = 0;
    const auto scalars = [&](const char* name, int size, std::vector<E>& out) {
      arguments.push_back({name, size});
      for (int i = 0; i < size; ++i) out.push_back(E::input(k++));
    };
    const auto perLink = [&](const char* name, std::vector<V6>& out) {
      arguments.push_back({name, 6 * m.numLinks()});
      for (int j = 0; j < m.numLinks(); ++j) {
        V6 g;
        for (int c = 0; c < 6; ++c) g[c] = E::input(k++);
        out.push_back(g);
      }
    };
    scalars("q", m.nq(), q);
    scalars("dq", m.nv(), dq);
    scalars("ddq", m.nv(), ddq);
    if (kind == SeedInputs::None) return;
    scalars("lambda", m.nv(), lambda);
    if (kind == SeedInputs::Torques) return;
    perLink("gx", seeds.gx);
    if (kind == SeedInputs::TorquesPoses) return;
    perLink("gv", seeds.gv);
    perLink("ga", seeds.ga);
    arguments.push_back({"gw", 6});
    for (int c = 0; c < 6; ++c) seeds.gw[c] = E::input(k++);
  }
};

// k when the axis is +-e_k exactly, else -1.
int alignedAxis(const Vector3d& a) {
  for (int k = 0; k < 3; ++k)
    if ((a[k] == 1 || a[k] == -1) && a[(k + 1) % 3] == 0 && a[(k + 2) % 3] == 0) return k;
  return -1;
}

using SubspaceE = Eigen::Matrix<E, 6, Eigen::Dynamic>;

// Joint motion (joint_model.hpp's computeJointMotion with symbolic q): T_J, nu = S dq, nudot = S ddq + Sdot dq and
// S itself, a constant for the constant-axis and tangent joints and a function of q for spherical and free joints in
// rotation-vector coordinates (S = [0; J_r(phi)] and blkdiag(R^T, J_r(phi)), docs/theory.md §3.2).
void jointMotion(const Link& L, const E* q, const E* dq, const E* ddq, PoseE& T, V6& nu, V6& nudot, SubspaceE& S) {
  T = PoseE();
  nu.setZero();
  nudot.setZero();
  S = SubspaceE::Zero(6, L.nv);
  const V3 s = L.axis.cast<E>();
  const auto vec3 = [](const E* x) { return V3(x[0], x[1], x[2]); };
  switch (L.type) {
    case JointType::Fixed: return;
    case JointType::Revolute: {
      // Rodrigues for a unit axis: R = cos I + sin s^ + (1 - cos) s s^T.
      const E c = cos(q[0]), sn = sin(q[0]);
      const int k = alignedAxis(L.axis);
      if (k >= 0) {  // +-e_k: the plane rotation, with the exact 1 that Rodrigues gives only up to rounding
        const int i = (k + 1) % 3, j = (k + 2) % 3;
        const E st = L.axis[k] > 0 ? sn : E(-sn);
        T.R(i, i) = c;
        T.R(j, j) = c;
        T.R(i, j) = -st;
        T.R(j, i) = st;
      } else {
        T.R = (s * s.transpose()) * (E(1) - c) + skew<E>(V3(s * sn));
        for (int d = 0; d < 3; ++d) T.R(d, d) += c;
      }
      S.block<3, 1>(3, 0) = s;
      nu.tail<3>() = s * dq[0];
      nudot.tail<3>() = s * ddq[0];
      return;
    }
    case JointType::Prismatic:
      T.p = s * q[0];
      S.block<3, 1>(0, 0) = s;
      nu.head<3>() = s * dq[0];
      nudot.head<3>() = s * ddq[0];
      return;
    case JointType::Spherical:
      if (L.param == Parameterization::Tangent) {
        T.R = quaternionToRotation<E>(q);
        S.bottomRows<3>().setIdentity();
        for (int k = 0; k < 3; ++k) {
          nu[3 + k] = dq[k];
          nudot[3 + k] = ddq[k];
        }
      } else {
        const V3 phi = vec3(q), phid = vec3(dq);
        T.R = expSO3<E>(phi);
        const Mat3<E> Jr = rightJacobian<E>(phi);
        S.bottomRows<3>() = Jr;
        nu.tail<3>() = Jr * phid;
        nudot.tail<3>() = rightJacobianDerivative<E>(phi, phid) * phid + Jr * vec3(ddq);
      }
      return;
    case JointType::Free:
      if (L.param == Parameterization::Tangent) {
        T.R = quaternionToRotation<E>(q + 3);
        T.p = vec3(q);
        S.setIdentity();
        for (int k = 0; k < 6; ++k) {
          nu[k] = dq[k];
          nudot[k] = ddq[k];
        }
      } else {
        const V3 phi = vec3(q + 3), phid = vec3(dq + 3), pd = vec3(dq);
        T.R = expSO3<E>(phi);
        T.p = vec3(q);
        const Mat3<E> Jr = rightJacobian<E>(phi);
        S.topLeftCorner<3, 3>() = T.R.transpose();
        S.bottomRightCorner<3, 3>() = Jr;
        const V3 w = Jr * phid, RtPd = T.R.transpose() * pd;
        nu = stack<E>(RtPd, w);
        nudot = stack<E>(V3(T.R.transpose() * vec3(ddq) - w.cross(RtPd)),
                         V3(rightJacobianDerivative<E>(phi, phid) * phid + Jr * vec3(ddq + 3)));
      }
      return;
  }
}

// The light pass (docs/theory.md §4) on expressions: per link the relative pose, joint motion, body velocity and
// acceleration, body-frame gravity, momentum, inertial and joint forces, and the torques.
struct LightPass {
  std::vector<PoseE> T;  // liXi's pose: offset * T_J
  std::vector<SubspaceE> S;
  std::vector<V6> nu, nudot, v, a, h, f, fJ;
  std::vector<V3> gB;    // R_j^T g, carried link to link
  std::vector<E> tau;
  const Inputs& inputs;

  LightPass(const Model& m, const Inputs& x) : inputs(x) {
    const int N = m.numLinks();
    const size_t n = static_cast<size_t>(N);
    T.resize(n);
    S.resize(n);
    nu.resize(n);
    nudot.resize(n);
    v.resize(n);
    a.resize(n);
    h.resize(n);
    f.resize(n);
    fJ.resize(n);
    gB.resize(n);
    tau.assign(static_cast<size_t>(m.nv()), E(0));
    const V3 g = m.gravity().cast<E>();
    for (int j = 0; j < N; ++j) {
      const size_t u = static_cast<size_t>(j);
      const Link& L = m.link(j);
      PoseE TJ;
      jointMotion(L, x.q.data() + L.q_index, x.dq.data() + L.v_index, x.ddq.data() + L.v_index, TJ, nu[u], nudot[u],
                  S[u]);
      T[u] = L.offset.cast<E>() * TJ;
      if (L.parent < 0) {
        v[u] = nu[u];
        a[u] = nudot[u];
        gB[u] = T[u].R.transpose() * g;
      } else {
        const size_t p = static_cast<size_t>(L.parent);
        const V6 vp = T[u].actMotionInverse(v[p]);
        v[u] = vp + nu[u];
        a[u] = T[u].actMotionInverse(a[p]) + nudot[u] + crossMotion<E>(vp, nu[u]);
        gB[u] = T[u].R.transpose() * gB[p];
      }
      const RigidInertia& in = L.inertia;
      h[u] = in.apply<E>(v[u]);
      f[u] = in.apply<E>(V6(a[u] - stack<E>(gB[u], V3::Zero()))) + crossForce<E>(v[u], h[u]);
      fJ[u] = f[u];
    }
    for (int j = N - 1; j >= 0; --j) {
      const size_t u = static_cast<size_t>(j);
      const Link& L = m.link(j);
      if (L.parent >= 0) fJ[static_cast<size_t>(L.parent)] += T[u].actForce(fJ[u]);
      for (int k = 0; k < L.nv; ++k) tau[static_cast<size_t>(L.v_index + k)] = S[u].col(k).dot(fJ[u]);
    }
  }
};

// The terms of a joint whose S depends on q (rotation-vector coordinates), with the co-vectors held fixed:
// nubar . dnu/dz + abar . dnudot/dz for z = q and dq (the dq entry replaces S^T nubar) and, for z = q,
// fJ . (dS/dq_k lambda_j), the torque correction D^T lambda of docs/theory.md §6. The partial derivatives of the
// joint's own nu(q, dq), nudot(q, dq, ddq) and S(q) are taken on the graph (codegen::derivative): those
// expressions read no other input, so these are exactly the partials with everything else fixed.
void jointCorrection(const Model& m, const Link& L, const LightPass& lp, size_t i, const V6& nubar, const V6& abar,
                     const std::vector<E>& lambda, std::vector<E>& grad) {
  const int nv = m.nv();
  const Inputs& x = lp.inputs;
  const auto contract = [&](int input) {
    E r(0);
    for (int c = 0; c < 6; ++c)
      r += nubar[c] * codegen::derivative(lp.nu[i][c], input) + abar[c] * codegen::derivative(lp.nudot[i][c], input);
    return r;
  };
  for (int k = 0; k < L.nv; ++k) {
    // q: the joint's q input k (nq = nv for these joints); its S columns enter through nu, nudot and tau.
    const int qk = codegen::inputIndex(x.q[static_cast<size_t>(L.q_index + k)]);
    E dtau(0);
    for (int c = 0; c < 6; ++c)
      for (int r = 0; r < L.nv; ++r)
        dtau += lp.fJ[i][c] * codegen::derivative(lp.S[i](c, r), qk) * lambda[static_cast<size_t>(L.v_index + r)];
    grad[static_cast<size_t>(L.v_index + k)] += contract(qk) + dtau;
    // dq: nudot = S ddq + Sdot(q, dq) dq is quadratic in dq, so the whole entry is the contraction (it contains
    // S^T nubar).
    const int dqk = codegen::inputIndex(x.dq[static_cast<size_t>(L.v_index + k)]);
    grad[static_cast<size_t>(nv + L.v_index + k)] = contract(dqk);
  }
}

// lambda^T d tau / d(q, dq, ddq), 3 nv in the library's layout, for torque seeds g^tau = lambda: the adjoint of the
// light pass (docs/theory.md §12). Root to leaf, the joint-force co-vectors eta_j = S_j lambda_j + jX_p eta_p of DGC
// (§6); leaf to root, per link the co-vectors of its velocity, acceleration and body gravity (vbar, abar, gbar),
// complete once its children have passed theirs up, give the joint's three gradient entries locally:
//   ddq: S^T abar,  dq: S^T (vbar - u x* abar),  q: S^T (-(u x* ubar) - (y x* abar) + bar(fJ)(eta - S lambda) + [0; gbar x g_B])
// with u = jX_p v_p, y = jX_p a_p, ubar = vbar + nu x* abar. Unlike DGC's co-jet Gamma, no pose co-vector travels up
// the tree: the pose variation of a joint enters only through its own three transforms and its gravity.
// With link-pose seeds g_x (body frame, [linear; angular], as CostSeeds::g_x), the body pose variation
// dx_j = jX_p dx_p + S_j dq_j adds the subtree sum W_j = g_x,j + sum over children c of cX_j^T W_c to the pose
// co-vector: q: ... + S^T W. Velocity and acceleration seeds g_v, g_a are partials w.r.t. the nodes v_j, a_j
// themselves: they start vbar_j and abar_j. The world wrench f_w = sum over roots r of oX_r^* fJ_r continues the
// joint-force recursion above the roots: eta_r = S_r lambda_r + oX_r^-1 g_w, which the pose term bar(fJ)(eta - S
// lambda) then differentiates through the root's pose as it does through every joint's.
std::vector<E> torqueAdjoint(const Model& m, const LightPass& lp, const std::vector<E>& lambda,
                             const Seeds* seeds = nullptr) {
  const int N = m.numLinks(), nv = m.nv();
  const size_t n = static_cast<size_t>(N);
  const bool pose_seeds = seeds && !seeds->gx.empty(), jet_seeds = seeds && !seeds->gv.empty();
  std::vector<V6> eta(n), gJ(n);
  std::vector<V6> vbar = jet_seeds ? seeds->gv : std::vector<V6>(n, V6::Zero());
  std::vector<V6> abar = jet_seeds ? seeds->ga : std::vector<V6>(n, V6::Zero());
  std::vector<V3> gbar(n, V3::Zero());
  std::vector<V6> W = pose_seeds ? seeds->gx : std::vector<V6>(n, V6::Zero());
  for (int j = 0; j < N; ++j) {
    const size_t u = static_cast<size_t>(j);
    const Link& L = m.link(j);
    gJ[u].setZero();
    for (int k = 0; k < L.nv; ++k) gJ[u] += lp.S[u].col(k) * lambda[static_cast<size_t>(L.v_index + k)];
    if (L.parent >= 0)
      eta[u] = gJ[u] + lp.T[u].actMotionInverse(eta[static_cast<size_t>(L.parent)]);
    else
      eta[u] = jet_seeds ? V6(gJ[u] + lp.T[u].actMotionInverse(seeds->gw)) : gJ[u];
  }
  std::vector<E> grad(static_cast<size_t>(3 * nv), E(0));
  for (int j = N - 1; j >= 0; --j) {
    const size_t i = static_cast<size_t>(j);
    const Link& L = m.link(j);
    const RigidInertia& in = L.inertia;
    // f = M (a - [g_B; 0]) + v x* M v, so abar += M eta, vbar += bar(h) eta - M (v x eta), gbar -= (M eta)_linear.
    const V6 Meta = in.apply<E>(eta[i]);
    abar[i] += Meta;
    vbar[i] += applyForceBar<E>(lp.h[i], eta[i]) - in.apply<E>(V6(crossMotion<E>(lp.v[i], eta[i])));
    gbar[i] -= linear(Meta);
    const bool child = L.parent >= 0;
    const size_t p = child ? static_cast<size_t>(L.parent) : 0;
    // u = jX_p v_p and y = jX_p a_p are nodes of the light pass already (the graph shares them).
    const V6 uv = child ? V6(lp.T[i].actMotionInverse(lp.v[p])) : V6::Zero();
    const V6 ya = child ? V6(lp.T[i].actMotionInverse(lp.a[p])) : V6::Zero();
    const V6 ubar = vbar[i] + crossForce<E>(lp.nu[i], abar[i]);
    if (L.nv > 0) {
      const V6 nubar = vbar[i] - crossForce<E>(uv, abar[i]);
      V6 pose = applyForceBar<E>(lp.fJ[i], V6(eta[i] - gJ[i])) - crossForce<E>(uv, ubar) - crossForce<E>(ya, abar[i]);
      pose.tail<3>() += gbar[i].cross(lp.gB[i]);
      pose += W[i];
      for (int k = 0; k < L.nv; ++k) {
        const V6 s = lp.S[i].col(k);
        grad[static_cast<size_t>(L.v_index + k)] = s.dot(pose);
        grad[static_cast<size_t>(nv + L.v_index + k)] = s.dot(nubar);
        grad[static_cast<size_t>(2 * nv + L.v_index + k)] = s.dot(abar[i]);
      }
      if (hasTorqueCorrection(L)) jointCorrection(m, L, lp, i, nubar, abar[i], lambda, grad);
    }
    if (child) {
      vbar[p] += lp.T[i].actForce(ubar);
      abar[p] += lp.T[i].actForce(abar[i]);
      gbar[p] += lp.T[i].R * gbar[i];
      if (pose_seeds) W[p] += lp.T[i].actForce(W[i]);
    }
  }
  return grad;
}

std::string header(const Model& m, CodegenFunction f) {
  return "/* Generated by cmtm-bench's CMTM code generator (lib/src/codegen): " + std::string(toString(f)) +
         " of a model of " + std::to_string(m.numLinks()) + " links, nq " + std::to_string(m.nq()) + ", nv " +
         std::to_string(m.nv()) +
         ". C ABI: lib/include/cmtm/codegen/cmtm_codegen.hpp. Do not edit. */\n#include <math.h>\n"
         "int cmtm_gen_abi(void) { return " + std::to_string(kCmtmCodegenAbi) + "; }\n";
}

}  // namespace

GeneratedFunction generateCmtmFunction(const Model& m, CodegenFunction f, int row_link) {
  if (row_link < 0 || row_link >= m.numLinks() || m.link(row_link).nv == 0)
    throw Error("codegen: the row link " + std::to_string(row_link) + " is not a moving joint's link");
  const int nv = m.nv();
  const Link& R = m.link(row_link);
  codegen::Graph graph;
  codegen::GraphScope scope(graph);
  const SeedInputs kind = f == CodegenFunction::JetSeedVjp ? SeedInputs::TorquesJetsWrench
                          : f == CodegenFunction::SeedVjp  ? SeedInputs::TorquesPoses
                          : f == CodegenFunction::TorqueVjp ? SeedInputs::Torques
                                                            : SeedInputs::None;
  const Inputs x(m, kind);
  const LightPass lp(m, x);
  std::vector<Argument> outputs;
  std::vector<std::vector<E>> values;
  E cost(0);
  bool returns = false;
  const auto unitSeed = [&](int k) {
    std::vector<E> s(static_cast<size_t>(nv), E(0));
    s[static_cast<size_t>(k)] = E(1);
    return s;
  };
  // Rows of an nv_r x 3nv Jacobian, column-major.
  const auto jacobian = [&](int first, int rows) {
    std::vector<std::vector<E>> r;
    for (int k = 0; k < rows; ++k) r.push_back(torqueAdjoint(m, lp, unitSeed(first + k)));
    std::vector<E> out(static_cast<size_t>(rows * 3 * nv));
    for (int c = 0; c < 3 * nv; ++c)
      for (int k = 0; k < rows; ++k) out[static_cast<size_t>(c * rows + k)] = r[static_cast<size_t>(k)][static_cast<size_t>(c)];
    return out;
  };
  switch (f) {
    case CodegenFunction::Rnea:
      outputs.push_back({"tau", nv});
      values.push_back(lp.tau);
      break;
    case CodegenFunction::Row:
      outputs.push_back({"row", R.nv * 3 * nv});
      values.push_back(jacobian(R.v_index, R.nv));
      break;
    case CodegenFunction::Full:
      outputs.push_back({"jac", nv * 3 * nv});
      values.push_back(jacobian(0, nv));
      break;
    case CodegenFunction::GradientAll:
    case CodegenFunction::GradientOne: {
      // h = 1/2 sum tau_i^2 over all torques or the row joint's; its torque seed is tau on those coordinates.
      std::vector<E> seed(static_cast<size_t>(nv), E(0));
      const int first = f == CodegenFunction::GradientAll ? 0 : R.v_index;
      const int count = f == CodegenFunction::GradientAll ? nv : R.nv;
      for (int k = first; k < first + count; ++k) {
        const E& t = lp.tau[static_cast<size_t>(k)];
        seed[static_cast<size_t>(k)] = t;
        cost += t * t;
      }
      cost = E(0.5) * cost;
      returns = true;
      outputs.push_back({"grad", 3 * nv});
      values.push_back(torqueAdjoint(m, lp, seed));
      break;
    }
    case CodegenFunction::TorqueVjp:
    case CodegenFunction::SeedVjp:
    case CodegenFunction::JetSeedVjp:
      outputs.push_back({"grad", 3 * nv});
      values.push_back(torqueAdjoint(m, lp, x.lambda, kind == SeedInputs::Torques ? nullptr : &x.seeds));
      break;
    case CodegenFunction::PosesTorques: {
      // World poses root to leaf, oT_j = oT_p jT (the light pass itself never forms them).
      std::vector<PoseE> world(static_cast<size_t>(m.numLinks()));
      std::vector<E> poses;
      for (int j = 0; j < m.numLinks(); ++j) {
        const size_t u = static_cast<size_t>(j);
        const int parent = m.link(j).parent;
        world[u] = parent < 0 ? lp.T[u] : PoseE(world[static_cast<size_t>(parent)] * lp.T[u]);
        for (int c = 0; c < 3; ++c)
          for (int r = 0; r < 3; ++r) poses.push_back(world[u].R(r, c));
        for (int r = 0; r < 3; ++r) poses.push_back(world[u].p[r]);
      }
      outputs.push_back({"tau", nv});
      values.push_back(lp.tau);
      outputs.push_back({"poses", 12 * m.numLinks()});
      values.push_back(poses);
      break;
    }
  }
  GeneratedFunction out;
  out.operations = codegen::countOperations(graph, values);
  out.source = header(m, f) +
               codegen::emitFunction(graph, codegenSymbol(f), x.arguments, outputs, values, returns ? &cost : nullptr);
  return out;
}

}  // namespace cmtm
