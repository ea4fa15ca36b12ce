// validator_bench: state validity and motion checks per second through one
// shared CdfStateValidityChecker / CdfMotionValidator, from 1 and 2 threads
// (Google Benchmark). Each thread checks with its own clone of the exact
// checker, so two threads should come near twice the rate of one on a
// 2-core machine; a common lock would hold them at one.
//   build/bin/validator_bench [--benchmark_filter=Panda]
// The Panda problem is scenario 1, trial 0, its library cache/panda_small.cdflib
// (built there when missing; the validity checks do not use the field).
#include <benchmark/benchmark.h>

#include <ompl/base/ScopedState.h>
#include <random>
#include <vector>

#include "ProgramSupport.h"
#include "cdf_mppi/experiments/ProblemFactory.h"
#include "cdf_mppi/ompl/JointStateMap.h"

using namespace cdf_mppi;
namespace co = cdf_mppi::planning;
namespace ob = ::ompl::base;

namespace {

const co::Problem& twoLink() {
  static const co::Problem problem = co::twoLinkProblem();
  return problem;
}

const co::Problem& panda() {
  static const co::Problem problem = [] {
    auto robot = std::make_shared<const RobotModel>(bench::loadRobot("panda"));
    co::ProblemOptions options;
    options.library =
        bench::cachedLibrary(*robot, bench::defaultLibraryPath(*robot, "small"), "small", 2);
    return co::pandaProblem(1, 0, options);
  }();
  return problem;
}

/// This thread's states: uniform in the joint limits, drawn from its own seed.
std::vector<ob::ScopedState<>> randomStates(const co::Problem& problem, int thread, int count) {
  const ob::SpaceInformationPtr& si = problem.setup->getSpaceInformation();
  const co::JointStateMap joints(si->getStateSpace(), "validator_bench");
  std::mt19937_64 rng(17 + static_cast<unsigned>(thread));
  std::vector<ob::ScopedState<>> states;
  for (int i = 0; i < count; ++i) {
    Eigen::VectorXd q(joints.dimension());
    for (Eigen::Index j = 0; j < q.size(); ++j)
      q[j] = std::uniform_real_distribution<double>(joints.lower()[j], joints.upper()[j])(rng);
    states.emplace_back(si);
    joints.toState(q, states.back().get());
  }
  return states;
}

void validityChecks(benchmark::State& state, const co::Problem& problem) {
  const ob::StateValidityChecker& validity =
      *problem.setup->getSpaceInformation()->getStateValidityChecker();
  const auto states = randomStates(problem, state.thread_index(), 256);
  std::size_t i = 0;
  for (auto _ : state)
    benchmark::DoNotOptimize(validity.isValid(states[i++ % states.size()].get()));
  state.SetItemsProcessed(state.iterations());
}

void motionChecks(benchmark::State& state, const co::Problem& problem) {
  static const auto validator = co::makeCdfMotionValidator(problem, 0.01);
  const auto states = randomStates(problem, state.thread_index(), 256);
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(validator->checkMotion(states[i % states.size()].get(),
                                                    states[(i + 1) % states.size()].get()));
    ++i;
  }
  state.SetItemsProcessed(state.iterations());
}

void TwoLinkValidity(benchmark::State& state) {
  validityChecks(state, twoLink());
}
void PandaValidity(benchmark::State& state) {
  validityChecks(state, panda());
}
void PandaMotions(benchmark::State& state) {
  motionChecks(state, panda());
}

}  // namespace

BENCHMARK(TwoLinkValidity)->Threads(1)->Threads(2)->UseRealTime();
BENCHMARK(PandaValidity)->Threads(1)->Threads(2)->UseRealTime();
BENCHMARK(PandaMotions)->Threads(1)->Threads(2)->UseRealTime();

BENCHMARK_MAIN();
