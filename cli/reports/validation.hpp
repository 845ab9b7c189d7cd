// Validation of every Jacobian and gradient of a model against its references, shared by validate, report, check.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cmtm/multibody/model.hpp"

namespace cmtm::cli {

struct ValidationOptions {
  int states = 3;
  std::uint64_t seed = 1;
  std::vector<std::string> quantities;  // families or single quantities; empty = all
  bool gradients = true;                // also DGC vs Jacobian route / autodiff / FD for every cost family
  double tol_autodiff = 1e-9, tol_fd = 1e-5, tol_route = 1e-12;
};

struct ValidationResult {
  bool passed = false;
  std::string text;  // the table, as printed
  std::string csv;
  nlohmann::json json;
};

// Throws "model 'NAME' has no moving joint: ..." for a model with nv = 0 (every Jacobian would have 0 columns).
void requireMovingJoint(const Model& model);
ValidationResult runValidation(const Model& model, const ValidationOptions& options);

}  // namespace cmtm::cli
