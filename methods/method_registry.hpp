// The method registry: every method the tool times or compares is one entry of one table — its name, what it
// computes, which library provides it, how the plots draw it, how closely it must agree with its reference, and the
// callables that time and evaluate it. The commands (scale, robots, validate, eval, grad, report, check, methods)
// and the plots (through the methods.json a run writes) all read this table; adding a method is one entry in its
// provider's file (cmtm_methods.cpp, reference_methods.cpp, peer/<peer>_methods.cpp) and nothing else.
//
// A peer that is not in this build has no entries at run time; the registry records it once as unavailable, and
// unknown-method errors say so.
#pragma once

#include <array>
#include <string>
#include <utility>
#include <vector>

#include "cmtm/derivatives/quantity.hpp"
#include "cmtm/gradient/cost.hpp"
#include "peer.hpp"

namespace cmtm::methods {

struct BenchCase;

// What a method's timed evaluation computes (the unit of the scaling figures and the robots table).
enum class Computes {
  Rnea,                   // the joint torques, one inverse-dynamics call (the time unit of every ratio)
  TorqueRow,              // the Jacobian of the first 1-DOF joint's torque w.r.t. (q, dq, ddq) (Fig. 3)
  TorqueJacobian,         // all torques' Jacobian (nv x 3nv), compared on the first joint's row or a peer's block
  CostGradient,           // the gradient of the figure's cost: 1/2 tau_1^2 (Fig. 4) or 1/2 |tau|^2 (Fig. 5)
  AllTorqueCostGradient,  // the gradient of 1/2 |tau|^2 only (Fig. 5)
  AnyQuantity,            // no timed unit: the Jacobian of any quantity (eval, validate) or gradient of any cost (grad)
  ForwardDynamics,        // ddq = FD(q, dq, tau), one forward-dynamics call (Fig. 6)
  ForwardDynamicsRow,     // the Jacobian of the first 1-DOF joint's ddq w.r.t. (q, dq, tau) (Fig. 6)
  ForwardDynamicsJacobian,  // all accelerations' Jacobian (nv x 3nv), compared on the first joint's row (Fig. 6)
  AccelerationCostGradient, // the gradient of 1/2 |ddq|^2 w.r.t. (q, dq, tau) (Fig. 6)
  StepJacobians,          // one simulation step's A = d(q', v')/d(q, v) and B = d(q', v')/dtau, [A | B] (Fig. 7)
  TorqueHessianVector,    // H v for the Hessian of lambda^T tau w.r.t. (q, dq, ddq) along a fixed v (Fig. 8)
  TorqueHessian,          // the contracted Hessian of lambda^T tau (3nv x 3nv), in the fixed chart (Fig. 8)
};
const char* toString(Computes c);

// Tolerance classes: the largest relative error (max |a - b| / max(1, |b|)) a method may have against its reference.
enum class Tolerance {
  Rounding,          // 1e-12: two analytic methods of the same algebra (CMTM and the Suleiman baseline)
  Analytic,          // 1e-9: analytic derivatives and exact references (rounding only)
  FiniteDifference,  // 1e-5: central differences of step 1e-6, or forward differences of a peer
  Unchecked,         // reported, not checked (the time unit, an approximation kept for its cost)
};
double toleranceValue(Tolerance t);  // -1 for Unchecked
const char* toString(Tolerance t);

// How the plots draw a method: a legend label, a matplotlib colour and marker.
struct MethodStyle {
  const char* label = "";
  const char* color = "black";
  const char* marker = "o";
};

// The timed unit: leaves its result in the bench case's buffers (or the peer's) and returns one entry of it so that
// the work cannot be optimized away. `peer` is the session of the method's peer, nullptr for our own methods.
using TimedFn = double (*)(BenchCase& b, peer::Peer* peer);
// The result compared across methods after one evaluation: a torque row, a gradient, the torques, or a peer's block.
using ValueFn = Eigen::MatrixXd (*)(BenchCase& b, peer::Peer* peer, int figure);
// Why the method cannot run on this bench case ("" when it can).
using RefusalFn = std::string (*)(const BenchCase& b, peer::Peer* peer);
// The Jacobian of a quantity at a state (eval, validate); the step is used by finite differences only.
using JacobianFn = JacobianResult (*)(const Model& model, const State& state, const Quantity& q, double fd_step);
// Why the method cannot give Jacobians on this model ("" when it can); validate leaves such a method out.
using ModelRefusalFn = std::string (*)(const Model& model);
// The gradient of a cost at a state, 3 nv (grad, validate); returns the cost.
using GradientFn = double (*)(const Model& model, const State& state, const Cost& cost, VectorXd& gradient,
                              double fd_step);
// The gradient of an acceleration cost h = 1/2 sum_k w_k ddq_k^2, ddq = FD(q, dq, tau) (gradient/cost.hpp's
// parseAccelerationCost), w.r.t. (q, dq, tau), 3 nv (grad, validate); returns h.
// The Hessian of a cost at a state, 3 nv x 3 nv (grad --hessian), in gradient/hessian.hpp's chart; returns the cost.
// The step is that of second differences (fd only).
using HessianFn = double (*)(const Model& model, const State& state, const Cost& cost, Eigen::MatrixXd& hessian,
                             double fd_step);
using AccelerationGradientFn = double (*)(const Model& model, const VectorXd& q, const VectorXd& dq, const VectorXd& tau,
                                          const VectorXd& weights, VectorXd& gradient, double fd_step);

// What each timed method is checked against, outside timing.
enum class Compared {
  No,               // the time unit, or a method measured for its time only
  FigureReference,  // the figure's reference method (kFigureReference) on the same value
  OwnReference,     // the entry's `reference` callable (a peer's block of our full Jacobian, our RNEA)
};

// The figures of the scaling study: 3, 4 and 5 of the paper and three of ours: 6, the derivatives of forward
// dynamics at tau = RNEA(state) (docs/theory.md §13), 7, the Jacobians of one semi-implicit Euler step of h = 2 ms
// under the same torques (§14), and 8, second order: the contracted Hessian of lambda^T tau and its products (§15);
// index figure - kFirstFigure.
constexpr int kFirstFigure = 3, kFigures = 6;
// Fig. 3's methods are checked against cmtm-row, Figs. 4-5's against dgc, Fig. 6's against cmtm-fd-row, Fig. 7's
// against cmtm-step, Fig. 8's against cmtm-torque-hessian.
const char* figureReference(int figure);

struct BenchMethod {
  BenchMethod() = default;
  BenchMethod(std::string name_, Computes computes_, std::string provider_, std::string summary_, MethodStyle style_ = {})
      : name(std::move(name_)), computes(computes_), provider(std::move(provider_)), summary(std::move(summary_)),
        style(style_) {}

