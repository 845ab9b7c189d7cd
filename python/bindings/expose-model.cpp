// Models (URDF, JSON, generators), random states, the tangent (Pinocchio) state conventions, and costs.
#include "bindings/conversions.hpp"

namespace cmtm::python {

namespace {

ModelPtr loadAs(const std::string& spec, bool floating_base, std::uint64_t seed) {
  ModelOptions o;
  o.floating_base = floating_base;
  o.seed = seed;
  return std::make_shared<Model>(loadModel(spec, o));
}

py::dict jointDict(const Link& L, int tangent_q_index) {
  py::dict j;
  j["name"] = L.joint_name, j["link"] = L.name, j["type"] = toString(L.type);
  j["parameterization"] = toString(L.param);
  j["q_index"] = L.q_index, j["nq"] = L.nq, j["v_index"] = L.v_index, j["nv"] = L.nv;
  j["tangent_q_index"] = tangent_q_index;
  j["tangent_nq"] = tangentJointNq(L);
  return j;
}

}  // namespace

void exposeModel(py::module_& module) {
  py::class_<Model, ModelPtr>(module, "Model", "An immutable robot model: links, joints, inertias, frames.")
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
  module.def("generate", [](const std::string& spec, std::uint64_t seed, bool floating_base) { return loadAs(spec, floating_base, seed); },
          py::arg("spec"), py::arg("seed") = 1, py::arg("floating_base") = false,
          "A built-in model: serial:N, spherical:N, humanoid, tree:N (append :tangent for quaternion joints), or any "
          "name cmtm-bench --model accepts (a URDF or JSON path too).");
  module.def(
      "random_state",
      [](const Model& m, std::uint64_t seed) {
        const State s = randomState(m, seed);
        return py::make_tuple(s.q, s.dq, s.ddq);
      },
      py::arg("model"), py::arg("seed"),
      "A reproducible random state (q, dq, ddq): angles in [-pi, pi], rotation vectors |phi| < 3, unit quaternions, "
      "dq and ddq in [-1, 1] (the same numbers as cmtm-bench --seed).");

  // Tangent (Pinocchio) conventions: the model's joint order (cmtm.pinocchio maps to Pinocchio's order by name).
  module.def(
      "to_tangent_state",
      [](const Model& m, const py::object& q, const py::object& dq, const py::object& ddq) {
        const TangentState t = toTangentState(m, makeState(m, q, dq, ddq));
        return py::make_tuple(t.q, t.v, t.a);
      },
      py::arg("model"), py::arg("q"), py::arg("dq"), py::arg("ddq"),
      "The state in the tangent conventions (q_t with quaternions [x, y, z, w], v = S dq and a = S ddq + Sdot dq, "
      "the child-frame joint motions, linear first): Pinocchio's, in our joint order.");
  module.def(
      "from_tangent_state",
      [](const Model& m, const py::object& q, const py::object& v, const py::object& a) {
        const State s = fromTangentState(m, TangentState{vectorArg(q, "q"), vectorArg(v, "v"), vectorArg(a, "a")});
        return py::make_tuple(s.q, s.dq, s.ddq);
      },
      py::arg("model"), py::arg("q"), py::arg("v"), py::arg("a"),
      "The inverse of to_tangent_state (rotation vectors with |phi| <= pi).");
  module.def(
      "to_tangent_torque", [](const Model& m, const py::object& q, const py::object& tau) {
        return toTangentTorque(m, vectorArg(q, "q"), vectorArg(tau, "tau"));
      },
      py::arg("model"), py::arg("q"), py::arg("tau"), "Our joint torques as the tangent conventions' forces f = S^-T tau.");
  module.def(
      "from_tangent_torque", [](const Model& m, const py::object& q, const py::object& f) {
        return fromTangentTorque(m, vectorArg(q, "q"), vectorArg(f, "f"));
      },
      py::arg("model"), py::arg("q"), py::arg("f"), "tau = S^T f: the inverse of to_tangent_torque.");

  py::class_<Cost>(module, "Cost", "A scalar cost of torques, link motions, forces and the ZMP (docs/theory.md §6).")
      .def_static("parse", &parseCost, py::arg("model"), py::arg("text"),
                  "A cost such as 'torque*0.01,zmp:0,0.05*10': terms separated by commas, each QUANTITY[:args][*weight].");
}

}  // namespace cmtm::python
