// The OMPL face of the planner: CdfMppiPlanner inside SimpleSetup, its
// parameters and status codes, the validity checker and the CDF motion
// validator against the exact checker and OMPL's DiscreteMotionValidator.
#include <gtest/gtest.h>

#include <ompl/base/PlannerData.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/goals/GoalState.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/util/Console.h>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <random>
#include <sstream>

#include "TestRobots.h"
#include "cdf_mppi/Error.h"
#include "cdf_mppi/cdf/ContactLibraryCdf.h"
#include "cdf_mppi/experiments/ProblemFactory.h"
#include "cdf_mppi/experiments/Scenarios.h"
#include "cdf_mppi/experiments/ValidatorComparison.h"
#include "cdf_mppi/ompl/CdfMppiPlanner.h"
#include "cdf_mppi/ompl/CdfStateValidityChecker.h"
#include "cdf_mppi/ompl/GuidedMppi.h"
#include "cdf_mppi/ompl/JointStateMap.h"

using namespace cdf_mppi;
namespace co = cdf_mppi::planning;
namespace ob = ::ompl::base;

namespace {

/// The paper's two-link problem, a fresh SimpleSetup each time (the grid
/// field takes half a second).
co::Problem twoLinkPaperProblem() {
  ::ompl::msg::setLogLevel(::ompl::msg::LOG_NONE);  // the status codes are the tests' subject
  return co::twoLinkProblem();
}

std::shared_ptr<co::CdfMppiPlanner> cdfMppi(const co::Problem& problem) {
  return std::dynamic_pointer_cast<co::CdfMppiPlanner>(co::makePlanner("CDF-MPPI", problem));
}

/// A parameter set by name, as a benchmark configuration would.
void set(co::CdfMppiPlanner& planner, const std::string& name, const std::string& value) {
  ASSERT_TRUE(planner.params().setParam(name, value)) << name << " = " << value;
}

/// The exact checker as the guide's test of states.
co::GuidedMppi::FreeTest freeTest(const co::Problem& problem) {
  std::shared_ptr<CollisionChecker> checker = problem.makeChecker();
  return [checker](const Eigen::VectorXd& q) { return !checker->inCollision(q); };
}

/// A configuration the exact checker finds in collision.
Eigen::VectorXd configurationInCollision(const co::Problem& problem, std::mt19937& rng) {
  const auto checker = problem.makeChecker();
  for (;;) {
    const Eigen::VectorXd q = test::randomConfiguration(*problem.robot, rng);
    if (checker->inCollision(q)) return q;
  }
}

/// Both validators at 0.001 rad on the motions, every motion the CDF
/// validator accepts re-checked by the exact checker; prints the counts.
co::ValidatorComparison compareAtFineResolution(const co::Problem& problem,
                                                const std::vector<co::Motion>& motions) {
  const co::ValidatorComparison c = co::compareMotionValidators(problem, motions, 0.001, true);
  std::printf(
      "  %d segments: CDF validator accepts %d with %zu exact checks (+%zu field "
      "certificates); DiscreteMotionValidator accepts %d with %zu exact checks (%.1fx)\n",
      c.motions, c.acceptedByCdf, c.cdfExactChecks, c.cdfCertificates, c.acceptedByDiscrete,
      c.discreteExactChecks,
      static_cast<double>(c.discreteExactChecks) / std::max<std::size_t>(1, c.cdfExactChecks));
  return c;
}

/// A window of the guide's tests: their controller, too slow to progress,
/// stalls and plans after it.
constexpr int kStallWindow = 10;

/// GuidedMppi on the problem's fields with `guide` (its window kStallWindow),
/// a test of the guide's states that calls everything free, and a controller
/// stepping 0.005 rad at most.
std::unique_ptr<co::GuidedMppi> stallingGuide(const co::Problem& problem,
                                              co::GuidedMppi::Parameters guide = {}) {
  OneStepMppi::Parameters slow = problem.parameters;
  slow.maxVelocity = 0.05;
  guide.window = kStallWindow;
  return std::make_unique<co::GuidedMppi>(problem.fields, problem.robot->lowerLimits(),
                                          problem.robot->upperLimits(), slow, guide,
                                          [](const Eigen::VectorXd&) { return true; });
}

/// Steps `mppi` from `start` toward `goal` until its first plan, a window and
/// a step at most. Returns the state it planned from; `after` gets the state
/// after that step.
Eigen::VectorXd stepUntilItPlans(co::GuidedMppi& mppi, const Eigen::VectorXd& start,
                                 const Eigen::VectorXd& goal, Eigen::VectorXd* after = nullptr) {
  mppi.reset(start, goal, 7);
  Eigen::VectorXd q = start, next, plannedFrom = start;
  for (int t = 0; t <= kStallWindow && mppi.plans() == 0; ++t) {
    plannedFrom = q;
    mppi.step(q, next);
    q = next;
  }
  if (after != nullptr) *after = q;
  return plannedFrom;
}

/// How deep q is in the problem's fields' bodies: the least field value, 0
/// where it is outside them all.
double bodiesDepth(const co::Problem& problem, const Eigen::VectorXd& q) {
  double least = 0.0;
  for (const auto& field : problem.fields)
    least = std::min(least, field->nearest(q).distance);
  return least;
}

/// The first configuration 0.1 rad deep in the fields' bodies on the straight
/// line from the problem's start to its goal (1000 steps along it).
Eigen::VectorXd deepOnTheStraightLine(const co::Problem& problem) {
  Eigen::VectorXd q = problem.start;
  for (int i = 0; i <= 1000 && bodiesDepth(problem, q) > -0.1; ++i)
    q = problem.start + (problem.goal - problem.start) * i / 1000.0;
  return q;
}

}  // namespace

