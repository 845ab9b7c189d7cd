#include "registration.hpp"

#include "peer_methods.hpp"

namespace cmtm::methods {

const MethodRegistry& methodRegistry() {
  static const MethodRegistry registry = [] {
    MethodRegistry r;
    addCmtmMethods(r);
    addReferenceMethods(r);
    const char* how = "scripts/setup.sh --peers, then rebuild";
#ifdef CMTM_HAVE_PINOCCHIO
    peer::addPinocchioMethods(r);
#else
    r.addUnavailablePeer("pinocchio", how);
#endif
#ifdef CMTM_HAVE_MUJOCO
    peer::addMujocoMethods(r);
#else
    r.addUnavailablePeer("mujoco", how);
#endif
    (void)how;
    return r;
  }();
  return registry;
}

}  // namespace cmtm::methods
