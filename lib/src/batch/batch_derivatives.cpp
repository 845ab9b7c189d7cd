// Derivatives of many states on a thread pool: the single calls on per-worker buffers (batch/batch_derivatives.hpp).
#include "cmtm/batch/batch_derivatives.hpp"

#include <cmath>
#include <string>

#include "cmtm/core/error.hpp"
#include "cmtm/core/finite.hpp"
#include "cmtm/derivatives/cmtm_derivatives.hpp"
#include "cmtm/dynamics/inverse_dynamics.hpp"
#include "cmtm/gradient/dgc.hpp"
#include "cmtm/gradient/hessian.hpp"

namespace cmtm {

// One worker's buffers: the single calls' data objects and the state being evaluated.
struct BatchDerivatives::Worker {
  explicit Worker(const Model& model)
      : rnea(model), cmtm(model), dgc(model), hessian(model), direction(VectorXd::Zero(3 * model.nv())) {
    state.q.resize(model.nq());
    state.dq.resize(model.nv());
    state.ddq.resize(model.nv());
  }
  RneaData<double> rnea;
  CmtmData cmtm;
  DgcData dgc;
  HessianData hessian;
  VectorXd direction;  // v_b of costHessianVectors
  State state;
};

BatchDerivatives::BatchDerivatives(const Model& model, int threads) : model_(model), pool_(threads) {
  for (int w = 0; w < pool_.size(); ++w) workers_.push_back(std::make_unique<Worker>(model_));
}

BatchDerivatives::~BatchDerivatives() = default;

int BatchDerivatives::checkStates(const Eigen::Ref<const Eigen::MatrixXd>& Q, const Eigen::Ref<const Eigen::MatrixXd>& DQ,
                                  const Eigen::Ref<const Eigen::MatrixXd>& DDQ) {
  const Eigen::Index B = Q.cols();
  if (Q.rows() != model_.nq() || DQ.rows() != model_.nv() || DDQ.rows() != model_.nv() || DQ.cols() != B ||
      DDQ.cols() != B)
    throw Error("batch: the states must be nq x B, nv x B and nv x B (nq = " + std::to_string(model_.nq()) +
                ", nv = " + std::to_string(model_.nv()) + "), got " + std::to_string(Q.rows()) + " x " +
                std::to_string(Q.cols()) + ", " + std::to_string(DQ.rows()) + " x " + std::to_string(DQ.cols()) +
                ", " + std::to_string(DDQ.rows()) + " x " + std::to_string(DDQ.cols()));
  if (B > Eigen::Index(1) << 30) throw Error("batch: more than 2^30 states");
  State& s = workers_[0]->state;
  for (Eigen::Index b = 0; b < B; ++b) {
    s.q = Q.col(b);
    s.dq = DQ.col(b);
    s.ddq = DDQ.col(b);
    try {
      validateState(model_, s);
    } catch (const Error& e) {
      throw BatchStateError(static_cast<int>(b), e.what());
    }
  }
  return static_cast<int>(B);
}

template <class Body>
void BatchDerivatives::forEachState(const Eigen::Ref<const Eigen::MatrixXd>& Q,
                                    const Eigen::Ref<const Eigen::MatrixXd>& DQ,
                                    const Eigen::Ref<const Eigen::MatrixXd>& DDQ, int B, const Body& body) {
  // A failing state does not stop its worker's block; the error reported is that of the lowest failing index, the
  // same whatever the thread count and timing.
  std::vector<int> failed(workers_.size(), -1);
  std::vector<std::string> messages(workers_.size());
  pool_.parallelFor(B, [&](int b, int w) {
    const size_t i = static_cast<size_t>(w);
    if (failed[i] >= 0) return;  // (a block's indices rise: a later failure of this worker cannot be the lowest)
    Worker& worker = *workers_[i];
    worker.state.q = Q.col(b);
    worker.state.dq = DQ.col(b);
    worker.state.ddq = DDQ.col(b);
    try {
      body(b, worker);
    } catch (const Error& e) {
      failed[i] = b;
      messages[i] = e.what();
    }
  });
  int first = -1;
  std::string message;
  for (size_t i = 0; i < failed.size(); ++i)
    if (failed[i] >= 0 && (first < 0 || failed[i] < first)) first = failed[i], message = messages[i];
  if (first >= 0) throw BatchStateError(first, message);
}

namespace {

template <class Block>
void requireFiniteOutput(const Block& x) {
  if (!allEntriesFinite(x)) throw Error("the result is not finite");  // (a sum first: cmtm/core/finite.hpp)
}

}  // namespace

void BatchDerivatives::inverseDynamics(const Eigen::Ref<const Eigen::MatrixXd>& Q,
                                       const Eigen::Ref<const Eigen::MatrixXd>& DQ,
                                       const Eigen::Ref<const Eigen::MatrixXd>& DDQ, Eigen::Ref<Eigen::MatrixXd> tau) {
  const int B = checkStates(Q, DQ, DDQ);
  if (tau.rows() != model_.nv() || tau.cols() != B) throw Error("batch: tau must be nv x B");
  forEachState(Q, DQ, DDQ, B, [&](int b, Worker& w) {
    tau.col(b) = cmtm::inverseDynamics(model_, w.state, w.rnea);
    requireFiniteOutput(tau.col(b));
  });
}

void BatchDerivatives::torqueJacobians(const Eigen::Ref<const Eigen::MatrixXd>& Q,
                                       const Eigen::Ref<const Eigen::MatrixXd>& DQ,
                                       const Eigen::Ref<const Eigen::MatrixXd>& DDQ, double* out) {
  const int B = checkStates(Q, DQ, DDQ);
  const int nv = model_.nv();
  if (!out && B > 0) throw Error("batch: no output buffer");
  forEachState(Q, DQ, DDQ, B, [&](int b, Worker& w) {
    Eigen::Map<Eigen::MatrixXd> J(out + static_cast<std::ptrdiff_t>(b) * nv * 3 * nv, nv, 3 * nv);
    computeCmtmDerivatives(model_, w.state, w.cmtm);
    torqueJacobian(model_, w.cmtm, J);
    requireFiniteOutput(J);
  });
}

void BatchDerivatives::torqueRows(const Eigen::Ref<const Eigen::MatrixXd>& Q, const Eigen::Ref<const Eigen::MatrixXd>& DQ,
                                  const Eigen::Ref<const Eigen::MatrixXd>& DDQ, int link, double* out) {
  if (link < 0 || link >= model_.numLinks() || model_.link(link).nv == 0)
    throw Error("batch: link " + std::to_string(link) + " has no moving joint");
  const int B = checkStates(Q, DQ, DDQ);
  const int nv = model_.nv(), rows = model_.link(link).nv;
  if (!out && B > 0) throw Error("batch: no output buffer");
  forEachState(Q, DQ, DDQ, B, [&](int b, Worker& w) {
    Eigen::Map<Eigen::MatrixXd> R(out + static_cast<std::ptrdiff_t>(b) * rows * 3 * nv, rows, 3 * nv);
    torqueRowAdjoint(model_, w.state, link, w.cmtm, w.dgc, R);
    requireFiniteOutput(R);
  });
}

void BatchDerivatives::costGradients(const Eigen::Ref<const Eigen::MatrixXd>& Q,
                                     const Eigen::Ref<const Eigen::MatrixXd>& DQ,
                                     const Eigen::Ref<const Eigen::MatrixXd>& DDQ, const Cost& cost,
                                     Eigen::Ref<VectorXd> values, Eigen::Ref<Eigen::MatrixXd> gradients) {
  checkCostModel(model_, cost);
  const int B = checkStates(Q, DQ, DDQ);
  if (values.size() != B || gradients.rows() != 3 * model_.nv() || gradients.cols() != B)
    throw Error("batch: values must have B entries and gradients be 3 nv x B");
  forEachState(Q, DQ, DDQ, B, [&](int b, Worker& w) {
    values[b] = dgcGradient(model_, w.state, cost, w.cmtm, w.dgc);
    gradients.col(b) = w.dgc.gradient;
    if (!std::isfinite(values[b])) throw Error("the cost is not finite");
    requireFiniteOutput(gradients.col(b));
  });
}

void BatchDerivatives::costHessianVectors(const Eigen::Ref<const Eigen::MatrixXd>& Q,
                                          const Eigen::Ref<const Eigen::MatrixXd>& DQ,
                                          const Eigen::Ref<const Eigen::MatrixXd>& DDQ, const Cost& cost,
                                          const Eigen::Ref<const Eigen::MatrixXd>& V, Eigen::Ref<VectorXd> values,
                                          Eigen::Ref<Eigen::MatrixXd> products) {
  checkCostModel(model_, cost);
  const int B = checkStates(Q, DQ, DDQ), n = 3 * model_.nv();
  if (V.rows() != n || V.cols() != B || values.size() != B || products.rows() != n || products.cols() != B)
    throw Error("batch: the directions must be 3 nv x B, values have B entries and products be 3 nv x B");
  for (int b = 0; b < B; ++b)
    if (!allEntriesFinite(V.col(b))) throw BatchStateError(b, "the direction v has a non-finite entry");
  forEachState(Q, DQ, DDQ, B, [&](int b, Worker& w) {
    w.direction = V.col(b);
    values[b] = costHessianVector(model_, w.state, cost, w.direction, w.hessian);
    products.col(b) = w.hessian.hessian_vector;
    if (!std::isfinite(values[b])) throw Error("the cost is not finite");
    requireFiniteOutput(products.col(b));
  });
}

}  // namespace cmtm
