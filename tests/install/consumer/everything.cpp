// The README's library example, built against the installed package with cmtm::cmtm: a model by name, the torque
// Jacobian, a DGC gradient and a Hessian-vector product, the last two checked against autodiff.
#include <algorithm>
#include <cstdio>

#include <cmtm/cmtm.hpp>

int main() {
  cmtm::Model model = cmtm::loadModel("humanoid:tangent");
  cmtm::State x = cmtm::randomState(model, /*seed=*/7);
  cmtm::CmtmData data(model);
  cmtm::computeCmtmDerivatives(model, x, data);
  Eigen::MatrixXd J(model.nv(), 3 * model.nv());
  cmtm::torqueJacobian(model, data, J);
  cmtm::DgcData dgc(model);
  const cmtm::Cost cost = cmtm::parseCost(model, "torque");
  const double h = cmtm::dgcGradient(model, x, cost, data, dgc);
  // d(1/2 |tau|^2) = J^T tau, and autodiff of the reference dynamics.
  Eigen::VectorXd reference;
  cmtm::autodiffGradient(model, x, cost, reference);
  const double scale = std::max(1.0, reference.cwiseAbs().maxCoeff());
  const double vs_autodiff = (dgc.gradient - reference).cwiseAbs().maxCoeff() / scale;
  const double vs_jacobian = (dgc.gradient - J.transpose() * data.tau).cwiseAbs().maxCoeff() / scale;
  // Second order: H v by forward mode over the reverse pass, against forward-over-forward autodiff.
  cmtm::HessianData second(model);
  const Eigen::VectorXd v = Eigen::VectorXd::Ones(3 * model.nv());
  cmtm::costHessianVector(model, x, cost, v, second);
  const Eigen::VectorXd Hv = cmtm::autodiffCostHessian(model, x, cost) * v;
  const double vs_hessian = (second.hessian_vector - Hv).cwiseAbs().maxCoeff() / std::max(1.0, Hv.cwiseAbs().maxCoeff());
  std::printf("everything: h = %.6g, relative |dgc - autodiff| = %.3g, |dgc - J^T tau| = %.3g, |Hv - autodiff| = %.3g\n",
              h, vs_autodiff, vs_jacobian, vs_hessian);
  return vs_autodiff < 1e-9 && vs_jacobian < 1e-12 && vs_hessian < 1e-9 ? 0 : 1;
}
