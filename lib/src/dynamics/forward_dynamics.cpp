// The articulated-body algorithm in body frames with gravity folded into the root acceleration (docs/theory.md §13).
#include "cmtm/dynamics/forward_dynamics.hpp"

#include <cmath>
#include <string>

#include "cmtm/core/error.hpp"
#include "cmtm/core/parse.hpp"

namespace cmtm {

AbaData::AbaData(const Model& model)
    : joint(static_cast<size_t>(model.numLinks())),
      liMi(joint.size()),
      v(joint.size(), Vector6d::Zero()),
      c(joint.size(), Vector6d::Zero()),
      a(joint.size(), Vector6d::Zero()),
      body_inertia(joint.size(), Matrix6d::Zero()),
      IA(joint.size(), Matrix6d::Zero()),
      pA(joint.size(), Vector6d::Zero()),
      S(joint.size()),
      U(joint.size()),
      Dinv(joint.size()),
      u(VectorXd::Zero(model.nv())),
      ddq(VectorXd::Zero(model.nv())),
      zero_nv(VectorXd::Zero(model.nv())),
      solve_force(joint.size(), Vector6d::Zero()),
      solve_acc(joint.size(), Vector6d::Zero()),
      solve_u(VectorXd::Zero(model.nv())),
      model_fingerprint(model.structureFingerprint()) {
  for (int j = 0; j < model.numLinks(); ++j) {
    const size_t u_ = static_cast<size_t>(j);
    const int n = model.link(j).nv;
    S[u_].setZero(6, n);
    U[u_].setZero(6, n);
    Dinv[u_].setZero(n, n);
    body_inertia[u_] = model.link(j).inertia.matrix();
    if (n > 0 && !hasTorqueCorrection(model.link(j))) constantJointSubspace(model.link(j), S[u_]);
  }
}

namespace {

// X^* I X^-1 for X = liMi (child pose in the parent): an inertia given in the child frame, in the parent frame.
// With the force transform F = [[R, 0], [p^ R, R]] it is F I F^T; done as the rotation of each 3 x 3 block and the
// shear [[1, 0], [p^, 1]] on both sides.
Matrix6d inertiaToParent(const Pose3d& X, const Matrix6d& I) {
  const Matrix3d& R = X.R;
  const Matrix3d A = R * I.topLeftCorner<3, 3>() * R.transpose();
  const Matrix3d B = R * I.topRightCorner<3, 3>() * R.transpose();
  const Matrix3d C = R * I.bottomRightCorner<3, 3>() * R.transpose();
  const Matrix3d P = skew<double>(X.p);
  const Matrix3d PA = P * A;
  Matrix6d out;
  out.topLeftCorner<3, 3>() = A;
  out.topRightCorner<3, 3>() = B - A * P;  // A P^T + B with P^T = -P
  out.bottomLeftCorner<3, 3>() = out.topRightCorner<3, 3>().transpose();
  const Matrix3d PB = P * B;
  out.bottomRightCorner<3, 3>() = C + PB + PB.transpose() - PA * P;
  return out;
}

// D^-1 of the joint's pivot block by a Cholesky factorization (n <= 6), refusing pivots that are not positive
// beyond rounding relative to `scale`, the articulated inertia's largest diagonal entry (which bounds every entry): such a pivot means M is singular (or, by
// rounding, indefinite), and dividing by it would return a silent wrong answer.
void invertPivot(const Model& model, int link, const JointSquare& D, double scale, JointSquare& Dinv) {
  const int n = static_cast<int>(D.rows());
  JointSquare L = JointSquare::Zero(n, n);
  const double tol = 1e-12 * scale;
  for (int k = 0; k < n; ++k) {
    double d = D(k, k);
    for (int m = 0; m < k; ++m) d -= L(k, m) * L(k, m);
    if (!(d > tol)) {
      const Link& Lk = model.link(link);
      throw Error("forward dynamics: the mass matrix of model '" + model.name() + "' is singular at joint '" +
                  Lk.joint_name + "' (link '" + Lk.name + "', motion coordinate " + std::to_string(k) +
                  "): the bodies it moves have no inertia along its motion (articulated pivot " + formatNumber(d) +
                  ", largest articulated inertia entry " + formatNumber(scale) + ")");
    }
    L(k, k) = std::sqrt(d);
    for (int r = k + 1; r < n; ++r) {
      double s = D(r, k);
      for (int m = 0; m < k; ++m) s -= L(r, m) * L(k, m);
      L(r, k) = s / L(k, k);
    }
  }
  // D^-1 = L^-T L^-1: invert L column by column, then multiply.
  JointSquare Li = JointSquare::Zero(n, n);
  for (int col = 0; col < n; ++col) {
    for (int r = col; r < n; ++r) {
      double s = r == col ? 1.0 : 0.0;
      for (int m = col; m < r; ++m) s -= L(r, m) * Li(m, col);
      Li(r, col) = s / L(r, r);
    }
  }
  Dinv.noalias() = Li.transpose() * Li;
}

}  // namespace

const VectorXd& forwardDynamics(const Model& model, const VectorXd& q, const VectorXd& dq, const VectorXd& tau,
                                AbaData& data) {
  model.requireOwnFingerprint(data.model_fingerprint, "AbaData");
  validateForwardDynamicsInput(model, q, dq, tau);
  data.factors_ready = false;
  const int N = model.numLinks();
  // Root to leaf: poses, twists, velocity-product accelerations, the links' own inertias and bias forces.
  for (int j = 0; j < N; ++j) {
    const Link& L = model.link(j);
    const size_t u = static_cast<size_t>(j);
    JointMotion<double>& m = data.joint[u];
    computeJointPlacement(L, q.data() + L.q_index, dq.data() + L.v_index, data.zero_nv.data() + L.v_index, m,
                          data.liMi[u]);
    if (L.parent < 0) {
      data.v[u] = m.nu;
      data.c[u] = m.nudot;  // v x nu = nu x nu = 0
    } else {
      data.v[u] = data.liMi[u].actMotionInverse(data.v[static_cast<size_t>(L.parent)]) + m.nu;
      data.c[u] = m.nudot;
      addCrossJointMotion(L, data.v[u], m.nu, data.c[u]);
    }
    if (hasTorqueCorrection(L)) {  // S depends on q: from the joint jet (its S block only is read)
      JointJet jet;
      computeJointJet(L, q.data() + L.q_index, dq.data() + L.v_index, data.zero_nv.data() + L.v_index, m, jet);
      data.S[u] = jet.S;
    }  // a constant S (1-DOF and tangent joints) was set once by the constructor
    data.IA[u] = data.body_inertia[u];
    data.pA[u] = crossForce<double>(data.v[u], L.inertia.apply<double>(data.v[u]));
  }
  // Leaf to root: articulated inertias and bias forces, the pivots D_i and u_i = tau_i - S_i^T p^A_i.
  for (int j = N - 1; j >= 0; --j) {
    const Link& L = model.link(j);
    const size_t u = static_cast<size_t>(j);
    const Matrix6d& IA = data.IA[u];
    Matrix6d Ia = IA;
    Vector6d pa = data.pA[u] + IA * data.c[u];
    if (L.nv == 1) {  // one DOF: U a 6-vector, D and its inverse scalars (most joints; no dynamic-size products)
      const Vector6d s = data.S[u].col(0);
      const Vector6d U = IA * s;
      const double D = s.dot(U);
      // |I_ij| <= max_k I_kk for a positive semi-definite I: its largest diagonal entry bounds every entry.
      const double scale = IA.diagonal().maxCoeff();
      if (!(D > 1e-12 * scale)) {
        JointSquare Dm(1, 1);
        Dm(0, 0) = D;
        invertPivot(model, j, Dm, scale, data.Dinv[u]);  // throws, naming the joint
      }
      const double Dinv = 1.0 / D;
      const double ui = tau[L.v_index] - s.dot(data.pA[u]);
      data.U[u].col(0) = U;
      data.Dinv[u](0, 0) = Dinv;
      data.u[L.v_index] = ui;
      Ia.noalias() -= (Dinv * U) * U.transpose();
      pa += (Dinv * (ui - U.dot(data.c[u]))) * U;
    } else if (L.nv > 0) {
      const int n = L.nv;
      data.U[u].noalias() = IA * data.S[u];
      const JointSquare D = data.S[u].transpose() * data.U[u];
      invertPivot(model, j, D, IA.diagonal().maxCoeff(), data.Dinv[u]);
      data.u.segment(L.v_index, n) = tau.segment(L.v_index, n) - data.S[u].transpose() * data.pA[u];
      const JointSubspace UDinv = data.U[u] * data.Dinv[u];
      Ia.noalias() -= UDinv * data.U[u].transpose();
      pa.noalias() -= UDinv * (data.U[u].transpose() * data.c[u]);
      pa.noalias() += UDinv * data.u.segment(L.v_index, n);
    }
    if (L.parent >= 0) {
      const size_t p = static_cast<size_t>(L.parent);
      data.IA[p] += inertiaToParent(data.liMi[u], Ia);
      data.pA[p] += data.liMi[u].actForce(pa);
    }
  }
  // Root to leaf: accelerations relative to free fall (the world moves up at -g) and the joint accelerations.
  Vector6d up = Vector6d::Zero();
  up.head<3>() = -model.gravity();
  for (int j = 0; j < N; ++j) {
    const Link& L = model.link(j);
    const size_t u = static_cast<size_t>(j);
    const Vector6d& parent_a = L.parent < 0 ? up : data.a[static_cast<size_t>(L.parent)];
    Vector6d a = data.liMi[u].actMotionInverse(parent_a) + data.c[u];
    if (L.nv == 1) {
      const double ddq = data.Dinv[u](0, 0) * (data.u[L.v_index] - data.U[u].col(0).dot(a));
      data.ddq[L.v_index] = ddq;
      a += ddq * data.S[u].col(0);
    } else if (L.nv > 0) {
      const int n = L.nv;
      auto ddq = data.ddq.segment(L.v_index, n);
      ddq.noalias() = data.Dinv[u] * (data.u.segment(L.v_index, n) - data.U[u].transpose() * a);
      a.noalias() += data.S[u] * ddq;
    }
    data.a[u] = a;
  }
  data.factors_ready = true;
  return data.ddq;
}

void solveMassMatrix(const Model& model, AbaData& data, const Eigen::Ref<const VectorXd>& b, Eigen::Ref<VectorXd> x) {
  model.requireOwnFingerprint(data.model_fingerprint, "AbaData");
  if (!data.factors_ready) throw Error("solveMassMatrix: AbaData holds no factors (call forwardDynamics first)");
  if (b.size() != model.nv() || x.size() != model.nv())
    throw Error("solveMassMatrix: b and x must have nv = " + std::to_string(model.nv()) + " entries");
  const int N = model.numLinks();
  for (auto& f : data.solve_force) f.setZero();
  // Leaf to root: p_i = sum_c X_c^* (p_c + U_c D_c^-1 u_c), u_i = b_i - S_i^T p_i (the ABA with v = 0, g = 0).
  for (int j = N - 1; j >= 0; --j) {
    const Link& L = model.link(j);
    const size_t u = static_cast<size_t>(j);
    Vector6d pa = data.solve_force[u];
    if (L.nv == 1) {
      const double ui = b[L.v_index] - data.S[u].col(0).dot(pa);
      data.solve_u[L.v_index] = ui;
      pa += (data.Dinv[u](0, 0) * ui) * data.U[u].col(0);
    } else if (L.nv > 0) {
      auto ui = data.solve_u.segment(L.v_index, L.nv);
      ui = b.segment(L.v_index, L.nv) - data.S[u].transpose() * pa;
      pa.noalias() += data.U[u] * (data.Dinv[u] * ui);
    }
    if (L.parent >= 0) data.solve_force[static_cast<size_t>(L.parent)] += data.liMi[u].actForce(pa);
  }
  // Root to leaf: a_i = iX_lambda a_lambda + S_i x_i, x_i = D_i^-1 (u_i - U_i^T iX_lambda a_lambda).
  for (int j = 0; j < N; ++j) {
    const Link& L = model.link(j);
    const size_t u = static_cast<size_t>(j);
    Vector6d a = L.parent < 0 ? Vector6d::Zero()
                              : Vector6d(data.liMi[u].actMotionInverse(data.solve_acc[static_cast<size_t>(L.parent)]));
    if (L.nv == 1) {
      const double xi = data.Dinv[u](0, 0) * (data.solve_u[L.v_index] - data.U[u].col(0).dot(a));
      x[L.v_index] = xi;
      a += xi * data.S[u].col(0);
    } else if (L.nv > 0) {
      auto xi = x.segment(L.v_index, L.nv);
      xi.noalias() = data.Dinv[u] * (data.solve_u.segment(L.v_index, L.nv) - data.U[u].transpose() * a);
      a.noalias() += data.S[u] * xi;
    }
    data.solve_acc[u] = a;
  }
}

}  // namespace cmtm
