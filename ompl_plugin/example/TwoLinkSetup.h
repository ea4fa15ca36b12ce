// The paper's two-link problem as an OMPL application sets it up with an
// installed cdf_mppi: a joint space bounded by the limits, states judged by
// the exact checker with the configuration space distance field as
// clearance (CdfStateValidityChecker), the paper's start and goal.
#pragma once

#include <ompl/geometric/SimpleSetup.h>
#include <memory>
#include <vector>

#include "cdf_mppi/DataPath.h"
#include "cdf_mppi/cdf/GridCdf.h"
#include "cdf_mppi/ompl/CdfStateValidityChecker.h"
#include "cdf_mppi/ompl/JointStateMap.h"

inline std::shared_ptr<ompl::geometric::SimpleSetup> twoLinkSetup() {
  namespace cp = cdf_mppi::planning;
  auto robot = std::make_shared<const cdf_mppi::RobotModel>(
      cdf_mppi::RobotModel::loadUrdf(cdf_mppi::dataPath("robots/two_link/two_link.urdf")));
  const auto scene = cdf_mppi::Scene::load(cdf_mppi::dataPath("robots/two_link/paper_scene.json"));
  const cdf_mppi::DistanceFields fields = {
      std::make_shared<cdf_mppi::GridCdf>(robot, scene.spheres())};

  auto space = cp::jointSpace(robot->lowerLimits(), robot->upperLimits());
  auto setup = std::make_shared<ompl::geometric::SimpleSetup>(space);
  auto checker = std::make_unique<cdf_mppi::CollisionChecker>(robot);
  checker->setObstacles(scene.collisionShapes());
  setup->setStateValidityChecker(std::make_shared<cp::CdfStateValidityChecker>(
      setup->getSpaceInformation(), std::move(checker), fields));

  ompl::base::ScopedState<> start(space), goal(space);
  start = std::vector<double>{2.1, 1.2};  // the paper's start and goal (rad)
  goal = std::vector<double>{-2.1, -0.9};
  setup->setStartAndGoalStates(start, goal, 0.1);  // the paper's allow_range (rad)
  return setup;
}
