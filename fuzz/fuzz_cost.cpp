// libFuzzer harness: the cost-specification parser on a humanoid with frames, then DGC on the parsed cost.
#include "cmtm/gradient/dgc.hpp"
#include "cmtm/io/model_source.hpp"
#include "cmtm/multibody/state.hpp"
#include "harness.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const cmtm::Model model = cmtm::loadModel("humanoid");
  static const cmtm::State state = cmtm::randomState(model, 1);
  static cmtm::CmtmData cmtm_data(model);
  static cmtm::DgcData dgc_data(model);
  const std::string text = cmtm::fuzz::text(data, size);
  return cmtm::fuzz::guarded([&] {
    const cmtm::Cost cost = cmtm::parseCost(model, text);
    cmtm::dgcGradient(model, state, cost, cmtm_data, dgc_data);
  });
}
