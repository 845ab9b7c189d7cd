// The Workspace: one model's CMTM data, the pass, every Jacobian getter of eval, DGC and the Jacobian route.
#include "bindings/conversions.hpp"

#include <chrono>
#include <mutex>
#include <type_traits>
#include <utility>

#include "cmtm/core/finite.hpp"
#include "cmtm/core/parse.hpp"
#include "cmtm/derivatives/step_derivatives.hpp"
#include "cmtm/gradient/hessian.hpp"

namespace cmtm::python {

namespace {

// CMTM data of one model: compute_derivatives(q, dq, ddq), then the getters.
// Thread safety: one Workspace may be shared by Python threads; its calls are serialized by a per-object lock
// (without it two threads interleaved their passes and got each other's results, 2-45 % of calls). Parallel work
// takes one Workspace per thread. Every call releases the GIL first and then takes the lock, in that order: a thread
// holding the lock never waits for the GIL, so two threads cannot deadlock. Every array handed out is checked
// finite (cmtm/core/finite.hpp): an overflow is a ValueError, as it is an error in the CLI.
class Workspace {
 public:
  explicit Workspace(ModelPtr model) : model_(std::move(model)), data_(*model_), cmtm_(*model_), dgc_(*model_) {}
  const Model& model() const { return *model_; }

  void computeDerivatives(const py::object& q, const py::object& dq, const py::object& ddq) {
    const State s = makeState(*model_, q, dq, ddq);
    exclusive([&] {
      computed_ = false;
      computeCmtmDerivatives(*model_, s, data_);
      requireFinite(data_.tau, "tau");
      state_ = s;
      computed_ = true;
    });
  }
  VectorXd tau() const {
    return exclusive([&] {
      require();
      return VectorXd(data_.tau);
    });
  }
  Eigen::MatrixXd torqueJacobian() const {
    return exclusive([&] { return checked(torqueJacobianOf(), "torque_jacobian"); });
  }
  Eigen::MatrixXd torqueRow(const std::string& joint) const {
    return exclusive([&] {
      require();
      const int link = model_->findJoint(joint);
      if (link < 0 || model_->link(link).nv == 0) throw Error("joint: no moving joint named '" + joint + "'");
      Eigen::MatrixXd out(model_->link(link).nv, 3 * model_->nv());
      torqueRowJacobian(*model_, data_, link, out);
      return checked(out, "torque_row(" + joint + ")");
    });
  }
  // Any quantity of eval by its name ("link:l_sole", "zmp:0.05", ...): value and Jacobian (rows x 3 nv).
  JacobianResult quantity(const std::string& name) const {
    return exclusive([&] {
      require();
      const Quantity q = parseQuantity(*model_, name);
      JacobianResult r;
      getQuantityJacobian(*model_, data_, q, r);
      requireFinite(r.value, name + " value");
      requireFinite(r.jacobian, name + " Jacobian");
      return r;
    });
  }
  Eigen::MatrixXd jacobianOf(const std::string& name) const { return quantity(name).jacobian; }
  // World pose (R, p), body-frame velocity and acceleration (linear first) of a link or frame.
  Cmtm frameMotion(const std::string& name) const {
    return exclusive([&] {
      require();
      const Frame f = model_->frame(name);
      Cmtm offset;
      offset.T = f.offset;
      return Cmtm(data_.oXi[static_cast<size_t>(f.link)] * offset);
    });
  }

  py::tuple dgcGradient(const Cost& cost, const py::object& q, const py::object& dq, const py::object& ddq) {
    const State s = makeState(*model_, q, dq, ddq);
    const auto [value, gradient] = exclusive([&] {
      const double v = cmtm::dgcGradient(*model_, s, cost, cmtm_, dgc_);
      return finiteGradient(v, dgc_.gradient, cost);
    });
    return gradientTuple(value, gradient, model_->nv());
  }
  py::tuple jacobianRouteGradient(const Cost& cost, const py::object& q, const py::object& dq, const py::object& ddq) {
    const State s = makeState(*model_, q, dq, ddq);
    const auto [value, gradient] = exclusive([&] {
      if (!route_) route_ = std::make_unique<JacobianRouteData>(*model_);
      const double v = cmtm::jacobianRouteGradient(*model_, s, cost, cmtm_, *route_);
      return finiteGradient(v, route_->gradient, cost);
    });
    return gradientTuple(value, gradient, model_->nv());
  }

