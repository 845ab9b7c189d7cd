#include "agreement.hpp"

#include <algorithm>

#include "cmtm/core/error.hpp"

namespace cmtm::methods {

double maxAbsDifference(const Eigen::MatrixXd& a, const Eigen::MatrixXd& reference, const std::string& what) {
  if (a.rows() != reference.rows() || a.cols() != reference.cols())
    throw Error(what + ": results of different shapes (" + std::to_string(a.rows()) + " x " + std::to_string(a.cols()) +
                " and " + std::to_string(reference.rows()) + " x " + std::to_string(reference.cols()) + ")");
  if (a.size() == 0) return 0.0;  // Eigen's maxCoeff of an empty matrix is undefined
  return (a - reference).cwiseAbs().maxCoeff();
}

double maxRelativeDifference(const Eigen::MatrixXd& a, const Eigen::MatrixXd& reference, const std::string& what) {
  const double abs = maxAbsDifference(a, reference, what);
  return reference.size() == 0 ? abs : abs / std::max(1.0, reference.cwiseAbs().maxCoeff());
}

}  // namespace cmtm::methods
