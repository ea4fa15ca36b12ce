#pragma once
// Robots and random draws shared by the test suites.

#include <memory>
#include <random>
#include <string>

#include "cdf_mppi/DataPath.h"
#include "cdf_mppi/robot/RobotModel.h"

namespace cdf_mppi::test {

inline RobotModel twoLink() {
  return RobotModel::loadUrdf(dataPath("robots/two_link/two_link.urdf"));
}

inline RobotModel panda() {
  return RobotModel::loadUrdf(dataPath("robots/panda/panda.urdf"));
}

/// Franka's own description with its collision meshes, 7 joints to the hand.
inline RobotModel referencePanda() {
  RobotModel::LoadOptions options;
  options.tipLink = "panda_hand";
  return RobotModel::loadUrdf(std::string(CDF_MPPI_REFERENCE_DIR) + "/panda/panda.urdf", options);
}

inline Eigen::VectorXd randomConfiguration(const RobotModel& robot, std::mt19937& rng) {
  Eigen::VectorXd q(robot.dof());
  for (std::size_t i = 0; i < robot.dof(); ++i)
    q[i] =
        std::uniform_real_distribution<double>(robot.lowerLimits()[i], robot.upperLimits()[i])(rng);
  return q;
}

}  // namespace cdf_mppi::test