  // Second order (docs/theory.md §15), on buffers of their own (made on the first call): H v of a cost or of
  // lambda^T tau along v = [delta q | dq | ddq] (3 nv), and the Hessians (3 nv x 3 nv, symmetric).
  py::tuple hessianVector(const Cost& cost, const py::object& q, const py::object& dq, const py::object& ddq,
                          const py::object& v) {
    const State s = makeState(*model_, q, dq, ddq);
    const VectorXd direction = vectorArg(v, "v", 3 * model_->nv());
    const auto [value, Hv] = exclusive([&] {
      const double h = costHessianVector(*model_, s, cost, direction, hessian());
      return std::make_pair(h, checked(hessian().hessian_vector, "hessian_vector(" + cost.text + ")"));
    });
    return py::make_tuple(value, Hv);
  }
  py::tuple torqueHessianVector(const py::object& lambda, const py::object& q, const py::object& dq,
                                const py::object& ddq, const py::object& v) {
    const State s = makeState(*model_, q, dq, ddq);
    const VectorXd l = vectorArg(lambda, "lam", model_->nv()), direction = vectorArg(v, "v", 3 * model_->nv());
    const auto [value, Hv] = exclusive([&] {
      const double h = cmtm::torqueHessianVector(*model_, s, l, direction, hessian());
      return std::make_pair(h, checked(hessian().hessian_vector, "torque_hessian_vector"));
    });
    return py::make_tuple(value, Hv);
  }
  Eigen::MatrixXd costHessianOf(const Cost& cost, const py::object& q, const py::object& dq, const py::object& ddq) {
    const State s = makeState(*model_, q, dq, ddq);
    return exclusive([&] {
      Eigen::MatrixXd H(3 * model_->nv(), 3 * model_->nv());
      costHessian(*model_, s, cost, hessian(), H);
      return checked(H, "cost_hessian(" + cost.text + ")");
    });
  }
  Eigen::MatrixXd torqueHessianOf(const py::object& lambda, const py::object& q, const py::object& dq,
                                  const py::object& ddq) {
    const State s = makeState(*model_, q, dq, ddq);
    const VectorXd l = vectorArg(lambda, "lam", model_->nv());
    return exclusive([&] {
      Eigen::MatrixXd H(3 * model_->nv(), 3 * model_->nv());
      torqueHessian(*model_, s, l, hessian(), H);
      return checked(H, "torque_hessian");
    });
  }

  // The four second-order tensors of tau as (nv, nv, nv) arrays [i, j, k] (gradient/hessian.hpp's TorqueTensors).
  py::tuple torqueTensors(const py::object& q, const py::object& dq, const py::object& ddq, bool local_frame) {
    const State s = makeState(*model_, q, dq, ddq);
    TorqueTensors T;
    exclusive([&] {
      torqueSecondDerivatives(*model_, s, hessian(), T, local_frame);
      for (const Eigen::MatrixXd* m : {&T.dqdq, &T.dvdv, &T.dqdv, &T.dadq}) checked(*m, "torque_tensors");
    });
    const py::ssize_t n = model_->nv(), d = static_cast<py::ssize_t>(sizeof(double));
    const auto tensor = [&](const Eigen::MatrixXd& m) {  // column-major nv x nv^2: entry (i, j + nv k) at i + nv j + nv^2 k
      py::array_t<double> a({n, n, n}, {d, d * n, d * n * n});
      std::copy(m.data(), m.data() + m.size(), a.mutable_data());
      return a;
    };
    return py::make_tuple(tensor(T.dqdq), tensor(T.dvdv), tensor(T.dqdv), tensor(T.dadq));
  }