// ------------------------------------------------------------------ planner

TEST(OmplCdfMppiPlanner, SolvesThePaperTwoLinkProblemInsideSimpleSetup) {
  co::Problem problem = twoLinkPaperProblem();
  auto planner = cdfMppi(problem);
  problem.setup->setPlanner(planner);
  const ob::PlannerStatus status = problem.setup->solve(10.0);
  ASSERT_EQ(status, ob::PlannerStatus::EXACT_SOLUTION) << status.asString();
  ASSERT_TRUE(problem.setup->haveExactSolutionPath());

  const auto& path = problem.setup->getSolutionPath();
  ASSERT_GE(path.getStateCount(), 2u);
  const co::JointStateMap joints(problem.setup->getStateSpace(), "test");
  const Eigen::VectorXd first = joints.configuration(path.getState(0));
  const Eigen::VectorXd last = joints.configuration(path.getState(path.getStateCount() - 1));
  EXPECT_NEAR((first - problem.start).norm(), 0.0, 1e-12);
  EXPECT_LT((last - problem.goal).norm(), problem.goalTolerance);
  // The exact checker, densely, on every segment of the returned path.
  const auto judge = problem.makeChecker();
  for (std::size_t i = 1; i < path.getStateCount(); ++i) {
    const Eigen::VectorXd a = joints.configuration(path.getState(i - 1));
    const Eigen::VectorXd b = joints.configuration(path.getState(i));
    ASSERT_TRUE(problem.robot->withinLimits(b));
    ASSERT_FALSE(judge->segmentInCollision(a, b, 0.001)) << "segment " << i << " collides";
  }
  // What the benchmark logs.
  ob::PlannerData data(problem.setup->getSpaceInformation());
  planner->getPlannerData(data);
  EXPECT_EQ(data.numVertices(), path.getStateCount());
  EXPECT_EQ(data.numEdges(), path.getStateCount() - 1);
  EXPECT_EQ(data.numStartVertices(), 1u);
  EXPECT_EQ(data.numGoalVertices(), 1u);
  EXPECT_EQ(data.properties.at("control steps INTEGER"), std::to_string(path.getStateCount() - 1));
  EXPECT_EQ(data.properties.at("field queries INTEGER"),
            std::to_string(path.getStateCount() - 1));  // one field, one query a step
  EXPECT_EQ(data.properties.at("restarts INTEGER"), "0");
  EXPECT_GT(std::stod(data.properties.at("control rate hz REAL")), 0.0);
  std::printf("  paper problem: %zu steps, length %.3f rad, %s Hz\n", path.getStateCount() - 1,
              path.length(), data.properties.at("control rate hz REAL").c_str());
}

