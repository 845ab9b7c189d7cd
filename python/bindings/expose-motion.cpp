// The §6.3 motion optimization: scenarios and optimize_motion.
#include <algorithm>
#include <cmath>
#include <mutex>
#include <vector>

#include "bindings/conversions.hpp"
#include "cmtm/core/finite.hpp"

namespace cmtm::python {

namespace {

py::dict constraintsDict(const ConstraintReport& c) {
  py::dict d;
  d["feasible"] = c.feasible(), d["torque_ok"] = c.torque_ok, d["clearance_ok"] = c.clearance_ok, d["via_ok"] = c.via_ok;
  d["max_abs_torque"] = c.max_abs_torque, d["torque_violation"] = c.torque_violation;
  d["min_clearance"] = c.min_clearance, d["min_clearance_fine"] = c.min_clearance_fine;
  d["via_error"] = c.via_error;
  return d;
}

// The penalty weights and margins of a problem by name (motion_problem.hpp's formulas).
std::vector<std::pair<const char*, double PenaltySettings::*>> penaltyFields() {
  return {{"effort", &PenaltySettings::effort},
          {"smoothness", &PenaltySettings::smoothness},
          {"torque_limit", &PenaltySettings::torque_limit},
          {"clearance", &PenaltySettings::clearance},
          {"via", &PenaltySettings::via},
          {"torque_margin", &PenaltySettings::torque_margin},
          {"clearance_margin", &PenaltySettings::clearance_margin},
          {"via_margin", &PenaltySettings::via_margin}};
}

// The §6.3 problem itself, for one's own solver (scipy.optimize.minimize with jac and hessp): the cost of the free
// control points x, its DGC gradient and its Hessian-vector product. Calls are serialized by a lock, with the GIL
// released first (as Workspace's).
class MotionProblemPy {
 public:
  MotionProblemPy(ScenarioPtr scenario, int threads) : scenario_(std::move(scenario)) {
    optimizerArguments("dgc", threads, -1);
    problem_ = std::make_unique<MotionProblem>(*scenario_, threads);
  }
  int size() const { return problem_->numParameters(); }
  VectorXd initialGuess() const { return problem_->initialGuess(); }
  double cost(const py::object& x) {
    const VectorXd xv = vectorArg(x, "x", size());
    return exclusive([&] { return finite(problem_->evaluate(xv.data(), nullptr, GradientRoute::Dgc), "cost"); });
  }
  py::tuple costAndGradient(const py::object& x) {
    const VectorXd xv = vectorArg(x, "x", size());
    VectorXd g(size());
    const double h = exclusive([&] { return problem_->evaluate(xv.data(), g.data(), GradientRoute::Dgc); });
    requireFinite(g, "gradient");
    return py::make_tuple(finite(h, "cost"), g);
  }
  VectorXd hessianVector(const py::object& x, const py::object& v) {
    const VectorXd xv = vectorArg(x, "x", size()), vv = vectorArg(v, "v", size());
    VectorXd hv(size());
    exclusive([&] { problem_->hessianVector(xv.data(), vv.data(), nullptr, hv.data()); });
    requireFinite(hv, "hessian_vector");
    return hv;
  }
  py::dict constraints(const py::object& x) {
    const VectorXd xv = vectorArg(x, "x", size());
    return constraintsDict(exclusive([&] { return problem_->constraints(xv.data()); }));
  }
  py::dict weights() {
    py::dict d;
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& [name, field] : penaltyFields()) d[name] = problem_->weights().*field;
    return d;
  }
  void setWeights(const py::dict& values) {
    PenaltySettings w;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      w = problem_->weights();
    }
    const auto fields = penaltyFields();
    for (const auto& [key, value] : values) {
      const std::string name = py::str(key);
      const auto it = std::find_if(fields.begin(), fields.end(), [&](const auto& f) { return name == f.first; });
      if (it == fields.end()) {
        std::string valid;
        for (const auto& f : fields) valid += std::string(valid.empty() ? "" : ", ") + f.first;
        throw py::key_error("weights: unknown name '" + name + "'; valid: " + valid);
      }
      double x = 0.0;
      try {
        x = py::cast<double>(value);
      } catch (const py::cast_error&) {
        throw py::type_error("weights: '" + name + "' must be a number");
      }
      if (!std::isfinite(x) || x < 0) throw py::value_error("weights: '" + name + "' must be finite and >= 0");
      w.*(it->second) = x;
    }
    std::lock_guard<std::mutex> lock(mutex_);
    problem_->weights() = w;
  }

