// libFuzzer target: the input as MoveIt's .scene text, then everything a
// scene is used for (UseScene.h).
#include <cstdint>

#include "FuzzInput.h"
#include "UseScene.h"
#include "cdf_mppi/Error.h"
#include "cdf_mppi/scene/MoveItScene.h"

using namespace cdf_mppi;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Scene scene;
  try {
    scene = parseMoveItSceneText(fuzz::text(data, size), "fuzz.scene");
  } catch (const Error&) {
    return 0;  // the library's report of bad input: what a fuzzed input should get
  }
  fuzz::useScene(scene);
  return 0;
}
