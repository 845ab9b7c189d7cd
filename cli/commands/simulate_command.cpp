// cmtm-bench simulate: plays an optimized §6.3 or §6.4 motion in a simulator peer, MuJoCo (the independent check
// that the motion holds up in another simulator; peer/simulator.hpp). The arm's link capsules and the scenario's obstacles become MuJoCo geoms (contacts between links and obstacles only); our planned
// torques (the reference RNEA along the optimized B-spline) are applied as feed-forward with a light PD on the
// planned trajectory, and once with the feed-forward alone, to show how much of the motion our torques explain.
#include <cmath>
#include <filesystem>
#include <memory>
#include <sstream>

#include <fmt/core.h>

#include "cmtm/core/error.hpp"
#include "cmtm/core/parse.hpp"
#include "cmtm/dynamics/inverse_dynamics.hpp"
#include "cmtm/dynamics/reference_dynamics.hpp"
#include "cmtm/io/input_file.hpp"
#include "cmtm/motion/identification_problem.hpp"
#include "cmtm/motion/scenario.hpp"
#include "cmtm/spatial/so3.hpp"
#include "cmtm/motion/trajectory.hpp"
#include "commands/commands.hpp"
#include "commands/motion_common.hpp"
#include "options/validators.hpp"
#include "output/build_info.hpp"
#include "output/exit_codes.hpp"
#include "output/output_file.hpp"
#include "registration.hpp"