TEST(OmplCdfMppiPlanner, EveryParameterRoundTripsThroughTheParamSet) {
  co::Problem problem = twoLinkPaperProblem();
  auto planner = cdfMppi(problem);
  const std::vector<std::pair<std::string, double>> values = {{"samples", 123},
                                                              {"time_step", 0.02},
                                                              {"max_velocity", 2.5},
                                                              {"initial_std", 0.7},
                                                              {"obstacle_angle_weight", 15},
                                                              {"goal_angle_weight", 7},
                                                              {"activation_distance", 0.8},
                                                              {"temperature", 0.05},
                                                              {"mean_filter", 0.4},
                                                              {"covariance_filter", 0.3},
                                                              {"covariance_floor", 0.002},
                                                              {"safety_rate", 4},
                                                              {"safety_margin", 0.3},
                                                              {"safety_distance", 0.03},
                                                              {"escape_window", 60},
                                                              {"escape_progress", 0.07},
                                                              {"goal_gain", 4},
                                                              {"apply_weighted_mean", 1},
                                                              {"hinge_obstacle_angle", 1},
                                                              {"degrees", 1},
                                                              {"goal_tolerance", 0.07},
                                                              {"max_steps", 777},
                                                              {"seed", 42},
                                                              {"restarts", 1},
                                                              {"guided", 1},
                                                              {"guide_window", 40},
                                                              {"guide_progress", 0.04},
                                                              {"guide_resolution", 0.02},
                                                              {"guide_waypoint_radius", 0.15},
                                                              {"guide_plan_seconds", 0.5},
                                                              {"guide_shortcuts", 30},
                                                              {"guide_field_bodies", 0},
                                                              {"guide_judge_fallback", 0}};
  std::vector<std::string> declared;
  planner->params().getParamNames(declared);
  EXPECT_EQ(declared.size(), values.size());
  for (const auto& [name, value] : values) {
    ASSERT_TRUE(planner->params().hasParam(name)) << name;
    std::ostringstream text;
    text << value;
    EXPECT_TRUE(planner->params().setParam(name, text.str())) << name;
    std::string back;
    ASSERT_TRUE(planner->params().getParam(name, back)) << name;
    EXPECT_NEAR(std::stod(back), value, 1e-9) << name << " read back as " << back;
  }
  EXPECT_EQ(planner->parameters().samples, 123);
  EXPECT_DOUBLE_EQ(planner->parameters().update.covarianceFilter, 0.3);
  EXPECT_TRUE(planner->settings().restarts);
  EXPECT_TRUE(planner->settings().guided);
  EXPECT_EQ(planner->guideParameters().window, 40);
  EXPECT_DOUBLE_EQ(planner->guideParameters().planSeconds, 0.5);
  EXPECT_FALSE(planner->guideParameters().fieldBodies);
  EXPECT_FALSE(planner->guideParameters().judgeFallback);
  // Values the controller rejects are refused and leave the parameter alone.
  EXPECT_FALSE(planner->params().setParam("samples", "0"));
  EXPECT_FALSE(planner->params().setParam("mean_filter", "1.5"));
  EXPECT_FALSE(planner->params().setParam("goal_tolerance", "-1"));
  EXPECT_FALSE(planner->params().setParam("max_steps", "0"));
  EXPECT_FALSE(planner->params().setParam("safety_rate", "-1"));
  EXPECT_FALSE(planner->params().setParam("time_step", "0"));
  EXPECT_FALSE(planner->params().setParam("guide_window", "0"));
  EXPECT_FALSE(planner->params().setParam("guide_plan_seconds", "0"));
  EXPECT_EQ(planner->parameters().samples, 123);
  EXPECT_DOUBLE_EQ(planner->parameters().update.meanFilter, 0.4);
  EXPECT_EQ(planner->guideParameters().window, 40);
  EXPECT_DOUBLE_EQ(planner->guideParameters().planSeconds, 0.5);
  // Every value is finite (OMPL's ParamSet cannot parse "inf"; the struct can hold it).
  OneStepMppi::Parameters infinite = planner->parameters();
  infinite.maxVelocity = std::numeric_limits<double>::infinity();
  EXPECT_THROW(planner->setParameters(infinite), std::invalid_argument);
}

TEST(OmplCdfMppiPlanner, SolvesAgainAfterClearAndOnRepeatedCalls) {
  co::Problem problem = twoLinkPaperProblem();
  auto planner = cdfMppi(problem);
  problem.setup->setPlanner(planner);
  ASSERT_EQ(problem.setup->solve(10.0), ob::PlannerStatus::EXACT_SOLUTION);
  const double length = problem.setup->getSolutionPath().length();
  const std::size_t states = problem.setup->getSolutionPath().getStateCount();

  // A second call on the solved query answers with the same path.
  ASSERT_EQ(planner->solve(1.0), ob::PlannerStatus::EXACT_SOLUTION);
  EXPECT_EQ(planner->statistics().steps, static_cast<long>(states - 1));

  // After clear() the same seed gives the same path again.
  problem.setup->clear();
  ASSERT_EQ(problem.setup->solve(10.0), ob::PlannerStatus::EXACT_SOLUTION);
  EXPECT_DOUBLE_EQ(problem.setup->getSolutionPath().length(), length);
  EXPECT_EQ(problem.setup->getSolutionPath().getStateCount(), states);

  // Another seed another path, still exact.
  set(*planner, "seed", "7");
  problem.setup->getProblemDefinition()->clearSolutionPaths();
  ASSERT_EQ(problem.setup->solve(10.0), ob::PlannerStatus::EXACT_SOLUTION);
  EXPECT_NE(problem.setup->getSolutionPath().length(), length);
}

TEST(OmplCdfMppiPlanner,
     StepLimitGivesTheApproximatePathToTheNearestStateAndGoesOnWhenCalledAgain) {
  co::Problem problem = twoLinkPaperProblem();
  auto planner = cdfMppi(problem);
  set(*planner, "max_steps", "20");
  problem.setup->setPlanner(planner);
  ASSERT_EQ(problem.setup->solve(10.0), ob::PlannerStatus::APPROXIMATE_SOLUTION);
  EXPECT_TRUE(problem.setup->haveSolutionPath());
  EXPECT_FALSE(problem.setup->haveExactSolutionPath());
  const auto& path = problem.setup->getSolutionPath();
  const double difference = problem.setup->getProblemDefinition()->getSolutionDifference();
  const co::JointStateMap joints(problem.setup->getStateSpace(), "test");
  EXPECT_NEAR((joints.configuration(path.getState(path.getStateCount() - 1)) - problem.goal).norm(),
              difference, 1e-9);
  EXPECT_LT(difference, (problem.start - problem.goal).norm());
  EXPECT_LE(path.getStateCount(), 21u);

  // With restarts, attempts too short for the whole detour (the paper
  // problem takes about 420 steps) each go on from the last state until the
  // goal. (Attempts of 20 steps never get there: every restart forgets the
  // policy's mean, the momentum that carries the arm around the obstacle.)
  set(*planner, "max_steps", "150");
  set(*planner, "restarts", "1");
  problem.setup->getProblemDefinition()->clearSolutionPaths();
  ASSERT_EQ(problem.setup->solve(10.0), ob::PlannerStatus::EXACT_SOLUTION);
  EXPECT_GT(planner->statistics().restarts, 0);
  ob::PlannerData data(problem.setup->getSpaceInformation());
  planner->getPlannerData(data);
  EXPECT_EQ(data.properties.at("restarts INTEGER"), std::to_string(planner->statistics().restarts));
}

