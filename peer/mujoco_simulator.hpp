// MuJoCo as the simulator of `cmtm-bench simulate`: our model with the scenario's collision shapes (links collide
// with the world's shapes and the floor, not with each other), RK4, our torques as qfrc_applied with a PD scaled by
// MuJoCo's mass matrix. The conventions are the derivative peer's (mujoco_peer.hpp); the two share the model
// builder of mujoco_model.hpp.
#pragma once

#include <memory>

#include "simulator.hpp"

namespace cmtm::peer {

struct MujocoModel;

class MujocoSimulator : public Simulator {
 public:
  // Throws cmtm::Error with MuJoCo's compiler message if it refuses the model.
  MujocoSimulator(const Model& model, const SimulationGeometry& geometry);
  ~MujocoSimulator() override;
  MujocoSimulator(const MujocoSimulator&) = delete;
  MujocoSimulator& operator=(const MujocoSimulator&) = delete;

  std::string name() const override { return "MuJoCo"; }
  std::string version() const override;
  void reset(const State& state) override;
  void step(const State& plan, const State& at, const VectorXd& tau_ff, double kp, double kd) override;
  double time() const override;
  const VectorXd& appliedTorques() const override { return applied_; }
  double trackingError() const override { return tracking_error_; }
  int contacts() const override;
  double penetration() const override;
  VectorXd configuration(const VectorXd& near = VectorXd()) const override;
  ContactSummary contactsOf(int link) const override;
  State state(const VectorXd& near = VectorXd()) const override;
  Vector3d framePosition(int k) const override;

 private:
  std::unique_ptr<MujocoModel> model_;
  // Scratch of a step, sized by reset (no allocation per step).
  struct Scratch {
    VectorXd plan_qpos, error, sim_qpos, sim_qvel, plan_qvel, pd_acceleration, pd, unit, column;
  } scratch_;
  VectorXd applied_;
  double tracking_error_ = 0.0;
};

}  // namespace cmtm::peer