namespace cmtm::cli {
namespace {

// control_points.csv of `optimize --out`: a header "k,<coordinate labels>", then one row per control point.
Eigen::MatrixXd readControlPoints(const std::string& file, const Model& model, int expected_rows) {
  std::string text;
  try {
    text = readInputFile(file, "control points");
  } catch (const Error& e) {
    throw Error(std::string(e.what()) + " (write the control points with optimize --out DIR)");
  }
  std::istringstream in(text);
  std::string line;
  if (!std::getline(in, line)) throw Error(file + ": empty");
  const std::vector<std::string> labels = coordinateLabels(model);
  const std::string expected = controlPointsHeader(model);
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

struct SimRun {
  double kp = 0, kd = 0;
  std::vector<double> t, tracking, ee_error, torque_ratio;
  std::vector<int> contacts;
  Eigen::MatrixXd q;  // steps x nq: simulated configuration
  double max_tracking = 0, final_tracking = 0, max_ee_error = 0, max_torque_ratio = 0, max_penetration = 0;
  double max_pd = 0, max_ff = 0;  // largest |applied - feed-forward| and |feed-forward| over the motion
  int contact_steps = 0, worst_joint = -1;
};

SimRun play(const Scenario& s, peer::Simulator& sim, const SplineTrajectory& spline, const Eigen::MatrixXd& c,
            double dt, double kp, double kd) {
  const Model& m = s.model;
  const int steps = static_cast<int>(std::lround(s.horizon / dt));
  SimRun r;
  r.kp = kp, r.kd = kd;
  r.q.resize(steps + 1, m.nq());
  RneaData<double> rnea(m);
  State plan = spline.sample(c, 0.0), mid = plan;  // sized once; sample(c, t, plan) then reuses them
  sim.reset(plan);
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
    r.q.row(k) = sim.configuration(plan.q).transpose();
    const Vector3d ee = sim.framePosition(0);
    if (k < steps) sim.step(plan, mid, tau, kp, kd);
    r.tracking.push_back(k < steps ? sim.trackingError() : r.tracking.back());
    r.ee_error.push_back((ee - ee_plan).norm());
    double ratio = 0;
    for (int i = 0; i < m.nv(); ++i)
      if (std::isfinite(s.torque_limit[i]) && std::abs(sim.appliedTorques()[i]) / s.torque_limit[i] > ratio) {
        ratio = std::abs(sim.appliedTorques()[i]) / s.torque_limit[i];
        if (ratio > r.max_torque_ratio) r.worst_joint = i;
      }
    r.torque_ratio.push_back(ratio);
    if (k < steps) {
      r.max_pd = std::max(r.max_pd, (sim.appliedTorques() - tau).norm());
      r.max_ff = std::max(r.max_ff, tau.norm());
    }
    r.contacts.push_back(sim.contacts());
    r.max_tracking = std::max(r.max_tracking, r.tracking.back());
    r.max_ee_error = std::max(r.max_ee_error, r.ee_error.back());
    r.max_torque_ratio = std::max(r.max_torque_ratio, ratio);
    r.max_penetration = std::max(r.max_penetration, sim.penetration());
    if (sim.contacts() > 0) ++r.contact_steps;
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

// The §6.4 one-leg motion on a floor: box feet under the soles (half sizes foot_half, 1 cm thick, the friction of the
// scenario), no force on the floating base, our joint torques under the contact (tau_c) at each step's midpoint as
// feed-forward plus a joint-by-joint PD. Reports whether the robot stays up, the stance-foot slip, and the centre of
// pressure of the stance foot's contacts against the planned ZMP.
int simulateIdentification(const SimulateOptions& o, const IdentificationScenario& s, const Eigen::MatrixXd& c) {
  const Model& m = s.model;
  const SplineTrajectory spline(m.nv(), s.control_points, s.horizon / (s.control_points - 3));
  peer::SimulationGeometry g;
  for (const Frame* sole : {&s.stance, &s.swing}) {
    Shape box;
    box.kind = ShapeKind::Box;
    box.rotation = sole->offset.R;
    box.half_extents = Vector3d(o.foot_half_length, o.foot_half_width, 0.005);
    box.center = sole->offset.p + sole->offset.R * Vector3d(0, 0, 0.005);  // its bottom face on the sole plane
    g.link_shapes.emplace_back(sole->link, box);
  }
  g.tracked = {s.stance, s.swing};
  g.floor = true;
  g.floor_height = s.floor_height;
  g.friction = s.friction;
  g.actuated_base = false;
  g.timestep = o.timestep;
  const std::unique_ptr<peer::Simulator> simulator = peer::makeSimulator(m, g);
  peer::Simulator& sim = *simulator;
  const bool computed_torque = o.controller == "computed-torque";
  const int steps = static_cast<int>(std::lround(s.horizon / o.timestep));
  RneaData<double> rnea(m);
  State plan = spline.sample(c, 0.0), mid = plan;
  sim.reset(plan);
  const Vector3d stance0 = sim.framePosition(0);
  std::ostringstream t;
  t << "t,base_height_error,base_tilt_error,stance_slip,normal_force,cop_x,cop_y,zmp_x,zmp_y,swing_contacts,tracking\n";
  double worst_slip = 0, worst_cop = 0, worst_height = 0, worst_tilt = 0, fall_time = -1;
  double steady_cop = 0, drift_time = -1;  // CoP error while the base is within 0.05 rad of the plan, and when it leaves
  int swing_contact_steps = 0, lost_contact_steps = 0;
  for (int k = 0; k <= steps; ++k) {
    const double time = std::min(k * o.timestep, s.horizon);
    spline.sample(c, std::min(time + 0.5 * o.timestep, s.horizon), mid);
    spline.sample(c, time, plan);
    VectorXd tau;
    State at = mid;  // the state whose joint maps convert tau
    if (computed_torque) {
      // Computed torque under the contact: the accelerations the plan wants from where the robot is, base included
      // (a_des = ddq + kp (q_plan - q) + kd (dq_plan - dq)), and the joint torques that produce them when the stance
      // foot carries the whole wrench (our inverse dynamics, then tau_c). The floating base is steered through the
      // contact: this is what balances the robot.
      at = sim.state(plan.q);
      at.ddq = mid.ddq + o.kp * (plan.q - at.q) + o.kd * (plan.dq - at.dq);
      referenceInverseDynamics<double>(m, at.q, at.dq, at.ddq, VectorXd(), rnea);
    } else {
      referenceInverseDynamics<double>(m, mid.q, mid.dq, mid.ddq, VectorXd(), rnea);
    }
    tau = contactJointTorques(m, s.stance.link, rnea);
    referenceInverseDynamics<double>(m, plan.q, plan.dq, plan.ddq, VectorXd(), rnea);
    const Vector6d& fw = rnea.fw;
    const Eigen::Vector2d zmp((s.floor_height * fw[0] - fw[4]) / fw[2], (fw[3] + s.floor_height * fw[1]) / fw[2]);
    const Pose3d base_plan = rnea.oMi[0];
    // The simulated base pose: our forward kinematics of the simulated configuration.
    const VectorXd q = sim.configuration(plan.q);
    referenceForwardKinematics<double>(m, q, VectorXd::Zero(m.nv()), VectorXd::Zero(m.nv()), VectorXd(), rnea);
    const Pose3d base = rnea.oMi[0];
    const double height_error = base.p.z() - base_plan.p.z();
    const double tilt = logSO3(base_plan.R.transpose() * base.R).norm();
    const Vector3d stance = sim.framePosition(0);
    const double slip = (stance - stance0).head<2>().norm();
    const peer::ContactSummary foot = sim.contactsOf(s.stance.link), other = sim.contactsOf(s.swing.link);
    if (k < steps) sim.step(plan, at, tau, computed_torque ? 0.0 : o.kp, computed_torque ? 0.0 : o.kd);
    if (fall_time < 0 && (height_error < -0.1 || tilt > 0.5)) fall_time = time;
    if (drift_time < 0 && tilt > 0.05) drift_time = time;
    const bool settled = time >= 0.05;  // the soft contact settles under the robot's weight in the first 50 ms
    if (drift_time < 0 && settled && foot.normal_force > 0)
      steady_cop = std::max(steady_cop, (foot.center_of_pressure.head<2>() - zmp).norm());
    if (fall_time < 0) {  // the statistics of the motion while the robot is up
      worst_slip = std::max(worst_slip, slip);
      worst_height = std::max(worst_height, std::abs(height_error));
      worst_tilt = std::max(worst_tilt, tilt);
      if (time >= 0.05 && foot.normal_force > 0) worst_cop = std::max(worst_cop, (foot.center_of_pressure.head<2>() - zmp).norm());
      if (other.contacts > 0) ++swing_contact_steps;
      if (foot.contacts == 0) ++lost_contact_steps;
    }
    if (k % 10 == 0)
      t << fmt::format("{:.6g},{:.6e},{:.6e},{:.6e},{:.6g},{:.8g},{:.8g},{:.8g},{:.8g},{},{:.6e}\n", time, height_error, tilt,
                       slip, foot.normal_force, foot.center_of_pressure.x(), foot.center_of_pressure.y(), zmp.x(),
                       zmp.y(), other.contacts, sim.trackingError());
  }
  const bool up = fall_time < 0;
  fmt::print("MuJoCo {} plays '{}' ({} s on the {} foot; box feet {:g} x {:g} m, mu {:g}; RK4 at {} s; {} with gains {:g}, "
             "{:g}):\n",
             sim.version(), s.name, s.horizon, m.link(s.stance.link).name, 2 * o.foot_half_length,
             2 * o.foot_half_width, s.friction, o.timestep, o.controller, o.kp, o.kd);
  if (up)
    fmt::print("stays up for the whole horizon: base within {:.2e} m and {:.2e} rad of the plan, stance foot slips {:.2e} m, "
               "its centre of pressure within {:.2e} m of the planned ZMP, {} step(s) with the swing foot on the floor, {} "
               "without the stance foot\n",
               worst_height, worst_tilt, worst_slip, worst_cop, swing_contact_steps, lost_contact_steps);
  else
    fmt::print("FALLS at t = {:.3f} s (base more than 0.1 m low or 0.5 rad off the plan); until then: slip {:.2e} m, centre of "
               "pressure within {:.2e} m of the planned ZMP\n",
               fall_time, worst_slip, worst_cop);
  fmt::print("the base stays within 0.05 rad of the plan until t = {:.3f} s, and the centre of pressure within {:.2e} m of the "
             "planned ZMP until then (after 50 ms of contact settling)\n",
             drift_time < 0 ? s.horizon : drift_time, steady_cop);
  if (!o.out.empty()) {
    OutputBatch files;
    nlohmann::json summary{{"scenario", s.name}, {"scenario_file", s.source}, {"control_points", o.control_points},
                           {"mujoco", sim.version()}, {"timestep_s", o.timestep}, {"integrator", "RK4"},
                           {"controller", o.controller}, {"kp", o.kp}, {"kd", o.kd}, {"foot_box_m", {2 * o.foot_half_length, 2 * o.foot_half_width, 0.01}},
                           {"friction", s.friction}, {"stays_up", up}, {"fall_time_s", up ? nlohmann::json(nullptr) : nlohmann::json(fall_time)},
                           {"max_base_height_error_m", worst_height}, {"max_base_tilt_error_rad", worst_tilt},
                           {"max_stance_slip_m", worst_slip}, {"max_cop_to_planned_zmp_m", worst_cop},
                           {"steps_with_swing_foot_contact", swing_contact_steps},
                           {"steps_without_stance_contact", lost_contact_steps},
                           {"base_within_0_05_rad_until_s", drift_time < 0 ? s.horizon : drift_time},
                           {"max_cop_to_planned_zmp_until_then_m", steady_cop}, {"build", buildInfoJson()}};
    if (up) summary.erase("fall_time_s");
    files.add(o.out + "/summary.json", summary);
    files.add(o.out + "/tracking.csv", t.str());
    files.commit();
    fmt::print("wrote {}/summary.json, tracking.csv\n", o.out);
  }
  return up ? kExitSuccess : kExitCheckFailed;
}

int runSimulate(const SimulateOptions& o) {
  // Which kind of scenario: a peek at its format (a text that does not parse goes to the motion reader, whose
  // error says why). The file is read once: a pipe (`-s <(cat f)`) cannot be read twice.
  const std::string text = readInputFile(o.scenario, "scenario");
  const std::string base_directory = o.scenario == "-" ? "" : std::filesystem::path(o.scenario).parent_path().string();
  const nlohmann::json head = nlohmann::json::parse(text, nullptr, false);
  if (!o.out.empty()) checkOutputsBeforeWork({{}, {o.out}});
  if (!head.is_discarded() && head.is_object() && head.contains("format") && head.at("format") == "cmtm-identification") {
    const IdentificationScenario s = identificationScenarioFromText(text, o.scenario, base_directory);
    const Eigen::MatrixXd c = readControlPoints(o.control_points, s.model, s.control_points);
    return simulateIdentification(o, s, c);
  }
  const Scenario s = scenarioFromText(text, o.scenario, base_directory);  // the inputs first: their errors are the same in every build
  const Model& m = s.model;
  const Eigen::MatrixXd c = readControlPoints(o.control_points, m, s.control_points);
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
  const std::unique_ptr<peer::Simulator> simulator = peer::makeSimulator(m, g);
  peer::Simulator& sim = *simulator;
  const SimRun pd = play(s, sim, spline, c, o.timestep, o.kp, o.kd);
  const SimRun ff = play(s, sim, spline, c, o.timestep, 0.0, 0.0);
  const auto line = [](const char* name, const SimRun& r) {
    fmt::print("{:<26} tracking error max {:.2e} rad (final {:.2e}), end effector off by {:.2e} m at most, torque "
               "{:.2f} x its limit at most (PD part {:.1e} of the feed-forward), {} step(s) with contacts (deepest "
               "{:.2e} m)\n",
               name, r.max_tracking, r.final_tracking, r.max_ee_error, r.max_torque_ratio,
               r.max_ff > 0 ? r.max_pd / r.max_ff : 0.0, r.contact_steps, r.max_penetration);
  };
  fmt::print("MuJoCo {} plays '{}' ({} s, {} obstacle shapes, {} link capsules, RK4 at {} s):\n", sim.version(),
             s.name, s.horizon, g.world_shapes.size(), g.link_shapes.size(), o.timestep);
  line(fmt::format("feed-forward + PD ({:g}, {:g})", o.kp, o.kd).c_str(), pd);
  line("feed-forward alone", ff);
  if (!o.out.empty()) {
    OutputBatch files;
    nlohmann::json summary{{"scenario", s.name}, {"scenario_file", s.source}, {"control_points", o.control_points},
                           {"mujoco", sim.version()}, {"timestep_s", o.timestep}, {"integrator", "RK4"},
                           {"feedforward_and_pd", runJson(pd, m)}, {"feedforward_only", runJson(ff, m)},
                           {"build", buildInfoJson()}};
    files.add(o.out + "/summary.json", summary);
    std::ostringstream t;
    const std::vector<std::string> labels = coordinateLabels(m);
    t << "t,tracking_pd,tracking_ff,ee_error_pd,ee_error_ff,torque_ratio_pd,torque_ratio_ff,contacts_pd,contacts_ff";
    RneaData<double> rnea(m);
    for (const char* p : {"plan", "pd", "ff"})
      for (const std::string& l : labels) t << "," << csvField(std::string(p) + ":" + l);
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
}

}  // namespace

void registerSimulateCommand(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<SimulateOptions>();
  CLI::App* cmd = app.add_subcommand(
      "simulate",
      "Play an optimized motion in MuJoCo (needs the peer). A motion scenario (paper §6.3): the link capsules and "
      "obstacles as geoms, our planned torques as feed-forward plus a light PD, and the feed-forward alone; reports "
      "tracking error, torques against their limits and contacts with obstacles (exit 0 without contacts, 1 with). An "
      "identification scenario (§6.4): a floor and box feet, our joint torques under the contact plus a PD, nothing on "
      "the floating base; reports whether the robot stays up, the stance-foot slip and the centre of pressure against "
      "the planned ZMP (exit 0 if it stays up, 1 if it falls). 2 on bad input.");
  cmd->add_option("-s,--scenario", o->scenario, "motion scenario, e.g. fixtures/scenarios/spherical-arm.json")->required()->check(nonEmpty());
  cmd->add_option("-c,--control-points", o->control_points, "control_points.csv written by optimize --out")->required()->check(nonEmpty());
  cmd->add_option("--kp", o->kp, "PD stiffness, in acceleration units (scaled by the mass matrix) [1/s^2]")->capture_default_str()->check(CLI::Range(0.0, 1e6));
  cmd->add_option("--kd", o->kd, "PD damping, in acceleration units [1/s]")->capture_default_str()->check(CLI::Range(0.0, 1e6));
  cmd->add_option("--timestep", o->timestep, "integrator step [s], in [1e-5, 0.01]")->capture_default_str()->check(CLI::Range(1e-5, 0.01));
  cmd->add_option("--foot-size", o->foot_half_length, "identification scenarios: half length of the box feet [m] (half width: --foot-width)")
      ->capture_default_str()->check(CLI::Range(0.01, 1.0));
  cmd->add_option("--foot-width", o->foot_half_width, "identification scenarios: half width of the box feet [m]")
      ->capture_default_str()->check(CLI::Range(0.01, 1.0));
  cmd->add_option("--controller", o->controller,
                  "identification scenarios: computed-torque (the plan's accelerations corrected by the PD, base included, "
                  "through our inverse dynamics under the contact) or joint-pd (our planned torques plus a joint PD)")
      ->capture_default_str()->check(CLI::IsMember({"computed-torque", "joint-pd"}));
  cmd->add_option("-o,--out", o->out, "directory for summary.json and tracking.csv (default: none)");
  cmd->callback([o, &exit_code] { exit_code = runSimulate(*o); });
}

}  // namespace cmtm::cli
