// The Python module `cmtm._cmtm` (pybind11): the library's models, states, CMTM derivatives and DGC gradients with
// numpy arrays in and out. Inputs are checked (sizes, finiteness) and errors are ValueError naming the argument;
// the long calls release the GIL. docs in python/cmtm/__init__.pyi.
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <memory>
#include <string>

#include "cmtm/cmtm.hpp"

namespace py = pybind11;
using namespace cmtm;

namespace {

// A vector argument of the expected size, finite, or ValueError naming it.
void checkVector(const Eigen::Ref<const VectorXd>& v, Eigen::Index size, const char* name) {
  if (v.size() != size)
    throw py::value_error(std::string(name) + ": expected " + std::to_string(size) + " entries, got " + std::to_string(v.size()));
  if (!v.allFinite()) throw py::value_error(std::string(name) + ": has a NaN or an infinite entry");
}

State makeState(const Model& m, const Eigen::Ref<const VectorXd>& q, const Eigen::Ref<const VectorXd>& dq,
                const Eigen::Ref<const VectorXd>& ddq) {
  checkVector(q, m.nq(), "q");
  checkVector(dq, m.nv(), "dq");
  checkVector(ddq, m.nv(), "ddq");
  State s;
  s.q = q, s.dq = dq, s.ddq = ddq;
  return s;
}

// A Model behind a shared pointer, so that workspaces keep theirs alive.
using ModelPtr = std::shared_ptr<Model>;

ModelPtr loadAs(const std::string& spec, bool floating_base, std::uint64_t seed) {
  ModelOptions o;
  o.floating_base = floating_base;
  o.seed = seed;
  try {
    return std::make_shared<Model>(loadModel(spec, o));
  } catch (const Error& e) {
    throw py::value_error(e.what());
  }
}

// CMTM data of one model: compute_derivatives(q, dq, ddq), then the getters.
class Workspace {
 public:
  explicit Workspace(ModelPtr model) : model_(std::move(model)), data_(*model_), cmtm_(*model_), dgc_(*model_) {}
  void computeDerivatives(const Eigen::Ref<const VectorXd>& q, const Eigen::Ref<const VectorXd>& dq,
                          const Eigen::Ref<const VectorXd>& ddq) {
    const State s = makeState(*model_, q, dq, ddq);
    py::gil_scoped_release release;
    computeCmtmDerivatives(*model_, s, data_);
    computed_ = true;
  }
  VectorXd tau() const {
    require();
    return data_.tau;
  }
  Eigen::MatrixXd torqueJacobian() const {
    require();
    Eigen::MatrixXd out(model_->nv(), 3 * model_->nv());
    cmtm::torqueJacobian(*model_, data_, out);
    return out;
  }
  Eigen::MatrixXd torqueRow(const std::string& joint) const {
    require();
    const int link = model_->findJoint(joint);
    if (link < 0 || model_->link(link).nv == 0) throw py::value_error("joint: no moving joint named '" + joint + "'");
    Eigen::MatrixXd out(model_->link(link).nv, 3 * model_->nv());
    torqueRowJacobian(*model_, data_, link, out);
    return out;
  }
  // Any quantity of eval by its name ("link:l_sole", "zmp:0.05", ...): (value, Jacobian rows x 3 nv).
  py::tuple quantity(const std::string& name) const {
    require();
    Quantity q;
    try {
      q = parseQuantity(*model_, name);
    } catch (const Error& e) {
      throw py::value_error(e.what());
    }
    JacobianResult r;
    try {
      getQuantityJacobian(*model_, data_, q, r);
    } catch (const Error& e) {
      throw py::value_error(e.what());
    }
    return py::make_tuple(r.value, r.jacobian);
  }
  Eigen::MatrixXd jacobianOf(const std::string& name) const { return quantity(name)[1].cast<Eigen::MatrixXd>(); }

  py::tuple dgcGradient(const Cost& cost, const Eigen::Ref<const VectorXd>& q, const Eigen::Ref<const VectorXd>& dq,
                        const Eigen::Ref<const VectorXd>& ddq) {
    const State s = makeState(*model_, q, dq, ddq);
    double value = 0.0;
    {
      py::gil_scoped_release release;
      value = cmtm::dgcGradient(*model_, s, cost, cmtm_, dgc_);
    }
    const int nv = model_->nv();
    return py::make_tuple(value, VectorXd(dgc_.gradient.head(nv)), VectorXd(dgc_.gradient.segment(nv, nv)),
                          VectorXd(dgc_.gradient.tail(nv)));
  }

 private:
  void require() const {
    if (!computed_) throw py::value_error("call compute_derivatives(q, dq, ddq) first");
  }
  ModelPtr model_;
  CmtmData data_, cmtm_;
  DgcData dgc_;
  bool computed_ = false;
};

}  // namespace

