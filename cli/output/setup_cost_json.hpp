// One generated function's generation and compile cost (peer.hpp's PeerSetupCost) as JSON, the same fields wherever
// a command records it (codegen --compile, optimize --codegen).
#pragma once

#include <nlohmann/json.hpp>

#include "peer.hpp"

namespace cmtm::cli {

inline nlohmann::json setupCostJson(const peer::PeerSetupCost& c) {
  return {{"function", c.function}, {"generate_s", c.generate_s}, {"compile_s", c.compile_s},
          {"cached", c.cached},     {"code_bytes", c.code_bytes}, {"refusal", c.refusal}};
}

}  // namespace cmtm::cli