TEST(OmplCdfMppiPlanner, ReportsInvalidStartsAndGoalsWithoutCrashing) {
  co::Problem problem = twoLinkPaperProblem();
  problem.setup->setPlanner(cdfMppi(problem));
  const auto space = problem.setup->getStateSpace();
  std::mt19937 rng(3);
  ob::ScopedState<> start(space), goal(space);
  const auto set = [&](const Eigen::VectorXd& s, const Eigen::VectorXd& g) {
    for (int i = 0; i < 2; ++i)
      start[i] = s[i], goal[i] = g[i];
    problem.setup->clear();
    problem.setup->setStartAndGoalStates(start, goal, problem.goalTolerance);
    return problem.setup->solve(1.0);
  };
  const Eigen::VectorXd inCollision = configurationInCollision(problem, rng);
  EXPECT_EQ(set(inCollision, problem.goal), ob::PlannerStatus::INVALID_START);
  EXPECT_EQ(set(Eigen::Vector2d(4.0, 0.0), problem.goal), ob::PlannerStatus::INVALID_START);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(set(Eigen::Vector2d(nan, 0.0), problem.goal), ob::PlannerStatus::INVALID_START);
  EXPECT_EQ(set(problem.start, Eigen::Vector2d(0.0, 3.5)), ob::PlannerStatus::INVALID_GOAL);
  EXPECT_EQ(set(problem.start, inCollision), ob::PlannerStatus::INVALID_GOAL);
  EXPECT_EQ(set(problem.start, Eigen::Vector2d(0.0, nan)), ob::PlannerStatus::INVALID_GOAL);
  // And the planner is still good for a proper query afterwards.
  EXPECT_EQ(set(problem.start, problem.goal), ob::PlannerStatus::EXACT_SOLUTION);
}

TEST(OmplCdfMppiPlanner, ReportsAMisconfigurationInsteadOfThrowing) {
  co::Problem problem = twoLinkPaperProblem();
  // A validity checker that is no CdfStateValidityChecker gives no field.
  auto si = std::make_shared<ob::SpaceInformation>(problem.setup->getStateSpace());
  si->setStateValidityChecker([](const ob::State*) { return true; });
  si->setup();
  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  pdef->setStartAndGoalStates(
      problem.setup->getProblemDefinition()->getStartState(0),
      problem.setup->getProblemDefinition()->getGoal()->as<ob::GoalState>()->getState());
  auto planner = std::make_shared<co::CdfMppiPlanner>(si);
  planner->setProblemDefinition(pdef);
  EXPECT_EQ(planner->solve(1.0), ob::PlannerStatus::ABORT);
  // Fields given to the constructor serve any checker.
  auto given = std::make_shared<co::CdfMppiPlanner>(si, problem.fields);
  given->setProblemDefinition(pdef);
  EXPECT_NE(given->solve(1.0), ob::PlannerStatus::ABORT);
}

/// OMPL's messages of one level, captured while it lives.
class CapturedMessages : public ::ompl::msg::OutputHandler {
 public:
  explicit CapturedMessages(::ompl::msg::LogLevel level)
      : level_(level), before_(::ompl::msg::getLogLevel()) {
    ::ompl::msg::useOutputHandler(this);
    ::ompl::msg::setLogLevel(level);
  }
  ~CapturedMessages() override {
    ::ompl::msg::restorePreviousOutputHandler();
    ::ompl::msg::setLogLevel(before_);
  }
  void log(const std::string& text, ::ompl::msg::LogLevel level, const char*, int) override {
    if (level == level_) text_ += text + "\n";
  }
  const std::string& text() const { return text_; }

 private:
  ::ompl::msg::LogLevel level_, before_;
  std::string text_;
};

TEST(OmplCdfMppiPlanner, WarnsOfABarrierMarginThatOneStepCanCross) {
  const co::Problem problem = twoLinkPaperProblem();
  const auto setUp = [&](const std::string& margin) {
    auto planner = co::makePlanner("CDF-MPPI+safe", problem);
    planner->setProblemDefinition(problem.setup->getProblemDefinition());
    if (!margin.empty()) {
      EXPECT_TRUE(planner->params().setParam("safety_margin", margin));
    }
    const CapturedMessages warnings(::ompl::msg::LOG_WARN);
    planner->setup();
    return warnings.text();
  };
  EXPECT_EQ(setUp("").find("safety_margin"), std::string::npos) << setUp("");
  // The two-link arm's longest step: 3 rad/s x 0.01 s x sqrt(2) = 0.042 rad,
  // which 0.05 does not leave above the barrier's 0.02 rad.
  const std::string warned = setUp("0.05");
  EXPECT_NE(warned.find("safety_margin 0.05 rad is less than safety_distance 0.02 rad plus the "
                        "longest step 0.0424264 rad"),
            std::string::npos)
      << warned;
  EXPECT_EQ(setUp("0.07").find("safety_margin"), std::string::npos) << setUp("0.07");
}

