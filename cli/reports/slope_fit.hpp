// Statistics of the scaling study: medians of repetitions and log-log least-squares slopes of time against N.
#pragma once

#include <vector>

namespace cmtm::cli {

double median(std::vector<double> v);

struct LogLogFit {
  double slope = 0, r2 = 0;
};
// Least squares of log y against log x (at least two points, x not all equal).
LogLogFit fitLogLog(const std::vector<double>& x, const std::vector<double>& y);

}  // namespace cmtm::cli
