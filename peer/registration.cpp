#include "registration.hpp"

#include "cmtm/core/error.hpp"
#include "peer_methods.hpp"
#ifdef CMTM_HAVE_MUJOCO
#include "mujoco_simulator.hpp"
#endif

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
    peer::addGeneratedCmtmMethods(r);
#ifdef CMTM_HAVE_CASADI
    peer::addCasadiMethods(r);
#else
    r.addUnavailablePeer("casadi", how);
#endif
    (void)how;
    return r;
  }();
  return registry;
}

}  // namespace cmtm::methods

namespace cmtm::peer {

std::string exampleRobotDataDir() {
#ifdef CMTM_EXAMPLE_ROBOT_DATA
  return CMTM_EXAMPLE_ROBOT_DATA;
#else
  return "";
#endif
}

std::unique_ptr<Simulator> makeSimulator(const Model& model, const SimulationGeometry& geometry) {
#ifdef CMTM_HAVE_MUJOCO
  return std::make_unique<MujocoSimulator>(model, geometry);
#else
  (void)model;
  (void)geometry;
  throw Error("simulate: this build has no MuJoCo peer (scripts/setup.sh --peers, then rebuild)");
#endif
}

}  // namespace cmtm::peer
