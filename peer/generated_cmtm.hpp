// CMTM specialized to one model: the C code of lib/include/cmtm/codegen/cmtm_codegen.hpp compiled with this build's C
// compiler and the library's flags (compiled_code.hpp: budget, size cap, a cache keyed by the generated source),
// loaded, and called through its C ABI. Behind the peer interface so that the bench cases open it like the peers that
// generate code (on first use, paying the compilation once per model), although the code is ours.
//
// One library per function (cmtm_codegen.hpp's CodegenFunction), so that a model too large for the full Jacobian's
// code (it grows as nv^2) still has the others. A function refused (size cap, compile budget, a failing compiler)
// says why (refusal): the generic methods serve it, never wrong code.
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "cmtm/codegen/cmtm_codegen.hpp"
#include "cmtm/gradient/gradient_data.hpp"
#include "compiled_code.hpp"
#include "peer.hpp"

namespace cmtm::peer {

class GeneratedCmtm : public Peer {
 public:
  // The full Jacobian is generated up to this nv (its code is nv adjoint passes: serial:40 is about 2.5 MB of C).
  static constexpr int kMaxFullNv = 40;
  // Operations per MB of the size cap (CompileSettings::max_code_mb): 3 MB allows 150000, about 30 s of gcc -O3 on
  // code in parts here. The cap on bytes is CasADi's (its code is one function); ours passes this one instead.
  static constexpr double kOperationsPerMb = 50000;
  static constexpr double kUncappedMb = 1e4;

  // The functions the bench methods time (the first six of CodegenFunction).
  static std::vector<CodegenFunction> benchFunctions();
  // Generates and compiles (or loads from the cache) `functions` for `model`; `row_link` is the link of the row
  // and of the one-joint gradient. Throws cmtm::Error for a row link without a joint or a missing compiler.
  GeneratedCmtm(const Model& model, int row_link, const CompileSettings& settings = compileSettings(),
                const std::vector<CodegenFunction>& functions = benchFunctions());

  const std::vector<int>& comparableCoordinates() const override { return all_coordinates_; }
  void prepare(const State& state) override;
  const VectorXd& rnea(const State& state) override;
  // The full torque Jacobian; cmtm::Error when it has no compiled code (see refusal).
  void torqueDerivatives(const State& state, Eigen::Ref<Eigen::MatrixXd> out) override;
  std::vector<PeerSetupCost> setupCosts() const override;

  // Why `f` has no compiled code ("" when it has): past kMaxFullNv, the size cap or the compile budget.
  std::string refusal(CodegenFunction f) const;
  // The timed unit: one call at the prepared state; returns one entry of the result.
  double timed(CodegenFunction f);
  // One call at `state`: rnea and the gradients as a column, row and full as matrices ([q | dq | ddq] columns).
  Eigen::MatrixXd value(CodegenFunction f, const State& state);
  // lambda^T dtau/d(q, dq, ddq) at the prepared state into grad (3 nv).
  void torqueVjp(const VectorXd& lambda, VectorXd& grad);
  // Thread-safe calls at any state (the caller's buffers): tau[nv] and poses[12 links] (cmtm_gen_poses_torques),
  // and the gradient of torque seeds lambda[nv] and link-pose seeds gx[6 links] into grad[3 nv] (cmtm_gen_seed_vjp).
  void posesTorques(const double* q, const double* dq, const double* ddq, double* tau, double* poses) const;
  void seedVjp(const double* q, const double* dq, const double* ddq, const double* lambda, const double* gx,
               double* grad) const;
  // The same with link velocity and acceleration seeds gv, ga[6 links] and the world wrench seed gw[6]
  // (cmtm_gen_jet_seed_vjp).
  void jetSeedVjp(const double* q, const double* dq, const double* ddq, const double* lambda, const double* gx,
                  const double* gv, const double* ga, const double* gw, double* grad) const;
  const Model& model() const { return model_; }
  // "cmtm <version>, generator <n>": the peer's version and part of every cache key.
  static std::string generatorVersion();

 private:
  struct Entry {
    CompiledCode code;
    void* symbol = nullptr;
    std::string refusal;
    int operations = 0;
    bool requested = false;
  };
  Model model_;
  int row_link_;
  std::array<Entry, kCodegenFunctions> entries_;
  VectorXd q_, dq_, ddq_, tau_;
  Eigen::MatrixXd out_;  // row, full
  VectorXd grad_;
  std::vector<int> all_coordinates_;
  const Entry& entry(CodegenFunction f) const { return entries_[static_cast<size_t>(f)]; }
  void* require(CodegenFunction f) const;
};

// The light pass and DGC of a trajectory cost (cmtm/gradient/gradient_data.hpp's SpecializedPass) by the model's
// generated code. Scope PosesTorques (the §6.3 motion costs): the generated poses-torques and seed-vjp functions;
// scope JetsAndWrench (the §6.4 identification costs, which read every member of the light pass): the generic light
// pass and the generated jet-seed-vjp. Thread-safe: the generated functions are pure, and the pose buffer is per
// thread.
class GeneratedSamplePass : public SpecializedPass {
 public:
  // Generates and compiles (or loads) the scope's functions. A failing compiler throws cmtm::Error (its command and
  // output); a function over the size cap or the budget leaves refusal() set, for the caller to fall back.
  explicit GeneratedSamplePass(const Model& model, Scope scope = Scope::PosesTorques,
                               const CompileSettings& settings = compileSettings());
  // Why the pass cannot run ("" when it can); prepare and gradient throw cmtm::Error with it.
  std::string refusal() const;
  Scope scope() const override { return scope_; }
  void prepare(const State& state, CmtmData& data) const override;
  void gradient(const State& state, const CostSeeds& seeds, VectorXd& gradient) const override;
  // Generation and compilation of the scope's functions (PeerSetupCost per function).
  std::vector<PeerSetupCost> setupCosts() const { return code_.setupCosts(); }

 private:
  Scope scope_;
  GeneratedCmtm code_;
  int links_;
  static std::vector<CodegenFunction> functionsOf(Scope scope);  // the generated functions a scope needs
};

}  // namespace cmtm::peer