 private:
  template <class F>
  std::invoke_result_t<F> exclusive(F&& f) {
    py::gil_scoped_release release;
    std::lock_guard<std::mutex> lock(mutex_);
    return f();
  }
  static double finite(double h, const char* what) {
    if (!std::isfinite(h)) throw Error(std::string(what) + ": not finite (" + nonFiniteText(h) + ")");
    return h;
  }
  ScenarioPtr scenario_;
  std::unique_ptr<MotionProblem> problem_;
  std::mutex mutex_;
};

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
  const auto constraints = constraintsDict;
  py::dict out;
  out["x"] = result.x, out["x0"] = x0, out["control_points"] = control;
  out["t"] = samples.t, out["q"] = samples.q, out["dq"] = samples.dq, out["ddq"] = samples.ddq, out["tau"] = samples.tau;
  out["end_effector"] = samples.end_effector, out["min_distance"] = samples.min_distance;
  out["iterations"] = result.iterations, out["rounds"] = result.rounds;
  out["initial_cost"] = result.initial_cost, out["final_cost"] = result.final_cost;
  out["seconds"] = result.total_seconds, out["gradient_seconds"] = result.gradient_seconds;
  out["gradient_evaluations"] = result.gradient_evaluations;
  out["constraints"] = constraints(result.constraints), out["initial_constraints"] = constraints(initial);
  py::dict final_weights;
  for (const auto& [name, field] : penaltyFields()) final_weights[name] = result.final_weights.*field;
  out["final_weights"] = final_weights;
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
  py::class_<MotionProblemPy>(module, "MotionProblem",
                              "The §6.3 trajectory-optimization problem of a scenario: the penalized cost of the free "
                              "B-spline control points x, for one's own solver.")
      .def(py::init<ScenarioPtr, int>(), py::arg("scenario"), py::arg("threads") = 1,
           "threads: workers of the sample loop of the cost, the gradient and the product (0: one per core); 1 and N "
           "give bitwise the same results")
      .def_property_readonly("size", &MotionProblemPy::size, "the number of free parameters")
      .def("initial_guess", &MotionProblemPy::initialGuess, "the scenario's initial guess of x")
      .def("cost", &MotionProblemPy::cost, py::arg("x"), "the penalized cost at x")
      .def("cost_and_gradient", &MotionProblemPy::costAndGradient, py::arg("x"), "(cost, DGC gradient) at x")
      .def("hessian_vector", &MotionProblemPy::hessianVector, py::arg("x"), py::arg("v"),
           "the cost's Hessian at x times v, analytic (per sample forward mode over DGC's reverse pass, the capsule "
           "distances' second derivatives included); the hinges' active set is that of x")
      .def("constraints", &MotionProblemPy::constraints, py::arg("x"),
           "the hard constraints at x: feasible, torque_ok, clearance_ok, via_ok, max_abs_torque, min_clearance, ...")
      .def_property("weights", &MotionProblemPy::weights, &MotionProblemPy::setWeights,
                    "the penalty weights and margins (effort, smoothness, torque_limit, clearance, via and the three "
                    "margins); assign a dict of some of them to change those");
  module.def("optimize_motion", &optimizeMotionPy, py::arg("scenario"), py::arg("route") = "dgc", py::arg("threads") = 1,
          py::arg("max_iterations") = -1, py::arg("progress") = nullptr,
          "Optimize the scenario's motion (L-BFGS in penalty rounds, as cmtm-bench optimize) with 'dgc' or "
          "'jacobian' gradients; progress(round, iteration, cost, gradient_norm) is called per iteration. Returns a "
          "dict: x, x0, control_points (K x nv), the samples t, q, dq, ddq, tau (samples x nv), end_effector, "
          "min_distance, iterations, rounds, initial_cost, final_cost, seconds, gradient_seconds, "
          "gradient_evaluations, final_weights (the penalty weights of the last round), constraints and initial_constraints (feasible, max_abs_torque, min_clearance, "
          "via_error, ...).");
}

}  // namespace cmtm::python
