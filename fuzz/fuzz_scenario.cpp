// libFuzzer harness: both scenario readers on the same text, relative paths resolved against fixtures/scenarios/:
// the motion scenario (its model, geometry, timing and optimizer fields, then the motion problem and its initial
// guess) and the identification scenario (feet, posture and balance, limits, then the base-parameter reduction).
#include "cmtm/motion/identification_scenario.hpp"
#include "cmtm/motion/motion_problem.hpp"
#include "cmtm/motion/scenario.hpp"
#include "harness.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text = cmtm::fuzz::text(data, size);
  const char* const dir = CMTM_FIXTURES_DIR "/scenarios";
  cmtm::fuzz::guarded([&] {
    const cmtm::Scenario s = cmtm::scenarioFromText(text, "fuzz.json", dir);
    cmtm::MotionProblem problem(s);
    problem.initialGuess();
  });
  return cmtm::fuzz::guarded([&] { cmtm::identificationScenarioFromText(text, "fuzz.json", dir); });
}
