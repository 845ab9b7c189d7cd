// The Python module `cmtm._cmtm` (pybind11): the library's models, states, CMTM derivatives, DGC gradients, their
// references (finite differences, autodiff, the Jacobian route, Suleiman), the tangent (Pinocchio) state conventions
// and the §6.3 and §6.4 optimizations, with numpy arrays in and out. Inputs are checked (sizes, finiteness); every
// cmtm::Error becomes a ValueError with the library's message; the calls that compute release the GIL.
// One file per concept in bindings/ (expose-*.cpp); documentation: the docstrings there and python/cmtm/__init__.pyi.
#include "bindings/conversions.hpp"

using namespace cmtm;
using namespace cmtm::python;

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
  exposeModel(mod);
  exposeReferences(mod);
  exposeWorkspace(mod);
  exposeMotion(mod);
  exposeIdentification(mod);
  exposeBatch(mod);
}
