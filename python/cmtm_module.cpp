// The Python module `cmtm._cmtm` (pybind11): the library's models, states, CMTM derivatives, DGC gradients, their
// references (finite differences, autodiff, the Jacobian route, Suleiman), the tangent (Pinocchio) state conventions
// and the §6.3 motion optimization, with numpy arrays in and out. Inputs are checked (sizes, finiteness); every
// cmtm::Error becomes a ValueError with the library's message; the calls that compute release the GIL.
// Documentation: the docstrings here and python/cmtm/__init__.pyi.
#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <chrono>
#include <cmath>
#include <memory>
#include <string>

#include "cmtm/cmtm.hpp"

namespace py = pybind11;
using namespace cmtm;

namespace {

// A vector argument: a 1-D array (or sequence) of real numbers, converted to float64 (exact for integers and float32),
// with `size` entries unless size < 0 (then the library checks it), finite; else ValueError naming it. Complex,
// boolean, string and object arrays are refused rather than cast (a cast would drop the imaginary part silently).
VectorXd vectorArg(const py::object& obj, const char* name, Eigen::Index size = -1) {
  const std::string n(name);
  py::array a = py::array::ensure(obj);
  if (!a) {
    PyErr_Clear();
    throw py::value_error(n + ": expected a 1-D array of numbers");
  }
  const char kind = a.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u')
    throw py::value_error(n + ": expected real numbers, got an array of dtype " + py::str(a.dtype()).cast<std::string>());
  if (a.ndim() != 1) {
    std::string shape;
    for (py::ssize_t k = 0; k < a.ndim(); ++k) shape += (k ? ", " : "") + std::to_string(a.shape(k));
    throw py::value_error(n + ": expected a 1-D array, got shape (" + shape + (a.ndim() == 1 ? ",)" : ")"));
  }
  const auto d = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(a);
  if (size >= 0 && d.size() != size)
    throw py::value_error(n + ": expected " + std::to_string(size) + " entries, got " + std::to_string(d.size()));
  VectorXd v = Eigen::Map<const VectorXd>(d.data(), d.size());
  if (!v.allFinite()) throw py::value_error(n + ": has a NaN or an infinite entry");
  return v;
}

State makeState(const Model& m, const py::object& q, const py::object& dq, const py::object& ddq) {
  State s{vectorArg(q, "q", m.nq()), vectorArg(dq, "dq", m.nv()), vectorArg(ddq, "ddq", m.nv())};
  validateState(m, s);  // quaternion norms
  return s;
}

// Models and motion scenarios behind shared pointers, so that workspaces and problems keep theirs alive.
using ModelPtr = std::shared_ptr<Model>;
using ScenarioPtr = std::shared_ptr<Scenario>;

ModelPtr loadAs(const std::string& spec, bool floating_base, std::uint64_t seed) {
  ModelOptions o;
  o.floating_base = floating_base;
  o.seed = seed;
  return std::make_shared<Model>(loadModel(spec, o));
}

// (value, d/dq, d/ddq, d/dddq) of a gradient vector [dh/dq | dh/ddq | dh/dddq].
py::tuple gradientTuple(double value, const VectorXd& g, int nv) {
  return py::make_tuple(value, VectorXd(g.head(nv)), VectorXd(g.segment(nv, nv)), VectorXd(g.tail(nv)));
}

// CMTM data of one model: compute_derivatives(q, dq, ddq), then the getters.
class Workspace {
 public:
  explicit Workspace(ModelPtr model) : model_(std::move(model)), data_(*model_), cmtm_(*model_), dgc_(*model_) {}
  const Model& model() const { return *model_; }

