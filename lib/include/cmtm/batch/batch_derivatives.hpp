// Derivatives of many states in one call, on a thread pool (core/thread_pool.hpp): RNEA, the full torque Jacobian,
// one joint's torque rows, the DGC gradient of one cost and its Hessian-vector products (gradient/hessian.hpp) for B
// states. The states are the columns of Q (nq x B),
// DQ and DDQ (nv x B) — a numpy array of shape (B, nq), row-major, is exactly such a matrix. Each state's work is
// the single call's (inverseDynamics, computeCmtmDerivatives + torqueJacobian, torqueRowAdjoint, dgcGradient) on its
// worker's own buffers, and the states are split into contiguous blocks, so every output is bitwise the single
// call's, whatever the thread count. Outputs go to caller-provided contiguous buffers, nothing is allocated per
// state. All states are checked before any work (BatchStateError "state b: ..." naming the first bad one and its
// field); a non-finite result is an error naming its state, and then the outputs' contents are unspecified.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "cmtm/core/error.hpp"
#include "cmtm/core/thread_pool.hpp"
#include "cmtm/gradient/cost.hpp"
#include "cmtm/multibody/model.hpp"
#include "cmtm/multibody/state.hpp"

namespace cmtm {

// The error of a batch call about one state ("state b: ..."), with that state's index for callers that map it back
// to their own numbering (a file's line).
class BatchStateError : public Error {
 public:
  BatchStateError(int state_index, const std::string& message)
      : Error("state " + std::to_string(state_index) + ": " + message), state(state_index) {}
  int state;
};

class BatchDerivatives {
 public:
  // `threads` workers (0: the machine's cores; see ThreadPool), each with the buffers of every call below, made
  // once for `model` (copied: the batch owns it).
  explicit BatchDerivatives(const Model& model, int threads = 0);
  ~BatchDerivatives();
  BatchDerivatives(const BatchDerivatives&) = delete;
  BatchDerivatives& operator=(const BatchDerivatives&) = delete;

  const Model& model() const { return model_; }
  int threads() const { return pool_.size(); }

  // tau = RNEA(q_b, dq_b, ddq_b) per state: column b of tau (nv x B).
  void inverseDynamics(const Eigen::Ref<const Eigen::MatrixXd>& Q, const Eigen::Ref<const Eigen::MatrixXd>& DQ,
                       const Eigen::Ref<const Eigen::MatrixXd>& DDQ, Eigen::Ref<Eigen::MatrixXd> tau);
  // [dtau/dq | dtau/ddq | dtau/dddq] per state, nv x 3 nv column-major, state b's at out + b 3 nv^2 (B 3 nv^2 values).
  void torqueJacobians(const Eigen::Ref<const Eigen::MatrixXd>& Q, const Eigen::Ref<const Eigen::MatrixXd>& DQ,
                       const Eigen::Ref<const Eigen::MatrixXd>& DDQ, double* out);
  // The torque rows of the joint of `link` per state by reverse mode, nv_j x 3 nv column-major, state b's at
  // out + b nv_j 3 nv. O(N) per state.
  void torqueRows(const Eigen::Ref<const Eigen::MatrixXd>& Q, const Eigen::Ref<const Eigen::MatrixXd>& DQ,
                  const Eigen::Ref<const Eigen::MatrixXd>& DDQ, int link, double* out);
  // The cost's value (values[b]) and DGC gradient (column b of gradients, 3 nv x B) per state. O(N) per state.
  void costGradients(const Eigen::Ref<const Eigen::MatrixXd>& Q, const Eigen::Ref<const Eigen::MatrixXd>& DQ,
                     const Eigen::Ref<const Eigen::MatrixXd>& DDQ, const Cost& cost, Eigen::Ref<VectorXd> values,
                     Eigen::Ref<Eigen::MatrixXd> gradients);
  // The cost's value (values[b]) and Hessian-vector product H_b v_b (column b of products, 3 nv x B) per state, v_b
  // column b of V (3 nv x B; each finite: BatchStateError otherwise). Forward mode over the reverse pass, O(N) per
  // state: the sum over samples of a trajectory's Newton-CG step.
  void costHessianVectors(const Eigen::Ref<const Eigen::MatrixXd>& Q, const Eigen::Ref<const Eigen::MatrixXd>& DQ,
                          const Eigen::Ref<const Eigen::MatrixXd>& DDQ, const Cost& cost,
                          const Eigen::Ref<const Eigen::MatrixXd>& V, Eigen::Ref<VectorXd> values,
                          Eigen::Ref<Eigen::MatrixXd> products);

 private:
  struct Worker;
  // Checks the sizes of Q, DQ, DDQ (and `outputs` columns) and every state; returns B.
  int checkStates(const Eigen::Ref<const Eigen::MatrixXd>& Q, const Eigen::Ref<const Eigen::MatrixXd>& DQ,
                  const Eigen::Ref<const Eigen::MatrixXd>& DDQ);
  // Runs body(b, worker) for every state with the worker's state set to state b; errors name the state.
  template <class Body>
  void forEachState(const Eigen::Ref<const Eigen::MatrixXd>& Q, const Eigen::Ref<const Eigen::MatrixXd>& DQ,
                    const Eigen::Ref<const Eigen::MatrixXd>& DDQ, int B, const Body& body);

  Model model_;
  ThreadPool pool_;
  std::vector<std::unique_ptr<Worker>> workers_;
};

}  // namespace cmtm
