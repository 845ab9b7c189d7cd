#include "cmtm/identification/regressor.hpp"

#include "cmtm/core/error.hpp"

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

}  // namespace cmtm
