#include "cmtm/derivatives/quantity.hpp"

#include "cmtm/dynamics/inverse_dynamics.hpp"
#include "cmtm/core/error.hpp"
#include "cmtm/core/parse.hpp"
#include "cmtm/dynamics/reference_dynamics.hpp"
#include "cmtm/derivatives/forward_dynamics_derivatives.hpp"
#include "cmtm/derivatives/suleiman.hpp"
#include "cmtm/gradient/dgc.hpp"

namespace cmtm {
namespace {

// A joint by joint name, or by the name of its child link.
int findJoint(const Model& model, const std::string& name, const std::string& quantity) {
  const int i = model.findJoint(name);
  if (i >= 0) return i;
  throw Error("quantity '" + quantity + "': no joint named '" + name + "' in model '" + model.name() + "'");
}

}  // namespace

Quantity parseQuantity(const Model& model, const std::string& name) {
  Quantity q;
  q.name = name;
  q.model_fingerprint = model.structureFingerprint();
  const size_t colon = name.find(':');
  const std::string kind = name.substr(0, colon);
  // The argument is everything after the first colon, so any name may follow bare; the quoted form of cost specs
  // (core/parse.hpp quoteName) is read too, so that one spelling serves both.
  const std::string arg = colon == std::string::npos ? "" : unquoteName(name.substr(colon + 1));
  const auto needArg = [&] {
    if (arg.empty()) throw Error("quantity '" + name + "': expected " + kind + ":NAME");
  };
  if (kind == "torque" && arg.empty()) {
    q.kind = QuantityKind::Torque;
  } else if (kind == "torque-row") {
    needArg();
    q.kind = QuantityKind::TorqueRow;
    q.link = findJoint(model, arg, name);
    if (model.link(q.link).nv == 0) throw Error("quantity '" + name + "': joint '" + arg + "' is fixed (no torque)");
  } else if (kind == "forward-dynamics" && arg.empty()) {
    q.kind = QuantityKind::ForwardDynamics;
  } else if (kind == "forward-dynamics-row") {
    needArg();
    q.kind = QuantityKind::ForwardDynamicsRow;
    q.link = findJoint(model, arg, name);
    if (model.link(q.link).nv == 0)
      throw Error("quantity '" + name + "': joint '" + arg + "' is fixed (no acceleration)");
  } else if (kind == "joint-force") {
    needArg();
    q.kind = QuantityKind::JointForce;
    q.link = findJoint(model, arg, name);
  } else if (kind == "inertial-force") {
    needArg();
    q.kind = QuantityKind::InertialForce;
    q.link = model.findLink(arg);
    if (q.link < 0) throw Error("quantity '" + name + "': no link named '" + arg + "'");
  } else if (kind == "link" || kind == "link-world") {
    needArg();
    q.kind = kind == "link" ? QuantityKind::Link : QuantityKind::LinkWorld;
    q.frame = model.frame(arg);
    q.link = q.frame.link;
  } else if (kind == "wrench" && arg.empty()) {
    q.kind = QuantityKind::Wrench;
  } else if (kind == "zmp") {
    q.kind = QuantityKind::Zmp;
    if (!arg.empty()) {
      const std::optional<double> h = parseDouble(arg);
      if (!h) throw Error("quantity '" + name + "': '" + arg + "' is not a plane height");
      q.zmp_height = *h;
    }
  } else {
    throw Error("unknown quantity '" + name +
                "' (expected torque, torque-row:JOINT, joint-force:JOINT, inertial-force:LINK, link:FRAME, "
                "link-world:FRAME, wrench, zmp[:h], forward-dynamics, forward-dynamics-row:JOINT)");
  }
  return q;
}

int jacobianRows(const Model& model, const Quantity& q) {
  switch (q.kind) {
    case QuantityKind::Torque:
    case QuantityKind::ForwardDynamics: return model.nv();
    case QuantityKind::TorqueRow:
    case QuantityKind::ForwardDynamicsRow: return model.link(q.link).nv;
    case QuantityKind::Link: return 18;
    case QuantityKind::LinkWorld: return 9;
    case QuantityKind::Zmp: return 2;
    default: return 6;
  }
}

int valueSize(const Model& model, const Quantity& q) {
  return q.kind == QuantityKind::Link ? 24 : jacobianRows(model, q);
}

std::vector<Quantity> allQuantities(const Model& model) {
  std::vector<std::string> names = {"torque", "wrench", "zmp:0.05", "forward-dynamics"};
  for (const Link& L : model.links()) {
    if (L.nv > 0) names.push_back("torque-row:" + quoteName(L.joint_name));
    if (L.nv > 0) names.push_back("forward-dynamics-row:" + quoteName(L.joint_name));
    names.push_back("joint-force:" + quoteName(L.joint_name));
    names.push_back("inertial-force:" + quoteName(L.name));
    names.push_back("link:" + quoteName(L.name));
    names.push_back("link-world:" + quoteName(L.name));
  }
  for (const Frame& f : model.frames()) {
    names.push_back("link:" + quoteName(f.name));
    names.push_back("link-world:" + quoteName(f.name));
  }
  std::vector<Quantity> out;
  for (const std::string& n : names) out.push_back(parseQuantity(model, n));
  return out;
}

namespace {
// All joints' values and Jacobian, or one joint's rows of them.
JacobianResult jointRows(const Model& model, const Quantity& q, bool all, const VectorXd& value,
                         const Eigen::MatrixXd& full) {
  JacobianResult r;
  if (all) {
    r.value = value;
    r.jacobian = full;
  } else {
    const Link& L = model.link(q.link);
    r.value = value.segment(L.v_index, L.nv);
    r.jacobian = full.middleRows(L.v_index, L.nv);
  }
  return r;
}
}  // namespace

JacobianResult torqueQuantity(const Model& model, const Quantity& q, const VectorXd& tau, const Eigen::MatrixXd& full,
                              const std::string& method) {
  if (!isTorqueQuantity(q.kind))
    throw Error("method " + method + " computes the quantities torque and torque-row only, not '" + q.name + "'");
  return jointRows(model, q, q.kind == QuantityKind::Torque, tau, full);
}

JacobianResult forwardDynamicsQuantity(const Model& model, const Quantity& q, const VectorXd& ddq,
                                       const Eigen::MatrixXd& full, const std::string& method) {
  if (!isForwardDynamicsQuantity(q.kind))
    throw Error("method " + method + " computes the quantities forward-dynamics and forward-dynamics-row only, not '" +
                q.name + "'");
  return jointRows(model, q, q.kind == QuantityKind::ForwardDynamics, ddq, full);
}

JacobianResult cmtmJacobian(const Model& model, const State& state, const Quantity& q, CmtmData& data) {
  JacobianResult r;
  if (q.kind == QuantityKind::TorqueRow) {  // the faster route for one row: reverse mode over the light pass
    DgcData dgc(model);
    r.jacobian.resize(jacobianRows(model, q), 3 * model.nv());
    torqueRowAdjoint(model, state, q.link, data, dgc, r.jacobian);
    r.value = data.tau.segment(model.link(q.link).v_index, model.link(q.link).nv);
    return r;
  }
  if (isForwardDynamicsQuantity(q.kind)) {
    model.requireOwnFingerprint(q.model_fingerprint, "the quantity");
    validateState(model, state);
    RneaData<double> rnea(model);
    const VectorXd tau = inverseDynamics(model, state, rnea);
    ForwardDynamicsDerivativesData fd(model);
    if (q.kind == QuantityKind::ForwardDynamics) {
      computeForwardDynamicsDerivatives(model, state.q, state.dq, tau, fd);
      return forwardDynamicsQuantity(model, q, fd.aba.ddq, fd.jacobian, "cmtm");
    }
    r.jacobian.resize(jacobianRows(model, q), 3 * model.nv());
    forwardDynamicsRow(model, state.q, state.dq, tau, q.link, fd, r.jacobian);
    r.value = fd.aba.ddq.segment(model.link(q.link).v_index, model.link(q.link).nv);
    return r;
  }
  computeCmtmDerivatives(model, state, data);
  getQuantityJacobian(model, data, q, r);
  return r;
}

void getQuantityJacobian(const Model& model, const CmtmData& data, const Quantity& q, JacobianResult& r) {
  model.requireOwnFingerprint(data.model_fingerprint, "CmtmData");
  model.requireOwnFingerprint(q.model_fingerprint, "the quantity");  // no message built unless it fails
  r.jacobian.resize(jacobianRows(model, q), 3 * model.nv());
  r.value.resize(valueSize(model, q));
  const size_t u = static_cast<size_t>(q.link);
  switch (q.kind) {
    case QuantityKind::Torque:
      r.value = data.tau;
      torqueJacobian(model, data, r.jacobian);
      break;
    case QuantityKind::TorqueRow:
      r.value = data.tau.segment(model.link(q.link).v_index, model.link(q.link).nv);
      torqueRowJacobian(model, data, q.link, r.jacobian);
      break;
    case QuantityKind::JointForce:
      r.value = data.fJ[u];
      jointForceJacobian(model, data, q.link, r.jacobian);
      break;
    case QuantityKind::InertialForce:
      r.value = data.f[u];
      inertialForceJacobian(model, data, q.link, r.jacobian);
      break;
    case QuantityKind::Wrench:
      r.value = data.fw;
      wrenchJacobian(model, data, r.jacobian);
      break;
    case QuantityKind::Zmp: {
      const double min_fz = zmpMinVerticalForce(model);
      r.value = zmpOnPlane(data.fw, q.zmp_height, min_fz);
      zmpJacobian(model, data, q.zmp_height, r.jacobian, min_fz);
      break;
    }
    case QuantityKind::Link:
    case QuantityKind::LinkWorld: {
      const Cmtm C = frameCmtm(data, q.frame);
      const Vector3d nu = linear(C.v), w = angular(C.v);
      r.value.head<3>() = C.T.p;
      if (q.kind == QuantityKind::Link) {
        for (int i = 0; i < 3; ++i)
          for (int c = 0; c < 3; ++c) r.value[3 + 3 * i + c] = C.T.R(i, c);
        r.value.segment<6>(12) = C.v;
        r.value.segment<6>(18) = C.a;
        linkJacobian(model, data, q.frame, r.jacobian);
      } else {
        r.value.segment<3>(3) = C.T.R * nu;
        r.value.segment<3>(6) = C.T.R * (linear(C.a) + w.cross(nu));
        linkWorldJacobian(model, data, q.frame, r.jacobian);
      }
      break;
    }
    case QuantityKind::ForwardDynamics:
    case QuantityKind::ForwardDynamicsRow:
      throw Error("quantity '" + q.name + "' is not read out of a CMTM pass: use cmtmJacobian or "
                  "computeForwardDynamicsDerivatives (derivatives/forward_dynamics_derivatives.hpp)");
  }
}

JacobianResult suleimanJacobian(const Model& model, const State& state, const Quantity& q) {
  if (q.kind != QuantityKind::Torque && q.kind != QuantityKind::TorqueRow)
    throw Error("method suleiman computes the quantities torque and torque-row only, not '" + q.name + "'");
  SuleimanData ws(model);
  JacobianResult r;
  RneaData<double> data(model);
  const VectorXd& tau = inverseDynamics(model, state, data);
  r.jacobian.resize(jacobianRows(model, q), 3 * model.nv());
  if (q.kind == QuantityKind::Torque) {
    r.value = tau;
    suleimanTorqueJacobian(model, state, ws, r.jacobian);
  } else {
    r.value = tau.segment(model.link(q.link).v_index, 1);
    suleimanTorqueRow(model, state, q.link, ws, r.jacobian);
  }
  return r;
}

}  // namespace cmtm

