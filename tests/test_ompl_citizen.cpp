// CdfMppiPlanner as any OMPL application meets it: allocated by name from a
// SpaceInformation whose only project part is the validity checker, on
// compound spaces, with several starts and lazy goals, keeping OMPL's
// contracts (an EXACT path satisfies the goal; the termination condition
// ends a solve within a control step, the guide's plan included).
#include <gtest/gtest.h>

#include <ompl/base/goals/GoalLazySamples.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/spaces/SO2StateSpace.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/util/Console.h>
#include <chrono>
#include <cstdio>
#include <thread>

#include "cdf_mppi/DataPath.h"
#include "cdf_mppi/cdf/GridCdf.h"
#include "cdf_mppi/experiments/ProblemFactory.h"
#include "cdf_mppi/experiments/Scenarios.h"
#include "cdf_mppi/ompl/CdfMppiPlanner.h"
#include "cdf_mppi/ompl/CdfStateValidityChecker.h"
#include "cdf_mppi/ompl/JointStateMap.h"
#include "cdf_mppi/ompl/PlannerRegistry.h"

using namespace cdf_mppi;
namespace co = cdf_mppi::planning;
namespace ob = ::ompl::base;
namespace og = ::ompl::geometric;

namespace {

/// What a user brings: the two-link robot, the paper's circles and their field.
struct TwoLinkWorld {
  std::shared_ptr<const RobotModel> robot;
  Scene scene;
  DistanceFields fields;

  std::unique_ptr<CollisionChecker> checker() const {
    auto c = std::make_unique<CollisionChecker>(robot);
    c->setObstacles(scene.collisionShapes());
    return c;
  }
};

const TwoLinkWorld& world() {
  static const TwoLinkWorld w = [] {
    TwoLinkWorld made;
    made.robot = std::make_shared<const RobotModel>(
        RobotModel::loadUrdf(dataPath("robots/two_link/two_link.urdf")));
    made.scene = twoLinkScene();
    made.fields = {std::make_shared<GridCdf>(made.robot, made.scene.spheres())};
    return made;
  }();
  return w;
}

/// The space's validity checker is the only project-specific part.
void judgeWithCdf(og::SimpleSetup& setup) {
  setup.setStateValidityChecker(std::make_shared<co::CdfStateValidityChecker>(
      setup.getSpaceInformation(), world().checker(), world().fields));
}

std::shared_ptr<og::SimpleSetup> realVectorSetup() {
  const RobotModel& robot = *world().robot;
  auto setup =
      std::make_shared<og::SimpleSetup>(co::jointSpace(robot.lowerLimits(), robot.upperLimits()));
  judgeWithCdf(*setup);
  return setup;
}

void setTo(ob::ScopedState<>& state, const Eigen::VectorXd& q) {
  co::JointStateMap(state.getSpace(), "test").toState(q, state.get());
}

ob::ScopedState<> stateOf(const og::SimpleSetup& setup, const Eigen::VectorXd& q) {
  ob::ScopedState<> state(setup.getStateSpace());
  setTo(state, q);
  return state;
}

/// The last state of the solution path satisfies the goal, and every motion
/// of the path is valid by the space's own checks.
void expectSatisfyingValidPath(og::SimpleSetup& setup) {
  ASSERT_TRUE(setup.haveExactSolutionPath());
  og::PathGeometric& path = setup.getSolutionPath();
  EXPECT_TRUE(setup.getGoal()->isSatisfied(path.getState(path.getStateCount() - 1)));
  EXPECT_TRUE(path.check());
}

}  // namespace

