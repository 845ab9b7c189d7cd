#include "reports/peers.hpp"

#include "cmtm/core/error.hpp"
#ifdef CMTM_HAVE_PINOCCHIO
#include "pinocchio_peer.hpp"
#endif
#ifdef CMTM_HAVE_MUJOCO
#include "mujoco_peer.hpp"
#endif

namespace cmtm::cli {

bool havePinocchio() {
#ifdef CMTM_HAVE_PINOCCHIO
  return true;
#else
  return false;
#endif
}

bool haveMujoco() {
#ifdef CMTM_HAVE_MUJOCO
  return true;
#else
  return false;
#endif
}

std::string mujocoVersionString() {
#ifdef CMTM_HAVE_MUJOCO
  return peer::mujocoVersion();
#else
  return "";
#endif
}

JacobianResult pinocchioJacobian(const Model& model, const State& state, const Quantity& q) {
#ifdef CMTM_HAVE_PINOCCHIO
  return peer::pinocchioJacobian(model, state, q);
#else
  (void)model;
  (void)state;
  (void)q;
  throw Error("method pinocchio: this build has no Pinocchio peer (scripts/setup.sh --peers, then rebuild)");
#endif
}

bool isMujocoMethod(const std::string& name) {
  return name == "mujoco-fd" || name == "mujoco-fd-centred" || name == "mujoco-fd-tuned";
}

JacobianResult mujocoJacobian(const Model& model, const State& state, const Quantity& q, const std::string& method) {
  // What the request is checked first, so that the same input gives the same error with and without the peer.
  if (q.kind != QuantityKind::Torque && q.kind != QuantityKind::TorqueRow) return torqueQuantity(model, q, {}, {}, "mujoco-fd");
  for (const Link& L : model.links())
    if (L.type == JointType::Free || (L.type == JointType::Spherical && L.param != Parameterization::Tangent))
      throw Error("method mujoco-fd: model '" + model.name() +
                  "' has a free or a rotation-vector spherical joint, whose MuJoCo coordinates differ from ours (use a "
                  "fixed-base model, :tangent spherical joints, or the robots table, which compares the joint block)");
#ifdef CMTM_HAVE_MUJOCO
  return peer::mujocoJacobian(model, state, q, method == "mujoco-fd-tuned" ? 1.5e-8 : 1e-6, method == "mujoco-fd-centred");
#else
  (void)model;
  (void)state;
  (void)q;
  throw Error("method " + method + ": this build has no MuJoCo peer (scripts/setup.sh --peers, then rebuild)");
#endif
}

}  // namespace cmtm::cli
