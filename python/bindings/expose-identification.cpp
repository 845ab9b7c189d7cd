// The §6.4 excitation-trajectory optimization: scenarios and optimize_identification.
#include "bindings/conversions.hpp"

namespace cmtm::python {

namespace {

py::dict identificationReportDict(const IdentificationReport& c) {
  py::dict d;
  d["feasible"] = c.feasible(), d["kappa"] = c.kappa, d["grid"] = c.grid;
  d["foot_position_error"] = c.foot_position_error, d["foot_rotation_error"] = c.foot_rotation_error;
  d["zmp_margin"] = c.zmp_margin, d["friction_margin"] = c.friction_margin;
  d["normal_force_margin"] = c.normal_force_margin, d["swing_clearance"] = c.swing_clearance;
  d["joint_limit_excess"] = c.joint_limit_excess, d["velocity_excess"] = c.velocity_excess;
  d["torque_margin"] = c.torque_margin, d["collision_margin"] = c.collision_margin;  // +inf: no such constraint
  return d;
}

// The §6.4 excitation-trajectory optimization of a scenario, as arrays.
py::dict optimizeIdentificationPy(const IdentificationScenarioPtr& scenario, const std::string& route_name, int threads,
                                  int max_iterations, const std::function<void(int, int, double, double, double)>& progress,
                                  int noise_seeds) {
  if (noise_seeds < 1) throw Error("noise_seeds: must be >= 1");
  const GradientRoute route = optimizerArguments(route_name, threads, max_iterations);
  IdentificationResult result;
  IdentificationReport check;
  IdentificationTrajectory tr;
  Eigen::MatrixXd control;
  VectorXd x0;
  SyntheticIdentification id0, id1;
  NoiseStatistics noise0, noise1;
  {
    py::gil_scoped_release release;
    IdentificationProblem problem(*scenario, threads);
    x0 = problem.initialGuess();
    IdentificationOptimizerOptions o;
    o.route = route;
    o.max_iterations = max_iterations;
    if (progress)
      o.on_iteration = [&progress, &problem](const IterationLog& l) {
        py::gil_scoped_acquire acquire;
        progress(l.round + 1, l.iteration, l.cost, problem.lastKappa(), l.gradient_norm);
      };
    result = optimizeIdentification(problem, x0, o);
    check = problem.constraints(result.x.data(), 4);
    tr = problem.trajectory(result.x.data(), 1);
    control = problem.controlPoints(result.x.data());
    // The synthetic identification (1 % noise, seed 1) on the optimization samples, as cmtm-bench identify reports it.
    const IdentificationScenario& s = *scenario;
    id0 = syntheticIdentification(s.model, s.base, problem.sampleStates(x0.data()), 0.01, 1, s.whole_body);
    id1 = syntheticIdentification(s.model, s.base, problem.sampleStates(result.x.data()), 0.01, 1, s.whole_body);
    noise0 = syntheticIdentificationOverSeeds(s.model, s.base, problem.sampleStates(x0.data()), 0.01, 1, noise_seeds, s.whole_body);
    noise1 = syntheticIdentificationOverSeeds(s.model, s.base, problem.sampleStates(result.x.data()), 0.01, 1, noise_seeds,
                                              s.whole_body);
  }
  py::dict out;
  out["x"] = result.x, out["x0"] = x0, out["control_points"] = control;
  out["t"] = tr.t, out["q"] = tr.q, out["dq"] = tr.dq, out["ddq"] = tr.ddq, out["wrench"] = tr.wrench, out["zmp"] = tr.zmp;
  out["stance"] = tr.stance, out["swing"] = tr.swing, out["torque_ratio"] = tr.torque_ratio;
  out["iterations"] = result.iterations, out["rounds"] = result.rounds;
  out["initial_cost"] = result.initial_cost, out["final_cost"] = result.final_cost;
  out["initial_kappa"] = result.initial.kappa, out["kappa"] = result.constraints.kappa;
  out["seconds"] = result.total_seconds, out["gradient_seconds"] = result.gradient_seconds;
  out["gradient_evaluations"] = result.gradient_evaluations;
  out["constraints"] = identificationReportDict(result.constraints), out["check"] = identificationReportDict(check);
  const auto idDict = [](const SyntheticIdentification& r, const NoiseStatistics& st) {
    py::dict d, over, error, worst;
    d["relative_error"] = r.relative_error, d["worst_parameter"] = r.worst_parameter, d["kappa"] = r.kappa;
    d["estimate"] = r.estimate, d["truth"] = r.truth;
    error["median"] = st.error_median, error["min"] = st.error_min, error["max"] = st.error_max;
    worst["median"] = st.worst_median, worst["min"] = st.worst_min, worst["max"] = st.worst_max;
    over["seeds"] = st.seeds, over["relative_error"] = error, over["worst_parameter"] = worst;
    d["over_seeds"] = over;
    return d;
  };
  out["identification_initial"] = idDict(id0, noise0), out["identification"] = idDict(id1, noise1);
  return out;
}

}  // namespace

void exposeIdentification(py::module_& module) {
  py::class_<IdentificationScenario, IdentificationScenarioPtr>(
      module, "IdentificationScenario", "A §6.4 excitation-trajectory scenario (docs/scenario-format.md, cmtm-identification).")
      .def_static("load", [](const std::string& path) { return std::make_shared<IdentificationScenario>(loadIdentificationScenario(path)); },
                  py::arg("path"), "Load a cmtm-identification JSON file (its model path relative to the file).")
      .def_static(
          "from_json",
          [](const std::string& text, const std::string& base_directory) {
            return std::make_shared<IdentificationScenario>(identificationScenarioFromText(text, "<python>", base_directory));
          },
          py::arg("text"), py::arg("base_directory") = ".", "A scenario from JSON text; model paths resolve against base_directory.")
      .def_property_readonly("name", [](const IdentificationScenario& s) { return s.name; }, "the scenario's name")
      .def_property_readonly("model", [](const IdentificationScenario& s) { return std::make_shared<Model>(s.model); }, "the robot")
      .def_property_readonly("samples", &IdentificationScenario::numSamples, "time samples of the regressor")
      .def_property_readonly("base_parameters", [](const IdentificationScenario& s) { return s.base.rank(); },
                             "number of identifiable (base) inertial parameters")
      .def_property(
          "guess_seed", [](const IdentificationScenario& s) { return s.guess_seed; },
          [](IdentificationScenario& s, std::uint64_t v) { s.guess_seed = v; },
          "the seed of the initial guess's random joint offsets (initial_guess.seed; identify --seed)")
      .def_property(
          "whole_body", [](const IdentificationScenario& s) { return s.whole_body; },
          [](IdentificationScenario& s, bool v) { s.whole_body = v; },
          "the regressor: False the base link's (external wrench), True the whole body's (wrench and joint torques)");
  module.def("optimize_identification", &optimizeIdentificationPy, py::arg("scenario"), py::arg("route") = "dgc",
          py::arg("threads") = 0, py::arg("max_iterations") = -1, py::arg("progress") = nullptr, py::arg("noise_seeds") = 20,
          "Optimize the scenario's excitation trajectory (L-BFGS in penalty rounds on log kappa, as cmtm-bench identify) "
          "with 'dgc' or 'jacobian' gradients, `threads` workers (0: one per core; results do not depend on it); "
          "progress(round, iteration, cost, kappa, gradient_norm) per iteration. Returns a dict: x, x0, control_points, "
          "the trajectory t, q, dq, ddq, wrench, zmp, stance, swing, torque_ratio, iterations, rounds, initial_cost, "
          "final_cost, initial_kappa, kappa, seconds, gradient_seconds, gradient_evaluations, constraints (on the "
          "optimization samples), check (a 4x finer grid, reference RNEA) and identification / identification_initial "
          "(the synthetic identification with 1 % noise: relative_error, worst_parameter, kappa, estimate, truth of "
          "noise seed 1, and over_seeds: median, min and max over seeds 1 .. noise_seeds).");
  module.def(
      "best_start",
      [](const std::vector<double>& kappas, const std::vector<bool>& feasible) {
        if (kappas.size() != feasible.size()) throw Error("best_start: one feasible flag per kappa");
        std::vector<StartOutcome> outcomes;
        for (size_t i = 0; i < kappas.size(); ++i) outcomes.push_back({kappas[i], feasible[i]});
        return bestStart(outcomes);
      },
      py::arg("kappas"), py::arg("feasible"),
      "The index of the best of several optimized starts, as cmtm-bench identify --starts keeps it: a feasible start "
      "first, then the smallest kappa, then the lowest index (-1 for none).");
}

}  // namespace cmtm::python