TEST(OmplCitizen, AnAppAllocatesCdfMppiByNameAndSolvesTheTwoLinkProblem) {
  ::ompl::msg::setLogLevel(::ompl::msg::LOG_WARN);
  const auto setup = realVectorSetup();
  setup->setStartAndGoalStates(stateOf(*setup, twoLinkPaperStart()),
                               stateOf(*setup, twoLinkPaperGoal(0)), 0.1);
  setup->setPlannerAllocator(co::plannerAllocator("geometric::CDFMPPI"));
  ASSERT_EQ(setup->solve(5.0), ob::PlannerStatus::EXACT_SOLUTION);
  EXPECT_EQ(setup->getPlanner()->getName(), "CDF-MPPI");
  expectSatisfyingValidPath(*setup);
  // The registry also serves OMPL's planners, and names what it knows.
  EXPECT_EQ(co::allocatePlanner("geometric::RRTConnect", setup->getSpaceInformation())->getName(),
            "RRTConnect");
  EXPECT_THROW(co::allocatePlanner("geometric::CDF-MPPI", setup->getSpaceInformation()), Error);
}

TEST(OmplCitizen, PlansOnACompoundSpaceOfTheSameDimension) {
  ::ompl::msg::setLogLevel(::ompl::msg::LOG_WARN);
  const RobotModel& robot = *world().robot;
  auto space = std::make_shared<ob::CompoundStateSpace>();
  for (int i = 0; i < 2; ++i) {
    auto joint = std::make_shared<ob::RealVectorStateSpace>(1);
    joint->setBounds(robot.lowerLimits()[i], robot.upperLimits()[i]);
    space->addSubspace(joint, 1.0);
  }
  og::SimpleSetup setup(space);
  judgeWithCdf(setup);
  const co::JointStateMap joints(space, "test");
  EXPECT_EQ(joints.dimension(), 2u);
  EXPECT_EQ(joints.lower(), robot.lowerLimits());
  setup.setStartAndGoalStates(stateOf(setup, twoLinkPaperStart()),
                              stateOf(setup, twoLinkPaperGoal(0)), 0.1);
  setup.setPlanner(std::make_shared<co::CdfMppiPlanner>(setup.getSpaceInformation()));
  ASSERT_EQ(setup.solve(5.0), ob::PlannerStatus::EXACT_SOLUTION);
  expectSatisfyingValidPath(setup);
  const og::PathGeometric& path = setup.getSolutionPath();
  EXPECT_LT((joints.configuration(path.getState(0)) - twoLinkPaperStart()).norm(), 1e-12);
  // A space whose values are not joint positions is refused, by name.
  auto so2 = std::make_shared<ob::CompoundStateSpace>();
  so2->addSubspace(std::make_shared<ob::SO2StateSpace>(), 1.0);
  EXPECT_THROW(co::JointStateMap(so2, "test"), Error);
}

TEST(OmplCitizen, WaitsForALazyGoalUnderTheTerminationCondition) {
  ::ompl::msg::setLogLevel(::ompl::msg::LOG_WARN);
  const auto setup = realVectorSetup();
  const ob::SpaceInformationPtr si = setup->getSpaceInformation();
  setup->addStartState(stateOf(*setup, twoLinkPaperStart()));
  const Eigen::VectorXd goal = twoLinkPaperGoal(0);
  // The goal sample arrives a while after planning began, as from an IK solver.
  auto lazy = std::make_shared<ob::GoalLazySamples>(
      si,
      [goal](const ob::GoalLazySamples* g, ob::State* out) {
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
        co::JointStateMap(g->getSpaceInformation()->getStateSpace(), "test").toState(goal, out);
        return g->getStateCount() == 0;  // one sample, then the sampling ends
      },
      false, 0.01);
  lazy->setThreshold(0.1);
  setup->setGoal(lazy);
  setup->setPlanner(std::make_shared<co::CdfMppiPlanner>(si));
  setup->setup();
  lazy->startSampling();
  ASSERT_EQ(setup->solve(5.0), ob::PlannerStatus::EXACT_SOLUTION);
  lazy->stopSampling();
  expectSatisfyingValidPath(*setup);
}

