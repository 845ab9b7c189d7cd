#include "reports/peers.hpp"

#include "cmtm/core/error.hpp"
#ifdef CMTM_HAVE_PINOCCHIO
#include "pinocchio_peer.hpp"
#endif

namespace cmtm::cli {

bool havePinocchio() {
#ifdef CMTM_HAVE_PINOCCHIO
  return true;
#else
  return false;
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

}  // namespace cmtm::cli
