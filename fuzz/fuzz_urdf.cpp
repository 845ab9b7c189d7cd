// libFuzzer harness: the URDF loader (urdfdom + our tree builder) on arbitrary text, fixed and floating base.
#include "cmtm/io/urdf_loader.hpp"
#include "harness.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string xml = cmtm::fuzz::text(data, size);
  return cmtm::fuzz::guarded([&] {
    cmtm::UrdfOptions options;
    options.floating_base = size % 2 == 1;
    cmtm::parseUrdf(xml, "fuzz.urdf", options);
  });
}