  void computeDerivatives(const py::object& q, const py::object& dq, const py::object& ddq) {
    const State s = makeState(*model_, q, dq, ddq);
    py::gil_scoped_release release;
    computeCmtmDerivatives(*model_, s, data_);
    state_ = s;
    computed_ = true;
  }
  VectorXd tau() const {
    require();
    return data_.tau;
  }
  // The getters below run without the GIL (callers hold a py::gil_scoped_release).
  Eigen::MatrixXd torqueJacobian() const {
    require();
    Eigen::MatrixXd out(model_->nv(), 3 * model_->nv());
    cmtm::torqueJacobian(*model_, data_, out);
    return out;
  }
  Eigen::MatrixXd torqueRow(const std::string& joint) const {
    require();
    const int link = model_->findJoint(joint);
    if (link < 0 || model_->link(link).nv == 0) throw Error("joint: no moving joint named '" + joint + "'");
    Eigen::MatrixXd out(model_->link(link).nv, 3 * model_->nv());
    torqueRowJacobian(*model_, data_, link, out);
    return out;
  }
  // Any quantity of eval by its name ("link:l_sole", "zmp:0.05", ...): value and Jacobian (rows x 3 nv).
  JacobianResult quantity(const std::string& name) const {
    require();
    const Quantity q = parseQuantity(*model_, name);
    JacobianResult r;
    getQuantityJacobian(*model_, data_, q, r);
    return r;
  }
  Eigen::MatrixXd jacobianOf(const std::string& name) const { return quantity(name).jacobian; }
  // World pose (R, p), body-frame velocity and acceleration (linear first) of a link or frame.
  Cmtm frameMotion(const std::string& name) const {
    require();
    const Frame f = model_->frame(name);
    Cmtm offset;
    offset.T = f.offset;
    return data_.oXi[static_cast<size_t>(f.link)] * offset;
  }

  py::tuple dgcGradient(const Cost& cost, const py::object& q, const py::object& dq, const py::object& ddq) {
    const State s = makeState(*model_, q, dq, ddq);
    double value = 0.0;
    {
      py::gil_scoped_release release;
      value = cmtm::dgcGradient(*model_, s, cost, cmtm_, dgc_);
    }
    return gradientTuple(value, dgc_.gradient, model_->nv());
  }
  py::tuple jacobianRouteGradient(const Cost& cost, const py::object& q, const py::object& dq, const py::object& ddq) {
    const State s = makeState(*model_, q, dq, ddq);
    if (!route_) route_ = std::make_unique<JacobianRouteData>(*model_);
    double value = 0.0;
    {
      py::gil_scoped_release release;
      value = cmtm::jacobianRouteGradient(*model_, s, cost, cmtm_, *route_);
    }
    return gradientTuple(value, route_->gradient, model_->nv());
  }

  // Mean seconds of `repetitions` C++ calls doing what the Python getter `what` does (the output matrix allocated
  // and filled), for the call-overhead measurement (bench/python_overhead.py).
  double timeCpp(const std::string& what, int repetitions) const {
    require();
    if (repetitions < 1) throw py::value_error("repetitions: must be >= 1");
    // The getter resolved once, before the timed loop (which then makes no string comparison).
    enum class Getter { ComputeDerivatives, TorqueJacobian, Tau };
    Getter getter;
    if (what == "compute_derivatives")
      getter = Getter::ComputeDerivatives;
    else if (what == "torque_jacobian")
      getter = Getter::TorqueJacobian;
    else if (what == "tau")
      getter = Getter::Tau;
    else
      throw py::value_error("what: expected compute_derivatives, torque_jacobian or tau");
    py::gil_scoped_release release;
    volatile double sink = 0.0;  // keeps the loop
    CmtmData scratch(*model_);
    const auto t0 = std::chrono::steady_clock::now();
    for (int r = 0; r < repetitions; ++r) {
      switch (getter) {
        case Getter::ComputeDerivatives: {  // the State copied as the binding does, then the pass
          const State s = state_;
          computeCmtmDerivatives(*model_, s, scratch);
          sink = sink + scratch.tau[0];
          break;
        }
        case Getter::TorqueJacobian: sink = sink + torqueJacobian()(0, 0); break;
        case Getter::Tau: sink = sink + tau()[0]; break;
      }
    }
    const auto t1 = std::chrono::steady_clock::now();
    return std::chrono::duration<double>(t1 - t0).count() / repetitions;
  }

