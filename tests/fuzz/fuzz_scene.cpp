// libFuzzer target: the input as scene JSON, then everything a scene is used
// for: the checker's shapes (and the checker on them), the field's balls, and
// a round trip through the writer, which must read back.
#include <Eigen/Core>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>

#include "FuzzInput.h"
#include "cdf_mppi/DataPath.h"
#include "cdf_mppi/Error.h"
#include "cdf_mppi/collision/CollisionChecker.h"
#include "cdf_mppi/robot/RobotModel.h"
#include "cdf_mppi/scene/Scene.h"

using namespace cdf_mppi;

namespace {

// A tenth of the default bound: the path that refuses is the same, and
// inputs near the bound run ten times faster.
constexpr std::size_t kMaxSpheres = Scene::kMaxSpheres / 10;

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const auto robot = std::make_shared<const RobotModel>(
      RobotModel::loadUrdf(dataPath("robots/two_link/two_link.urdf")));
  Scene scene;
  try {
    scene = Scene::parse(fuzz::text(data, size), "fuzz.json");
  } catch (const Error&) {
    return 0;  // the library's report of bad input: what a fuzzed input should get
  }
  // The scene was accepted: the checker must take its shapes (an Error is a
  // finding here), the writer's text must read back.
  CollisionChecker checker(robot);
  checker.setObstacles(scene.collisionShapes());
  static_cast<void>(
      checker.signedDistance(robot->clampToLimits(Eigen::VectorXd::Zero(robot->dof()))));
  try {
    static_cast<void>(scene.spheres(0.02, kMaxSpheres));
  } catch (const Error&) {
    // More balls than the bound: refused before they are made.
  }
  try {
    Scene::parse(scene.toJson(), "round trip");
  } catch (const Error& e) {
    std::fprintf(stderr, "a parsed scene does not read back: %s\n", e.what());
    std::abort();
  }
  return 0;
}
