// The OMPL face under threads: the validity checker and the motion validator
// shared by several threads give the exact checker's verdicts, and OMPL's
// ParallelPlan runs CDF-MPPI and RRTConnect instances on one
// SpaceInformation. Built under ThreadSanitizer too (CDF_MPPI_SANITIZE=thread).
#include <gtest/gtest.h>

#include <ompl/base/ScopedState.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/tools/multiplan/ParallelPlan.h>
#include <ompl/util/Console.h>
#include <atomic>
#include <random>
#include <thread>
#include <vector>

#include "TestRobots.h"
#include "cdf_mppi/experiments/ProblemFactory.h"
#include "cdf_mppi/ompl/CdfMotionValidator.h"
#include "cdf_mppi/ompl/CdfMppiPlanner.h"
#include "cdf_mppi/ompl/JointStateMap.h"

using namespace cdf_mppi;
namespace co = cdf_mppi::planning;
namespace ob = ::ompl::base;
namespace og = ::ompl::geometric;

namespace {

constexpr int kThreads = 4;

/// Runs `work(thread index)` on kThreads threads at once.
template <class Work>
void onThreads(Work work) {
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t)
    threads.emplace_back(work, t);
  for (std::thread& thread : threads)
    thread.join();
}

}  // namespace

TEST(Threads, SharedValidatorsGiveTheExactVerdictsFromEveryThread) {
  ::ompl::msg::setLogLevel(::ompl::msg::LOG_NONE);
  const co::Problem problem = co::twoLinkProblem();
  const ob::SpaceInformationPtr& si = problem.setup->getSpaceInformation();
  const ob::StateValidityChecker& validity = *si->getStateValidityChecker();
  const co::CdfMotionValidator motions(si, problem.makeChecker(), problem.fields, 0.001);
  const co::JointStateMap joints(si->getStateSpace(), "test");
  std::atomic<int> wrongStates{0}, wrongMotions{0}, colliding{0};
  onThreads([&](int t) {
    const auto judge = problem.makeChecker();  // this thread's own reference
    std::mt19937 rng(100 + t);
    ob::ScopedState<> a(si), b(si);
    for (int i = 0; i < 300; ++i) {
      const Eigen::VectorXd p = test::randomConfiguration(*problem.robot, rng);
      const Eigen::VectorXd q = test::randomConfiguration(*problem.robot, rng);
      joints.toState(p, a.get());
      joints.toState(q, b.get());
      const bool free = !judge->inCollision(q);
      colliding += !free;
      wrongStates += validity.isValid(b.get()) != free;
      // A motion from a free state that the validator accepts must be free.
      if (!judge->inCollision(p) && motions.checkMotion(a.get(), b.get()))
        wrongMotions += judge->segmentInCollision(p, q, 0.001);
    }
  });
  EXPECT_GT(colliding.load(), 20);  // the two circles are small
  EXPECT_EQ(wrongStates.load(), 0);
  EXPECT_EQ(wrongMotions.load(), 0);
  EXPECT_EQ(motions.getValidMotionCount() + motions.getInvalidMotionCount(),
            motions.getCheckedMotionCount());
}

TEST(Threads, ParallelPlanRunsCdfMppiAndRrtConnectOnOneSpaceInformation) {
  ::ompl::msg::setLogLevel(::ompl::msg::LOG_NONE);
  const co::Problem problem = co::twoLinkProblem();
  const ob::SpaceInformationPtr& si = problem.setup->getSpaceInformation();
  problem.setup->setup();
  const ob::ProblemDefinitionPtr pdef = problem.setup->getProblemDefinition();
  ::ompl::tools::ParallelPlan parallel(pdef);
  for (int seed = 1; seed <= 2; ++seed) {
    auto mppi = std::dynamic_pointer_cast<co::CdfMppiPlanner>(co::makePlanner("CDF-MPPI", problem));
    ASSERT_TRUE(mppi->params().setParam("seed", std::to_string(seed)));
    ASSERT_TRUE(mppi->params().setParam("restarts", "1"));
    parallel.addPlanner(mppi);
    parallel.addPlanner(std::make_shared<og::RRTConnect>(si));
  }
  // Every planner runs to the end (no hybridisation): each adds its solution.
  const ob::PlannerStatus status = parallel.solve(5.0, 4, 4, false);
  ASSERT_EQ(status, ob::PlannerStatus::EXACT_SOLUTION) << status.asString();
  const std::vector<ob::PlannerSolution>& solutions = pdef->getSolutions();
  EXPECT_GE(solutions.size(), 2u);
  const auto judge = problem.makeChecker();
  const co::JointStateMap joints(si->getStateSpace(), "test");
  bool fromCdfMppi = false;
  for (const ob::PlannerSolution& solution : solutions) {
    const auto& path = static_cast<const og::PathGeometric&>(*solution.path_);
    fromCdfMppi = fromCdfMppi || solution.plannerName_ == "CDF-MPPI";
    for (std::size_t i = 1; i < path.getStateCount(); ++i)
      ASSERT_FALSE(judge->segmentInCollision(joints.configuration(path.getState(i - 1)),
                                             joints.configuration(path.getState(i)), 0.001))
          << solution.plannerName_ << " segment " << i;
  }
  EXPECT_TRUE(fromCdfMppi);
}
