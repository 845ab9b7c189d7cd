// libFuzzer harness: model names (serial:N, spherical:N:tangent, tree:N, humanoid, ...) through loadModel, with and
// without a floating base. Names of files (*.urdf, *.xml, *.json) are left to the file harnesses.
#include "cmtm/io/model_source.hpp"
#include "harness.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string spec = cmtm::fuzz::text(data, size);
  for (const char* ext : {".urdf", ".xml", ".json"})
    if (spec.find(ext) != std::string::npos) return 0;
  return cmtm::fuzz::guarded([&] {
    cmtm::ModelOptions options;
    options.floating_base = size % 2 == 1;
    options.seed = size;
    cmtm::loadModel(spec, options);
  });
}
