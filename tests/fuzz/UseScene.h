#pragma once
// What the scene targets do with a scene that was read: everything a scene is
// used for. The checker on its shapes (an Error there is a finding: the
// scene was accepted), the field's balls, and a round trip through the
// writer, which must read back.

#include <Eigen/Core>
#include <cstdio>
#include <cstdlib>
#include <memory>

#include "cdf_mppi/DataPath.h"
#include "cdf_mppi/Error.h"
#include "cdf_mppi/collision/CollisionChecker.h"
#include "cdf_mppi/robot/RobotModel.h"
#include "cdf_mppi/scene/Scene.h"

namespace cdf_mppi::fuzz {

inline void useScene(const Scene& scene) {
  // A tenth of the default bound: the path that refuses is the same, and
  // inputs near the bound run ten times faster.
  constexpr std::size_t kMaxSpheres = Scene::kMaxSpheres / 10;
  static const auto robot = std::make_shared<const RobotModel>(
      RobotModel::loadUrdf(dataPath("robots/two_link/two_link.urdf")));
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
    std::fprintf(stderr, "a scene that was read does not read back: %s\n", e.what());
    std::abort();
  }
}

}  // namespace cdf_mppi::fuzz
