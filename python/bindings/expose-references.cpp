// The references: Jacobians and gradients by finite differences, autodiff, the Suleiman baseline or CMTM.
#include "bindings/conversions.hpp"

#include <cmath>

namespace cmtm::python {

void exposeReferences(py::module_& module) {
  module.def(
      "reference_jacobian",
      [](const Model& m, const std::string& name, const py::object& q, const py::object& dq, const py::object& ddq,
         const std::string& method, double step) {
        const State s = makeState(m, q, dq, ddq);
        const Quantity quantity = parseQuantity(m, name);
        const Method meth = parseMethod(method);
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
  module.def(
      "reference_gradient",
      [](const Model& m, const Cost& cost, const py::object& q, const py::object& dq, const py::object& ddq,
         const std::string& method, double step) {
        const State s = makeState(m, q, dq, ddq);
        if (method != "fd" && method != "autodiff") throw py::value_error("method: expected fd or autodiff, got '" + method + "'");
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
}

}  // namespace cmtm::python