  // Forward dynamics ddq = FD(q, dq, tau) and its derivatives (docs/theory.md §13), on buffers of their own (made on
  // the first call), independent of compute_derivatives.
  VectorXd forwardDynamics(const py::object& q, const py::object& dq, const py::object& tau) {
    const ForwardInput in = forwardInput(q, dq, tau);
    return exclusive([&] { return checked(cmtm::forwardDynamics(*model_, in.q, in.dq, in.tau, forward().aba), "ddq"); });
  }
  py::tuple forwardDynamicsJacobian(const py::object& q, const py::object& dq, const py::object& tau) {
    const ForwardInput in = forwardInput(q, dq, tau);
    const auto [ddq, J] = exclusive([&] {
      ForwardDynamicsDerivativesData& f = forward();
      computeForwardDynamicsDerivatives(*model_, in.q, in.dq, in.tau, f);
      return std::make_pair(checked(f.aba.ddq, "ddq"), checked(Eigen::MatrixXd(f.jacobian), "forward_dynamics_jacobian"));
    });
    const long nv = model_->nv();
    return py::make_tuple(ddq, Eigen::MatrixXd(J.leftCols(nv)), Eigen::MatrixXd(J.middleCols(nv, nv)),
                          Eigen::MatrixXd(J.rightCols(nv)));
  }
  py::tuple forwardDynamicsVjp(const py::object& q, const py::object& dq, const py::object& tau, const py::object& mu) {
    const ForwardInput in = forwardInput(q, dq, tau);
    const VectorXd m = vectorArg(mu, "mu", model_->nv());
    const VectorXd g = exclusive([&] {
      VectorXd out(3 * model_->nv());
      forwardDynamicsVectorJacobian(*model_, in.q, in.dq, in.tau, m, forward(), out);
      return checked(out, "forward_dynamics_vjp");
    });
    const long nv = model_->nv();
    return py::make_tuple(VectorXd(g.head(nv)), VectorXd(g.segment(nv, nv)), VectorXd(g.tail(nv)));
  }
  py::tuple accelerationCostGradient(const py::object& q, const py::object& dq, const py::object& tau,
                                     const py::object& weights) {
    const ForwardInput in = forwardInput(q, dq, tau);
    const VectorXd w = weights.is_none() ? VectorXd() : vectorArg(weights, "weights", model_->nv());
    const auto [value, g] = exclusive([&] {
      VectorXd out(3 * model_->nv());
      const double h = cmtm::accelerationCostGradient(*model_, in.q, in.dq, in.tau, w, forward(), out);
      requireFiniteCostGradient(h, out, "1/2 sum w ddq^2");
      return std::make_pair(h, out);
    });
    return gradientTuple(value, g, model_->nv());
  }

