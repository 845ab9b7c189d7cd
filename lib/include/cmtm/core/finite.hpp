// Results that overflowed double precision (huge but finite inputs: velocities of 1e200, masses near 1e308, cost
// weights of 1e308) are an input error naming the quantity, not NaN or inf returned as an answer: the CLI (exit 2,
// nothing written) and the Python module (ValueError) both check every result they hand out here.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <string>

#include "cmtm/core/error.hpp"

namespace cmtm {

inline std::string nonFiniteText(double v) { return std::isnan(v) ? "NaN" : v > 0 ? "inf" : "-inf"; }

// Throws cmtm::Error "WHAT is not finite (ENTRY at row r, column c): ..." when any entry of m is inf or NaN.
inline void requireFinite(const Eigen::Ref<const Eigen::MatrixXd>& m, const std::string& what) {
  for (Eigen::Index c = 0; c < m.cols(); ++c)
    for (Eigen::Index r = 0; r < m.rows(); ++r)
      if (!std::isfinite(m(r, c)))
        throw Error(what + " is not finite (" + nonFiniteText(m(r, c)) + " at row " + std::to_string(r) +
                    ", column " + std::to_string(c) + "): the model or state is too large for double precision");
}

inline void requireFinite(double v, const std::string& what) {
  if (!std::isfinite(v))
    throw Error(what + " is not finite (" + nonFiniteText(v) +
                "): the model, state or cost weights are too large for double precision");
}

// A cost's value and gradient, as grad and the Python module hand them out.
inline void requireFiniteCostGradient(double value, const Eigen::Ref<const Eigen::MatrixXd>& gradient, const std::string& cost) {
  requireFinite(value, "cost '" + cost + "' value");
  requireFinite(gradient, "gradient of cost '" + cost + "'");
}

}  // namespace cmtm
