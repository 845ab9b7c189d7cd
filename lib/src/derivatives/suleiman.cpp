#include "cmtm/derivatives/suleiman.hpp"

#include <cmath>

#include "cmtm/core/error.hpp"

namespace cmtm {

void checkSuleimanSupported(const Model& model) {
  for (const Link& L : model.links())
    if (L.type == JointType::Spherical || L.type == JointType::Free)
      throw Error("method suleiman supports revolute, prismatic and fixed joints only; joint '" + L.joint_name +
                  "' of model '" + model.name() + "' is " + toString(L.type));
}

SuleimanData::SuleimanData(const Model& model) {
  checkSuleimanSupported(model);
  const size_t n = static_cast<size_t>(model.numLinks());
  inv.resize(n);
  for (auto* vec : {&S, &v, &a, &g, &f, &fJ, &dv, &da, &dg, &df, &dfJ}) vec->assign(n, Vector6d::Zero());
  dtau = VectorXd::Zero(model.nv());
}

namespace {

// Nominal body-frame RNEA (docs/theory.md §8).
void nominalPass(const Model& model, const State& x, SuleimanData& ws) {
  validateState(model, x);
  const Vector6d g0 = stack<double>(model.gravity(), Vector3d::Zero());
  for (int j = 0; j < model.numLinks(); ++j) {
    const size_t u = static_cast<size_t>(j);
    const Link& L = model.link(j);
    Pose3d joint;
    ws.S[u].setZero();
    if (L.type == JointType::Revolute) {
      const double q = x.q[L.q_index];
      const Matrix3d K = skew<double>(L.axis);
      joint.R = Matrix3d::Identity() + std::sin(q) * K + (1 - std::cos(q)) * K * K;
      ws.S[u].tail<3>() = L.axis;
    } else if (L.type == JointType::Prismatic) {
      joint.p = L.axis * x.q[L.q_index];
      ws.S[u].head<3>() = L.axis;
    }
    ws.inv[u] = (L.offset * joint).inverse();
    const double qd = L.nv ? x.dq[L.v_index] : 0.0, qdd = L.nv ? x.ddq[L.v_index] : 0.0;
    const Vector6d vp = L.parent < 0 ? Vector6d::Zero() : ws.v[static_cast<size_t>(L.parent)];
    const Vector6d ap = L.parent < 0 ? Vector6d::Zero() : ws.a[static_cast<size_t>(L.parent)];
    const Vector6d gp = L.parent < 0 ? g0 : ws.g[static_cast<size_t>(L.parent)];
    // jX_lambda y = inverse-of-relative-pose acting on a motion: actMotion of the inverse pose.
    ws.v[u] = ws.inv[u].actMotion(vp) + ws.S[u] * qd;
    ws.a[u] = ws.inv[u].actMotion(ap) + ws.S[u] * qdd + crossMotion<double>(ws.v[u], Vector6d(ws.S[u] * qd));
    ws.g[u] = ws.inv[u].actMotion(gp);
    const RigidInertia& M = L.inertia;
    ws.f[u] = M.apply<double>(Vector6d(ws.a[u] - ws.g[u])) + crossForce<double>(ws.v[u], M.apply<double>(ws.v[u]));
    ws.fJ[u] = ws.f[u];
  }
  for (int j = model.numLinks() - 1; j >= 0; --j) {
    const int p = model.link(j).parent;
    const size_t u = static_cast<size_t>(j);
    if (p >= 0) ws.fJ[static_cast<size_t>(p)] += ws.inv[u].actForceInverse(ws.fJ[u]);  // (jX_lambda)^T fJ_j
  }
}

// Derivative of every torque with respect to one coordinate: part 0/1/2 = q/dq/ddq of the joint of link i.
void derivativePass(const Model& model, const State& x, int i, int part, SuleimanData& ws) {
  for (int j = 0; j < model.numLinks(); ++j) {
    const size_t u = static_cast<size_t>(j);
    const Link& L = model.link(j);
    const bool here = j == i;
    const Vector6d& S = ws.S[u];
    const double qd = L.nv ? x.dq[L.v_index] : 0.0;
    Vector6d dvp = Vector6d::Zero(), dap = Vector6d::Zero(), dgp = Vector6d::Zero();
    Vector6d vp = Vector6d::Zero(), ap = Vector6d::Zero(), gp = stack<double>(model.gravity(), Vector3d::Zero());
    if (L.parent >= 0) {
      const size_t p = static_cast<size_t>(L.parent);
      dvp = ws.dv[p];
      dap = ws.da[p];
      dgp = ws.dg[p];
      vp = ws.v[p];
      ap = ws.a[p];
      gp = ws.g[p];
    }
    ws.dv[u] = ws.inv[u].actMotion(dvp);
    ws.da[u] = ws.inv[u].actMotion(dap);
    ws.dg[u] = ws.inv[u].actMotion(dgp);
    if (here && part == 0) {  // d(jX_lambda)/dq_i = -[S_i x] jX_lambda
      ws.dv[u] -= crossMotion<double>(S, ws.inv[u].actMotion(vp));
      ws.da[u] -= crossMotion<double>(S, ws.inv[u].actMotion(ap));
      ws.dg[u] -= crossMotion<double>(S, ws.inv[u].actMotion(gp));
    }
    if (here && part == 1) ws.dv[u] += S;
    ws.da[u] += crossMotion<double>(ws.dv[u], Vector6d(S * qd));
    if (here && part == 1) ws.da[u] += crossMotion<double>(ws.v[u], S);
    if (here && part == 2) ws.da[u] += S;
    const RigidInertia& M = L.inertia;
    ws.df[u] = M.apply<double>(Vector6d(ws.da[u] - ws.dg[u])) + crossForce<double>(ws.dv[u], M.apply<double>(ws.v[u])) +
               crossForce<double>(ws.v[u], M.apply<double>(ws.dv[u]));
    ws.dfJ[u] = ws.df[u];
  }
  for (int j = model.numLinks() - 1; j >= 0; --j) {
    const size_t u = static_cast<size_t>(j);
    const Link& L = model.link(j);
    if (L.parent >= 0) {
      Vector6d up = ws.inv[u].actForceInverse(ws.dfJ[u]);
      // d(cX_j)^T fJ_c = (cX_j)^T [S_c x]* fJ_c when differentiating by q_c.
      if (j == i && part == 0) up += ws.inv[u].actForceInverse(crossForce<double>(ws.S[u], ws.fJ[u]));
      ws.dfJ[static_cast<size_t>(L.parent)] += up;
    }
    if (L.nv) ws.dtau[L.v_index] = ws.S[u].dot(ws.dfJ[u]);
  }
}

void checkOut(const Model& model, const Eigen::Ref<Eigen::MatrixXd>& out, int rows) {
  if (out.rows() != rows || out.cols() != 3 * model.nv())
    throw Error("suleiman: output must be " + std::to_string(rows) + " x " + std::to_string(3 * model.nv()));
}

}  // namespace

// The conventional method: all 3 nv derivative passes, each handing dtau (one Jacobian column) to `column`.
template <class Column>
void forEachTorqueColumn(const Model& model, const State& x, SuleimanData& ws, Column&& column) {
  nominalPass(model, x, ws);
  for (int i = 0; i < model.numLinks(); ++i) {
    const Link& L = model.link(i);
    if (L.nv == 0) continue;
    for (int part = 0; part < 3; ++part) {
      derivativePass(model, x, i, part, ws);
      column(part * model.nv() + L.v_index, ws.dtau);
    }
  }
}

void suleimanTorqueJacobian(const Model& model, const State& x, SuleimanData& ws, Eigen::Ref<Eigen::MatrixXd> out) {
  checkOut(model, out, model.nv());
  forEachTorqueColumn(model, x, ws, [&](int c, const VectorXd& dtau) { out.col(c) = dtau; });
}

void suleimanTorqueRow(const Model& model, const State& x, int link, SuleimanData& ws,
                       Eigen::Ref<Eigen::MatrixXd> out) {
  checkOut(model, out, 1);
  const Link& row = model.link(link);
  if (row.nv != 1) throw Error("suleiman: joint '" + row.joint_name + "' has no torque (fixed)");
  forEachTorqueColumn(model, x, ws, [&](int c, const VectorXd& dtau) { out(0, c) = dtau[row.v_index]; });
}

}  // namespace cmtm
