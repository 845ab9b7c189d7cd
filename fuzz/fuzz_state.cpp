// libFuzzer harness: the state reader for two models (1-DOF joints; quaternion spherical and free joints), then the
// torque and its CMTM Jacobian at the state read, which must not crash whatever numbers it holds.
#include "cmtm/derivatives/quantity.hpp"
#include "cmtm/io/model_source.hpp"
#include "cmtm/io/state_json.hpp"
#include "harness.hpp"
#include "io/json_read.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const cmtm::Model models[2] = {cmtm::loadModel("serial:2"), cmtm::loadModel("humanoid:tangent")};
  const std::string text = cmtm::fuzz::text(data, size);
  return cmtm::fuzz::guarded([&] {
    const cmtm::Model& model = models[size % 2];
    const cmtm::State state = cmtm::stateFromJson(model, cmtm::json_read::parseText(text, "fuzz.json"), "fuzz.json");
    static cmtm::CmtmData workspaces[2] = {cmtm::CmtmData(models[0]), cmtm::CmtmData(models[1])};
    cmtm::cmtmJacobian(model, state, cmtm::parseQuantity(model, "torque"), workspaces[size % 2]);
  });
}
