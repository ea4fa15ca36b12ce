#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <vector>

#include "cdf_mppi/collision/CollisionChecker.h"
#include "cdf_mppi/scene/Scene.h"

namespace cdf_mppi {

/// The paper's 2-DoF experiment: two circles of radius 0.3 at (2.3, -2.3) and
/// (0, 2.45), as balls in the arm's plane.
Scene twoLinkScene();

/// The paper's start (2.1, 1.2) and goals (-2.1, -0.9), (-0.5, 0) for Figure 3.
Eigen::Vector2d twoLinkPaperStart();
Eigen::Vector2d twoLinkPaperGoal(int which);

/// One start/goal problem among obstacles, reproducible from its seed.
struct ScenarioTrial {
  Scene scene;
  Eigen::VectorXd start, goal;
  std::uint64_t seed = 0;  ///< regenerates this trial alone (pandaScenario1/2Trial)
};

/// The Panda's fixed start and goal of Scenario 1 (the paper's appendix).
Eigen::VectorXd pandaScenario1Start();
Eigen::VectorXd pandaScenario1Goal();

/// The cross of Scenario 1: 60 balls of radius 0.05, a horizontal bar of 30
/// along y and a vertical bar of 30 along z, 0.02 m apart, centred at
/// (0.53, 0, 0.9) + offset, in front of the robot (the authors' layout).
Scene pandaCross(const Eigen::Vector3d& offset);

/// The seed of trial `index` of a run with `seed` (a SplitMix64 step of
/// both): every trial regenerates alone from it.
std::uint64_t trialSeed(std::uint64_t seed, std::size_t index);

/// A checker of the judge's robot as the field sees it (its field bodies as
/// collision geometry), with the judge's options and no obstacles.
std::unique_ptr<CollisionChecker> fieldBodiesChecker(const CollisionChecker& judge);

/// Scenario 1, trial `index` of a run with `seed`: the cross shifted by
/// (dx, 0, dz), dx in [0, 0.06] and dz in [-0.45, 0] m, redrawn until the
/// straight joint-space line from start to goal (the paper's linear input)
/// collides with it. `checker` is the judge (its obstacles are replaced);
/// start and goal are free for it and for the robot's field bodies
/// (RobotModel::withFieldBodiesAsCollision), as the paper's are for its SDF.
ScenarioTrial pandaScenario1Trial(CollisionChecker& checker, std::uint64_t seed, std::size_t index);

/// The walls and rings of Scenario 2: 123 balls of radius 0.05 forming two
/// walls beside the robot (48 balls each, at y = +-0.5) and a ring of 27
/// balls of radius 0.2 in front of it (centre (0.55, 0, 0.5), facing x).
Scene pandaWallsAndRing();

/// Scenario 2, trial `index`: start and goal drawn uniformly in the joint
/// limits, free of the scene (and of self-collision) for the judge and for the
/// robot's field bodies, redrawn until the straight line between them
/// collides with the judge.
ScenarioTrial pandaScenario2Trial(CollisionChecker& checker, std::uint64_t seed, std::size_t index);

}  // namespace cdf_mppi
