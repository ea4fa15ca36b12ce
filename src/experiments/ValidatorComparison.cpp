#include "cdf_mppi/experiments/ValidatorComparison.h"

#include <ompl/base/DiscreteMotionValidator.h>
#include <ompl/base/SpaceInformation.h>
#include <algorithm>
#include <chrono>
#include <random>

#include "cdf_mppi/Error.h"
#include "cdf_mppi/collision/CollisionChecker.h"
#include "cdf_mppi/ompl/CdfMotionValidator.h"
#include "cdf_mppi/ompl/CdfStateValidityChecker.h"
#include "cdf_mppi/ompl/JointStateMap.h"

namespace cdf_mppi::planning {

std::vector<Motion> randomMotions(const Problem& problem, int count, double maxLength,
                                  std::uint64_t seed) {
  const auto checker = problem.makeChecker();
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<Motion> motions;
  motions.reserve(static_cast<std::size_t>(std::max(count, 0)));
  while (static_cast<int>(motions.size()) < count) {
    Eigen::VectorXd from = sampleFreeConfiguration(*checker, rng);
    Eigen::VectorXd direction(from.size());
    for (Eigen::Index i = 0; i < direction.size(); ++i)
      direction[i] = normal(rng);
    Eigen::VectorXd to =
        problem.robot->clampToLimits(from + maxLength * unit(rng) * direction.normalized());
    motions.push_back({std::move(from), std::move(to)});
  }
  return motions;
}

ValidatorComparison compareMotionValidators(const Problem& problem,
                                            const std::vector<Motion>& motions, double resolution,
                                            bool verify,
                                            const std::function<void(double)>& progress) {
  using Clock = std::chrono::steady_clock;
  const auto seconds = [](Clock::time_point begin) {
    return std::chrono::duration<double>(Clock::now() - begin).count();
  };
  const ::ompl::base::SpaceInformationPtr& si = problem.setup->getSpaceInformation();
  const auto* validity =
      dynamic_cast<const CdfStateValidityChecker*>(si->getStateValidityChecker().get());
  if (validity == nullptr)
    throw Error(
        "compareMotionValidators: the problem's validity checker is not a "
        "CdfStateValidityChecker");
  const double savedFraction = si->getStateValidityCheckingResolution();
  si->setStateValidityCheckingResolution(resolution / si->getMaximumExtent());
  si->setup();
  const auto cdf =
      std::dynamic_pointer_cast<CdfMotionValidator>(makeCdfMotionValidator(problem, resolution));
  const ::ompl::base::DiscreteMotionValidator discrete(si);
  const auto judge = verify ? problem.makeChecker() : nullptr;

  const JointStateMap joints(si->getStateSpace(), "compareMotionValidators");
  ::ompl::base::State *a = si->allocState(), *b = si->allocState();
  ValidatorComparison c;
  for (const Motion& m : motions) {
    joints.toState(m.from, a);
    joints.toState(m.to, b);
    Clock::time_point begin = Clock::now();
    const bool byCdf = cdf->checkMotion(a, b);
    c.cdfSeconds += seconds(begin);
    const std::size_t before = validity->exactChecks();
    begin = Clock::now();
    const bool byDiscrete = discrete.checkMotion(a, b);
    c.discreteSeconds += seconds(begin);
    c.discreteExactChecks += validity->exactChecks() - before;
    ++c.motions;
    c.acceptedByCdf += byCdf;
    c.acceptedByDiscrete += byDiscrete;
    c.disagreements += byCdf != byDiscrete;
    if (judge && byCdf && judge->segmentInCollision(m.from, m.to, resolution)) ++c.unsound;
    if (progress) progress(static_cast<double>(c.motions) / static_cast<double>(motions.size()));
  }
  c.cdfExactChecks = cdf->exactChecks();
  c.cdfCertificates = cdf->certificates();
  si->freeState(a);
  si->freeState(b);
  si->setStateValidityCheckingResolution(savedFraction);
  si->setup();
  return c;
}

}  // namespace cdf_mppi::planning