TEST(OmplCitizen, TriesEveryStartStateInTurn) {
  ::ompl::msg::setLogLevel(::ompl::msg::LOG_NONE);
  const auto setup = realVectorSetup();
  const Eigen::VectorXd goal = twoLinkPaperGoal(0);
  const Eigen::Vector2d nearGoal = goal + Eigen::Vector2d(0.15, 0.1);
  // The first start is in collision (skipped), the second cannot reach the
  // goal within 20 steps (the paper's detour takes hundreds), the third can.
  setup->addStartState(stateOf(*setup, Eigen::Vector2d(-M_PI / 4, 0.0)));
  ASSERT_FALSE(
      setup->getSpaceInformation()->isValid(setup->getProblemDefinition()->getStartState(0)));
  setup->addStartState(stateOf(*setup, twoLinkPaperStart()));
  setup->addStartState(stateOf(*setup, nearGoal));
  setup->setGoalState(stateOf(*setup, goal), 0.1);
  auto planner = std::make_shared<co::CdfMppiPlanner>(setup->getSpaceInformation());
  ASSERT_TRUE(planner->params().setParam("max_steps", "20"));
  setup->setPlanner(planner);
  ASSERT_EQ(setup->solve(5.0), ob::PlannerStatus::EXACT_SOLUTION);
  expectSatisfyingValidPath(*setup);
  const co::JointStateMap joints(setup->getStateSpace(), "test");
  EXPECT_LT((joints.configuration(setup->getSolutionPath().getState(0)) - nearGoal).norm(), 1e-12);
  EXPECT_GT(planner->statistics().steps, 20);  // the second start's attempt ran first
}

TEST(OmplCitizen, AnExactPathAlwaysSatisfiesTheGoal) {
  // The paper's start and goal with OMPL's default goal threshold (machine
  // epsilon): the controller stops within goal_tolerance, and only the goal
  // state appended after it makes the path satisfy the goal.
  ::ompl::msg::setLogLevel(::ompl::msg::LOG_WARN);
  for (int seed = 1; seed <= 5; ++seed) {
    const auto setup = realVectorSetup();
    setup->setStartAndGoalStates(stateOf(*setup, twoLinkPaperStart()),
                                 stateOf(*setup, twoLinkPaperGoal(0)));
    auto planner = std::make_shared<co::CdfMppiPlanner>(setup->getSpaceInformation());
    planner->setParameters(co::twoLinkParameters());
    ASSERT_TRUE(planner->params().setParam("seed", std::to_string(seed)));
    setup->setPlanner(planner);
    const ob::PlannerStatus status = setup->solve(5.0);
    SCOPED_TRACE("seed " + std::to_string(seed));
    ASSERT_EQ(status, ob::PlannerStatus::EXACT_SOLUTION);
    expectSatisfyingValidPath(*setup);
  }
}

TEST(OmplCitizen, AGuidedSolveEndsWithinAControlStepOfItsTimeLimit) {
  // Two-link trial 185 traps the reactive law at its start, so the guide
  // plans there. Around the goal a shell of invalid states, unknown to the
  // field, leaves RRTConnect no way in: its plan would run the guide's 10 s;
  // the solve's 0.2 s must end it.
  ::ompl::msg::setLogLevel(::ompl::msg::LOG_NONE);
  co::Problem problem = co::twoLinkProblem(185);
  const Eigen::VectorXd goal = problem.goal;
  const double shell = 0.5 * (problem.start - goal).norm();
  auto si = std::make_shared<ob::SpaceInformation>(problem.setup->getStateSpace());
  const std::shared_ptr<CollisionChecker> judge = problem.makeChecker();
  const co::JointStateMap joints(si->getStateSpace(), "test");
  si->setStateValidityChecker([=, space = si->getStateSpace()](const ob::State* s) {
    const Eigen::VectorXd q = joints.configuration(s);
    const double r = (q - goal).norm();
    return space->satisfiesBounds(s) && !judge->inCollision(q) && !(r > shell && r < shell + 0.1);
  });
  si->setup();
  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  ob::ScopedState<> start(si), end(si);
  joints.toState(problem.start, start.get());
  joints.toState(goal, end.get());
  pdef->setStartAndGoalStates(start, end, problem.goalTolerance);
  auto planner = std::make_shared<co::CdfMppiPlanner>(si, problem.fields);
  auto parameters = co::withExtensions(problem.parameters);
  parameters.escapeWindow = 0;
  planner->setParameters(parameters);
  for (const auto& [name, value] :
       {std::pair{"guided", "1"}, {"restarts", "1"}, {"guide_plan_seconds", "10"}})
    ASSERT_TRUE(planner->params().setParam(name, value)) << name;
  planner->setProblemDefinition(pdef);
  const auto begin = std::chrono::steady_clock::now();
  const ob::PlannerStatus status = planner->solve(0.2);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  std::printf("  guided solve under a 0.2 s limit: %s after %.3f s, %ld steps, %s plans\n",
              status.asString().c_str(), seconds, planner->statistics().steps,
              [&] {
                ob::PlannerData data(si);
                planner->getPlannerData(data);
                return data.properties.at("guide plans INTEGER");
              }()
                  .c_str());
  EXPECT_NE(status, ob::PlannerStatus::EXACT_SOLUTION);
  EXPECT_LT(seconds, 0.25);
  ob::PlannerData data(si);
  planner->getPlannerData(data);
  EXPECT_GE(std::stoi(data.properties.at("guide plans INTEGER")), 1);
}