  // One step (semi-implicit Euler or RK4), its Jacobians and a rollout's adjoint gradient (docs/theory.md §14), on
  // the forward-dynamics buffers' siblings (made on the first call).
  py::tuple step(const py::object& q, const py::object& v, const py::object& tau, double h,
                 const std::string& integrator) {
    const ForwardInput in = forwardInput(q, v, tau);
    const Integrator rule = integratorArg(integrator);
    const auto [q_next, v_next] = exclusive([&] {
      VectorXd qn, vn;
      if (rule == Integrator::RungeKutta4) {
        RungeKutta4Stages stages;
        rungeKutta4Step(*model_, in.q, in.dq, in.tau, h, forward().aba, stages, qn, vn);
      } else {
        semiImplicitEulerStep(*model_, in.q, in.dq, in.tau, h, forward().aba, qn, vn);
      }
      requireFinite(vn, "v_next");
      return std::make_pair(qn, vn);
    });
    return py::make_tuple(q_next, v_next);
  }
  py::tuple stepDerivatives(const py::object& q, const py::object& v, const py::object& tau, double h,
                            const std::string& integrator) {
    const ForwardInput in = forwardInput(q, v, tau);
    const Integrator rule = integratorArg(integrator);
    return exclusive([&] {
      const Eigen::MatrixXd *A = nullptr, *B = nullptr;
      const VectorXd *qn = nullptr, *vn = nullptr;
      if (rule == Integrator::RungeKutta4) {
        if (!rk4_) rk4_ = std::make_unique<RungeKutta4DerivativesData>(*model_);
        computeRungeKutta4Derivatives(*model_, in.q, in.dq, in.tau, h, *rk4_);
        A = &rk4_->A, B = &rk4_->B, qn = &rk4_->q_next, vn = &rk4_->v_next;
      } else {
        if (!step_) step_ = std::make_unique<StepDerivativesData>(*model_);
        computeStepDerivatives(*model_, in.q, in.dq, in.tau, h, *step_);
        A = &step_->A, B = &step_->B, qn = &step_->q_next, vn = &step_->v_next;
      }
      requireFinite(*A, "A");
      requireFinite(*B, "B");
      py::gil_scoped_acquire gil;
      return py::make_tuple(*qn, *vn, *A, *B);
    });
  }
  // taus: K x nv (one row per step); returns qs (K + 1 x nq) and vs (K + 1 x nv), row 0 the start.
  py::tuple rollout(const py::object& q0, const py::object& v0, const py::object& taus, double h,
                    const std::string& integrator) {
    const VectorXd q = vectorArg(q0, "q0", model_->nq()), v = vectorArg(v0, "v0", model_->nv());
    const Eigen::MatrixXd t = stepTorques(taus);
    const Integrator rule = integratorArg(integrator);
    return exclusive([&] {
      Eigen::MatrixXd qs, vs, accelerations;
      simulateRollout(*model_, q, v, t, h, forward().aba, qs, vs, accelerations, rule);
      py::gil_scoped_acquire gil;
      return py::make_tuple(Eigen::MatrixXd(qs.transpose()), Eigen::MatrixXd(vs.transpose()));
    });
  }
  // cost(k, q_k, v_k) -> (l_k, grad_q, grad_v) for k = 1 .. K (grad_q in the delta convention, nv entries).
  py::tuple rolloutGradient(const py::object& q0, const py::object& v0, const py::object& taus, double h,
                            const py::object& cost, const std::string& integrator) {
    const VectorXd q = vectorArg(q0, "q0", model_->nq()), v = vectorArg(v0, "v0", model_->nv());
    const Eigen::MatrixXd t = stepTorques(taus);
    const Integrator rule = integratorArg(integrator);
    if (!PyCallable_Check(cost.ptr())) throw py::type_error("cost: must be a callable cost(k, q, v) -> (l, grad_q, grad_v)");
    const long nv = model_->nv();
    const RolloutStateCost state_cost = [&](int k, const VectorXd& qk, const VectorXd& vk, Eigen::Ref<VectorXd> gq,
                                            Eigen::Ref<VectorXd> gv) {
      py::gil_scoped_acquire gil;
      const py::tuple r = cost(k, qk, vk).cast<py::tuple>();
      if (r.size() != 3) throw py::value_error("cost: must return (l, grad_q, grad_v)");
      gq = vectorArg(r[1], "cost's grad_q", nv);
      gv = vectorArg(r[2], "cost's grad_v", nv);
      return r[0].cast<double>();
    };
    return exclusive([&] {
      if (!rollout_) rollout_ = std::make_unique<RolloutData>(*model_);
      VectorXd grad_start;
      Eigen::MatrixXd grad_taus;
      const double c = rolloutCostGradient(*model_, q, v, t, h, state_cost, *rollout_, grad_start, grad_taus, rule);
      requireFinite(grad_start, "rollout gradient");
      requireFinite(grad_taus, "rollout gradient");
      py::gil_scoped_acquire gil;
      return py::make_tuple(c, VectorXd(grad_start.head(nv)), VectorXd(grad_start.tail(nv)),
                            Eigen::MatrixXd(grad_taus.transpose()));
    });
  }