 private:
  void require() const {
    if (!computed_) throw Error("call compute_derivatives(q, dq, ddq) first");
  }
  ModelPtr model_;
  CmtmData data_, cmtm_;
  DgcData dgc_;
  std::unique_ptr<JacobianRouteData> route_;  // made on the first jacobian_route_gradient
  State state_;  // of the last compute_derivatives (for timeCpp)
  bool computed_ = false;
};

py::dict jointDict(const Link& L, int tangent_q_index) {
  py::dict j;
  j["name"] = L.joint_name, j["link"] = L.name, j["type"] = toString(L.type);
  j["parameterization"] = toString(L.param);
  j["q_index"] = L.q_index, j["nq"] = L.nq, j["v_index"] = L.v_index, j["nv"] = L.nv;
  j["tangent_q_index"] = tangent_q_index;
  j["tangent_nq"] = tangentJointNq(L);
  return j;
}

// The arguments both optimizers take, checked; the gradient route by name.
GradientRoute optimizerArguments(const std::string& route, int threads, int max_iterations) {
  if (threads < 0) throw py::value_error("threads: must be >= 0 (0: one per core)");
  if (max_iterations == 0 || max_iterations < -1) throw py::value_error("max_iterations: must be >= 1 (or -1: the scenario's)");
  if (route == "dgc") return GradientRoute::Dgc;
  if (route == "jacobian") return GradientRoute::Jacobian;
  throw py::value_error("route: expected dgc or jacobian, got '" + route + "'");
}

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

using IdentificationScenarioPtr = std::shared_ptr<IdentificationScenario>;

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
                                  int max_iterations, const std::function<void(int, int, double, double, double)>& progress) {
  const GradientRoute route = optimizerArguments(route_name, threads, max_iterations);
  IdentificationResult result;
  IdentificationReport check;
  IdentificationTrajectory tr;
  Eigen::MatrixXd control;
  VectorXd x0;
  SyntheticIdentification id0, id1;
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
  const auto idDict = [](const SyntheticIdentification& r) {
    py::dict d;
    d["relative_error"] = r.relative_error, d["worst_parameter"] = r.worst_parameter, d["kappa"] = r.kappa;
    d["estimate"] = r.estimate, d["truth"] = r.truth;
    return d;
  };
  out["identification_initial"] = idDict(id0), out["identification"] = idDict(id1);
  return out;
}

}  // namespace

