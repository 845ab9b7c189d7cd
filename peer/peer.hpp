// The interface every peer adapter implements (Pinocchio, MuJoCo, and those to come): a session of the peer on one of
// our models, built from our Model, with our states converted to the peer's conventions and its results converted
// back to ours (joint order, tangent coordinates, column layout [q | dq | ddq]). Free of any peer's types, so that
// only the adapter's own translation unit includes the peer. The adapter's benchmark methods (its
// `<peer>_methods.cpp`) reach the peer's other calls through its concrete class; everything generic (the bench cases
// of methods/bench_case.hpp, validate, eval) uses this interface alone.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "cmtm/multibody/model.hpp"
#include "cmtm/multibody/state.hpp"

namespace cmtm::peer {

// What a session cost to open beyond building the peer's model, for peers that generate and compile code per model
// (one entry per generated function): users pay it once per model, so it is reported apart from the timings.
struct PeerSetupCost {
  std::string function;        // the generated function ("full", "gradient-all", ...)
  double generate_s = 0, compile_s = 0;
  bool cached = false;         // loaded from the cache (the times are those of the run that built it)
  long long code_bytes = 0;    // size of the generated source
  std::string refusal;         // why there is no compiled code ("" when there is)
};

class Peer {
 public:
  virtual ~Peer() = default;

  // Our velocity coordinates whose derivatives the peer gives in our sense, in our order: all of them for a peer
  // whose conventions cover every joint; MuJoCo leaves out a free joint's (its linear velocity is world-frame).
  virtual const std::vector<int>& comparableCoordinates() const = 0;
  // Converts our state into the peer's once, so that the adapter's timed calls do only the peer's own work.
  virtual void prepare(const State& state) = 0;
  // The joint torques of inverse dynamics at our state, in our coordinates (nv).
  virtual const VectorXd& rnea(const State& state) = 0;
  // The torque derivatives by the peer's own method, [dtau/dq | dtau/ddq | dtau/dddq] restricted to
  // comparableCoordinates (rows and columns: c x 3c), in our order.
  virtual void torqueDerivatives(const State& state, Eigen::Ref<Eigen::MatrixXd> out) = 0;
  // The session's code generation and compilation, per generated function (none for the other peers).
  virtual std::vector<PeerSetupCost> setupCosts() const { return {}; }
};

// A peer as the registry knows it: its name, its version, and how to open a session on a model.
struct PeerInfo {
  std::string name;     // "pinocchio", "mujoco", "casadi": the prefix of its methods' names
  std::string version;  // the library's own version string
  // Builds the peer's model from ours; throws cmtm::Error with the peer's reason when it cannot express the model.
  std::unique_ptr<Peer> (*load)(const Model& model) = nullptr;
};

}  // namespace cmtm::peer
