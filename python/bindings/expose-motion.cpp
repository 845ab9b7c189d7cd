// The §6.3 motion optimization: scenarios and optimize_motion.
#include "bindings/conversions.hpp"

namespace cmtm::python {

namespace {

// The §6.3 motion optimization of a scenario, as arrays.
py::dict optimizeMotionPy(const ScenarioPtr& scenario, const std::string& route_name, int threads, int max_iterations,
                          const std::function<void(int, int, double, double)>& progress) {
  const GradientRoute route = optimizerArguments(route_name, threads, max_iterations);
  MotionOptimizerResult result;
  SampledTrajectory samples;
  ConstraintReport initial;
  Eigen::MatrixXd control;
  VectorXd x0;
  {
    py::gil_scoped_release release;
    MotionProblem problem(*scenario, threads);
    x0 = problem.initialGuess();
    initial = problem.constraints(x0.data());
    MotionOptimizerOptions o;
    o.route = route;
    o.max_iterations = max_iterations;
    if (progress)
      o.on_iteration = [&progress](const IterationLog& l) {
        py::gil_scoped_acquire acquire;
        progress(l.round + 1, l.iteration, l.cost, l.gradient_norm);
      };
    result = optimizeMotion(problem, x0, o);
    samples = problem.sampled(result.x.data());
    control = problem.controlPoints(result.x.data());
  }
  const auto constraints = [](const ConstraintReport& c) {
    py::dict d;
    d["feasible"] = c.feasible(), d["torque_ok"] = c.torque_ok, d["clearance_ok"] = c.clearance_ok, d["via_ok"] = c.via_ok;
    d["max_abs_torque"] = c.max_abs_torque, d["torque_violation"] = c.torque_violation;
    d["min_clearance"] = c.min_clearance, d["min_clearance_fine"] = c.min_clearance_fine;
    d["via_error"] = c.via_error;
    return d;
  };
  py::dict out;
  out["x"] = result.x, out["x0"] = x0, out["control_points"] = control;
  out["t"] = samples.t, out["q"] = samples.q, out["dq"] = samples.dq, out["ddq"] = samples.ddq, out["tau"] = samples.tau;
  out["end_effector"] = samples.end_effector, out["min_distance"] = samples.min_distance;
  out["iterations"] = result.iterations, out["rounds"] = result.rounds;
  out["initial_cost"] = result.initial_cost, out["final_cost"] = result.final_cost;
  out["seconds"] = result.total_seconds, out["gradient_seconds"] = result.gradient_seconds;
  out["gradient_evaluations"] = result.gradient_evaluations;
  out["constraints"] = constraints(result.constraints), out["initial_constraints"] = constraints(initial);
  return out;
}

}  // namespace

void exposeMotion(py::module_& module) {
  py::class_<Scenario, ScenarioPtr>(module, "MotionScenario", "A §6.3 motion-optimization scenario (docs/scenario-format.md).")
      .def_static("load", [](const std::string& path) { return std::make_shared<Scenario>(loadScenario(path)); },
                  py::arg("path"), "Load a cmtm-scenario JSON file (its model path relative to the file).")
      .def_static(
          "from_json",
          [](const std::string& text, const std::string& base_directory) {
            return std::make_shared<Scenario>(scenarioFromText(text, "<python>", base_directory));
          },
          py::arg("text"), py::arg("base_directory") = ".",
          "A scenario from JSON text (edit a loaded file's dict and json.dumps it to script variations); relative "
          "model paths resolve against base_directory.")
      .def_property_readonly("name", [](const Scenario& s) { return s.name; }, "the scenario's name")
      .def_property_readonly("model", [](const Scenario& s) { return std::make_shared<Model>(s.model); }, "the robot")
      .def_property_readonly("horizon", [](const Scenario& s) { return s.horizon; }, "seconds")
      .def_property_readonly("control_points", [](const Scenario& s) { return s.control_points; },
                             "number of B-spline control points")
      .def_property_readonly("torque_limit", [](const Scenario& s) { return s.torque_limit; }, "per velocity coordinate")
      .def_property_readonly("start", [](const Scenario& s) { return s.start; }, "the configuration at t = 0");
  module.def("optimize_motion", &optimizeMotionPy, py::arg("scenario"), py::arg("route") = "dgc", py::arg("threads") = 1,
          py::arg("max_iterations") = -1, py::arg("progress") = nullptr,
          "Optimize the scenario's motion (L-BFGS in penalty rounds, as cmtm-bench optimize) with 'dgc' or "
          "'jacobian' gradients; progress(round, iteration, cost, gradient_norm) is called per iteration. Returns a "
          "dict: x, x0, control_points (K x nv), the samples t, q, dq, ddq, tau (samples x nv), end_effector, "
          "min_distance, iterations, rounds, initial_cost, final_cost, seconds, gradient_seconds, "
          "gradient_evaluations, constraints and initial_constraints (feasible, max_abs_torque, min_clearance, "
          "via_error, ...).");
}

}  // namespace cmtm::python
