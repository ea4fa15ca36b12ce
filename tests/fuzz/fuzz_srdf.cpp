// libFuzzer target: the input as the SRDF of the shipped Panda, whose allowed
// pairs the exact checker reads, then its self-collision verdict.
#include <Eigen/Core>
#include <cstdint>
#include <memory>

#include "FuzzInput.h"
#include "cdf_mppi/DataPath.h"
#include "cdf_mppi/Error.h"
#include "cdf_mppi/collision/CollisionChecker.h"
#include "cdf_mppi/robot/RobotModel.h"

using namespace cdf_mppi;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const auto robot =
      std::make_shared<const RobotModel>(RobotModel::loadUrdf(dataPath("robots/panda/panda.urdf")));
  static const fuzz::InputFile file(".srdf");
  CollisionChecker::Options options;
  options.srdfPath = file.write(data, size);
  try {
    const CollisionChecker checker(robot, options);
    static_cast<void>(checker.selfCollisionPairs());
    static_cast<void>(
        checker.inCollision(robot->clampToLimits(Eigen::VectorXd::Zero(robot->dof()))));
  } catch (const Error&) {
    // The library's report of bad input: what a fuzzed input should get.
  }
  return 0;
}
