// How two results of the same quantity are compared in every agreement report (validate, scale, check): the largest
// absolute difference, and the largest relative to max(1, the largest entry of the reference). Empty results (a
// model without moving joints has Jacobians of 0 columns) compare as 0; results of different shapes are an error.
#pragma once

#include <Eigen/Core>
#include <string>

namespace cmtm::methods {

// max |a - b| (0 when both are empty); cmtm::Error naming `what` when the shapes differ.
double maxAbsDifference(const Eigen::MatrixXd& a, const Eigen::MatrixXd& reference, const std::string& what);
// max |a - b| / max(1, max |reference|).
double maxRelativeDifference(const Eigen::MatrixXd& a, const Eigen::MatrixXd& reference, const std::string& what);

}  // namespace cmtm::methods