PYBIND11_MODULE(_cmtm, mod) {
  mod.doc() = "CMTM: analytical derivatives of robot kinematics and dynamics (Ayusawa & Yoshida, IJRR 2018).";
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const Error& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });
  mod.attr("__version__") = version();
  mod.def(
      "build_info",
      [] {
        py::dict d;
        d["version"] = version(), d["git_revision"] = gitRevision(), d["compiler"] = compilerDescription();
        d["build_type"] = buildType();
        return d;
      },
      "The library's version, git revision, compiler and flags, and build type (as every report records them).");

  py::class_<Model, ModelPtr>(mod, "Model", "An immutable robot model: links, joints, inertias, frames.")
      .def_static("from_urdf", [](const std::string& path, bool floating_base) { return loadAs(path, floating_base, 1); },
                  py::arg("path"), py::arg("floating_base") = false,
                  "Load a URDF file (fixed joints merged, their links kept as frames). floating_base adds a free joint "
                  "'root_joint' at the root (quaternion, body-frame velocity: Pinocchio's free flyer).")
      .def_static("from_json", [](const std::string& path, bool floating_base) { return loadAs(path, floating_base, 1); },
                  py::arg("path"), py::arg("floating_base") = false, "Load a cmtm-model JSON file (docs/model-format.md).")
      .def_property_readonly("name", [](const Model& m) { return m.name(); }, "the model's name")
      .def_property_readonly("nq", [](const Model& m) { return m.nq(); }, "size of the configuration q")
      .def_property_readonly("nv", [](const Model& m) { return m.nv(); }, "size of the velocities dq and ddq")
      .def_property_readonly("tangent_nq", [](const Model& m) { return tangentNq(m); },
                             "size of q in the tangent conventions (quaternions for spherical and free joints)")
      .def_property_readonly(
          "joints",
          [](const Model& m) {
            py::list out;
            const std::vector<int> qt = tangentQIndices(m);
            for (int i = 0; i < m.numLinks(); ++i)
              if (m.link(i).type != JointType::Fixed) out.append(jointDict(m.link(i), qt[static_cast<size_t>(i)]));
            return out;
          },
          "the moving joints in order, as dicts: name, link, type, parameterization, q_index, nq, v_index, nv, "
          "tangent_q_index, tangent_nq")
      .def_property_readonly(
          "frames",
          [](const Model& m) {
            py::list out;
            for (const Link& L : m.links()) out.append(L.name);
            for (const Frame& f : m.frames()) out.append(f.name);
            return out;
          },
          "names of the links, then of the extra frames (what link_jacobian and link_pose accept)")
      .def("to_json", [](const Model& m) { return modelToJson(m).dump(1); }, "the model as cmtm-model JSON text");
  mod.def("generate", [](const std::string& spec, std::uint64_t seed, bool floating_base) { return loadAs(spec, floating_base, seed); },
          py::arg("spec"), py::arg("seed") = 1, py::arg("floating_base") = false,
          "A built-in model: serial:N, spherical:N, humanoid, tree:N (append :tangent for quaternion joints), or any "
          "name cmtm-bench --model accepts (a URDF or JSON path too).");
  mod.def(
      "random_state",
      [](const Model& m, std::uint64_t seed) {
        const State s = randomState(m, seed);
        return py::make_tuple(s.q, s.dq, s.ddq);
      },
      py::arg("model"), py::arg("seed"),
      "A reproducible random state (q, dq, ddq): angles in [-pi, pi], rotation vectors |phi| < 3, unit quaternions, "
      "dq and ddq in [-1, 1] (the same numbers as cmtm-bench --seed).");

  // Tangent (Pinocchio) conventions: the model's joint order (cmtm.pinocchio maps to Pinocchio's order by name).
  mod.def(
      "to_tangent_state",
      [](const Model& m, const py::object& q, const py::object& dq, const py::object& ddq) {
        const TangentState t = toTangentState(m, makeState(m, q, dq, ddq));
        return py::make_tuple(t.q, t.v, t.a);
      },
      py::arg("model"), py::arg("q"), py::arg("dq"), py::arg("ddq"),
      "The state in the tangent conventions (q_t with quaternions [x, y, z, w], v = S dq and a = S ddq + Sdot dq, "
      "the child-frame joint motions, linear first): Pinocchio's, in our joint order.");
  mod.def(
      "from_tangent_state",
      [](const Model& m, const py::object& q, const py::object& v, const py::object& a) {
        const State s = fromTangentState(m, TangentState{vectorArg(q, "q"), vectorArg(v, "v"), vectorArg(a, "a")});
        return py::make_tuple(s.q, s.dq, s.ddq);
      },
      py::arg("model"), py::arg("q"), py::arg("v"), py::arg("a"),
      "The inverse of to_tangent_state (rotation vectors with |phi| <= pi).");
  mod.def(
      "to_tangent_torque", [](const Model& m, const py::object& q, const py::object& tau) {
        return toTangentTorque(m, vectorArg(q, "q"), vectorArg(tau, "tau"));
      },
      py::arg("model"), py::arg("q"), py::arg("tau"), "Our joint torques as the tangent conventions' forces f = S^-T tau.");
  mod.def(
      "from_tangent_torque", [](const Model& m, const py::object& q, const py::object& f) {
        return fromTangentTorque(m, vectorArg(q, "q"), vectorArg(f, "f"));
      },
      py::arg("model"), py::arg("q"), py::arg("f"), "tau = S^T f: the inverse of to_tangent_torque.");

  py::class_<Cost>(mod, "Cost", "A scalar cost of torques, link motions, forces and the ZMP (docs/theory.md §6).")
      .def_static("parse", &parseCost, py::arg("model"), py::arg("text"),
                  "A cost such as 'torque*0.01,zmp:0,0.05*10': terms separated by commas, each QUANTITY[:args][*weight].");

  mod.def(
      "reference_jacobian",
      [](const Model& m, const std::string& name, const py::object& q, const py::object& dq, const py::object& ddq,
         const std::string& method, double step) {
        const State s = makeState(m, q, dq, ddq);
        const Quantity quantity = parseQuantity(m, name);
        const Method meth = parseMethod(method);
        if (!(step > 0.0) || !std::isfinite(step)) throw py::value_error("step: must be a finite number > 0");
        JacobianResult r;
        {
          py::gil_scoped_release release;
          r = meth == Method::FiniteDifference ? finiteDifferenceJacobian(m, s, quantity, step) : evaluateJacobian(m, s, quantity, meth);
        }
        return py::make_tuple(r.value, r.jacobian);
      },
      py::arg("model"), py::arg("quantity"), py::arg("q"), py::arg("dq"), py::arg("ddq"), py::arg("method") = "fd",
      py::arg("step") = 1e-6,
      "(value, Jacobian) of a quantity of eval by another method: 'fd' (central differences of the reference "
      "dynamics, step `step`), 'autodiff' (ceres::Jet), 'suleiman' (differentiated Newton-Euler) or 'cmtm'.");
  mod.def(
      "reference_gradient",
      [](const Model& m, const Cost& cost, const py::object& q, const py::object& dq, const py::object& ddq,
         const std::string& method, double step) {
        const State s = makeState(m, q, dq, ddq);
        if (method != "fd" && method != "autodiff") throw py::value_error("method: expected fd or autodiff, got '" + method + "'");
        if (!(step > 0.0) || !std::isfinite(step)) throw py::value_error("step: must be a finite number > 0");
        VectorXd g;
        double value = 0.0;
        {
          py::gil_scoped_release release;
          value = method == "fd" ? finiteDifferenceGradient(m, s, cost, g, step) : autodiffGradient(m, s, cost, g);
        }
        return gradientTuple(value, g, m.nv());
      },
      py::arg("model"), py::arg("cost"), py::arg("q"), py::arg("dq"), py::arg("ddq"), py::arg("method") = "fd",
      py::arg("step") = 1e-6,
      "(value, d/dq, d/ddq, d/dddq) of the cost by 'fd' (central differences) or 'autodiff' (ceres::Jet).");

  const auto released = py::call_guard<py::gil_scoped_release>();
  py::class_<Workspace>(mod, "Workspace", "CMTM data of one model: compute_derivatives(q, dq, ddq), then the getters.")
      .def(py::init<ModelPtr>(), py::arg("model"))
      .def_property_readonly("model", [](const Workspace& w) { return w.model().name(); }, "the model's name")
      .def("compute_derivatives", &Workspace::computeDerivatives, py::arg("q"), py::arg("dq"), py::arg("ddq"),
           "The CMTM pass at (q, dq, ddq): fills what the getters read. O(N).")
      .def("tau", &Workspace::tau, "joint torques (nv) of the last compute_derivatives")
      .def("torque_jacobian", &Workspace::torqueJacobian, released, "d tau / d[q, dq, ddq]: an nv x 3 nv array. O(N^2).")
      .def("torque_row", &Workspace::torqueRow, py::arg("joint"), released, "the rows of one joint's torque: n_j x 3 nv")
      .def(
          "quantity",
          [](const Workspace& w, const std::string& name) {
            JacobianResult r;
            {
              py::gil_scoped_release release;
              r = w.quantity(name);
            }
            return py::make_tuple(r.value, r.jacobian);
          },
          py::arg("name"),
          "(value, Jacobian) of any quantity of cmtm-bench eval by name: torque, torque-row:JOINT, joint-force:JOINT, "
          "inertial-force:LINK, link:FRAME, link-world:FRAME, wrench, zmp[:h]")
      .def("link_jacobian", [](const Workspace& w, const std::string& f) { return w.jacobianOf("link:" + f); }, py::arg("frame"),
           released, "body-frame pose variation, velocity and acceleration of a link or frame: 18 x 3 nv")
      .def("link_world_jacobian", [](const Workspace& w, const std::string& f) { return w.jacobianOf("link-world:" + f); },
           py::arg("frame"), released, "the same in world-frame components: 18 x 3 nv")
      .def("inertial_force_jacobian", [](const Workspace& w, const std::string& l) { return w.jacobianOf("inertial-force:" + l); },
           py::arg("link"), released, "a link's inertial force incl. gravity, body frame: 6 x 3 nv")
      .def("joint_force_jacobian", [](const Workspace& w, const std::string& j) { return w.jacobianOf("joint-force:" + j); },
           py::arg("joint"), released, "a joint's constraint force, child frame: 6 x 3 nv")
      .def("wrench_jacobian", [](const Workspace& w) { return w.jacobianOf("wrench"); }, released,
           "the external wrench (world frame, moment about the origin): 6 x 3 nv")
      .def("zmp_jacobian", [](const Workspace& w, double h) { return w.jacobianOf("zmp:" + formatNumber(h)); }, py::arg("h") = 0.0,
           released, "the ZMP on the floor z = h: 2 x 3 nv")
      .def(
          "link_pose",
          [](const Workspace& w, const std::string& f) {
            const Cmtm X = w.frameMotion(f);
            return py::make_tuple(Matrix3d(X.T.R), Vector3d(X.T.p));
          },
          py::arg("frame"), "(R, p): the world pose of a link or frame at the last compute_derivatives")
      .def(
          "link_velocity",
          [](const Workspace& w, const std::string& f) {
            const Cmtm X = w.frameMotion(f);
            return py::make_tuple(Vector6d(X.v), Vector6d(X.a));
          },
          py::arg("frame"), "(v, a): body-frame velocity and acceleration of a link or frame, linear first (6 each)")
      .def("dgc_gradient", &Workspace::dgcGradient, py::arg("cost"), py::arg("q"), py::arg("dq"), py::arg("ddq"),
           "DGC: (value, d/dq, d/ddq, d/dddq) of the cost at (q, dq, ddq), in O(N) without forming Jacobians.")
      .def("jacobian_route_gradient", &Workspace::jacobianRouteGradient, py::arg("cost"), py::arg("q"), py::arg("dq"),
           py::arg("ddq"), "The same gradient by the Jacobian route (CMTM Jacobians times the cost's partials).")
      .def("_time_cpp", &Workspace::timeCpp, py::arg("what"), py::arg("repetitions"),
           "mean seconds of the C++ work behind 'compute_derivatives', 'torque_jacobian' or 'tau', for bench/python_overhead.py");

  py::class_<Scenario, ScenarioPtr>(mod, "MotionScenario", "A §6.3 motion-optimization scenario (docs/scenario-format.md).")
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
  py::class_<IdentificationScenario, IdentificationScenarioPtr>(
      mod, "IdentificationScenario", "A §6.4 excitation-trajectory scenario (docs/scenario-format.md, cmtm-identification).")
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
          "whole_body", [](const IdentificationScenario& s) { return s.whole_body; },
          [](IdentificationScenario& s, bool v) { s.whole_body = v; },
          "the regressor: False the base link's (external wrench), True the whole body's (wrench and joint torques)");
  mod.def("optimize_identification", &optimizeIdentificationPy, py::arg("scenario"), py::arg("route") = "dgc",
          py::arg("threads") = 0, py::arg("max_iterations") = -1, py::arg("progress") = nullptr,
          "Optimize the scenario's excitation trajectory (L-BFGS in penalty rounds on log kappa, as cmtm-bench identify) "
          "with 'dgc' or 'jacobian' gradients, `threads` workers (0: one per core; results do not depend on it); "
          "progress(round, iteration, cost, kappa, gradient_norm) per iteration. Returns a dict: x, x0, control_points, "
          "the trajectory t, q, dq, ddq, wrench, zmp, stance, swing, torque_ratio, iterations, rounds, initial_cost, "
          "final_cost, initial_kappa, kappa, seconds, gradient_seconds, gradient_evaluations, constraints (on the "
          "optimization samples), check (a 4x finer grid, reference RNEA) and identification / identification_initial "
          "(the synthetic identification with 1 % noise: relative_error, worst_parameter, kappa, estimate, truth).");
  mod.def("optimize_motion", &optimizeMotionPy, py::arg("scenario"), py::arg("route") = "dgc", py::arg("threads") = 1,
          py::arg("max_iterations") = -1, py::arg("progress") = nullptr,
          "Optimize the scenario's motion (L-BFGS in penalty rounds, as cmtm-bench optimize) with 'dgc' or "
          "'jacobian' gradients; progress(round, iteration, cost, gradient_norm) is called per iteration. Returns a "
          "dict: x, x0, control_points (K x nv), the samples t, q, dq, ddq, tau (samples x nv), end_effector, "
          "min_distance, iterations, rounds, initial_cost, final_cost, seconds, gradient_seconds, "
          "gradient_evaluations, constraints and initial_constraints (feasible, max_abs_torque, min_clearance, "
          "via_error, ...).");
}