namespace cmtm {

const char* familyName(QuantityKind kind) {
  switch (kind) {
    case QuantityKind::Torque: return "torque";
    case QuantityKind::TorqueRow: return "torque-row";
    case QuantityKind::JointForce: return "joint-force";
    case QuantityKind::InertialForce: return "inertial-force";
    case QuantityKind::Link: return "link";
    case QuantityKind::LinkWorld: return "link-world";
    case QuantityKind::Wrench: return "wrench";
    case QuantityKind::Zmp: return "zmp";
    case QuantityKind::ForwardDynamics: return "forward-dynamics";
    case QuantityKind::ForwardDynamicsRow: return "forward-dynamics-row";
  }
  return "unknown";
}

std::vector<std::string> rowLabels(const Model& model, const Quantity& q) {
  std::vector<std::string> out;
  const auto jointRows = [&](const Link& L) {
    for (int k = 0; k < L.nv; ++k)
      out.push_back("tau[" + L.joint_name + (L.nv > 1 ? "." + std::to_string(k) : "") + "]");
  };
  const auto withPrefix = [&](std::initializer_list<const char*> prefixes, std::initializer_list<const char*> axes) {
    for (const char* p : prefixes)
      for (const char* a : axes) out.push_back(std::string(p) + "." + a);
  };
  const auto accelerationRows = [&](const Link& L) {
    for (int k = 0; k < L.nv; ++k)
      out.push_back("ddq[" + L.joint_name + (L.nv > 1 ? "." + std::to_string(k) : "") + "]");
  };
  switch (q.kind) {
    case QuantityKind::Torque:
      for (const Link& L : model.links()) jointRows(L);
      break;
    case QuantityKind::TorqueRow: jointRows(model.link(q.link)); break;
    case QuantityKind::ForwardDynamics:
      for (const Link& L : model.links()) accelerationRows(L);
      break;
    case QuantityKind::ForwardDynamicsRow: accelerationRows(model.link(q.link)); break;
    case QuantityKind::JointForce:
    case QuantityKind::InertialForce:
    case QuantityKind::Wrench: withPrefix({"F", "n"}, {"x", "y", "z"}); break;
    case QuantityKind::Link:
      withPrefix({"dx.v", "dx.w", "dv.v", "dv.w", "da.v", "da.w"}, {"x", "y", "z"});
      break;
    case QuantityKind::LinkWorld: withPrefix({"p", "dp", "ddp"}, {"x", "y", "z"}); break;
    case QuantityKind::Zmp: out = {"zmp.x", "zmp.y"}; break;
  }
  return out;
}

}  // namespace cmtm
