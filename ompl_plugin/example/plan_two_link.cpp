// plan_two_link: the paper's two-link problem planned by CDF-MPPI through
// OMPL's SimpleSetup, as an application that installed cdf_mppi would do it.
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/SimpleSetup.h>
#include <cstdio>
#include <exception>

#include "cdf_mppi/DataPath.h"
#include "cdf_mppi/cdf/GridCdf.h"
#include "cdf_mppi/ompl/CdfMppiPlanner.h"
#include "cdf_mppi/ompl/CdfStateValidityChecker.h"
#include "cdf_mppi/ompl/ProblemFactory.h"
#include "cdf_mppi/scene/Scenarios.h"

namespace ob = ompl::base;

int main() {
  try {
    // The robot, its obstacles and their configuration space distance field.
    auto robot = std::make_shared<const cdf_mppi::RobotModel>(
        cdf_mppi::RobotModel::loadUrdf(cdf_mppi::dataPath("robots/two_link/two_link.urdf")));
    const cdf_mppi::Scene scene = cdf_mppi::twoLinkScene();
    const cdf_mppi::DistanceFields fields = {
        std::make_shared<cdf_mppi::GridCdf>(robot, scene.spheres())};

    // OMPL's view: joint space bounded by the limits, states judged by FCL.
    auto space = std::make_shared<ob::RealVectorStateSpace>(2);
    ob::RealVectorBounds bounds(2);
    for (int i = 0; i < 2; ++i) {
      bounds.setLow(i, robot->lowerLimits()[i]);
      bounds.setHigh(i, robot->upperLimits()[i]);
    }
    space->setBounds(bounds);
    ompl::geometric::SimpleSetup setup(space);
    auto checker = std::make_unique<cdf_mppi::CollisionChecker>(robot);
    checker->setObstacles(scene.collisionShapes());
    setup.setStateValidityChecker(std::make_shared<cdf_mppi::ompl::CdfStateValidityChecker>(
        setup.getSpaceInformation(), std::move(checker), fields));

    ob::ScopedState<> start(space), goal(space);
    for (int i = 0; i < 2; ++i) {
      start[i] = cdf_mppi::twoLinkPaperStart()[i];
      goal[i] = cdf_mppi::twoLinkPaperGoal(0)[i];
    }
    setup.setStartAndGoalStates(start, goal, 0.1);  // the paper's allow_range (rad)
    auto planner = std::make_shared<cdf_mppi::ompl::CdfMppiPlanner>(
        setup.getSpaceInformation(), fields, cdf_mppi::ompl::twoLinkParameters());
    planner->params().setParam("samples", "200");  // every MPPI parameter is in the ParamSet
    setup.setPlanner(planner);

    const ob::PlannerStatus status = setup.solve(5.0);
    std::printf("CDF-MPPI: %s, %u states, path length %.3f rad\n", status.asString().c_str(),
                setup.haveSolutionPath() ? setup.getSolutionPath().getStateCount() : 0u,
                setup.haveSolutionPath() ? setup.getSolutionPath().length() : 0.0);
    return status == ob::PlannerStatus::EXACT_SOLUTION ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "plan_two_link: %s\n", e.what());
    return 1;
  }
}
