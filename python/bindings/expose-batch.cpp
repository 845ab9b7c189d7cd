// Batch: derivatives of B states in one call on a thread pool (cmtm/batch/batch_derivatives.hpp), numpy arrays of
// shape (B, ...) in and out, the GIL released once per call and no Python work per state.
#include "bindings/conversions.hpp"

#include <mutex>

#include "cmtm/batch/batch_derivatives.hpp"

namespace cmtm::python {

namespace {

// A (B, cols) array of real numbers as a C-contiguous float64 array (converted once if needed), or ValueError naming
// it; its memory is the column-major cols x B matrix of the library's batch calls.
py::array_t<double, py::array::c_style> statesArg(const py::object& obj, const char* name, Eigen::Index cols) {
  const py::array any = py::array::ensure(obj);
  if (!any) throw Error(std::string(name) + ": expected an array of shape (B, " + std::to_string(cols) + ")");
  const char kind = any.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u')
    throw Error(std::string(name) + ": expected real numbers, got an array of dtype kind '" + std::string(1, kind) + "'");
  auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(any);
  if (!a || a.ndim() != 2 || a.shape(1) != cols)
    throw Error(std::string(name) + ": expected an array of shape (B, " + std::to_string(cols) + ")");
  return a;
}

Eigen::Map<const Eigen::MatrixXd> columns(const py::array_t<double, py::array::c_style>& a) {
  return {a.data(), static_cast<Eigen::Index>(a.shape(1)), static_cast<Eigen::Index>(a.shape(0))};
}

class Batch {
 public:
  Batch(ModelPtr model, int threads) : model_(std::move(model)), batch_(*model_, threads) {}
  int threads() const { return batch_.threads(); }

  py::array_t<double> inverseDynamics(const py::object& q, const py::object& dq, const py::object& ddq) {
    const States s = states(q, dq, ddq);
    py::array_t<double> tau({s.count, static_cast<py::ssize_t>(model_->nv())});
    Eigen::Map<Eigen::MatrixXd> out(tau.mutable_data(), model_->nv(), s.count);
    exclusive([&] { batch_.inverseDynamics(columns(s.q), columns(s.dq), columns(s.ddq), out); });
    return tau;
  }
  py::array_t<double> torqueJacobians(const py::object& q, const py::object& dq, const py::object& ddq) {
    const States s = states(q, dq, ddq);
    py::array_t<double> out = blocks(s.count, model_->nv());
    exclusive([&] { batch_.torqueJacobians(columns(s.q), columns(s.dq), columns(s.ddq), out.mutable_data()); });
    return out;
  }
  py::array_t<double> torqueRows(const py::object& q, const py::object& dq, const py::object& ddq,
                                 const std::string& joint) {
    const int link = model_->findJoint(joint);
    if (link < 0 || model_->link(link).nv == 0) throw Error("joint: no moving joint named '" + joint + "'");
    const States s = states(q, dq, ddq);
    py::array_t<double> out = blocks(s.count, model_->link(link).nv);
    exclusive([&] { batch_.torqueRows(columns(s.q), columns(s.dq), columns(s.ddq), link, out.mutable_data()); });
    return out;
  }
  py::tuple costGradients(const py::object& q, const py::object& dq, const py::object& ddq, const std::string& text) {
    const Cost cost = parseCost(*model_, text);
    const States s = states(q, dq, ddq);
    py::array_t<double> values(s.count), gradients({s.count, static_cast<py::ssize_t>(3 * model_->nv())});
    Eigen::Map<VectorXd> v(values.mutable_data(), s.count);
    Eigen::Map<Eigen::MatrixXd> g(gradients.mutable_data(), 3 * model_->nv(), s.count);
    exclusive([&] { batch_.costGradients(columns(s.q), columns(s.dq), columns(s.ddq), cost, v, g); });
    return py::make_tuple(values, gradients);
  }

 private:
  struct States {
    py::array_t<double, py::array::c_style> q, dq, ddq;
    py::ssize_t count;
  };
  States states(const py::object& q, const py::object& dq, const py::object& ddq) const {
    States s{statesArg(q, "q", model_->nq()), statesArg(dq, "dq", model_->nv()), statesArg(ddq, "ddq", model_->nv()), 0};
    s.count = s.q.shape(0);
    if (s.dq.shape(0) != s.count || s.ddq.shape(0) != s.count)
      throw Error("q, dq, ddq: expected the same number of states (rows), got " + std::to_string(s.q.shape(0)) + ", " +
                  std::to_string(s.dq.shape(0)) + " and " + std::to_string(s.ddq.shape(0)));
    return s;
  }
  // (B, rows, 3 nv) whose every (rows, 3 nv) block is column-major: the library's layout, without a copy.
  py::array_t<double> blocks(py::ssize_t count, int rows) const {
    const py::ssize_t r = rows, c = 3 * model_->nv(), d = static_cast<py::ssize_t>(sizeof(double));
    return py::array_t<double>({count, r, c}, {r * c * d, d, r * d});
  }
  // The GIL released, then the per-object lock (the Workspace's order: no deadlock between Python threads).
  template <class F>
  void exclusive(F&& f) {
    py::gil_scoped_release release;
    std::lock_guard<std::mutex> lock(mutex_);
    f();
  }

  ModelPtr model_;
  BatchDerivatives batch_;
  std::mutex mutex_;
};

}  // namespace

void exposeBatch(py::module_& module) {
  py::class_<Batch>(module, "Batch",
                    "Derivatives of B states in one call on a thread pool: states as arrays of shape (B, nq) and "
                    "(B, nv), results of shape (B, ...), bitwise equal to the Workspace's single calls whatever the "
                    "thread count; an error names the first bad state.")
      .def(py::init<ModelPtr, int>(), py::arg("model"), py::arg("threads") = 0,
           "threads workers (0: the machine's cores), each with its own buffers")
      .def_property_readonly("threads", &Batch::threads)
      .def("inverse_dynamics", &Batch::inverseDynamics, py::arg("q"), py::arg("dq"), py::arg("ddq"),
           "tau per state, (B, nv)")
      .def("torque_jacobians", &Batch::torqueJacobians, py::arg("q"), py::arg("dq"), py::arg("ddq"),
           "[dtau/dq | dtau/ddq | dtau/dddq] per state, (B, nv, 3 nv)")
      .def("torque_rows", &Batch::torqueRows, py::arg("q"), py::arg("dq"), py::arg("ddq"), py::arg("joint"),
           "one joint's torque rows per state by reverse mode, O(N) each, (B, nv_j, 3 nv)")
      .def("cost_gradients", &Batch::costGradients, py::arg("q"), py::arg("dq"), py::arg("ddq"), py::arg("cost"),
           "(values (B,), gradients (B, 3 nv)) of a cost (grad's syntax) by DGC per state");
}

}  // namespace cmtm::python