  // Mean seconds of `repetitions` C++ calls doing what the Python getter `what` does (the output matrix allocated
  // and filled), for the call-overhead measurement (bench/python_overhead.py).
  double timeCpp(const std::string& what, int repetitions) const {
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
    return exclusive([&] {
    require();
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
        case Getter::TorqueJacobian: sink = sink + torqueJacobianOf()(0, 0); break;
        case Getter::Tau: sink = sink + VectorXd(data_.tau)[0]; break;
      }
    }
    const auto t1 = std::chrono::steady_clock::now();
    return std::chrono::duration<double>(t1 - t0).count() / repetitions;
    });
  }

 private:
  void require() const {
    if (!computed_) throw Error("call compute_derivatives(q, dq, ddq) first");
  }
  // Runs f with the GIL released and the lock held (see the class comment for the order).
  template <class F>
  std::invoke_result_t<F> exclusive(F&& f) const {
    py::gil_scoped_release release;
    std::lock_guard<std::mutex> lock(mutex_);
    return f();
  }
  Eigen::MatrixXd torqueJacobianOf() const {
    require();
    Eigen::MatrixXd out(model_->nv(), 3 * model_->nv());
    cmtm::torqueJacobian(*model_, data_, out);
    return out;
  }
  static Eigen::MatrixXd checked(Eigen::MatrixXd m, const std::string& what) {
    requireFinite(m, what);
    return m;
  }
  static VectorXd checked(const VectorXd& v, const std::string& what) {
    requireFinite(v, what);
    return v;
  }
  struct ForwardInput {
    VectorXd q, dq, tau;
  };
  // (q, dq, tau) checked like a state: sizes, finiteness, quaternion norms (ValueError naming the argument).
  ForwardInput forwardInput(const py::object& q, const py::object& dq, const py::object& tau) const {
    ForwardInput in{vectorArg(q, "q", model_->nq()), vectorArg(dq, "dq", model_->nv()),
                    vectorArg(tau, "tau", model_->nv())};
    validateForwardDynamicsInput(*model_, in.q, in.dq, in.tau);  // quaternion norms
    return in;
  }
  static Integrator integratorArg(const std::string& name) {
    const std::optional<Integrator> rule = parseIntegrator(name);
    if (!rule) throw Error("integrator: unknown '" + name + "' (expected euler or rk4)");
    return *rule;
  }
  Eigen::MatrixXd stepTorques(const py::object& taus) const {
    const Eigen::MatrixXd t = py::cast<Eigen::MatrixXd>(taus);
    if (t.cols() != model_->nv())
      throw py::value_error("taus: expected K x nv = K x " + std::to_string(model_->nv()) + ", got " +
                            std::to_string(t.rows()) + " x " + std::to_string(t.cols()));
    return t.transpose();
  }
  HessianData& hessian() {
    if (!hessian_) hessian_ = std::make_unique<HessianData>(*model_);
    return *hessian_;
  }
  ForwardDynamicsDerivativesData& forward() {
    if (!forward_) forward_ = std::make_unique<ForwardDynamicsDerivativesData>(*model_);
    return *forward_;
  }
  static std::pair<double, VectorXd> finiteGradient(double value, const VectorXd& gradient, const Cost& cost) {
    requireFiniteCostGradient(value, gradient, cost.text);
    return {value, gradient};
  }
  mutable std::mutex mutex_;  // serializes every call (see the class comment)
  ModelPtr model_;
  CmtmData data_, cmtm_;
  DgcData dgc_;
  std::unique_ptr<JacobianRouteData> route_;  // made on the first jacobian_route_gradient
  std::unique_ptr<ForwardDynamicsDerivativesData> forward_;  // made on the first forward-dynamics call
  std::unique_ptr<HessianData> hessian_;  // made on the first second-order call
  std::unique_ptr<StepDerivativesData> step_;  // made on the first step_derivatives call
  std::unique_ptr<RungeKutta4DerivativesData> rk4_;  // made on the first step_derivatives(integrator="rk4") call
  std::unique_ptr<RolloutData> rollout_;       // made on the first rollout_gradient call
  State state_;  // of the last compute_derivatives (for timeCpp)
  bool computed_ = false;
};

}  // namespace

