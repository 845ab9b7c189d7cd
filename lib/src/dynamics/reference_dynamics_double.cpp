// The double instantiation of the reference dynamics, and the ZMP.
#include <algorithm>
#include <cmath>
#include <sstream>

#include "dynamics/reference_dynamics_impl.hpp"

namespace cmtm {

template struct RneaData<double>;
template void referenceForwardKinematics<double>(const Model&, const VectorXd&, const VectorXd&, const VectorXd&,
                                                 const VectorXd&, RneaData<double>&);
template void referenceInverseDynamics<double>(const Model&, const VectorXd&, const VectorXd&, const VectorXd&,
                                               const VectorXd&, RneaData<double>&);
template void referenceForwardDynamics<double>(const Model&, const VectorXd&, const VectorXd&, const VectorXd&,
                                               const VectorXd&, RneaData<double>&, VectorXd&);
template double kineticEnergy<double>(const Model&, const RneaData<double>&);
template double potentialEnergy<double>(const Model&, const RneaData<double>&);

double zmpMinVerticalForce(const Model& model) {
  return std::max(1e-6, 1e-3 * model.totalMass() * model.gravity().norm());
}

Eigen::Vector2d zmpOnPlane(const Vector6d& fw, double h, double min_fz) {
  const double Fx = fw[0], Fy = fw[1], Fz = fw[2], nx = fw[3], ny = fw[4];
  if (!fw.allFinite()) throw Error("ZMP: external wrench is not finite");
  if (!(std::abs(Fz) >= min_fz)) {
    std::ostringstream msg;
    msg << "ZMP undefined: vertical force |Fz| = " << std::abs(Fz) << " N is below the threshold " << min_fz << " N";
    throw Error(msg.str());
  }
  return Eigen::Vector2d((h * Fx - ny) / Fz, (nx + h * Fy) / Fz);
}

}  // namespace cmtm