// ---------------------------------------------------------- validity checker

TEST(OmplCdfStateValidityChecker, AgreesWithTheExactCheckerAndRejectsNanAndOutOfBounds) {
  co::Problem problem = twoLinkPaperProblem();
  const ob::SpaceInformationPtr& si = problem.setup->getSpaceInformation();
  const auto& validity = *si->getStateValidityChecker();
  const co::JointStateMap joints(si->getStateSpace(), "test");
  co::CdfStateValidityChecker shortcut(si, problem.makeChecker(), problem.fields, {true});
  const auto judge = problem.makeChecker();
  std::mt19937 rng(5);
  ob::State* s = si->allocState();
  int colliding = 0, clearanceAgrees = 0, clear = 0;
  for (int i = 0; i < 2000; ++i) {
    const Eigen::VectorXd q = test::randomConfiguration(*problem.robot, rng);
    joints.toState(q, s);
    const bool free = !judge->inCollision(q);
    ASSERT_EQ(validity.isValid(s), free);
    ASSERT_EQ(shortcut.isValid(s), free);
    colliding += !free;
    const double c = validity.clearance(s);
    if (std::abs(c) > 0.01) ++clear, clearanceAgrees += (c > 0) == free;
  }
  EXPECT_GT(colliding, 50);
  EXPECT_EQ(clearanceAgrees, clear);             // the field's sign is the checker's
  EXPECT_LT(shortcut.exactChecks(), 2000u / 2);  // most states are certified
  joints.toState(Eigen::Vector2d(std::numeric_limits<double>::quiet_NaN(), 0.0), s);
  EXPECT_FALSE(validity.isValid(s));
  EXPECT_FALSE(shortcut.isValid(s));
  EXPECT_EQ(validity.clearance(s), 0.0);
  joints.toState(Eigen::Vector2d(3.5, 0.0), s);
  EXPECT_FALSE(validity.isValid(s));
  si->freeState(s);
}

// ----------------------------------------------------------- motion validator

TEST(OmplCdfMotionValidator, TwoLinkNeverAcceptsACollidingSegmentAndChecksFarLess) {
  const co::Problem problem = twoLinkPaperProblem();
  const co::ValidatorComparison c =
      compareAtFineResolution(problem, co::randomMotions(problem, 3000, 1.0, 11));
  EXPECT_EQ(c.unsound, 0);
  EXPECT_GT(c.motions - c.acceptedByCdf, 100);  // the set has colliding segments
  EXPECT_GT(c.acceptedByCdf, 1000);             // and free ones
  // Both are discrete at 0.001 rad near the obstacles: they agree but for
  // collisions thinner than the resolution.
  EXPECT_LE(std::abs(c.acceptedByCdf - c.acceptedByDiscrete), 3);
  EXPECT_LT(3 * c.cdfExactChecks, c.discreteExactChecks);
}

TEST(OmplCdfMotionValidator, LastValidStateIsFreeAndOnTheSegment) {
  const co::Problem problem = twoLinkPaperProblem();
  const ob::SpaceInformationPtr& si = problem.setup->getSpaceInformation();
  const auto validator = co::makeCdfMotionValidator(problem, 0.001);
  const auto judge = problem.makeChecker();
  const co::JointStateMap joints(si->getStateSpace(), "test");
  ob::State *a = si->allocState(), *b = si->allocState(), *last = si->allocState();
  int invalid = 0;
  for (const co::Motion& s : co::randomMotions(problem, 500, 2.0, 12)) {
    joints.toState(s.from, a);
    joints.toState(s.to, b);
    std::pair<ob::State*, double> lastValid(last, -1.0);
    if (validator->checkMotion(a, b, lastValid)) continue;
    ++invalid;
    ASSERT_GE(lastValid.second, 0.0);
    ASSERT_LT(lastValid.second, 1.0);
    const Eigen::VectorXd q = joints.configuration(last);
    EXPECT_NEAR((q - (s.from + lastValid.second * (s.to - s.from))).norm(), 0.0, 1e-9);
    EXPECT_FALSE(judge->segmentInCollision(s.from, q, 0.001));
  }
  EXPECT_GT(invalid, 20);
  // A non-finite end is an invalid motion, not a crash.
  joints.toState(Eigen::Vector2d(std::numeric_limits<double>::quiet_NaN(), 0.0), b);
  EXPECT_FALSE(validator->checkMotion(a, b));
  si->freeState(a);
  si->freeState(b);
  si->freeState(last);
}

