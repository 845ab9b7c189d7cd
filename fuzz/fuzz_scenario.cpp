// libFuzzer harness: the scenario reader (its model, geometry, timing and optimizer fields), relative paths resolved
// against fixtures/scenarios/, then the motion problem built from it and its initial guess.
#include "cmtm/motion/motion_problem.hpp"
#include "cmtm/motion/scenario.hpp"
#include "harness.hpp"
#include "io/json_read.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text = cmtm::fuzz::text(data, size);
  return cmtm::fuzz::guarded([&] {
    const cmtm::Scenario s =
        cmtm::scenarioFromJson(cmtm::json_read::parseText(text, "fuzz.json"), "fuzz.json", CMTM_FIXTURES_DIR "/scenarios");
    cmtm::MotionProblem problem(s);
    problem.initialGuess();
  });
}
