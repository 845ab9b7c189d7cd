// The generated CMTM code's methods in the registry (cmtm-gen-*): our passes specialized to the model, compiled per
// model (generated_cmtm.hpp), next to the generic ones and to CasADi's generated code.
#include "bench_case.hpp"
#include "cmtm/core/error.hpp"
#include "cmtm/derivatives/quantity.hpp"
#include "generated_cmtm.hpp"
#include "peer_methods.hpp"

namespace cmtm::peer {
namespace {

using methods::BenchCase;
using F = CodegenFunction;

GeneratedCmtm& generated(Peer* p) { return *static_cast<GeneratedCmtm*>(p); }

template <F f>
double timed(BenchCase&, Peer* p) {
  return generated(p).timed(f);
}
template <F f>
std::string refusal(const BenchCase&, Peer* p) {
  return generated(p).refusal(f);
}
std::string gradientRefusal(const BenchCase& b, Peer* p) {
  const std::string one = refusal<F::GradientOne>(b, p);
  return one.empty() ? refusal<F::GradientAll>(b, p) : one;
}

Eigen::MatrixXd rneaValue(BenchCase& b, Peer* p, int) { return generated(p).value(F::Rnea, b.state); }
Eigen::MatrixXd rowValue(BenchCase& b, Peer* p, int) { return generated(p).value(F::Row, b.state); }
// The full Jacobian is compared on the figure's row.
Eigen::MatrixXd fullValue(BenchCase& b, Peer* p, int) {
  const Link& L = b.model.link(b.first);
  return generated(p).value(F::Full, b.state).middleRows(L.v_index, L.nv);
}
Eigen::MatrixXd gradientValue(BenchCase& b, Peer* p, int figure) {
  return generated(p).value(figure == 4 ? F::GradientOne : F::GradientAll, b.state);
}

// eval: the torques and the full Jacobian generated for the model and compiled once at -O1 (a one-off evaluation
// pays the compiler, not the optimizer; the expressions are those the timed -O3 code runs), torque and torque-row
// quantities; past nv 40, the size cap or the budget, the refusal is the error.
JacobianResult quantityJacobian(const Model& model, const State& state, const Quantity& q, double) {
  if (q.kind != QuantityKind::Torque && q.kind != QuantityKind::TorqueRow)
    return torqueQuantity(model, q, {}, {}, "cmtm-gen");
  CompileSettings settings = compileSettings();
  settings.flags = "-O1";
  GeneratedCmtm gen(model, methods::figureLink(model), settings, {F::Rnea, F::Full});
  if (!gen.refusal(F::Full).empty()) throw Error("cmtm-gen: no compiled full Jacobian: " + gen.refusal(F::Full));
  const VectorXd tau = gen.value(F::Rnea, state).col(0);
  return torqueQuantity(model, q, tau, gen.value(F::Full, state), "cmtm-gen");
}

}  // namespace

PeerInfo generatedCmtmInfo() {
  return {"cmtm-gen", GeneratedCmtm::generatorVersion(), [](const Model& model) -> std::unique_ptr<Peer> {
            return std::make_unique<GeneratedCmtm>(model, methods::figureLink(model));
          }};
}

void addGeneratedCmtmMethods(methods::MethodRegistry& r) {
  using methods::BenchMethod;
  using methods::Compared;
  using methods::Computes;
  using methods::Tolerance;
  r.addPeer(generatedCmtmInfo());

  BenchMethod m("cmtm-gen-rnea", Computes::Rnea, "cmtm-gen", "our light pass generated for the model, compiled C",
                {"CMTM generated rnea", "tab:cyan", "o"});
  m.tolerance = Tolerance::Unchecked;
  m.timed = {timed<F::Rnea>, nullptr, nullptr};
  m.order = {1, 0, 0};
  m.value = rneaValue;
  m.refusal = refusal<F::Rnea>;
  r.add(m);

  m = BenchMethod("cmtm-gen-full", Computes::TorqueJacobian, "cmtm-gen",
                  "the full torque Jacobian as nv DGC adjoints generated for the model, compiled C (nv <= 40; eval: compiled "
                  "at -O1; torque and torque-row)",
                  {"CMTM generated full Jacobian", "tab:cyan", "P"});
  m.tolerance = Tolerance::Rounding;
  m.timed = {timed<F::Full>, nullptr, nullptr};
  m.order = {2, 0, 0};
  m.value = fullValue;
  m.compared = Compared::FigureReference;
  m.refusal = refusal<F::Full>;
  m.jacobian = quantityJacobian;
  m.handles_quantity = isTorqueQuantity;
  m.aliases = {"cmtm-gen"};
  r.add(m);

  m = BenchMethod("cmtm-gen-row", Computes::TorqueRow, "cmtm-gen",
                  "the figure joint's torque row by DGC's adjoint generated for the model, compiled C",
                  {"CMTM generated row (adjoint)", "darkcyan", "*"});
  m.tolerance = Tolerance::Rounding;
  m.timed = {timed<F::Row>, nullptr, nullptr};
  m.order = {1, 0, 0};
  m.value = rowValue;
  m.compared = Compared::FigureReference;
  m.refusal = refusal<F::Row>;
  r.add(m);

  m = BenchMethod("cmtm-gen-grad", Computes::CostGradient, "cmtm-gen",
                  "the figure cost's gradient by DGC generated for the model, compiled C",
                  {"CMTM generated DGC gradient", "darkcyan", "*"});
  m.tolerance = Tolerance::Rounding;
  m.timed = {nullptr, timed<F::GradientOne>, timed<F::GradientAll>};
  m.order = {0, 1, 1};
  m.value = gradientValue;
  m.compared = Compared::FigureReference;
  m.refusal = gradientRefusal;
  r.add(m);
}

}  // namespace cmtm::peer