TEST(OmplCdfMotionValidator, PandaNeverAcceptsACollidingSegmentAndChecksFarLess) {
  // The small contact library (seconds to build) and Scenario 1's cross:
  // the motion validator's certificates come from the workspace bound, which
  // does not depend on the library's resolution.
  ::ompl::msg::setLogLevel(::ompl::msg::LOG_NONE);
  auto robot = std::make_shared<const RobotModel>(test::panda());
  co::ProblemOptions options;
  options.library = std::make_shared<const ContactLibrary>(
      ContactLibrary::build(*robot, ContactLibrary::Options::small()));
  const co::Problem problem = co::pandaProblem(1, 0, options);
  ASSERT_EQ(problem.fields.size(), 2u);  // the cross and the robot itself
  const co::ValidatorComparison c =
      compareAtFineResolution(problem, co::randomMotions(problem, 300, 0.5, 13));
  EXPECT_EQ(c.unsound, 0);
  EXPECT_GT(c.motions - c.acceptedByCdf, 10);
  EXPECT_GT(c.acceptedByCdf, 100);
  EXPECT_LE(std::abs(c.acceptedByCdf - c.acceptedByDiscrete), 3);
  EXPECT_LT(3 * c.cdfExactChecks, c.discreteExactChecks);
}

// ------------------------------------------------------------------ factory

TEST(OmplProblemFactory, MakesEveryPlannerByNameAndRefusesUnknownOnes) {
  const co::Problem problem = twoLinkPaperProblem();
  for (const std::string& name : co::benchmarkPlannerNames()) {
    const ob::PlannerPtr planner =
        co::plannerAllocator(name, problem)(problem.setup->getSpaceInformation());
    ASSERT_TRUE(planner) << name;
    EXPECT_EQ(planner->getName(), name == "BITstar" ? "kBITstar" : name);
  }
  EXPECT_THROW(co::makePlanner("RRT*", problem), Error);
  EXPECT_THROW(co::namedProblem("panda_s3", 0, {}), Error);
  EXPECT_THROW(co::namedProblem("panda_s1", 0, {}), Error);  // no contact library
}

TEST(OmplProblemFactory, ProjectionPlannersWorkOnTheTwoDimensionalSpace) {
  // OMPL 1.5.2's own default projection for 2 dimensions overruns its
  // output (KPIECE1 aborts); the factory registers a working one.
  co::Problem problem = twoLinkPaperProblem();
  problem.setup->setPlanner(co::makePlanner("KPIECE1", problem));
  ASSERT_EQ(problem.setup->solve(5.0), ob::PlannerStatus::EXACT_SOLUTION);
  EXPECT_TRUE(problem.setup->getSolutionPath().check());
}

TEST(OmplProblemFactory, TwoLinkTrialsAreFreeAndReproducible) {
  ::ompl::msg::setLogLevel(::ompl::msg::LOG_NONE);
  const co::Problem a = co::twoLinkProblem(4), b = co::twoLinkProblem(4);
  EXPECT_EQ(a.start, b.start);
  EXPECT_EQ(a.goal, b.goal);
  const auto judge = a.makeChecker();
  EXPECT_FALSE(judge->inCollision(a.start));
  EXPECT_FALSE(judge->inCollision(a.goal));
  EXPECT_GT((a.goal - a.start).norm(), a.goalTolerance);
  EXPECT_NE(a.start, co::twoLinkProblem(5).start);
}

// Too slow to make progress, the controller stalls by construction after one
// window: GuidedMppi then plans from where the arm is to the goal and steers
// at the guide's first vertex. The guide is free by the exact checker, ends at
// the goal, and is the same for the same seed.
TEST(OmplGuidedMppi, PlansAFreeGuideAtAStallAndSteersAtIt) {
  const co::Problem problem = twoLinkPaperProblem();
  OneStepMppi::Parameters slow = problem.parameters;
  slow.maxVelocity = 0.05;  // 0.005 rad in a window of 10 steps
  co::GuidedMppi::Parameters guide;
  guide.window = 10;
  const auto checker = problem.makeChecker();
  std::vector<std::vector<Eigen::VectorXd>> guides;
  for (int run = 0; run < 2; ++run) {
    co::GuidedMppi mppi(problem.fields, problem.robot->lowerLimits(), problem.robot->upperLimits(),
                        slow, guide, freeTest(problem));
    mppi.reset(problem.start, problem.goal, 7);
    Eigen::VectorXd q = problem.start, next;
    for (int t = 0; t <= guide.window; ++t) {
      EXPECT_EQ(mppi.plans(), 0) << "step " << t;
      mppi.step(q, next);
      q = next;
    }
    ASSERT_EQ(mppi.plans(), 1);
    ASSERT_EQ(mppi.guides(), 1);
    const std::vector<Eigen::VectorXd>& w = mppi.waypoints();
    ASSERT_FALSE(w.empty());
    EXPECT_LT((w.back() - problem.goal).norm(), 1e-12);
    Eigen::VectorXd from = problem.start;  // near it: the plan began one step back
    for (const Eigen::VectorXd& to : w) {
      for (int i = 1; i <= 200; ++i)
        EXPECT_FALSE(checker->inCollision(from + (to - from) * i / 200.0));
      from = to;
    }
    guides.push_back(w);
    // The next step passes the vertices within reach and steers at the next.
    std::size_t k = 0;
    while (k < w.size() && (w[k] - q).norm() < guide.waypointRadius)
      ++k;
    const Eigen::VectorXd target = k < w.size() ? w[k] : problem.goal;
    mppi.step(q, next);
    EXPECT_LT((mppi.controller().goalDirection() - (target - q)).norm(), 1e-12);
  }
  ASSERT_EQ(guides[0].size(), guides[1].size());
  for (std::size_t i = 0; i < guides[0].size(); ++i)
    EXPECT_EQ(guides[0][i], guides[1][i]);
}

