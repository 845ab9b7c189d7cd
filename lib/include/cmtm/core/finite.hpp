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

// Whether every entry of m is finite. A sum is finite only if every term is (an inf or NaN term makes it inf or NaN),
// and a vectorized reduction costs far fewer instructions than a std::isfinite test per entry; allFinite settles the
// rare non-finite sum of finite terms (an overflow). Contiguous storage is summed as one vector, so that Eigen
// vectorizes the whole reduction rather than column by column. Callgrind, the Python module's torque_jacobian() on
// Talos (50 x 150): the check took 53.7k instructions per call as a std::isfinite loop (65 % on top of the 82k of
// computing the Jacobian), 22.7k as a column-wise sum and 13.2k as one vector's sum.
inline bool allEntriesFinite(const Eigen::Ref<const Eigen::MatrixXd>& m) {
  const double sum = m.outerStride() == m.rows() ? Eigen::Map<const Eigen::VectorXd>(m.data(), m.size()).sum() : m.sum();
  return std::isfinite(sum) || m.allFinite();
}

// Throws cmtm::Error "WHAT is not finite (ENTRY at row r, column c): ..." when any entry of m is inf or NaN.
inline void requireFinite(const Eigen::Ref<const Eigen::MatrixXd>& m, const std::string& what) {
  if (allEntriesFinite(m)) return;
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
