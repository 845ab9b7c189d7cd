#include "cmtm/motion/identification_problem.hpp"

#include <cmath>
#include <limits>

#include "cmtm/core/error.hpp"
#include "cmtm/core/random.hpp"
#include "cmtm/derivatives/cmtm_derivatives.hpp"
#include "cmtm/dynamics/reference_dynamics.hpp"
#include "cmtm/gradient/jacobian_route.hpp"
#include "cmtm/identification/regressor.hpp"
#include "cmtm/motion/geometry.hpp"
#include "cmtm/multibody/joint_jet.hpp"
#include "cmtm/spatial/so3.hpp"

namespace cmtm {
namespace {

// vee of the skew part: (B - B^T)^vee / 2.
Vector3d veeSkew(const Matrix3d& B) {
  return 0.5 * Vector3d(B(2, 1) - B(1, 2), B(0, 2) - B(2, 0), B(1, 0) - B(0, 1));
}

double hinge(double x) { return x > 0.0 ? x : 0.0; }

// S of a 1-DOF joint in its child frame ([0; axis] or [axis; 0]).
Vector6d oneDofSubspace(const Link& L) {
  JointSubspace S;
  constantJointSubspace(L, S);
  return S.col(0);
}

// The joint torque with the stance sole in contact: the floating-base RNEA puts the whole external wrench F_w on the
// base, so a joint between the base and the sole carries S^T of it less (in its own frame, X_i^T F_w).
double contactTorque(const Vector6d& S, bool carries_contact, const Pose3d& oMi, double tau, const Vector6d& fw) {
  return carries_contact ? tau - S.dot(oMi.actForceInverse(fw)) : tau;
}

// The pair distance of two link capsules whose links have world poses Ta, Tb.
CapsulePairDistance linkCapsuleDistance(const LinkCapsule& a, const Pose3d& Ta, const LinkCapsule& b, const Pose3d& Tb) {
  return capsulePairDistance(Ta.R * a.a + Ta.p, Ta.R * a.b + Ta.p, a.radius, Tb.R * b.a + Tb.p, Tb.R * b.b + Tb.p, b.radius);
}

}  // namespace

VectorXd contactJointTorques(const Model& model, int stance_link, const RneaData<double>& data) {
  VectorXd tau = data.tau;
  for (int i = 0; i < model.numLinks(); ++i) {
    const Link& L = model.link(i);
    if (L.nv == 0 || !model.inSubtree(stance_link, i)) continue;
    if (L.type == JointType::Free && L.parent < 0) {
      tau.segment(L.v_index, L.nv).setZero();
      continue;
    }
    if (L.nv != 1) throw Error("contact torques: joint '" + L.joint_name + "' on the stance leg has several degrees of freedom");
    tau[L.v_index] = contactTorque(oneDofSubspace(L), true, data.oMi[i], data.tau[L.v_index], data.fw);
  }
  return tau;
}

// The buffers of one worker thread.
struct IdentificationProblem::Worker : GradientData {
  Worker(const Model& model, int base_rank, int rows)
      : GradientData(model), W(rows, 10 * model.numLinks()), WB(6, 10 * model.numLinks()),
        dYbar(rows, base_rank), direct(3 * model.nv()), g(3 * model.nv()) {
    state.q.resize(model.nq());
    state.dq.resize(model.nv());
    state.ddq.resize(model.nv());
  }
  State state;
  Eigen::MatrixXd W;      // the regressor weight of the current sample (rows x 10 N: Y_B's, then Y_tau's)
  Eigen::MatrixXd WB;     // the whole-body weight folded onto Y_B (6 x 10 N)
  Eigen::MatrixXd dYbar;  // its rows of d kappa / d Ybar (rows x r)
  VectorXd direct;    // partials w.r.t. (q, dq, ddq) that need no pass (joint limits)
  VectorXd g;
};

IdentificationProblem::IdentificationProblem(const IdentificationScenario& s, int threads)
    : s_(s),
      w_(s.weights),
      spline_(s.model.nv(), s.control_points, s.horizon / (s.control_points - 3)),
      n_(s.model.nv()),
      K_(s.control_points),
      free_rows_(s.control_points - 6),
      samples_(s.numSamples()),
      torque_rows_(s.whole_body ? torqueRegressorRows(s.model) : 0),
      rows_(6 + torque_rows_),
      pool_(threads) {
  if (free_rows_ < 2) throw Error(s.source + ": control_points: need at least 8");
  for (int k = 0; k < samples_; ++k) times_.push_back(s.horizon * k / (samples_ - 1));
  for (int w = 0; w < pool_.size(); ++w) workers_.push_back(std::make_unique<Worker>(s.model, s.base.rank(), rows_));
  for (int i = 0; i < s.model.numLinks(); ++i) {
    const Link& L = s.model.link(i);
    if (L.nv != 1 || !std::isfinite(s.tau_max[L.v_index])) continue;
    limited_.push_back({i, L.v_index, oneDofSubspace(L), s.model.inSubtree(s.stance.link, i), s.tau_max[L.v_index]});
  }
  control_.resize(K_, n_);
  Y_.resize(rows_ * samples_, 10 * s.model.numLinks());
  Ybar_.resize(rows_ * samples_, s.base.rank());
  G_.resize(3 * n_, samples_);
  spline_gradient_.resize(K_, n_);
  penalty_.resize(samples_);
  // Two row blocks when each has at least r rows (the split, and so every rounding, is fixed by the problem size).
  qr_blocks_ = rows_ * (samples_ / 2) >= 2 * s.base.rank() ? 2 : 1;
  prepareBlocks(qr_blocks_, s.base.rank(), condition_);
  if (rows_ * samples_ < s.base.rank())
    throw Error(s.source + ": " + std::to_string(samples_) + " samples give fewer rows than the " +
                std::to_string(s.base.rank()) + " base parameters");
}

IdentificationProblem::~IdentificationProblem() = default;

void IdentificationProblem::useSpecializedPass(std::shared_ptr<const SpecializedPass> pass) {
  if (pass && pass->scope() != SpecializedPass::Scope::JetsAndWrench)
    throw Error(s_.source + ": the identification costs need a specialized pass of link-jet and wrench seeds "
                "(scope JetsAndWrench), not of torques and poses only");
  specialized_ = std::move(pass);
  for (auto& w : workers_) w->specialized = specialized_.get();
}

void IdentificationProblem::fillControlPoints(const double* x, Eigen::MatrixXd& c) const {
  for (int k = 0; k < 3; ++k) c.row(k) = s_.posture.transpose();
  for (int r = 0; r < free_rows_; ++r) c.row(3 + r) = Eigen::Map<const Eigen::RowVectorXd>(x + r * n_, n_);
  for (int k = K_ - 3; k < K_; ++k) c.row(k) = s_.posture.transpose();
}

Eigen::MatrixXd IdentificationProblem::controlPoints(const double* x) const {
  Eigen::MatrixXd c(K_, n_);
  fillControlPoints(x, c);
  return c;
}

std::vector<State> IdentificationProblem::sampleStates(const double* x) const {
  const Eigen::MatrixXd c = controlPoints(x);
  std::vector<State> out;
  out.reserve(times_.size());
  for (double t : times_) out.push_back(spline_.sample(c, t));
  return out;
}

VectorXd IdentificationProblem::initialGuess() const {
  // Every joint moves by a random offset at every free control point (a link that never moves shows only its
  // weight, and the regressor would be rank deficient); the floating base is then placed so that the stance sole
  // is exactly where it belongs at each control point: with X the sole pose at zero base coordinates (the root's
  // offset T_off included), T_J = T_off^-1 S* X^-1 T_off. Between control points the spline keeps it close.
  const Model& m = s_.model;
  Rng rng(s_.guess_seed);
  RneaData<double> rnea(m);
  const VectorXd zero = VectorXd::Zero(n_);
  const Pose3d& T_off = m.link(0).offset;
  VectorXd x(numParameters());
  for (int r = 0; r < free_rows_; ++r) {
    VectorXd q = s_.posture;
    for (int i = 6; i < n_; ++i) q[i] = std::min(std::max(q[i] + s_.guess_amplitude * rng.uniform(-1.0, 1.0), s_.q_min[i]), s_.q_max[i]);
    q.head<6>().setZero();
    referenceForwardKinematics<double>(m, q, zero, zero, VectorXd(), rnea);
    const Pose3d X = rnea.oMi[s_.stance.link] * s_.stance.offset;
    const Pose3d T_J = T_off.inverse() * s_.stance_pose * X.inverse() * T_off;
    q.head<3>() = T_J.p;
    q.segment<3>(3) = logSO3(T_J.R);
    x.segment(r * n_, n_) = q;
  }
  return x;
}

double IdentificationProblem::samplePenalty(const CmtmData& data, const State& state, CostSeeds* seeds,
                                            double* direct) const {
  const IdentificationWeights& w = w_;
  double h = 0.0;
  // Stance sole: fixed to within its tolerances (hinges on the position error and on ||R - R*||_F).
  {
    const int j = s_.stance.link;
    const Cmtm C = frameCmtm(data, s_.stance);
    const Vector3d e = C.T.p - s_.stance_pose.p;
    const double d = (C.T.R - s_.stance_pose.R).norm(), ne = e.norm();
    const double a = (1.0 - w.foot_margin) * s_.foot_position_tolerance;
    const double b = std::sqrt(2.0) * (1.0 - w.foot_margin) * s_.foot_rotation_tolerance;
    const double vp = hinge(ne - a), vr = hinge(d - b);
    h += 0.5 * w.foot * (vp * vp + vr * vr);
    if (seeds) {
      // Position: the point seed on link j, partial w vp e / |e|; orientation: d(1/2 ||R - R*||^2) is
      // -2 vee(R^T R*) in the sole frame (docs/theory.md §6), times w vr / d, carried to link j's frame by the sole's
      // fixed rotation.
      if (vp > 0) seeds->g_x[j] += pointPositionSeed(data.oXi[j].T.R, s_.stance.offset.p, (w.foot * vp / ne) * e);
      if (vr > 0)
        seeds->g_x[j].tail<3>() +=
            s_.stance.offset.R * ((-2.0 * w.foot * vr / d) * veeSkew(C.T.R.transpose() * s_.stance_pose.R));
    }
  }
  // Swing sole above the floor.
  {
    const int j = s_.swing.link;
    const Cmtm C = frameCmtm(data, s_.swing);
    const double v = hinge(s_.floor_height + s_.swing_clearance + w.clearance_margin - C.T.p.z());
    h += 0.5 * w.clearance * v * v;
    if (seeds && v > 0)
      seeds->g_x[j] += pointPositionSeed(data.oXi[j].T.R, s_.swing.offset.p, Vector3d(0, 0, -w.clearance * v));
  }
  // Contact wrench: friction cone, normal force, ZMP box.
  {
    const Vector6d& fw = data.fw;
    const double mu = (1.0 - w.friction_margin) * s_.friction;
    Vector6d gw = Vector6d::Zero();
    for (int a = 0; a < 2; ++a) {
      const double v = hinge(std::abs(fw[a]) - mu * fw[2]);
      h += 0.5 * w.friction * v * v;
      gw[a] += w.friction * v * (fw[a] >= 0 ? 1.0 : -1.0);
      gw[2] -= w.friction * v * mu;
    }
    const double vn = hinge(s_.min_normal_force - fw[2]);
    h += 0.5 * w.friction * vn * vn;
    gw[2] -= w.friction * vn;
    if (fw[2] > 0.5 * s_.min_normal_force) {  // the ZMP exists only with a clear normal force
      const double floor = s_.floor_height;
      const Eigen::Vector2d p((floor * fw[0] - fw[4]) / fw[2], (fw[3] + floor * fw[1]) / fw[2]);
      const Eigen::Vector2d d = p - s_.stance_pose.p.head<2>();
      const Eigen::Vector2d ax = s_.stance_pose.R.col(0).head<2>(), ay = s_.stance_pose.R.col(1).head<2>();
      const double ux = ax.dot(d), uy = ay.dot(d), m = w.zmp_margin;
      const double front = hinge(ux - (s_.zmp_front - m)), back = hinge(-ux - (s_.zmp_back - m));
      const double side = hinge(std::abs(uy) - (s_.zmp_lateral - m));
      h += 0.5 * w.zmp * (front * front + back * back + side * side);
      const Eigen::Vector2d gp = w.zmp * ((front - back) * ax + side * (uy >= 0 ? 1.0 : -1.0) * ay);
      if (seeds && gp.squaredNorm() > 0) gw += zmpPartial(fw, floor, 1e-9).transpose() * gp;
    }
    if (seeds && gw.squaredNorm() > 0) {
      seeds->g_w += gw;
      seeds->any_wrench = true;
    }
  }
  // Joint torques under the contact. d tau_c = d tau - S^T X_i^T d F_w - (F_w's part through the pose of link i):
  // with X_i -> X_i (I + [delta x]) that last term is (X_i^T F_w)^T [S x] delta, the link-pose seed -(S x* f_i).
  for (const LimitedJoint& J : limited_) {
    const Pose3d& T = data.oXi[J.link].T;
    const double tau = contactTorque(J.S, J.carries_contact, T, data.tau[J.v], data.fw);
    const double v = hinge(std::abs(tau) - (1.0 - w.torque_margin) * J.limit);
    if (v <= 0) continue;
    h += 0.5 * w.torque_limit * v * v;
    if (!seeds) continue;
    const double g = w.torque_limit * v * (tau >= 0 ? 1.0 : -1.0);
    seeds->g_tau[J.v] += g;
    if (J.carries_contact) {
      seeds->g_w -= g * T.actMotion(J.S);
      seeds->any_wrench = true;
      seeds->g_x[J.link] -= g * crossForce<double>(J.S, T.actForceInverse(data.fw));
    }
  }
  // Self-collision of the two link groups: the capsule end points are points fixed in their links.
  for (const auto& [ia, ib] : s_.collision_pairs) {
    const LinkCapsule &a = s_.collision_capsules[static_cast<size_t>(ia)], &b = s_.collision_capsules[static_cast<size_t>(ib)];
    const Pose3d &Ta = data.oXi[a.link].T, &Tb = data.oXi[b.link].T;
    const CapsulePairDistance d = linkCapsuleDistance(a, Ta, b, Tb);
    const double v = hinge(s_.collision_clearance + w.collision_margin - d.distance);
    if (v <= 0) continue;
    h += 0.5 * w.self_collision * v * v;
    if (!seeds) continue;
    const double g = -w.self_collision * v;  // d h / d distance
    seeds->g_x[a.link] += pointPositionSeed(Ta.R, a.a, g * d.grad_a1) + pointPositionSeed(Ta.R, a.b, g * d.grad_b1);
    seeds->g_x[b.link] += pointPositionSeed(Tb.R, b.a, g * d.grad_a2) + pointPositionSeed(Tb.R, b.b, g * d.grad_b2);
  }
  // Joint position and velocity limits: partials of (q, dq) directly.
  for (int i = 0; i < n_; ++i) {
    const double up = hinge(state.q[i] - (s_.q_max[i] - w.limit_margin)), down = hinge(s_.q_min[i] + w.limit_margin - state.q[i]);
    const double fast = hinge(std::abs(state.dq[i]) - (1.0 - w.velocity_margin) * s_.dq_max[i]);
    h += 0.5 * w.joint_limit * (up * up + down * down) + 0.5 * w.velocity_limit * fast * fast;
    if (direct) {
      direct[i] += w.joint_limit * (up - down);
      direct[n_ + i] += w.velocity_limit * fast * (state.dq[i] >= 0 ? 1.0 : -1.0);
    }
  }
  return h;
}

double IdentificationProblem::evaluate(const double* x, double* gradient, GradientRoute route) {
  const Model& m = s_.model;
  fillControlPoints(x, control_);
  // Pass 1, per sample: the regressor rows and the penalties.
  pool_.parallelFor(samples_, [&](int k, int worker) {
    Worker& W = *workers_[static_cast<size_t>(worker)];
    spline_.sample(control_, times_[static_cast<size_t>(k)], W.state);
    computeCmtmDynamics(m, W.state, W.cmtm);
    baseRegressor(m, W.cmtm, Y_.middleRows(rows_ * k, 6));
    if (torque_rows_ > 0) torqueRegressor(m, W.cmtm, Y_.middleRows(rows_ * k, 6), Y_.middleRows(rows_ * k + 6, torque_rows_));
    penalty_[k] = samplePenalty(W.cmtm, W.state, nullptr, nullptr);
  });
  // kappa by a tall-skinny QR: the row blocks of Ybar factored in parallel, then one QR of their stacked R factors.
  pool_.parallelFor(qr_blocks_, [&](int b, int) {
    const int first = b * samples_ / qr_blocks_, last = (b + 1) * samples_ / qr_blocks_;
    auto rows = Ybar_.middleRows(rows_ * first, rows_ * (last - first));
    reducedRegressor(s_.base, Y_.middleRows(rows_ * first, rows_ * (last - first)), rows);
    factorBlock(rows, b, condition_);
  });
  kappa_ = conditionNumberOfBlocks(condition_, pairs_);
  if (!std::isfinite(kappa_)) return kappa_;  // rank deficient on these samples: an invalid point for the line search
  double total = w_.condition * std::log(kappa_);
  for (int k = 0; k < samples_; ++k) total += penalty_[k];  // in sample order, whatever the threads
  const double knot = s_.horizon / (K_ - 3);
  if (!gradient) return total + splineSmoothness(control_, knot, w_.smoothness, nullptr);
  // Pass 2, per sample: d(w log kappa)/dY_k as a link-jet seed, plus the penalties' seeds; one DGC pass (or the
  // Jacobian route) gives the sample's gradient w.r.t. (q, dq, ddq).
  const double scale = w_.condition / kappa_;
  pool_.parallelFor(samples_, [&](int k, int worker) {
    Worker& W = *workers_[static_cast<size_t>(worker)];
    spline_.sample(control_, times_[static_cast<size_t>(k)], W.state);
    CostSeeds& seeds = preparePass(m, W.state, route, W);
    conditionSampleWeight(s_.base, Ybar_.middleRows(rows_ * k, rows_), pairs_, scale, W.dYbar, W.W);  // d(w log kappa)/dY_k
    W.direct.setZero();
    if (torque_rows_ > 0) {  // the torque rows' weight: partly onto Y_B's columns, partly pose seeds and q partials
      W.WB = W.W.topRows<6>();
      addTorqueRegressorSeeds(m, W.cmtm, Y_.middleRows(rows_ * k, 6), W.W.bottomRows(torque_rows_), W.state.q.data(), W.WB,
                              seeds, W.direct.data());
      addRegressorSeeds(m, W.cmtm, W.WB, seeds);
    } else {
      addRegressorSeeds(m, W.cmtm, W.W, seeds);
    }
    samplePenalty(W.cmtm, W.state, &seeds, W.direct.data());
    G_.col(k) = gradientFromSeeds(m, W.state, route, W) + W.direct;
  });
  spline_gradient_.setZero();
  VectorXd& g = workers_[0]->g;
  for (int k = 0; k < samples_; ++k) {  // reduced in sample order: bitwise independent of the thread count
    g = G_.col(k);
    spline_.accumulateGradient(times_[static_cast<size_t>(k)], g, spline_gradient_);
  }
  total += splineSmoothness(control_, knot, w_.smoothness, &spline_gradient_);
  Eigen::Map<Eigen::MatrixXd>(gradient, n_, free_rows_) = spline_gradient_.middleRows(3, free_rows_).transpose();
  return total;
}

IdentificationTrajectory IdentificationProblem::trajectory(const double* x, int refine) {
  const Model& m = s_.model;
  const Eigen::MatrixXd c = controlPoints(x);
  const int T = refine * (samples_ - 1) + 1;
  IdentificationTrajectory out;
  out.q.resize(T, n_), out.dq.resize(T, n_), out.ddq.resize(T, n_);
  out.wrench.resize(T, 6), out.zmp.resize(T, 2), out.stance.resize(T, 3), out.swing.resize(T, 3);
  out.links.resize(T, 3 * m.numLinks());
  out.torque_ratio = Eigen::MatrixXd::Zero(T, n_);
  RneaData<double> rnea(m);
  State st;
  for (int i = 0; i < T; ++i) {
    const double t = s_.horizon * i / (T - 1);
    out.t.push_back(t);
    st = spline_.sample(c, t);
    referenceInverseDynamics<double>(m, st.q, st.dq, st.ddq, VectorXd(), rnea);
    out.q.row(i) = st.q.transpose(), out.dq.row(i) = st.dq.transpose(), out.ddq.row(i) = st.ddq.transpose();
    const Vector6d& fw = rnea.fw;
    out.wrench.row(i) = fw.transpose();
    const double floor = s_.floor_height;
    out.zmp.row(i) << (floor * fw[0] - fw[4]) / fw[2], (fw[3] + floor * fw[1]) / fw[2];
    out.stance.row(i) = (rnea.oMi[s_.stance.link] * s_.stance.offset).p.transpose();
    out.swing.row(i) = (rnea.oMi[s_.swing.link] * s_.swing.offset).p.transpose();
    for (int j = 0; j < m.numLinks(); ++j) out.links.block<1, 3>(i, 3 * j) = rnea.oMi[j].p.transpose();
    for (const LimitedJoint& J : limited_)
      out.torque_ratio(i, J.v) = std::abs(contactTorque(J.S, J.carries_contact, rnea.oMi[J.link], rnea.tau[J.v], fw)) / J.limit;
  }
  return out;
}

IdentificationReport IdentificationProblem::constraints(const double* x, int refine) {
  IdentificationReport r;
  evaluate(x, nullptr, GradientRoute::Dgc);
  r.kappa = kappa_;
  const Model& m = s_.model;
  const Eigen::MatrixXd c = controlPoints(x);
  const int T = refine * (samples_ - 1) + 1;
  r.grid = T;
  r.foot_position_tolerance = s_.foot_position_tolerance;
  r.foot_rotation_tolerance = s_.foot_rotation_tolerance;
  const double inf = std::numeric_limits<double>::infinity();
  r.swing_clearance = r.zmp_margin = r.friction_margin = r.normal_force_margin = inf;
  r.torque_margin = r.collision_margin = inf;
  RneaData<double> rnea(m);
  State st;
  const Eigen::Vector2d ax = s_.stance_pose.R.col(0).head<2>(), ay = s_.stance_pose.R.col(1).head<2>();
  for (int i = 0; i < T; ++i) {
    st = spline_.sample(c, s_.horizon * i / (T - 1));
    referenceInverseDynamics<double>(m, st.q, st.dq, st.ddq, VectorXd(), rnea);
    const Pose3d stance = rnea.oMi[s_.stance.link] * s_.stance.offset;
    const Pose3d swing = rnea.oMi[s_.swing.link] * s_.swing.offset;
    r.foot_position_error = std::max(r.foot_position_error, (stance.p - s_.stance_pose.p).norm());
    r.foot_rotation_error = std::max(r.foot_rotation_error, logSO3(s_.stance_pose.R.transpose() * stance.R).norm());
    r.swing_clearance = std::min(r.swing_clearance, swing.p.z() - s_.floor_height - s_.swing_clearance);
    const Vector6d& fw = rnea.fw;
    r.normal_force_margin = std::min(r.normal_force_margin, fw[2] - s_.min_normal_force);
    r.friction_margin = std::min(r.friction_margin, s_.friction * fw[2] - std::max(std::abs(fw[0]), std::abs(fw[1])));
    const double floor = s_.floor_height;
    const Eigen::Vector2d p((floor * fw[0] - fw[4]) / fw[2], (fw[3] + floor * fw[1]) / fw[2]);
    const Eigen::Vector2d d = p - s_.stance_pose.p.head<2>();
    const double ux = ax.dot(d), uy = ay.dot(d);
    const double margin = fw[2] > 0 ? std::min({s_.zmp_front - ux, s_.zmp_back + ux, s_.zmp_lateral - std::abs(uy)}) : -inf;
    r.zmp_margin = std::min(r.zmp_margin, margin);
    for (const LimitedJoint& J : limited_) {
      const double margin = J.limit - std::abs(contactTorque(J.S, J.carries_contact, rnea.oMi[J.link], rnea.tau[J.v], fw));
      if (margin < r.torque_margin) r.torque_margin = margin, r.torque_worst_joint = m.link(J.link).joint_name;
    }
    for (const auto& [ia, ib] : s_.collision_pairs) {
      const LinkCapsule &a = s_.collision_capsules[static_cast<size_t>(ia)], &b = s_.collision_capsules[static_cast<size_t>(ib)];
      const double margin = linkCapsuleDistance(a, rnea.oMi[a.link], b, rnea.oMi[b.link]).distance - s_.collision_clearance;
      if (margin < r.collision_margin) r.collision_margin = margin, r.collision_worst_pair = m.link(a.link).name + "/" + m.link(b.link).name;
    }
    for (int k = 0; k < n_; ++k) {
      r.joint_limit_excess = std::max({r.joint_limit_excess, st.q[k] - s_.q_max[k], s_.q_min[k] - st.q[k]});
      r.velocity_excess = std::max(r.velocity_excess, std::abs(st.dq[k]) - s_.dq_max[k]);
    }
  }
  return r;
}

}  // namespace cmtm