PYBIND11_MODULE(_cmtm, mod) {
  mod.doc() = "CMTM: analytical derivatives of robot kinematics and dynamics (Ayusawa & Yoshida, IJRR 2018).";
  py::class_<Model, ModelPtr>(mod, "Model")
      .def_static("from_urdf", [](const std::string& path, bool floating_base) { return loadAs(path, floating_base, 1); },
                  py::arg("path"), py::arg("floating_base") = false,
                  "Load a URDF file (fixed joints merged, their links kept as frames).")
      .def_static("from_json", [](const std::string& path, bool floating_base) { return loadAs(path, floating_base, 1); },
                  py::arg("path"), py::arg("floating_base") = false, "Load a cmtm-model JSON file (docs/model-format.md).")
      .def_property_readonly("name", [](const Model& m) { return m.name(); })
      .def_property_readonly("nq", [](const Model& m) { return m.nq(); }, "size of the configuration q")
      .def_property_readonly("nv", [](const Model& m) { return m.nv(); }, "size of the velocities dq and ddq")
      .def_property_readonly(
          "joints",
          [](const Model& m) {
            py::list out;
            for (const Link& L : m.links()) {
              if (L.type == JointType::Fixed) continue;
              py::dict j;
              j["name"] = L.joint_name, j["link"] = L.name, j["type"] = toString(L.type);
              j["parameterization"] = toString(L.param);
              j["q_index"] = L.q_index, j["nq"] = L.nq, j["v_index"] = L.v_index, j["nv"] = L.nv;
              out.append(j);
            }
            return out;
          },
          "the moving joints in order: name, link, type, parameterization, q_index, nq, v_index, nv")
      .def("to_json", [](const Model& m) { return modelToJson(m).dump(1); }, "the model as cmtm-model JSON text");
  mod.def("generate", [](const std::string& spec, std::uint64_t seed, bool floating_base) { return loadAs(spec, floating_base, seed); },
          py::arg("spec"), py::arg("seed") = 1, py::arg("floating_base") = false,
          "A built-in model: serial:N, spherical:N, humanoid, tree:N (append :tangent for quaternion joints).");
  mod.def(
      "random_state",
      [](const Model& m, std::uint64_t seed) {
        const State s = randomState(m, seed);
        return py::make_tuple(s.q, s.dq, s.ddq);
      },
      py::arg("model"), py::arg("seed"), "A reproducible random state (q, dq, ddq) of the model.");
  py::class_<Cost>(mod, "Cost").def_static(
      "parse",
      [](const Model& m, const std::string& text) {
        try {
          return parseCost(m, text);
        } catch (const Error& e) {
          throw py::value_error(e.what());
        }
      },
      py::arg("model"), py::arg("text"), "A scalar cost such as 'torque*0.01,zmp:0,0.05*10' (docs/theory.md §6).");
  py::class_<Workspace>(mod, "Workspace")
      .def(py::init<ModelPtr>(), py::arg("model"))
      .def("compute_derivatives", &Workspace::computeDerivatives, py::arg("q"), py::arg("dq"), py::arg("ddq"),
           "The CMTM pass at (q, dq, ddq): fills what the getters read.")
      .def("tau", &Workspace::tau, "joint torques (nv) of the last compute_derivatives")
      .def("torque_jacobian", &Workspace::torqueJacobian, "d tau / d[q, dq, ddq]: an nv x 3 nv array")
      .def("torque_row", &Workspace::torqueRow, py::arg("joint"), "the rows of one joint's torque: n_j x 3 nv")
      .def("quantity", &Workspace::quantity, py::arg("name"),
           "(value, Jacobian) of any quantity of cmtm-bench eval by name: torque, torque-row:JOINT, joint-force:JOINT, "
           "inertial-force:LINK, link:FRAME, link-world:FRAME, wrench, zmp[:h]")
      .def("link_jacobian", [](const Workspace& w, const std::string& f) { return w.jacobianOf("link:" + f); }, py::arg("frame"),
           "body-frame pose variation, velocity and acceleration of a link or frame: 18 x 3 nv")
      .def("link_world_jacobian", [](const Workspace& w, const std::string& f) { return w.jacobianOf("link-world:" + f); },
           py::arg("frame"), "the same in world-frame components: 18 x 3 nv")
      .def("inertial_force_jacobian", [](const Workspace& w, const std::string& l) { return w.jacobianOf("inertial-force:" + l); },
           py::arg("link"), "a link's inertial force incl. gravity, body frame: 6 x 3 nv")
      .def("joint_force_jacobian", [](const Workspace& w, const std::string& j) { return w.jacobianOf("joint-force:" + j); },
           py::arg("joint"), "a joint's constraint force, child frame: 6 x 3 nv")
      .def("wrench_jacobian", [](const Workspace& w) { return w.jacobianOf("wrench"); },
           "the external wrench (world frame, moment about the origin): 6 x 3 nv")
      .def("zmp_jacobian", [](const Workspace& w, double h) { return w.jacobianOf("zmp:" + formatNumber(h)); }, py::arg("h") = 0.0,
           "the ZMP on the floor z = h: 2 x 3 nv")
      .def("dgc_gradient", &Workspace::dgcGradient, py::arg("cost"), py::arg("q"), py::arg("dq"), py::arg("ddq"),
           "DGC: (value, d/dq, d/ddq, d/dddq) of the cost at (q, dq, ddq), in O(N) without forming Jacobians.");
}
