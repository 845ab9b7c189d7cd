// The fields every per-state output shares (eval, grad): model, nq, nv, the joint table and the state.
#pragma once

#include <nlohmann/json.hpp>

#include "cmtm/io/json_model.hpp"
#include "cmtm/multibody/state.hpp"
#include "cmtm/io/state_json.hpp"

namespace cmtm::cli {

inline nlohmann::json modelStateJson(const Model& model, const State& state) {
  return nlohmann::json{{"model", model.name()},
                        {"nq", model.nq()},
                        {"nv", model.nv()},
                        {"joints", jointTableJson(model)},
                        {"state", stateToJson(state)}};
}

}  // namespace cmtm::cli
