// MuJoCo's methods in the registry: mj_inverse, mjd_inverseFD (its derivatives of inverse dynamics are finite
// differences) with three step choices, the route a MuJoCo user has to the gradient of 1/2 |tau|^2, and
// mjd_transitionFD, its finite differences of one simulation step (Fig. 7).
#include "bench_case.hpp"
#include "cmtm/core/error.hpp"
#include "mujoco_peer.hpp"
#include "peer_methods.hpp"

namespace cmtm::peer {
namespace {

using methods::BenchCase;
using methods::BenchMethod;

// mjd_inverseFD's steps: 1e-6, the value of MuJoCo's own tests and examples (the C API has no default), and the
// forward-difference optimum sqrt(machine epsilon) for quantities of order one.
constexpr double kStep = 1e-6, kTunedStep = 1.5e-8;

MujocoPeer& mujoco(Peer* p) { return *static_cast<MujocoPeer*>(p); }

double timedRnea(BenchCase&, Peer* p) { return mujoco(p).timedInverse(); }
template <int Centred, int Tuned>
double timedFd(BenchCase&, Peer* p) {
  const double eps = Tuned ? kTunedStep : kStep;
  return Centred ? mujoco(p).timedInverseFD(eps) + mujoco(p).timedInverseFD(-eps) : mujoco(p).timedInverseFD(eps);
}
double timedRoute(BenchCase&, Peer* p) { return mujoco(p).timedAllTorqueCostGradient(kStep); }

Eigen::MatrixXd rneaValue(BenchCase& b, Peer* p, int) { return p->rnea(b.state); }
Eigen::MatrixXd ourRnea(BenchCase& b, Peer*, int) { return inverseDynamics(b.model, b.state, b.rnea); }
// The block of coordinates whose conventions agree, against the same block of CMTM's full torque Jacobian.
template <int Centred, int Tuned>
Eigen::MatrixXd fdValue(BenchCase& b, Peer* p, int) {
  const int c = static_cast<int>(p->comparableCoordinates().size());
  Eigen::MatrixXd block(c, 3 * c);
  mujoco(p).inverseDerivativesFD(b.state, Tuned ? kTunedStep : kStep, Centred != 0, block);
  return block;
}
Eigen::MatrixXd ourBlock(BenchCase& b, Peer* p, int) {
  computeCmtmDerivatives(b.model, b.state, b.cmtm);
  torqueJacobian(b.model, b.cmtm, b.full);
  return methods::comparableBlock(p->comparableCoordinates(), b.full);
}
Eigen::MatrixXd routeValue(BenchCase& b, Peer* p, int) {
  mujoco(p).allTorqueCostGradient(b.state, kStep, b.grad);
  return b.grad;
}
std::string routeRefusal(const BenchCase& b, Peer* p) {
  return static_cast<int>(p->comparableCoordinates().size()) == b.model.nv()
             ? std::string()
             : "a rotation-vector joint (MuJoCo has no derivative in its coordinates)";
}

// Whether MuJoCo's derivatives describe every coordinate of the model: no rotation-vector spherical or free joint
// (a tangent free joint's world-frame tangent is mapped by the adapter).
bool sharesMujocoCoordinates(const Model& model) {
  for (const Link& L : model.links())
    if ((L.type == JointType::Free || L.type == JointType::Spherical) && L.param != Parameterization::Tangent) return false;
  return true;
}

// eval's and validate's route: torque and torque-row quantities of models whose coordinates MuJoCo shares. What the
// request is, is checked first, so that a bad quantity gives the same error in every build.
template <int Centred, int Tuned>
JacobianResult quantityJacobian(const Model& model, const State& state, const Quantity& q, double) {
  if (q.kind != QuantityKind::Torque && q.kind != QuantityKind::TorqueRow) return torqueQuantity(model, q, {}, {}, "mujoco-fd");
  if (!sharesMujocoCoordinates(model))
    throw Error("method mujoco-fd: model '" + model.name() +
                "' has a rotation-vector spherical or free joint, whose coordinates MuJoCo has no derivative in (use "
                ":tangent joints, or the robots table, which compares the other coordinates' block)");
  return mujocoJacobian(model, state, q, Tuned ? kTunedStep : kStep, Centred != 0);
}
std::string modelRefusal(const Model& model) {
  if (!sharesMujocoCoordinates(model)) return "a rotation-vector spherical or free joint";
  try {  // MuJoCo also refuses inertias that break the triangle inequality (some random generators make them)
    MujocoPeer check(model);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

// MuJoCo's derivatives are compared on the coordinates it describes: none on a model of rotation-vector joints only.
std::string fdRefusal(const BenchCase&, Peer* p) {
  return p->comparableCoordinates().empty() ? "no coordinate in MuJoCo's conventions (rotation-vector joints only)"
                                            : std::string();
}

// Fig. 7: mjd_transitionFD of one mj_step (integrator Euler, h = 2 ms) at the bench state under tau = RNEA(state).
// Each timed call sets MuJoCo's state and the motors' controls from ours first (O(N), as our method starts from
// (q, dq, tau)), keeping the state's accelerations for the inverse-dynamics methods timed in the same run.
template <int Centred>
double timedTransition(BenchCase& b, Peer* p) {
  mujoco(p).prepareTransition(b.state, b.tau, BenchCase::kSimulationStep);
  return mujoco(p).timedTransitionFD(kStep, Centred != 0);
}
template <int Centred>
Eigen::MatrixXd transitionValue(BenchCase& b, Peer* p, int) {
  const int nv = b.model.nv();
  Eigen::MatrixXd A(2 * nv, 2 * nv), B(2 * nv, nv), AB(2 * nv, 3 * nv);
  mujoco(p).transitionFD(b.state.q, b.state.dq, b.tau, BenchCase::kSimulationStep, kStep, Centred != 0, A, B);
  mujoco(p).prepare(b.state);
  AB << A, B;
  return AB;
}
std::string transitionRefusal(const BenchCase& b, Peer* p) {
  if (!b.forward_refusal.empty()) return methods::forwardDynamicsRefusal(b, p);
  for (const Link& L : b.model.links())
    if ((L.type == JointType::Free || L.type == JointType::Spherical) && L.param != Parameterization::Tangent)
      return "joint '" + L.joint_name + "' is in rotation-vector coordinates, in which MuJoCo has no step";
  return "";
}
template <int Centred>
BenchMethod transitionMethod(const char* name, const char* summary, methods::MethodStyle style) {
  BenchMethod m(name, methods::Computes::StepJacobians, "mujoco", summary, style);
  m.tolerance = methods::Tolerance::FiniteDifference;
  m.timed = {nullptr, nullptr, nullptr, nullptr, timedTransition<Centred>};
  m.order = {0, 0, 0, 0, 3};
  m.value = transitionValue<Centred>;
  m.compared = methods::Compared::FigureReference;
  m.refusal = transitionRefusal;
  return m;
}

template <int Centred, int Tuned>
BenchMethod fdMethod(const char* name, const char* summary, methods::MethodStyle style) {
  BenchMethod m(name, methods::Computes::TorqueJacobian, "mujoco", summary, style);
  m.tolerance = methods::Tolerance::FiniteDifference;
  m.timed = {timedFd<Centred, Tuned>, nullptr, nullptr};
  m.order = {2, 0, 0};
  m.value = fdValue<Centred, Tuned>;
  m.compared = methods::Compared::OwnReference;
  m.reference = ourBlock;
  m.refusal = fdRefusal;
  m.jacobian = quantityJacobian<Centred, Tuned>;
  m.handles_quantity = isTorqueQuantity;
  return m;
}

}  // namespace

void addMujocoMethods(methods::MethodRegistry& r) {
  r.addPeer(mujocoPeerInfo());
  BenchMethod m("mujoco-rnea", methods::Computes::Rnea, "mujoco",
                  "MuJoCo's mj_inverse, against our RNEA",
                  {"MuJoCo mj_inverse", "tab:brown", "o"});
  m.timed = {timedRnea, nullptr, nullptr};
  m.order = {1, 0, 0};
  m.value = rneaValue;
  m.compared = methods::Compared::OwnReference;
  m.reference = ourRnea;
  r.add(m);

  m = fdMethod<0, 0>("mujoco-fd", "MuJoCo's mjd_inverseFD, forward differences of step 1e-6 (MuJoCo's tests)",
                     {"MuJoCo mjd_inverseFD, all rows (forward, 1e-6)", "tab:brown", "X"});
  m.jacobian_refusal = modelRefusal;
  m.validation_pair = "cmtm-mujoco-fd";
  r.add(m);
  r.add(fdMethod<1, 0>("mujoco-fd-centred", "mjd_inverseFD centred: the mean of its steps +1e-6 and -1e-6 (twice the cost)",
                       {"MuJoCo mjd_inverseFD, all rows (centred, 1e-6)", "sienna", "X"}));
  r.add(fdMethod<0, 1>("mujoco-fd-tuned", "mjd_inverseFD forward with step 1.5e-8 (sqrt of machine epsilon)",
                       {"MuJoCo mjd_inverseFD, all rows (forward, 1.5e-8)", "peru", "X"}));

  m = BenchMethod("mujoco-fd-route", methods::Computes::AllTorqueCostGradient, "mujoco",
                  "MuJoCo's route to the gradient of 1/2 |tau|^2: mj_inverse, mjd_inverseFD, its transpose times tau",
                  {"MuJoCo mjd_inverseFD + transpose", "tab:brown", "X"});
  m.tolerance = methods::Tolerance::FiniteDifference;
  m.timed = {nullptr, nullptr, timedRoute};
  m.order = {0, 0, 2};
  m.value = routeValue;
  m.compared = methods::Compared::FigureReference;
  m.refusal = routeRefusal;
  r.add(m);

  r.add(transitionMethod<0>("mujoco-transition-fd",
                            "MuJoCo's mjd_transitionFD of one mj_step (Euler, h = 2 ms), forward differences of step 1e-6",
                            {"MuJoCo mjd_transitionFD (forward, 1e-6)", "tab:brown", "X"}));
  r.add(transitionMethod<1>("mujoco-transition-fd-centred", "mjd_transitionFD centred (flg_centered, step 1e-6)",
                            {"MuJoCo mjd_transitionFD (centred, 1e-6)", "sienna", "X"}));
}

}  // namespace cmtm::peer