TEST(OmplCitizen, ReportsProgressForTheBenchmarksProgressThread) {
  const auto setup = realVectorSetup();
  auto planner = std::make_shared<co::CdfMppiPlanner>(setup->getSpaceInformation());
  const ob::Planner::PlannerProgressProperties& properties =
      planner->getPlannerProgressProperties();
  for (const char* name : {"distance to goal REAL", "control steps INTEGER", "restarts INTEGER"})
    EXPECT_EQ(properties.count(name), 1u) << name;
  setup->setStartAndGoalStates(stateOf(*setup, twoLinkPaperStart()),
                               stateOf(*setup, twoLinkPaperGoal(0)), 0.1);
  setup->setPlanner(planner);
  ASSERT_EQ(setup->solve(5.0), ob::PlannerStatus::EXACT_SOLUTION);
  EXPECT_EQ(properties.at("control steps INTEGER")(), std::to_string(planner->statistics().steps));
  EXPECT_LT(std::stod(properties.at("distance to goal REAL")()), 0.1);
}

TEST(OmplCitizen, ARepeatedSolveGoesOnOnlyWithTheSameQuery) {
  ::ompl::msg::setLogLevel(::ompl::msg::LOG_WARN);
  const auto setup = realVectorSetup();
  auto planner = std::make_shared<co::CdfMppiPlanner>(setup->getSpaceInformation());
  ASSERT_TRUE(planner->params().setParam("max_steps", "20"));
  setup->setPlanner(planner);
  setup->setStartAndGoalStates(stateOf(*setup, twoLinkPaperStart()),
                               stateOf(*setup, twoLinkPaperGoal(0)), 0.1);
  ASSERT_EQ(setup->solve(5.0), ob::PlannerStatus::APPROXIMATE_SOLUTION);
  EXPECT_EQ(planner->statistics().steps, 20);
  // The same values in new state objects: the same query, nothing to add.
  setup->setStartAndGoalStates(stateOf(*setup, twoLinkPaperStart()),
                               stateOf(*setup, twoLinkPaperGoal(0)), 0.1);
  setup->solve(5.0);
  EXPECT_EQ(planner->statistics().steps, 20);
  // Another goal: a new query from the start.
  const Eigen::Vector2d nearStart = twoLinkPaperStart() + Eigen::Vector2d(0.1, 0.1);
  setup->setStartAndGoalStates(stateOf(*setup, twoLinkPaperStart()), stateOf(*setup, nearStart),
                               0.05);
  ASSERT_EQ(setup->solve(5.0), ob::PlannerStatus::EXACT_SOLUTION);
  EXPECT_LT(planner->statistics().steps, 20);
  expectSatisfyingValidPath(*setup);
}
