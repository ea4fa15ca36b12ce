// libFuzzer target: the input as URDF text, then what a planner does first
// with the model it gives: kinematics at the middle of the joint limits and
// the exact checker's verdict there.
#include <Eigen/Core>
#include <cstdint>
#include <iostream>
#include <memory>

#include "FuzzInput.h"
#include "cdf_mppi/Error.h"
#include "cdf_mppi/collision/CollisionChecker.h"
#include "cdf_mppi/robot/RobotModel.h"

using namespace cdf_mppi;

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  // Every input with a visual mesh would print a warning; the sanitizers
  // and libFuzzer write to the file descriptor, not through std::cerr.
  std::cerr.rdbuf(nullptr);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    // Relative mesh paths resolve against a folder that does not exist.
    const auto robot = std::make_shared<const RobotModel>(
        RobotModel::parseUrdf(fuzz::text(data, size), "fuzz.urdf", "/nonexistent"));
    static_cast<void>(robot->hash());
    const Eigen::VectorXd q =
        robot->clampToLimits(robot->lowerLimits() / 2 + robot->upperLimits() / 2);
    const auto poses = robot->forwardKinematics(q);
    static_cast<void>(
        robot->pointJacobian(poses, robot->tipLink(), poses[robot->tipLink()].translation()));
    const CollisionChecker checker(robot);
    static_cast<void>(checker.inCollision(q));
    static_cast<void>(checker.signedDistance(q));
  } catch (const Error&) {
    // The library's report of bad input: what a fuzzed input should get.
  }
  return 0;
}
