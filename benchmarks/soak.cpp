// soak: plans many problems in one process with CdfMppiPlanner, as a
// long-running application would, and prints its resident memory at the
// start, after a warm-up and at the end; fails when the memory grew by more
// than --max-growth after the warm-up.
//
//   soak --two-link 9000 --panda 1000     (10 000 problems, some minutes)
//
// Every problem is a new random free start and goal on the same robot and
// obstacles (the paper's two circles; the Panda's scenario 1 cross), solved
// from a cleared planner through the problem's SimpleSetup.
#include <ompl/base/ScopedState.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/util/Console.h>
#include <unistd.h>
#include <boost/program_options.hpp>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <random>

#include "ProgramSupport.h"
#include "cdf_mppi/Error.h"
#include "cdf_mppi/experiments/ProblemFactory.h"
#include "cdf_mppi/ompl/JointStateMap.h"

using namespace cdf_mppi;
namespace co = cdf_mppi::planning;
namespace ob = ::ompl::base;
namespace po = boost::program_options;

namespace {

/// Resident set size of this process (MiB), from /proc/self/statm.
double residentMiB() {
  std::ifstream statm("/proc/self/statm");
  long pages = 0, resident = 0;
  statm >> pages >> resident;
  return static_cast<double>(resident) * static_cast<double>(sysconf(_SC_PAGESIZE)) / (1 << 20);
}

/// Random free queries on one problem, planned from a cleared planner.
class QueryStream {
 public:
  QueryStream(co::Problem& problem, double seconds, std::uint64_t seed)
      : problem_(problem),
        checker_(problem.makeChecker()),
        joints_(problem.setup->getStateSpace(), "soak"),
        rng_(seed),
        seconds_(seconds) {
    problem_.setup->setPlanner(co::makePlanner("CDF-MPPI", problem_));
  }

  void plan(int count) {
    ::ompl::geometric::SimpleSetup& setup = *problem_.setup;
    ob::ScopedState<> start(setup.getStateSpace()), goal(setup.getStateSpace());
    for (int i = 0; i < count; ++i) {
      joints_.toState(sampleFreeConfiguration(*checker_, rng_), start.get());
      joints_.toState(sampleFreeConfiguration(*checker_, rng_), goal.get());
      setup.clear();
      setup.setStartAndGoalStates(start, goal, problem_.goalTolerance);
      solved_ += setup.solve(seconds_) == ob::PlannerStatus::EXACT_SOLUTION;
      ++planned_;
    }
  }
  int planned() const { return planned_; }
  int solved() const { return solved_; }

 private:
  co::Problem& problem_;
  std::unique_ptr<CollisionChecker> checker_;
  co::JointStateMap joints_;
  std::mt19937_64 rng_;
  double seconds_;
  int planned_ = 0, solved_ = 0;
};

}  // namespace

int main(int argc, char** argv) {
  int twoLink = 9000, panda = 1000;
  double seconds = 1.0, maxGrowth = 0.05;
  std::uint64_t seed = 1;
  std::string libraryPath;
  po::options_description desc("soak options");
  desc.add_options()("help", "show this help")("two-link", po::value(&twoLink)->default_value(9000),
                                               "two-link problems")(
      "panda", po::value(&panda)->default_value(1000), "Panda problems (scenario 1's cross)")(
      "time", po::value(&seconds)->default_value(1.0), "seconds per solve")(
      "seed", po::value(&seed)->default_value(1), "seed of the starts and goals")(
      "max-growth", po::value(&maxGrowth)->default_value(0.05),
      "largest allowed growth of resident memory after the warm-up (0.05: 5 %)")(
      "library", po::value(&libraryPath)->default_value("cache/panda_full.cdflib"),
      "Panda contact library (built there if missing or stale)");
  try {
    const std::optional<po::variables_map> vm = bench::parseCommandLine(argc, argv, desc);
    if (!vm) return 0;  // --help
    if (twoLink < 0 || panda < 0 || twoLink + panda == 0)
      throw Error("--two-link and --panda must not be negative, and not both 0");
    ::ompl::msg::setLogLevel(::ompl::msg::LOG_ERROR);
    co::ProblemOptions options;
    options.seed = seed;
    co::Problem twoLinkProblem = co::twoLinkProblem(-1, options);
    std::optional<co::Problem> pandaProblem;
    if (panda > 0) {
      const RobotModel robot = bench::loadRobot("panda");
      options.library = bench::cachedLibrary(robot, libraryPath, "full", 2);
      pandaProblem = co::pandaProblem(1, 0, options);
    }
    // Ten rounds, each a tenth of both kinds; the first round is the warm-up
    // (the allocator's pools and the planners' buffers reach their size).
    QueryStream twoLinkQueries(twoLinkProblem, seconds, seed);
    std::optional<QueryStream> pandaQueries;
    if (pandaProblem) pandaQueries.emplace(*pandaProblem, seconds, seed + 1);
    const double atStart = residentMiB();
    double atWarmUp = 0.0;
    constexpr int kRounds = 10;
    for (int round = 0; round < kRounds; ++round) {
      const auto share = [&](int count) {
        return count * (round + 1) / kRounds - count * round / kRounds;
      };
      twoLinkQueries.plan(share(twoLink));
      if (pandaQueries) pandaQueries->plan(share(panda));
      if (round == 0) atWarmUp = residentMiB();
      std::fprintf(stderr, "  round %d / %d: %d problems, %.1f MiB resident\n", round + 1, kRounds,
                   twoLinkQueries.planned() + (pandaQueries ? pandaQueries->planned() : 0),
                   residentMiB());
    }
    const double atEnd = residentMiB();
    const double growth = atEnd / atWarmUp - 1.0;
    std::printf("planned %d two-link problems (%d solved) and %d Panda problems (%d solved)\n",
                twoLinkQueries.planned(), twoLinkQueries.solved(),
                pandaQueries ? pandaQueries->planned() : 0,
                pandaQueries ? pandaQueries->solved() : 0);
    std::printf(
        "resident memory: %.1f MiB at the start, %.1f MiB after the first tenth, %.1f MiB "
        "at the end: %+.1f %% after the warm-up (allowed %+.1f %%)\n",
        atStart, atWarmUp, atEnd, 100 * growth, 100 * maxGrowth);
    return growth <= maxGrowth ? 0 : 1;
  } catch (const std::exception& e) {
    std::cerr << "soak: " << e.what() << "\n";
    return 1;
  }
}
