// cmtm-bench simulate: plays an optimized §6.3 motion in MuJoCo (issue 14's simulation check). The arm's link
// capsules and the scenario's obstacles become MuJoCo geoms (contacts between links and obstacles only); our planned
// torques (the reference RNEA along the optimized B-spline) are applied as feed-forward with a light PD on the
// planned trajectory, and once with the feed-forward alone, to show how much of the motion our torques explain.
#include <cmath>
#include <fstream>
#include <memory>
#include <sstream>

#include <fmt/core.h>

#include "cmtm/core/error.hpp"
#include "cmtm/core/parse.hpp"
#include "cmtm/dynamics/inverse_dynamics.hpp"
#include "cmtm/dynamics/reference_dynamics.hpp"
#include "cmtm/motion/scenario.hpp"
#include "cmtm/motion/trajectory.hpp"
#include "commands/commands.hpp"
#include "commands/motion_common.hpp"
#include "options/validators.hpp"
#include "output/build_info.hpp"
#include "output/exit_codes.hpp"
#include "output/output_file.hpp"
#include "reports/peers.hpp"
#ifdef CMTM_HAVE_MUJOCO
#include "mujoco_peer.hpp"
#endif

namespace cmtm::cli {
namespace {

// control_points.csv of `optimize --out`: a header "k,<coordinate labels>", then one row per control point.
Eigen::MatrixXd readControlPoints(const std::string& file, const Model& model, int expected_rows) {
  std::ifstream in(file);
  if (!in) throw Error(file + ": cannot open the control points (write them with optimize --out DIR)");
  std::string line;
  if (!std::getline(in, line)) throw Error(file + ": empty");
  const std::vector<std::string> labels = coordinateLabels(model);
  std::string expected = "k";
  for (const std::string& l : labels) expected += "," + l;
  if (line != expected) throw Error(file + ": line 1: expected the header '" + expected.substr(0, 60) + "...' of model '" + model.name() + "'");
  Eigen::MatrixXd c(expected_rows, model.nv());
  int row = 0;
  for (int line_no = 2; std::getline(in, line); ++line_no) {
    if (line.empty()) continue;
    if (row == expected_rows) throw Error(file + ": line " + std::to_string(line_no) + ": more than the scenario's " + std::to_string(expected_rows) + " control points");
    std::stringstream ss(line);
    std::string cell;
    std::getline(ss, cell, ',');  // k
    for (int k = 0; k < model.nv(); ++k) {
      if (!std::getline(ss, cell, ','))
        throw Error(file + ": line " + std::to_string(line_no) + ": " + std::to_string(k) + " of " + std::to_string(model.nv()) + " coordinates");
      const std::optional<double> v = parseDouble(cell);
      if (!v || !std::isfinite(*v))
        throw Error(file + ": line " + std::to_string(line_no) + ", column " + labels[static_cast<size_t>(k)] + ": '" + cell + "' is not a finite number");
      c(row, k) = *v;
    }
    if (std::getline(ss, cell, ',')) throw Error(file + ": line " + std::to_string(line_no) + ": more columns than coordinates");
    ++row;
  }
  if (row != expected_rows)
    throw Error(file + ": " + std::to_string(row) + " control points; the scenario has " + std::to_string(expected_rows));
  return c;
}

#ifdef CMTM_HAVE_MUJOCO
struct SimRun {
  double kp = 0, kd = 0;
  std::vector<double> t, tracking, ee_error, torque_ratio;
  std::vector<int> contacts;
  Eigen::MatrixXd q;  // steps x nq: simulated configuration
  double max_tracking = 0, final_tracking = 0, max_ee_error = 0, max_torque_ratio = 0, max_penetration = 0;
  double max_pd = 0, max_ff = 0;  // largest |applied - feed-forward| and |feed-forward| over the motion
  int contact_steps = 0, worst_joint = -1;
};

SimRun play(const Scenario& s, peer::MujocoPeer& mj, const SplineTrajectory& spline, const Eigen::MatrixXd& c,
            double dt, double kp, double kd) {
  const Model& m = s.model;
  const int steps = static_cast<int>(std::lround(s.horizon / dt));
  SimRun r;
  r.kp = kp, r.kd = kd;
  r.q.resize(steps + 1, m.nq());
  RneaData<double> rnea(m);
  State plan = spline.sample(c, 0.0), mid = plan;  // sized once; sample(c, t, plan) then reuses them
  mj.simReset(plan);
  for (int k = 0; k <= steps; ++k) {
    const double t = std::min(k * dt, s.horizon);
    // The feed-forward of the step [t, t + dt] from the plan at its midpoint (held over the step, a torque taken at
    // t would lag by dt / 2 and drift by O(dt)); the PD reference and the error at t.
    spline.sample(c, std::min(t + 0.5 * dt, s.horizon), mid);
    const VectorXd tau = inverseDynamics(m, mid, rnea);
    spline.sample(c, t, plan);
    // The planned end-effector position (reference kinematics of the planned state).
    referenceForwardKinematics<double>(m, plan.q, plan.dq, plan.ddq, VectorXd(), rnea);
    const Vector3d ee_plan = (rnea.oMi[s.end_effector.link] * s.end_effector.offset).p;
    r.t.push_back(t);
    r.q.row(k) = mj.simConfiguration(plan.q).transpose();
    const Vector3d ee = mj.simFramePosition(0);
    if (k < steps) mj.simStep(plan, mid, tau, kp, kd);
    r.tracking.push_back(k < steps ? mj.simTrackingError() : r.tracking.back());
    r.ee_error.push_back((ee - ee_plan).norm());
    double ratio = 0;
    for (int i = 0; i < m.nv(); ++i)
      if (std::isfinite(s.torque_limit[i]) && std::abs(mj.simAppliedTorques()[i]) / s.torque_limit[i] > ratio) {
        ratio = std::abs(mj.simAppliedTorques()[i]) / s.torque_limit[i];
        if (ratio > r.max_torque_ratio) r.worst_joint = i;
      }
    r.torque_ratio.push_back(ratio);
    if (k < steps) {
      r.max_pd = std::max(r.max_pd, (mj.simAppliedTorques() - tau).norm());
      r.max_ff = std::max(r.max_ff, tau.norm());
    }
    r.contacts.push_back(mj.simContacts());
    r.max_tracking = std::max(r.max_tracking, r.tracking.back());
    r.max_ee_error = std::max(r.max_ee_error, r.ee_error.back());
    r.max_torque_ratio = std::max(r.max_torque_ratio, ratio);
    r.max_penetration = std::max(r.max_penetration, mj.simPenetration());
    if (mj.simContacts() > 0) ++r.contact_steps;
  }
  r.final_tracking = r.tracking.back();
  return r;
}

nlohmann::json runJson(const SimRun& r, const Model& m) {
  std::string joint = "-";
  for (const Link& L : m.links())
    if (r.worst_joint >= L.v_index && r.worst_joint < L.v_index + L.nv) joint = L.joint_name;
  return {{"kp", r.kp}, {"kd", r.kd}, {"max_tracking_error_rad", r.max_tracking}, {"final_tracking_error_rad", r.final_tracking},
          {"max_end_effector_error_m", r.max_ee_error}, {"max_torque_over_limit", r.max_torque_ratio},
          {"max_torque_joint", joint}, {"steps_with_contacts", r.contact_steps}, {"max_penetration_m", r.max_penetration},
          {"max_pd_torque_over_max_feedforward", r.max_ff > 0 ? r.max_pd / r.max_ff : 0.0}};
}
#endif

int runSimulate(const SimulateOptions& o) {
  const Scenario s = loadScenario(o.scenario);  // the inputs first: their errors are the same in every build
  const Model& m = s.model;
  const Eigen::MatrixXd c = readControlPoints(o.control_points, m, s.control_points);
#ifndef CMTM_HAVE_MUJOCO
  throw Error("simulate: this build has no MuJoCo peer (scripts/setup.sh --peers, then rebuild)");
#else
  const SplineTrajectory spline(m.nv(), s.control_points, s.horizon / (s.control_points - 3));
  peer::SimulationGeometry g;
  for (const LinkCapsule& cap : s.capsules) {
    Shape shape;
    shape.kind = ShapeKind::Capsule;
    shape.a = cap.a, shape.b = cap.b, shape.radius = cap.radius;
    g.link_shapes.emplace_back(cap.link, shape);
  }
  for (const Obstacle& ob : s.obstacles) g.world_shapes.insert(g.world_shapes.end(), ob.shapes.begin(), ob.shapes.end());
  g.tracked.push_back(s.end_effector);
  g.timestep = o.timestep;
  peer::MujocoPeer mj(m, &g);
  const SimRun pd = play(s, mj, spline, c, o.timestep, o.kp, o.kd);
  const SimRun ff = play(s, mj, spline, c, o.timestep, 0.0, 0.0);
  const auto line = [](const char* name, const SimRun& r) {
    fmt::print("{:<26} tracking error max {:.2e} rad (final {:.2e}), end effector off by {:.2e} m at most, torque "
               "{:.2f} x its limit at most (PD part {:.1e} of the feed-forward), {} step(s) with contacts (deepest "
               "{:.2e} m)\n",
               name, r.max_tracking, r.final_tracking, r.max_ee_error, r.max_torque_ratio,
               r.max_ff > 0 ? r.max_pd / r.max_ff : 0.0, r.contact_steps, r.max_penetration);
  };
  fmt::print("MuJoCo {} plays '{}' ({} s, {} obstacle shapes, {} link capsules, RK4 at {} s):\n", peer::mujocoVersion(),
             s.name, s.horizon, g.world_shapes.size(), g.link_shapes.size(), o.timestep);
  line(fmt::format("feed-forward + PD ({:g}, {:g})", o.kp, o.kd).c_str(), pd);
  line("feed-forward alone", ff);
  if (!o.out.empty()) {
    OutputBatch files;
    nlohmann::json summary{{"scenario", s.name}, {"scenario_file", s.source}, {"control_points", o.control_points},
                           {"mujoco", peer::mujocoVersion()}, {"timestep_s", o.timestep}, {"integrator", "RK4"},
                           {"feedforward_and_pd", runJson(pd, m)}, {"feedforward_only", runJson(ff, m)},
                           {"build", buildInfoJson()}};
    files.add(o.out + "/summary.json", summary.dump(1) + "\n");
    std::ostringstream t;
    const std::vector<std::string> labels = coordinateLabels(m);
    t << "t,tracking_pd,tracking_ff,ee_error_pd,ee_error_ff,torque_ratio_pd,torque_ratio_ff,contacts_pd,contacts_ff";
    RneaData<double> rnea(m);
    for (const char* p : {"plan", "pd", "ff"})
      for (const std::string& l : labels) t << "," << p << ":" << l;
    t << "\n";
    State plan = spline.sample(c, 0.0);
    for (size_t k = 0; k < pd.t.size(); k += 10) {  // every 10th step
      const int r = static_cast<int>(k);
      spline.sample(c, pd.t[k], plan);
      t << fmt::format("{:.6g},{:.6e},{:.6e},{:.6e},{:.6e},{:.6g},{:.6g},{},{}", pd.t[k], pd.tracking[k], ff.tracking[k],
                       pd.ee_error[k], ff.ee_error[k], pd.torque_ratio[k], ff.torque_ratio[k], pd.contacts[k], ff.contacts[k]);
      for (int i = 0; i < m.nq(); ++i) t << fmt::format(",{:.8g}", plan.q[i]);
      for (int i = 0; i < m.nq(); ++i) t << fmt::format(",{:.8g}", pd.q(r, i));
      for (int i = 0; i < m.nq(); ++i) t << fmt::format(",{:.8g}", ff.q(r, i));
      t << "\n";
    }
    files.add(o.out + "/tracking.csv", t.str());
    files.commit();
    fmt::print("wrote {}/summary.json, tracking.csv\n", o.out);
  }
  return pd.contact_steps == 0 ? kExitSuccess : kExitCheckFailed;
#endif
}

}  // namespace

void registerSimulateCommand(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<SimulateOptions>();
  CLI::App* cmd = app.add_subcommand(
      "simulate",
      "Play an optimized motion of a scenario (paper §6.3) in MuJoCo: the link capsules and obstacles as geoms, our "
      "planned torques as feed-forward plus a light PD on the planned trajectory, and the feed-forward alone; reports "
      "tracking error, torques against their limits and contacts with obstacles. Exit code 0 without contacts, 1 "
      "with, 2 on bad input (needs the MuJoCo peer).");
  cmd->add_option("-s,--scenario", o->scenario, "motion scenario, e.g. fixtures/scenarios/spherical-arm.json")->required()->check(nonEmpty());
  cmd->add_option("-c,--control-points", o->control_points, "control_points.csv written by optimize --out")->required()->check(nonEmpty());
  cmd->add_option("--kp", o->kp, "PD stiffness, in acceleration units (scaled by the mass matrix) [1/s^2]")->capture_default_str()->check(CLI::Range(0.0, 1e6));
  cmd->add_option("--kd", o->kd, "PD damping, in acceleration units [1/s]")->capture_default_str()->check(CLI::Range(0.0, 1e6));
  cmd->add_option("--timestep", o->timestep, "integrator step [s], in [1e-5, 0.01]")->capture_default_str()->check(CLI::Range(1e-5, 0.01));
  cmd->add_option("-o,--out", o->out, "directory for summary.json and tracking.csv (default: none)");
  cmd->callback([o, &exit_code] { exit_code = runSimulate(*o); });
}

}  // namespace cmtm::cli
