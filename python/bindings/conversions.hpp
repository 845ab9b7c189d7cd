// What every binding of the module shares: argument conversion (numpy arrays to checked vectors and states), the
// shared pointers that keep models and scenarios alive, and the gradient tuple. One expose-*.cpp per concept
// declares its part of the module here.
#pragma once

#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <memory>
#include <string>

#include "cmtm/cmtm.hpp"

namespace cmtm::python {

namespace py = pybind11;

// A vector argument: a 1-D array (or sequence) of real numbers, converted to float64 (exact for integers and float32),
// with `size` entries unless size < 0 (then the library checks it), finite; else ValueError naming it. Complex,
// boolean, string and object arrays are refused rather than cast (a cast would drop the imaginary part silently).
VectorXd vectorArg(const py::object& obj, const char* name, Eigen::Index size = -1);
// (q, dq, ddq) checked against the model (sizes, finiteness, quaternion norms).
State makeState(const Model& m, const py::object& q, const py::object& dq, const py::object& ddq);

// Models and scenarios behind shared pointers, so that workspaces and problems keep theirs alive.
using ModelPtr = std::shared_ptr<Model>;
using ScenarioPtr = std::shared_ptr<Scenario>;
using IdentificationScenarioPtr = std::shared_ptr<IdentificationScenario>;

// (value, d/dq, d/ddq, d/dddq) of a gradient vector [dh/dq | dh/ddq | dh/dddq].
py::tuple gradientTuple(double value, const VectorXd& g, int nv);
// The arguments both optimizers take, checked; the gradient route by name.
GradientRoute optimizerArguments(const std::string& route, int threads, int max_iterations);

// The module's parts, one per concept (expose-<concept>.cpp).
void exposeModel(py::module_& module);           // Model, generate, random_state, tangent conventions, Cost
void exposeWorkspace(py::module_& module);       // Workspace: the CMTM pass, every Jacobian getter, DGC
void exposeReferences(py::module_& module);      // reference_jacobian, reference_gradient
void exposeMotion(py::module_& module);          // MotionScenario, optimize_motion (§6.3)
void exposeIdentification(py::module_& module);  // IdentificationScenario, optimize_identification (§6.4)
void exposeBatch(py::module_& module);           // Batch: many states in one call on a thread pool

}  // namespace cmtm::python
