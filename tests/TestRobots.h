#pragma once
// Robots, random draws and small checks shared by the test suites.

#include <cmath>
#include <memory>
#include <random>
#include <string>

#include "cdf_mppi/DataPath.h"
#include "cdf_mppi/Error.h"
#include "cdf_mppi/cdf/CapsuleModel.h"
#include "cdf_mppi/cdf/DistanceField.h"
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

/// A ball obstacle for the exact checker.
inline PlacedShape ball(const Eigen::Vector3d& centre, double radius,
                        const std::string& name = "ball") {
  PlacedShape s{Shape::sphere(radius), Eigen::Isometry3d::Identity(), name};
  s.pose.translation() = centre;
  return s;
}

/// A point within 6 cm (per axis) of a random vertex of a random collision
/// mesh of a random link, at the link poses `poses`: balls there land where
/// two models of the robot could disagree. (A link's part is drawn only
/// when it has several, so that a robot of one mesh a link draws as few.)
inline Eigen::Vector3d nearAMeshVertex(const RobotModel& robot,
                                       const std::vector<Eigen::Isometry3d>& poses,
                                       std::mt19937& rng) {
  int link;
  do
    link = static_cast<int>(rng() % robot.links().size());
  while (robot.links()[link].collision.empty());
  const auto& parts = robot.links()[link].collision;
  const PlacedShape& mesh = parts[parts.size() == 1 ? 0 : rng() % parts.size()];
  const auto& vertices = mesh.shape.mesh->vertices;
  const Eigen::Vector3d vertex = poses[link] * mesh.pose * vertices[rng() % vertices.size()];
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  return vertex + 0.06 * Eigen::Vector3d(unit(rng), unit(rng), unit(rng));
}

/// Whether a ball (centre, r) touches a field body of a link some joint
/// moves, the robot at the link poses `poses`.
inline bool touchesFieldBodies(const RobotModel& robot, const std::vector<Eigen::Isometry3d>& poses,
                               const Eigen::Vector3d& centre, double r) {
  for (std::size_t l = 0; l < robot.links().size(); ++l) {
    if (robot.lastMovingJoint(static_cast<int>(l)) < 0) continue;
    for (const Capsule& c : linkCapsules(robot, static_cast<int>(l)))
      if (c.placed(poses[l]).signedDistance(centre) < r) return true;
  }
  return false;
}

/// Whether steps of 1e-3 rad either way along the gradient `v` of the
/// field at q change its value by the step, to 1 %: away from the medial
/// set the field is an exact distance there.
inline bool slopeAlongGradientIsOne(const DistanceField& field, const Eigen::VectorXd& q,
                                    const FieldValue& v) {
  const double h = 1e-3;
  const double ahead = field.nearest(q + h * v.gradient).distance;
  const double behind = field.nearest(q - h * v.gradient).distance;
  return std::abs((ahead - behind) / (2 * h) - 1.0) < 1e-2;
}

/// The message of the Error that `run` throws, or "(accepted)" when it
/// throws none.
template <class Run>
std::string messageOf(Run&& run) {
  try {
    run();
  } catch (const Error& e) {
    return e.what();
  }
  return "(accepted)";
}

}  // namespace cdf_mppi::test
