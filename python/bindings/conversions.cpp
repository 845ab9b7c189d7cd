#include "bindings/conversions.hpp"

#include <string>

#include "cmtm/core/thread_pool.hpp"

namespace cmtm::python {

VectorXd vectorArg(const py::object& obj, const char* name, Eigen::Index size) {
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


py::tuple gradientTuple(double value, const VectorXd& g, int nv) {
  return py::make_tuple(value, VectorXd(g.head(nv)), VectorXd(g.segment(nv, nv)), VectorXd(g.tail(nv)));
}

GradientRoute optimizerArguments(const std::string& route, int threads, int max_iterations) {
  if (threads < 0 || threads > kMaxThreads)
    throw py::value_error("threads: must be in [0, " + std::to_string(kMaxThreads) + "] (0: one per core), not " + std::to_string(threads));
  if (max_iterations == 0 || max_iterations < -1) throw py::value_error("max_iterations: must be >= 1 (or -1: the scenario's)");
  if (route == "dgc") return GradientRoute::Dgc;
  if (route == "jacobian") return GradientRoute::Jacobian;
  throw py::value_error("route: expected dgc or jacobian, got '" + route + "'");
}

}  // namespace cmtm::python