// With a test that calls everything free, the guide is the straight line
// to the goal, through the fields' bodies, unless they judge it too: then
// its vertices and its segments (at 200 points) are outside them.
TEST(OmplGuidedMppi, AGuideKeepsOutOfTheFieldsBodies) {
  const co::Problem problem = twoLinkPaperProblem();
  co::GuidedMppi::Parameters guide;
  for (const bool fieldBodies : {false, true}) {
    guide.fieldBodies = fieldBodies;
    const auto mppi = stallingGuide(problem, guide);
    Eigen::VectorXd q;
    stepUntilItPlans(*mppi, problem.start, problem.goal, &q);
    ASSERT_EQ(mppi->guides(), 1);
    const std::vector<Eigen::VectorXd>& w = mppi->waypoints();
    int inside = 0;
    Eigen::VectorXd from = q;
    for (const Eigen::VectorXd& to : w) {
      for (int i = 0; i <= 200; ++i)
        inside += bodiesDepth(problem, from + (to - from) * i / 200.0) < 0;
      from = to;
    }
    if (fieldBodies) {
      EXPECT_EQ(inside, 0);
      EXPECT_GT(w.size(), 1u);
    } else {
      EXPECT_EQ(w.size(), 1u);  // the goal, straight
      EXPECT_GT(inside, 0);
    }
  }
}

// An arm the barrier let into the fields' bodies (the judge, here, calls
// everything free) still gets a guide: it leads out, no vertex deeper in the
// bodies than where it starts, and ends at the goal, outside them.
TEST(OmplGuidedMppi, AGuideLeadsOutOfTheFieldsBodiesNoDeeperThanItStarts) {
  const co::Problem problem = twoLinkPaperProblem();
  const Eigen::VectorXd start = deepOnTheStraightLine(problem);
  ASSERT_LT(bodiesDepth(problem, start), -0.1 + 0.01);
  co::GuidedMppi::Parameters guide;
  guide.judgeFallback = false;  // the guide by the bodies' own rule, not the judge's
  const auto mppi = stallingGuide(problem, guide);
  const Eigen::VectorXd plannedFrom = stepUntilItPlans(*mppi, start, problem.goal);
  ASSERT_EQ(mppi->plans(), 1);
  ASSERT_EQ(mppi->guides(), 1);
  const double startDepth = bodiesDepth(problem, plannedFrom);
  EXPECT_LT(startDepth, -0.05);
  const std::vector<Eigen::VectorXd>& w = mppi->waypoints();
  for (const Eigen::VectorXd& vertex : w)
    EXPECT_GE(bodiesDepth(problem, vertex), startDepth);
  EXPECT_LT((w.back() - problem.goal).norm(), 1e-12);
  EXPECT_EQ(bodiesDepth(problem, w.back()), 0.0);
}

// A goal inside the fields' bodies (the judge, here, calls everything free)
// has no guide outside them; with the judge's fallback the guide is the one
// by the judge alone, straight to the goal, and so are the episode's later
// plans; without it there is none.
TEST(OmplGuidedMppi, WhereTheBodiesCloseTheWayTheGuideIsTheJudges) {
  const co::Problem problem = twoLinkPaperProblem();
  const Eigen::VectorXd goal = deepOnTheStraightLine(problem);
  ASSERT_LT(bodiesDepth(problem, goal), -0.05);
  co::GuidedMppi::Parameters guide;
  for (const bool fallback : {false, true}) {
    guide.judgeFallback = fallback;
    const auto mppi = stallingGuide(problem, guide);
    stepUntilItPlans(*mppi, problem.start, goal);
    ASSERT_EQ(mppi->plans(), 1);
    EXPECT_EQ(mppi->guides(), fallback ? 1 : 0);
    EXPECT_EQ(mppi->plansByJudgeAlone(), fallback);  // and so the episode's later plans
    if (fallback) {
      ASSERT_EQ(mppi->waypoints().size(), 1u);
      EXPECT_EQ(mppi->waypoints().front(), goal);
      mppi->reset(problem.start, goal, 7);
      EXPECT_FALSE(mppi->plansByJudgeAlone());
    }
  }
}

