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

/// The project's Panda, fingers at the URDF's default opening (0.04 m).
inline RobotModel panda() {
  return RobotModel::loadUrdf(dataPath("robots/panda/panda.urdf"));
}

/// The project's Panda with both fingers held at `opening` (m).
inline RobotModel panda(double opening) {
  RobotModel::LoadOptions options;
  options.heldJointValues["panda_finger_joint1"] = opening;
  return RobotModel::loadUrdf(dataPath("robots/panda/panda.urdf"), options);
}

/// Franka's own description with its collision meshes, 7 joints to the hand,
/// the fingers held at `opening` (m).
inline RobotModel referencePanda(double opening = 0.04) {
  RobotModel::LoadOptions options;
  options.tipLink = "panda_hand";
  options.heldJointValues["panda_finger_joint1"] = opening;
  options.requireClosedMeshes = false;  // its link6 is an open surface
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