void exposeWorkspace(py::module_& module) {
  py::class_<Workspace>(module, "Workspace", "CMTM data of one model: compute_derivatives(q, dq, ddq), then the getters.")
      .def(py::init<ModelPtr>(), py::arg("model"))
      .def_property_readonly("model", [](const Workspace& w) { return w.model().name(); }, "the model's name")
      .def("compute_derivatives", &Workspace::computeDerivatives, py::arg("q"), py::arg("dq"), py::arg("ddq"),
           "The CMTM pass at (q, dq, ddq): fills what the getters read. O(N).")
      .def("tau", &Workspace::tau, "joint torques (nv) of the last compute_derivatives")
      .def("torque_jacobian", &Workspace::torqueJacobian, "d tau / d[q, dq, ddq]: an nv x 3 nv array. O(N^2).")
      .def("torque_row", &Workspace::torqueRow, py::arg("joint"), "the rows of one joint's torque: n_j x 3 nv")
      .def(
          "quantity",
          [](const Workspace& w, const std::string& name) {
            const JacobianResult r = w.quantity(name);
            return py::make_tuple(r.value, r.jacobian);
          },
          py::arg("name"),
          "(value, Jacobian) of any quantity of cmtm-bench eval by name: torque, torque-row:JOINT, joint-force:JOINT, "
          "inertial-force:LINK, link:FRAME, link-world:FRAME, wrench, zmp[:h]")
      .def("link_jacobian", [](const Workspace& w, const std::string& f) { return w.jacobianOf("link:" + quoteName(f)); }, py::arg("frame"),
           "body-frame pose variation, velocity and acceleration of a link or frame: 18 x 3 nv")
      .def("link_world_jacobian", [](const Workspace& w, const std::string& f) { return w.jacobianOf("link-world:" + quoteName(f)); },
           py::arg("frame"), "the same in world-frame components: 18 x 3 nv")
      .def("inertial_force_jacobian", [](const Workspace& w, const std::string& l) { return w.jacobianOf("inertial-force:" + quoteName(l)); },
           py::arg("link"), "a link's inertial force incl. gravity, body frame: 6 x 3 nv")
      .def("joint_force_jacobian", [](const Workspace& w, const std::string& j) { return w.jacobianOf("joint-force:" + quoteName(j)); },
           py::arg("joint"), "a joint's constraint force, child frame: 6 x 3 nv")
      .def("wrench_jacobian", [](const Workspace& w) { return w.jacobianOf("wrench"); },
           "the external wrench (world frame, moment about the origin): 6 x 3 nv")
      .def("zmp_jacobian", [](const Workspace& w, double h) { return w.jacobianOf("zmp:" + formatNumber(h)); }, py::arg("h") = 0.0,
           "the ZMP on the floor z = h: 2 x 3 nv")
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
      .def("hessian_vector", &Workspace::hessianVector, py::arg("cost"), py::arg("q"), py::arg("dq"), py::arg("ddq"),
           py::arg("v"),
           "(value, H v): the cost's Hessian w.r.t. [delta q, dq, ddq] times v (3 nv) by forward mode over the reverse "
           "pass, O(N). delta q moves q as q (+) delta (right multiplication on tangent joints).")
      .def("torque_hessian_vector", &Workspace::torqueHessianVector, py::arg("lam"), py::arg("q"), py::arg("dq"),
           py::arg("ddq"), py::arg("v"), "(lam . tau, H v) for the Hessian of lam^T tau, O(N)")
      .def("cost_hessian", &Workspace::costHessianOf, py::arg("cost"), py::arg("q"), py::arg("dq"), py::arg("ddq"),
           "the cost's Hessian (3 nv x 3 nv, symmetric), 3 nv products, O(N^2)")
      .def("torque_hessian", &Workspace::torqueHessianOf, py::arg("lam"), py::arg("q"), py::arg("dq"), py::arg("ddq"),
           "the contracted Hessian of lam^T tau (3 nv x 3 nv, symmetric; zero ddq-ddq and dq-ddq blocks, the q-ddq "
           "block lam^T dM/dq), 2 nv products, O(N^2)")
      .def("torque_tensors", &Workspace::torqueTensors, py::arg("q"), py::arg("dq"), py::arg("ddq"),
           py::arg("local_frame") = false,
           "(d2tau/dq2, d2tau/ddq2, d2tau/dq ddq, dM/dq), each (nv, nv, nv) indexed [i, j, k] as Pinocchio's "
           "ComputeRNEASecondOrderDerivatives (dadq[i, j, k] = dM_ij/dq_k); local_frame: Pinocchio's convention on "
           "tangent joints. One contracted Hessian per torque, O(N^3)")
      .def("forward_dynamics", &Workspace::forwardDynamics, py::arg("q"), py::arg("dq"), py::arg("tau"),
           "ddq = FD(q, dq, tau) by the articulated-body algorithm, O(N); ValueError naming the joint where the mass "
           "matrix is singular")
      .def("forward_dynamics_jacobian", &Workspace::forwardDynamicsJacobian, py::arg("q"), py::arg("dq"), py::arg("tau"),
           "(ddq, d ddq/dq, d ddq/ddq, d ddq/dtau = M^-1), each nv x nv; d/dq w.r.t. the tangent variation for "
           "tangent joints")
      .def("forward_dynamics_vjp", &Workspace::forwardDynamicsVjp, py::arg("q"), py::arg("dq"), py::arg("tau"),
           py::arg("mu"), "mu^T d ddq/d(q, dq, tau) as (g_q, g_dq, g_tau), O(N): the gradient of mu . ddq")
      .def("acceleration_cost_gradient", &Workspace::accelerationCostGradient, py::arg("q"), py::arg("dq"),
           py::arg("tau"), py::arg("weights") = py::none(),
           "(h, dh/dq, dh/ddq, dh/dtau) of h = 1/2 sum_k w_k ddq_k^2 at ddq = FD(q, dq, tau), O(N); weights None: all 1")
      .def("step", &Workspace::step, py::arg("q"), py::arg("v"), py::arg("tau"), py::arg("h"),
           py::arg("integrator") = "euler",
           "(q', v') of one step. integrator 'euler': MuJoCo's semi-implicit Euler, v' = v + h FD(q, v, tau), "
           "q' = q (+) h v' per joint, a tangent free joint integrating its world-frame linear velocity; 'rk4': "
           "MuJoCo's RK4, four FD evaluations (docs/theory.md §14)")
      .def("step_derivatives", &Workspace::stepDerivatives, py::arg("q"), py::arg("v"), py::arg("tau"), py::arg("h"),
           py::arg("integrator") = "euler",
           "(q', v', A, B): A = d(q', v')/d(q, v) (2 nv x 2 nv), B = d(q', v')/dtau (2 nv x nv), mjd_transitionFD's "
           "layout, q rows and columns in the tangent (delta) convention; integrator 'euler' or 'rk4' (analytic "
           "through the four stages)")
      .def("rollout", &Workspace::rollout, py::arg("q0"), py::arg("v0"), py::arg("taus"), py::arg("h"),
           py::arg("integrator") = "euler",
           "(qs, vs) of K steps under taus (K x nv): (K + 1) x nq and (K + 1) x nv, row 0 the start")
      .def("rollout_gradient", &Workspace::rolloutGradient, py::arg("q0"), py::arg("v0"), py::arg("taus"),
           py::arg("h"), py::arg("cost"), py::arg("integrator") = "euler",
           "(c, dc/dq0, dc/dv0, dc/dtaus) of c = sum_{k=1..K} l_k(q_k, v_k) along the rollout, by one backward sweep "
           "(the discrete adjoint, O(N K)); cost(k, q, v) -> (l, grad_q, grad_v), grad_q in the delta convention")
      .def("_time_cpp", &Workspace::timeCpp, py::arg("what"), py::arg("repetitions"),
           "mean seconds of the C++ work behind 'compute_derivatives', 'torque_jacobian' or 'tau', for bench/python_overhead.py");
}

}  // namespace cmtm::python