// The space's checker refuses the first motions CDF-MPPI+guided asks: the
// controller goes on from where it is instead of restarting (which would drop
// its guide), and the refusals are reported with the run's properties.
TEST(OmplGuidedMppi, GoesOnAfterARefusedStepWithoutARestart) {
  co::Problem problem = twoLinkPaperProblem();
  const ob::SpaceInformationPtr si = problem.setup->getSpaceInformation();
  struct Refusing : ob::MotionValidator {
    Refusing(const ob::SpaceInformationPtr& si, ob::MotionValidatorPtr inner)
        : ob::MotionValidator(si), inner(std::move(inner)) {}
    bool checkMotion(const ob::State* a, const ob::State* b) const override {
      return refusals-- <= 0 && inner->checkMotion(a, b);
    }
    bool checkMotion(const ob::State* a, const ob::State* b,
                     std::pair<ob::State*, double>& lastValid) const override {
      return refusals-- <= 0 && inner->checkMotion(a, b, lastValid);
    }
    ob::MotionValidatorPtr inner;
    mutable int refusals = 3;
  };
  si->setMotionValidator(std::make_shared<Refusing>(si, si->getMotionValidator()));
  const auto planner =
      std::dynamic_pointer_cast<co::CdfMppiPlanner>(co::makePlanner("CDF-MPPI+guided", problem));
  problem.setup->setPlanner(planner);
  ASSERT_EQ(problem.setup->solve(10.0), ob::PlannerStatus::EXACT_SOLUTION);
  EXPECT_EQ(planner->statistics().restarts, 0);
  EXPECT_EQ(planner->statistics().refusedSteps, 3);
  ob::PlannerData data(si);
  planner->getPlannerData(data);
  EXPECT_EQ(data.properties.at("refused steps INTEGER"), "3");
  // Refused before any guide: the controller's own steps, none along a guide.
  EXPECT_EQ(data.properties.at("guide steps INTEGER"), "0");
}

// After a refused step the guided controller goes straight at its guide's
// vertex, a controller step at a time, not where its barrier (which sees only
// the fields' bodies) would steer it; without a refusal the step is the
// controller's.
TEST(OmplGuidedMppi, AfterARefusedStepTheArmGoesStraightAlongTheGuide) {
  const co::Problem problem = twoLinkPaperProblem();
  co::GuidedMppi::Parameters guide;
  guide.waypointRadius = 0.001;  // the first vertex stays the one steered at
  const auto mppi = stallingGuide(problem, guide);
  Eigen::VectorXd q;
  stepUntilItPlans(*mppi, problem.start, problem.goal, &q);
  ASSERT_EQ(mppi->guides(), 1);
  const Eigen::VectorXd vertex = mppi->waypoints().front();
  const OneStepMppi::Parameters& p = mppi->controller().parameters();
  const double length = p.maxVelocity * p.timeStep;
  ASSERT_GT((vertex - q).norm(), guide.waypointRadius + 4 * length);
  Eigen::VectorXd next;
  mppi->step(q, next);
  EXPECT_EQ(mppi->guideSteps(), 0);
  mppi->stepRefused();  // the arm stays at q
  for (int i = 1; i <= 3; ++i) {
    mppi->step(q, next);
    EXPECT_EQ(mppi->guideSteps(), i);
    EXPECT_LT((next - q - length * (vertex - q).normalized()).norm(), 1e-12);
    q = next;
  }
}

TEST(OmplGuidedMppi, RejectsBadParametersAndAnEscapeOfItsOwn) {
  const co::Problem problem = twoLinkPaperProblem();
  const auto make = [&](OneStepMppi::Parameters p, co::GuidedMppi::Parameters g) {
    co::GuidedMppi(problem.fields, problem.robot->lowerLimits(), problem.robot->upperLimits(), p, g,
                   freeTest(problem));
  };
  OneStepMppi::Parameters escaping = problem.parameters;
  escaping.escapeWindow = 50;
  EXPECT_THROW(make(escaping, {}), Error);
  co::GuidedMppi::Parameters g;
  g.window = 0;
  EXPECT_THROW(make(problem.parameters, g), Error);
  g = {};
  g.planSeconds = std::nan("");
  EXPECT_THROW(make(problem.parameters, g), Error);
  EXPECT_THROW(co::GuidedMppi(problem.fields, problem.robot->lowerLimits(),
                              problem.robot->upperLimits(), problem.parameters, {}, nullptr),
               Error);
  EXPECT_NO_THROW(make(problem.parameters, {}));
}

// Two-link trial 185 of bench_two_link's draws is one of the paper method's
// three step limits in 500, a symmetric trap at the start. With the barrier
// and the arrival but no escape the planner stays in it for its 1000 steps;
// guided, it plans its way out and arrives. With the escape on as well,
// guided is a misconfiguration, reported.
TEST(OmplCdfMppiPlanner, GuidedLeavesATrapTheReactiveLawStaysIn) {
  ::ompl::msg::setLogLevel(::ompl::msg::LOG_NONE);
  co::Problem problem = co::twoLinkProblem(185);
  problem.parameters = co::withExtensions(problem.parameters);
  problem.parameters.escapeWindow = 0;
  auto planner = cdfMppi(problem);
  problem.setup->setPlanner(planner);
  EXPECT_NE(problem.setup->solve(10.0), ob::PlannerStatus::EXACT_SOLUTION);
  EXPECT_EQ(planner->statistics().steps, 1000);
  set(*planner, "guided", "1");
  problem.setup->getProblemDefinition()->clearSolutionPaths();
  ASSERT_EQ(problem.setup->solve(10.0), ob::PlannerStatus::EXACT_SOLUTION);
  EXPECT_LT(planner->statistics().steps, 1000);
  EXPECT_TRUE(problem.setup->getSolutionPath().check());
  set(*planner, "escape_window", "50");
  problem.setup->getProblemDefinition()->clearSolutionPaths();
  EXPECT_EQ(problem.setup->solve(1.0), ob::PlannerStatus::ABORT);
}
