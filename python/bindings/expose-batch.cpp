// Batch: derivatives of B states in one call on a thread pool (cmtm/batch/batch_derivatives.hpp), numpy arrays of
// shape (B, ...) in and out, the GIL released once per call and no Python work per state.
#include "bindings/conversions.hpp"

#include <chrono>
#include <functional>
#include <mutex>
#include <vector>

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

  py::array_t<double> inverseDynamics(const py::object& q, const py::object& dq, const py::object& ddq,
                                      const py::object& out_arg) {
    const States s = states(q, dq, ddq);
    py::array_t<double> tau = output(out_arg, {s.count, static_cast<py::ssize_t>(model_->nv())}, rowMajor(model_->nv()));
    Eigen::Map<Eigen::MatrixXd> out(tau.mutable_data(), model_->nv(), s.count);
    exclusive([&] { batch_.inverseDynamics(columns(s.q), columns(s.dq), columns(s.ddq), out); });
    return tau;
  }
  py::array_t<double> torqueJacobians(const py::object& q, const py::object& dq, const py::object& ddq,
                                      const py::object& out_arg) {
    const States s = states(q, dq, ddq);
    py::array_t<double> out = blocks(out_arg, s.count, model_->nv());
    exclusive([&] { batch_.torqueJacobians(columns(s.q), columns(s.dq), columns(s.ddq), out.mutable_data()); });
    return out;
  }
  py::array_t<double> torqueRows(const py::object& q, const py::object& dq, const py::object& ddq,
                                 const std::string& joint, const py::object& out_arg) {
    const int link = movingJoint(joint);
    const States s = states(q, dq, ddq);
    py::array_t<double> out = blocks(out_arg, s.count, model_->link(link).nv);
    exclusive([&] { batch_.torqueRows(columns(s.q), columns(s.dq), columns(s.ddq), link, out.mutable_data()); });
    return out;
  }
  py::tuple costGradients(const py::object& q, const py::object& dq, const py::object& ddq, const std::string& text,
                          const py::object& out_arg) {
    const Cost cost = parseCost(*model_, text);
    const States s = states(q, dq, ddq);
    py::object values_arg = py::none(), gradients_arg = py::none();
    if (!out_arg.is_none()) {
      const py::tuple t = py::reinterpret_borrow<py::object>(out_arg).cast<py::tuple>();
      if (t.size() != 2) throw Error("out: expected a tuple (values, gradients)");
      values_arg = t[0], gradients_arg = t[1];
    }
    const py::ssize_t d = static_cast<py::ssize_t>(sizeof(double)), n3 = 3 * model_->nv();
    py::array_t<double> values = output(values_arg, {s.count}, {d});
    py::array_t<double> gradients = output(gradients_arg, {s.count, n3}, rowMajor(static_cast<int>(n3)));
    Eigen::Map<VectorXd> v(values.mutable_data(), s.count);
    Eigen::Map<Eigen::MatrixXd> g(gradients.mutable_data(), 3 * model_->nv(), s.count);
    exclusive([&] { batch_.costGradients(columns(s.q), columns(s.dq), columns(s.ddq), cost, v, g); });
    return py::make_tuple(values, gradients);
  }
  py::tuple costHessianVectors(const py::object& q, const py::object& dq, const py::object& ddq,
                               const std::string& text, const py::object& v, const py::object& out_arg) {
    const Cost cost = parseCost(*model_, text);
    const States s = states(q, dq, ddq);
    const int n3 = 3 * model_->nv();
    const py::array_t<double, py::array::c_style> directions = statesArg(v, "v", n3);
    if (directions.shape(0) != s.count)
      throw Error("v: expected one direction (row) per state, " + std::to_string(s.count) + ", got " +
                  std::to_string(directions.shape(0)));
    py::object values_arg = py::none(), products_arg = py::none();
    if (!out_arg.is_none()) {
      const py::tuple t = py::reinterpret_borrow<py::object>(out_arg).cast<py::tuple>();
      if (t.size() != 2) throw Error("out: expected a tuple (values, products)");
      values_arg = t[0], products_arg = t[1];
    }
    const py::ssize_t d = static_cast<py::ssize_t>(sizeof(double));
    py::array_t<double> values = output(values_arg, {s.count}, {d});
    py::array_t<double> products = output(products_arg, {s.count, static_cast<py::ssize_t>(n3)}, rowMajor(n3));
    Eigen::Map<VectorXd> val(values.mutable_data(), s.count);
    Eigen::Map<Eigen::MatrixXd> out(products.mutable_data(), n3, s.count);
    const Eigen::Map<const Eigen::MatrixXd> V(directions.data(), n3, s.count);
    exclusive([&] { batch_.costHessianVectors(columns(s.q), columns(s.dq), columns(s.ddq), cost, V, val, out); });
    return py::make_tuple(values, products);
  }
  // Mean seconds of one batch call's C++ work on these states into buffers allocated once (bench/batch_python.py):
  // 'inverse_dynamics', 'torque_jacobians', 'torque_rows' (of `argument`, a joint) or 'cost_gradients' (`argument`,
  // a cost).
  double timeCpp(const std::string& what, const py::object& q, const py::object& dq, const py::object& ddq,
                 const std::string& argument, int repetitions) {
    if (repetitions < 1) throw Error("repetitions: must be >= 1");
    const States s = states(q, dq, ddq);
    const auto Q = columns(s.q), DQ = columns(s.dq), DDQ = columns(s.ddq);
    const int nv = model_->nv();
    std::function<void()> call;
    Eigen::MatrixXd buffer;
    VectorXd values(s.count);
    Cost cost;
    if (what == "inverse_dynamics") {
      buffer.resize(nv, s.count);
      call = [&] { batch_.inverseDynamics(Q, DQ, DDQ, buffer); };
    } else if (what == "torque_jacobians") {
      buffer.resize(nv * 3 * nv, s.count);
      call = [&] { batch_.torqueJacobians(Q, DQ, DDQ, buffer.data()); };
    } else if (what == "torque_rows") {
      const int link = movingJoint(argument);
      buffer.resize(model_->link(link).nv * 3 * nv, s.count);
      call = [&, link] { batch_.torqueRows(Q, DQ, DDQ, link, buffer.data()); };
    } else if (what == "cost_gradients") {
      cost = parseCost(*model_, argument);
      buffer.resize(3 * nv, s.count);
      call = [&] { batch_.costGradients(Q, DQ, DDQ, cost, values, buffer); };
    } else {
      throw Error("what: expected inverse_dynamics, torque_jacobians, torque_rows or cost_gradients, got '" + what + "'");
    }
    double seconds = 0;
    exclusive([&] {
      call();  // buffers touched once before the clock
      const auto t0 = std::chrono::steady_clock::now();
      for (int r = 0; r < repetitions; ++r) call();
      seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / repetitions;
    });
    return seconds;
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
  int movingJoint(const std::string& joint) const {
    const int link = model_->findJoint(joint);
    if (link < 0 || model_->link(link).nv == 0) throw Error("joint: no moving joint named '" + joint + "'");
    return link;
  }
  static std::vector<py::ssize_t> rowMajor(int cols) {  // strides of a C-contiguous (B, cols) array
    const py::ssize_t d = static_cast<py::ssize_t>(sizeof(double));
    return {cols * d, d};
  }
  // The result array: a new one of `shape` and `strides`, or `out` when given, which must be a writable float64
  // array of that shape and memory layout (a previous result of the same call has it), so that the library writes
  // into it directly; ValueError otherwise.
  static py::array_t<double> output(const py::object& out, const std::vector<py::ssize_t>& shape,
                                    const std::vector<py::ssize_t>& strides) {
    if (out.is_none()) return py::array_t<double>(shape, strides);
    const py::array a = py::array::ensure(out);
    auto describe = [](const std::vector<py::ssize_t>& v) {
      std::string t = "(";
      for (size_t i = 0; i < v.size(); ++i) t += (i ? ", " : "") + std::to_string(v[i]);
      return t + (v.size() == 1 ? ",)" : ")");
    };
    if (!a || !py::isinstance<py::array_t<double>>(a) || a.dtype().kind() != 'f' || a.itemsize() != sizeof(double))
      throw Error("out: expected a float64 numpy array of shape " + describe(shape));
    if (!a.writeable()) throw Error("out: the array is read-only");
    std::vector<py::ssize_t> got_shape(a.shape(), a.shape() + a.ndim()), got_strides(a.strides(), a.strides() + a.ndim());
    if (got_shape != shape) throw Error("out: expected shape " + describe(shape) + ", got " + describe(got_shape));
    bool same_layout = true;  // a dimension of extent 1 may have any stride
    for (size_t i = 0; i < shape.size(); ++i) same_layout = same_layout && (shape[i] == 1 || got_strides[i] == strides[i]);
    if (!same_layout)
      throw Error("out: expected the memory layout of this call's own result (strides " + describe(strides) +
                  " bytes, got " + describe(got_strides) + "); pass a previous result");
    return py::reinterpret_borrow<py::array_t<double>>(a);
  }
  // (B, rows, 3 nv) whose every (rows, 3 nv) block is column-major: the library's layout, without a copy.
  py::array_t<double> blocks(const py::object& out, py::ssize_t count, int rows) const {
    const py::ssize_t r = rows, c = 3 * model_->nv(), d = static_cast<py::ssize_t>(sizeof(double));
    return output(out, {count, r, c}, {r * c * d, d, r * d});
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
           py::arg("out") = py::none(), "tau per state, (B, nv); out: a previous result to write into")
      .def("torque_jacobians", &Batch::torqueJacobians, py::arg("q"), py::arg("dq"), py::arg("ddq"),
           py::arg("out") = py::none(),
           "[dtau/dq | dtau/ddq | dtau/dddq] per state, (B, nv, 3 nv), each block column-major; out: a previous "
           "result (or np.empty((B, 3 nv, nv)).transpose(0, 2, 1)) to write into")
      .def("torque_rows", &Batch::torqueRows, py::arg("q"), py::arg("dq"), py::arg("ddq"), py::arg("joint"),
           py::arg("out") = py::none(),
           "one joint's torque rows per state by reverse mode, O(N) each, (B, nv_j, 3 nv); out as for torque_jacobians")
      .def("cost_gradients", &Batch::costGradients, py::arg("q"), py::arg("dq"), py::arg("ddq"), py::arg("cost"),
           py::arg("out") = py::none(),
           "(values (B,), gradients (B, 3 nv)) of a cost (grad's syntax) by DGC per state; out: a previous (values, "
           "gradients) to write into")
      .def("cost_hessian_vectors", &Batch::costHessianVectors, py::arg("q"), py::arg("dq"), py::arg("ddq"),
           py::arg("cost"), py::arg("v"), py::arg("out") = py::none(),
           "(values (B,), products (B, 3 nv)): per state the cost's Hessian times that state's direction v[b] (v of "
           "shape (B, 3 nv)), forward mode over the reverse pass, O(N) each; out: a previous (values, products)")
      .def("_time_cpp", &Batch::timeCpp, py::arg("what"), py::arg("q"), py::arg("dq"), py::arg("ddq"),
           py::arg("argument") = "", py::arg("repetitions") = 1,
           "mean seconds of one call's C++ work into buffers allocated once, for bench/batch_python.py");
}

}  // namespace cmtm::python
