#include "bench_case.hpp"

#include "cmtm/core/error.hpp"
#include "cmtm/core/parse.hpp"
#include "cmtm/core/random.hpp"

namespace cmtm::methods {

BenchCase::BenchCase(Model m, std::uint64_t state_seed, const MethodRegistry& registry)
    : model(std::move(m)), state(randomState(model, state_seed)), rnea(model), cmtm(model), dgc(model), route(model) {
  first = figureLink(model);
  if (first < 0) throw Error("model '" + model.name() + "' has no moving joint");
  row_quantity = parseQuantity(model, "torque-row:" + quoteName(model.link(first).joint_name));
  row.resize(model.link(first).nv, 3 * model.nv());
  full.resize(model.nv(), 3 * model.nv());
  cost_one = parseCost(model, "torque:" + quoteName(model.link(first).joint_name));
  cost_all = parseCost(model, "torque");
  tau = inverseDynamics(model, state, rnea);
  grad = VectorXd::Zero(3 * model.nv());
  try {  // forward dynamics is undefined where M is singular (massless moving links: romeo's fingers)
    AbaData aba(model);
    forwardDynamics(model, state.q, state.dq, tau, aba);
  } catch (const Error& e) {
    forward_refusal = e.what();
  }
  fd_row_quantity = parseQuantity(model, "forward-dynamics-row:" + quoteName(model.link(first).joint_name));
  fd_row.resize(model.link(first).nv, 3 * model.nv());
  try {
    suleiman = std::make_unique<SuleimanData>(model);
  } catch (const Error&) {
  }
  peers.resize(registry.peers().size());
  peer_refusals.resize(registry.peers().size());
  peer_opened.assign(registry.peers().size(), false);
}

ForwardDynamicsDerivativesData& BenchCase::forwardData() {
  if (!forward) forward = std::make_unique<ForwardDynamicsDerivativesData>(model);
  return *forward;
}

StepDerivativesData& BenchCase::stepData() {
  if (!step) step = std::make_unique<StepDerivativesData>(model);
  return *step;
}

BenchCase::SecondOrder::SecondOrder(const Model& model)
    : data(model), lambda(model.nv()), direction(3 * model.nv()), hessian(3 * model.nv(), 3 * model.nv()) {
  Rng rng(8);
  for (int k = 0; k < lambda.size(); ++k) lambda[k] = rng.uniform(-1, 1);
  for (int k = 0; k < direction.size(); ++k) direction[k] = rng.uniform(-1, 1);
}

BenchCase::SecondOrder& BenchCase::secondOrder() {
  if (!second_order) second_order = std::make_unique<SecondOrder>(model);
  return *second_order;
}

RungeKutta4DerivativesData& BenchCase::rk4Data() {
  if (!rk4) rk4 = std::make_unique<RungeKutta4DerivativesData>(model);
  return *rk4;
}

namespace {

// The session of the method's peer (nullptr for our methods, or with the reason when there is none).
peer::Peer* sessionOf(const BenchCase& b, const BenchMethod& method, const MethodRegistry& registry, std::string& reason) {
  if (!method.isPeer()) return nullptr;
  const int k = registry.peerIndex(method.provider);
  if (k < 0) {
    reason = "peer " + method.provider + " is not in this build";
    return nullptr;
  }
  const size_t u = static_cast<size_t>(k);
  if (!b.peer_opened[u]) {
    b.peer_opened[u] = true;
    try {
      b.peers[u] = registry.peers()[u].load(b.model);
      b.peers[u]->prepare(b.state);
    } catch (const Error& e) {
      b.peers[u].reset();
      b.peer_refusals[u] = e.what();
    }
  }
  peer::Peer* p = b.peers[u].get();
  if (!p) reason = b.peer_refusals[u];
  return p;
}

}  // namespace

peer::Peer* BenchCase::peerFor(const BenchMethod& method, const MethodRegistry& registry) const {
  std::string reason;
  peer::Peer* p = sessionOf(*this, method, registry, reason);
  if (!reason.empty()) throw Error("method " + method.name + " on " + model.name() + ": " + reason);
  return p;
}

std::string BenchCase::refusal(const BenchMethod& method, const MethodRegistry& registry) const {
  std::string reason;
  peer::Peer* p = sessionOf(*this, method, registry, reason);
  if (!reason.empty()) return reason;
  return method.refusal ? method.refusal(*this, p) : std::string();
}

std::string forwardDynamicsRefusal(const BenchCase& b, peer::Peer*) { return b.forward_refusal; }

int figureLink(const Model& model) {
  for (int i = 0; i < model.numLinks(); ++i)
    if (model.link(i).nv == 1) return i;
  for (int i = 0; i < model.numLinks(); ++i)
    if (model.link(i).nv > 0) return i;
  return -1;
}

Eigen::MatrixXd comparableBlock(const std::vector<int>& c, const Eigen::MatrixXd& full) {
  const int n = static_cast<int>(c.size()), nv = static_cast<int>(full.rows());
  Eigen::MatrixXd out(n, 3 * n);
  for (int p = 0; p < 3; ++p)
    for (int col = 0; col < n; ++col)
      for (int row = 0; row < n; ++row)
        out(row, p * n + col) = full(c[static_cast<size_t>(row)], p * nv + c[static_cast<size_t>(col)]);
  return out;
}

}  // namespace cmtm::methods