  std::string name;      // as on the command line, in scale.csv and the plots
  Computes computes = Computes::AnyQuantity;
  std::string provider;  // "cmtm" (this library's method), "reference" (fd, autodiff, Suleiman), or a peer's name
  std::string summary;   // one line for --help and `cmtm-bench methods`
  MethodStyle style;
  Tolerance tolerance = Tolerance::Analytic;
  // check's regression gate: the method's time ratio to the in-run RNEA may grow this much over the baseline. Our
  // methods whose speed-ups docs/derivations.md records are gated at 1.5 (losing one fails); the rest at 2.
  double ratio_band = 2.0;
  // Per figure: the timed unit (nullptr: not part of that figure) and the complexity order the paper expects.
  std::array<TimedFn, kFigures> timed{};
  std::array<int, kFigures> order{};
  ValueFn value = nullptr;
  Compared compared = Compared::No;
  ValueFn reference = nullptr;  // with Compared::OwnReference
  RefusalFn refusal = nullptr;  // nullptr: runs on every case its provider accepts
  // eval / validate: the Jacobian of a quantity (nullptr: not offered); the validation pair and when it sits out.
  JacobianFn jacobian = nullptr;
  ModelRefusalFn jacobian_refusal = nullptr;
  std::string validation_pair;  // e.g. "cmtm-pinocchio": the row of validate's table comparing CMTM with it
  // The quantities its Jacobians cover (nullptr: every quantity), e.g. isTorqueQuantity (derivatives/quantity.hpp).
  bool (*handles_quantity)(QuantityKind) = nullptr;
  bool handles(QuantityKind kind) const { return !handles_quantity || handles_quantity(kind); }
  // grad / validate: the gradient of any cost (nullptr: not offered).
  GradientFn gradient = nullptr;
  AccelerationGradientFn acceleration_gradient = nullptr;  // the same for a cost of forward dynamics
  HessianFn hessian = nullptr;  // grad --hessian: the cost's Hessian (nullptr: not offered)
  // The largest nv grad --hessian runs it on: (3 nv)^2 numbers of output, and 3 nv O(N) products (ours) or O(N^3)
  // sweeps (the references); past it a run is minutes to hours, indistinguishable from a hang.
  int max_hessian_nv = 0;
  std::vector<std::string> aliases;  // other names the commands accept (eval's "pinocchio", grad's "jacobian")
  // The largest nv eval, grad and validate run it on (0: no bound). The references cost O(nv^2) per Jacobian or
  // gradient (15 s at nv = 2000 here): serial:100000 by autodiff was half a day, indistinguishable from a hang.
  int max_nv = 0;
  // Throws cmtm::Error naming the method, the model's nv and the bound when the model is larger than max_nv.
  void requireWithinSize(const Model& model) const;

