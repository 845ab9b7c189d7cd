// The benchmark arm: serial:N with a fixed seed, a random state and a CMTM workspace (shared by the suites).
#pragma once

#include "cmtm/derivatives/cmtm_derivatives.hpp"
#include "cmtm/multibody/generators.hpp"

namespace cmtm::bench {

struct SerialArm {
  explicit SerialArm(int n) : model(makeSerialArm(n, 1)), x(randomState(model, 7)), ws(model) {}
  Model model;
  State x;
  CmtmData ws;
};

}  // namespace cmtm::bench
