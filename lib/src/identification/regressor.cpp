#include "cmtm/identification/regressor.hpp"

#include "cmtm/core/error.hpp"
#include "cmtm/multibody/joint_jet.hpp"

namespace cmtm {
namespace {

// M_p u for the unit parameter vector e_p (docs/theory.md §10): M(phi) = [m I, -(mc)^; (mc)^, I].
Vector6d unitInertiaApply(int p, const Vector6d& u) {
  const Vector3d ul = linear(u), uw = angular(u);
  Vector6d r = Vector6d::Zero();
  if (p == 0) {
    r.head<3>() = ul;
  } else if (p < 4) {
    const Vector3d e = Vector3d::Unit(p - 1);
    r.head<3>() = uw.cross(e);
    r.tail<3>() = e.cross(ul);
  } else {
    // I_xx, I_xy, I_xz, I_yy, I_yz, I_zz: the symmetric unit matrices.
    static constexpr int kRow[6] = {0, 0, 0, 1, 1, 2}, kCol[6] = {0, 1, 2, 1, 2, 2};
    const int a = kRow[p - 4], b = kCol[p - 4];
    r[3 + a] += uw[b];
    if (a != b) r[3 + b] += uw[a];
  }
  return r;
}

// bar(h) b = [F x b_w; F x b_l + n x b_w] for h = [F; n] (docs/theory.md §1), i.e. -(b x* h) read as a map of b.
Vector6d barApply(const Vector6d& h, const Vector6d& b) {
  const Vector3d F = linear(h), n = angular(h);
  return stack<double>(F.cross(angular(b)), F.cross(linear(b)) + n.cross(angular(b)));
}

template <class PoseAt>
void fillRegressor(const Model& model, PoseAt&& at, Eigen::Ref<Eigen::MatrixXd> Y) {
  if (Y.rows() != 6 || Y.cols() != 10 * model.numLinks())
    throw Error("baseRegressor: output must be 6 x " + std::to_string(10 * model.numLinks()));
  for (int j = 0; j < model.numLinks(); ++j) {
    const auto [T, v, a] = at(j);
    const LinkRegressor A = inertialForceRegressor(v, a - bodyGravity<double>(T.R, model.gravity()));
    for (int p = 0; p < 10; ++p) Y.col(10 * j + p) = T.actForce(A.col(p));
  }
}


// A free root joint has no torque rows: its "torques" are the base wrench, already Y_B's rows.
bool hasTorqueRows(const Link& L) { return L.nv > 0 && !(L.parent < 0 && L.type == JointType::Free); }

// Y_tau from the link poses and motion subspaces (child frame) `at(i)` -> (pose, S).
template <class SubspaceAt>
void fillTorqueRegressor(const Model& model, SubspaceAt&& at, const Eigen::Ref<const Eigen::MatrixXd>& YB,
                         Eigen::Ref<Eigen::MatrixXd> Yt) {
  if (YB.rows() != 6 || YB.cols() != 10 * model.numLinks() || Yt.rows() != torqueRegressorRows(model) ||
      Yt.cols() != YB.cols())
    throw Error("torqueRegressor: Y_B must be 6 x 10 N and Y_tau " + std::to_string(torqueRegressorRows(model)) + " x 10 N");
  Yt.setZero();
  int row = 0;
  for (int i = 0; i < model.numLinks(); ++i) {
    const Link& L = model.link(i);
    if (!hasTorqueRows(L)) continue;
    const auto [T, S] = at(i);
    for (int k = 0; k < L.nv; ++k, ++row) {
      const Vector6d s = T.actMotion(S.col(k));
      for (int j = 0; j < model.numLinks(); ++j)
        if (model.inSubtree(j, i)) Yt.row(row).segment<10>(10 * j) = s.transpose() * YB.block<6, 10>(0, 10 * j);
    }
  }
}

}  // namespace

InertialParameters inertialParameters(const RigidInertia& in) {
  const Vector3d h = in.mass * in.com;
  const Matrix3d C = skew<double>(in.com);
  const Matrix3d I = in.inertia_com - in.mass * C * C;
  InertialParameters phi;
  phi << in.mass, h, I(0, 0), I(0, 1), I(0, 2), I(1, 1), I(1, 2), I(2, 2);
  return phi;
}

VectorXd modelInertialParameters(const Model& model) {
  VectorXd phi(10 * model.numLinks());
  for (int j = 0; j < model.numLinks(); ++j) phi.segment<10>(10 * j) = inertialParameters(model.link(j).inertia);
  return phi;
}

std::vector<std::string> inertialParameterNames(const Model& model) {
  static const char* const kNames[10] = {"m", "mcx", "mcy", "mcz", "Ixx", "Ixy", "Ixz", "Iyy", "Iyz", "Izz"};
  std::vector<std::string> names;
  names.reserve(10 * model.numLinks());
  for (int j = 0; j < model.numLinks(); ++j)
    for (const char* n : kNames) names.push_back(model.link(j).name + ":" + n);
  return names;
}

LinkRegressor inertialForceRegressor(const Vector6d& v, const Vector6d& a_minus_g) {
  LinkRegressor A;
  for (int p = 0; p < 10; ++p) A.col(p) = unitInertiaApply(p, a_minus_g) + crossForce<double>(v, unitInertiaApply(p, v));
  return A;
}

void baseRegressor(const Model& model, const CmtmData& data, Eigen::Ref<Eigen::MatrixXd> Y) {
  fillRegressor(model, [&](int j) { return std::make_tuple(data.oXi[j].T, data.oXi[j].v, data.oXi[j].a); }, Y);
}

void baseRegressor(const Model& model, const RneaData<double>& data, Eigen::Ref<Eigen::MatrixXd> Y) {
  fillRegressor(model, [&](int j) { return std::make_tuple(data.oMi[j], data.v[j], data.a[j]); }, Y);
}

double addRegressorSeeds(const Model& model, const CmtmData& data, const Eigen::Ref<const Eigen::MatrixXd>& W,
                         CostSeeds& seeds) {
  if (W.rows() != 6 || W.cols() != 10 * model.numLinks())
    throw Error("addRegressorSeeds: W must be 6 x " + std::to_string(10 * model.numLinks()));
  double h = 0.0;
  for (int j = 0; j < model.numLinks(); ++j) {
    const Cmtm& X = data.oXi[j];
    const Vector6d& v = X.v;
    const Vector6d g = bodyGravity<double>(X.T.R, model.gravity());
    const Vector6d a_minus_g = X.a - g;
    Vector6d ga = Vector6d::Zero(), gv = Vector6d::Zero(), gx = Vector6d::Zero();
    for (int p = 0; p < 10; ++p) {
      // X_j^*T W_jp = X_j^-1 W_jp: the weight, dual to a force, is carried to the body frame as a motion vector.
      const Vector6d b = X.T.actMotionInverse(W.col(10 * j + p));
      const Vector6d Mv = unitInertiaApply(p, v);
      const Vector6d fp = unitInertiaApply(p, a_minus_g) + crossForce<double>(v, Mv);
      h += b.dot(fp);
      ga += unitInertiaApply(p, b);
      gv += barApply(Mv, b) - unitInertiaApply(p, crossMotion<double>(v, b));
      gx += barApply(fp, b);
    }
    // -[g x]^T g^a with [g x] = [0 g_l^; 0 0]: [0; g_l x g^a_l] (gravity turns with the link).
    gx.tail<3>() += linear(g).cross(linear(ga));
    seeds.g_x[j] += gx;
    seeds.g_v[j] += gv;
    seeds.g_a[j] += ga;
  }
  return h;
}


int torqueRegressorRows(const Model& model) {
  int rows = 0;
  for (const Link& L : model.links())
    if (hasTorqueRows(L)) rows += L.nv;
  return rows;
}

void torqueRegressor(const Model& model, const CmtmData& data, const Eigen::Ref<const Eigen::MatrixXd>& YB,
                     Eigen::Ref<Eigen::MatrixXd> Yt) {
  fillTorqueRegressor(model, [&](int i) { return std::tie(data.oXi[i].T, data.jet[i].S); }, YB, Yt);
}

void torqueRegressor(const Model& model, const RneaData<double>& data, const VectorXd& q,
                     const Eigen::Ref<const Eigen::MatrixXd>& YB, Eigen::Ref<Eigen::MatrixXd> Yt) {
  JointJet jet;
  const VectorXd zero = VectorXd::Zero(model.nv());
  fillTorqueRegressor(
      model,
      [&](int i) {
        const Link& L = model.link(i);
        computeJointJet(L, q.data() + L.q_index, zero.data() + L.v_index, zero.data() + L.v_index, data.joint[i], jet);
        return std::make_tuple(data.oMi[i], jet.S);
      },
      YB, Yt);
}

double addTorqueRegressorSeeds(const Model& model, const CmtmData& data, const Eigen::Ref<const Eigen::MatrixXd>& YB,
                               const Eigen::Ref<const Eigen::MatrixXd>& Wt, const double* q,
                               Eigen::Ref<Eigen::MatrixXd> WB, CostSeeds& seeds, double* direct_q) {
  const int cols = 10 * model.numLinks();
  if (YB.rows() != 6 || YB.cols() != cols || WB.rows() != 6 || WB.cols() != cols ||
      Wt.rows() != torqueRegressorRows(model) || Wt.cols() != cols)
    throw Error("addTorqueRegressorSeeds: Y_B and W_B must be 6 x 10 N and W_tau " +
                std::to_string(torqueRegressorRows(model)) + " x 10 N");
  double h = 0.0;
  int row = 0;
  JointSquare D;
  for (int i = 0; i < model.numLinks(); ++i) {
    const Link& L = model.link(i);
    if (!hasTorqueRows(L)) continue;
    const Pose3d& T = data.oXi[i].T;
    const JointSubspace& S = data.jet[i].S;
    for (int k = 0; k < L.nv; ++k, ++row) {
      const Vector6d s = T.actMotion(S.col(k));  // X_i S_i e_k, world frame
      Vector6d c = Vector6d::Zero();              // sum over sub(i) of B_j Wt_ik,j (a world wrench)
      for (int j = 0; j < model.numLinks(); ++j) {
        if (!model.inSubtree(j, i)) continue;
        const auto w = Wt.row(row).segment<10>(10 * j);
        c.noalias() += YB.block<6, 10>(0, 10 * j) * w.transpose();
        WB.block<6, 10>(0, 10 * j).noalias() += s * w;
      }
      h += s.dot(c);
      // d(c^T X_i S_i e_k) with X_i -> X_i (I + [dx x]): -(X_i^T c)^T [S e_k x] dx, i.e. the pose seed
      // (S e_k) x* (X_i^T c); and, when S depends on q, the row k of d(S^T (X_i^T c))/dq.
      const Vector6d cb = T.actForceInverse(c);
      seeds.g_x[i] += crossForce<double>(S.col(k), cb);
      if (hasTorqueCorrection(L)) {
        computeTorqueCorrection(L, q + L.q_index, cb, D);
        for (int m = 0; m < L.nv; ++m) direct_q[L.v_index + m] += D(k, m);
      }
    }
  }
  return h;
}

}  // namespace cmtm