  bool inFigure(int figure) const;
  bool isPeer() const { return provider != "cmtm" && provider != "reference"; }
};

class MethodRegistry {
 public:
  void add(BenchMethod method);
  void addPeer(peer::PeerInfo info);
  // A peer this build was made without, and how to get it: its methods are absent, and errors say so.
  void addUnavailablePeer(const std::string& name, const std::string& how);

  const std::vector<BenchMethod>& methods() const { return methods_; }
  const std::vector<peer::PeerInfo>& peers() const { return peers_; }
  // "pinocchio: not in this build (...)", one per missing peer.
  const std::vector<std::string>& unavailable() const { return unavailable_; }
  // The index of a peer in peers(), -1 when it is not in this build.
  int peerIndex(const std::string& name) const;
  bool hasPeer(const std::string& name) const { return peerIndex(name) >= 0; }

  // The entry of this name or alias, or nullptr.
  const BenchMethod* find(const std::string& name) const;
  // The entry of this name or alias among those `usable` accepts; cmtm::Error listing the valid names (and the
  // missing peers) otherwise. `what` names the option in the message ("--method").
  const BenchMethod& get(const std::string& name, bool (*usable)(const BenchMethod&), const std::string& what) const;
  // The names `usable` accepts, in table order, comma-separated.
  std::string names(bool (*usable)(const BenchMethod&)) const;
  // The methods of one figure, in display order.
  std::vector<const BenchMethod*> figureMethods(int figure) const;

 private:
  std::vector<BenchMethod> methods_;
  std::vector<peer::PeerInfo> peers_;
  std::vector<std::string> unavailable_;
};

// Selection predicates for get() and names().
bool isTimed(const BenchMethod& m);
bool givesJacobians(const BenchMethod& m);
bool givesGradients(const BenchMethod& m);
bool givesHessians(const BenchMethod& m);

// The providers' entries, in display order (the registration point calls them; see peer/registration.hpp).
void addCmtmMethods(MethodRegistry& registry);
void addReferenceMethods(MethodRegistry& registry);

}  // namespace cmtm::methods
