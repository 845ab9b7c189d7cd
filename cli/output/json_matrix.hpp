// Eigen to JSON: vectors as arrays, matrices as row-major nested arrays.
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>

namespace cmtm::cli {

template <class V>
nlohmann::json vectorJson(const V& v) {
  nlohmann::json a = nlohmann::json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(v[i]);
  return a;
}

template <class M>
nlohmann::json matrixJson(const M& m) {
  nlohmann::json rows = nlohmann::json::array();
  for (Eigen::Index r = 0; r < m.rows(); ++r) rows.push_back(vectorJson(m.row(r)));
  return rows;
}

}  // namespace cmtm::cli
