// libFuzzer harness: the JSON model reader, from text (as loadJsonModel reads a file) to a Model and back to JSON.
#include "cmtm/io/json_model.hpp"
#include "harness.hpp"
#include "io/json_read.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text = cmtm::fuzz::text(data, size);
  return cmtm::fuzz::guarded([&] {
    const cmtm::Model model = cmtm::modelFromJson(cmtm::json_read::parseText(text, "fuzz.json"), "fuzz.json");
    cmtm::modelToJson(model);
  });
}
