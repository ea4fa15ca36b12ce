#include "cdf_mppi/experiments/RandomSampling.h"

#include "cdf_mppi/Error.h"

namespace cdf_mppi {

RandomSampling::RandomSampling(DistanceFields fields, Eigen::VectorXd lower, Eigen::VectorXd upper,
                               const Parameters& parameters)
    : fields_(std::move(fields)),
      lower_(std::move(lower)),
      upper_(std::move(upper)),
      parameters_(parameters),
      values_(fields_.size()) {
  if (parameters_.samples < 1) throw Error("random sampling: 'samples' must be at least 1");
  if (!(parameters_.timeStep > 0)) throw Error("random sampling: 'timeStep' must be positive");
  samples_.resize(lower_.size(), parameters_.samples);
  workspaces_ = makeWorkspaces(fields_);
}

void RandomSampling::reset(const Eigen::VectorXd&, const Eigen::VectorXd& goal,
                           std::uint64_t seed) {
  goal_ = goal;
  rng_.reseed(seed);
}

void RandomSampling::step(const Eigen::VectorXd& q, Eigen::VectorXd& next) {
  for (Eigen::Index i = 0; i < samples_.size(); ++i)
    samples_.data()[i] = std::clamp(parameters_.initialStd * rng_(), -parameters_.maxVelocity,
                                    parameters_.maxVelocity);
  for (std::size_t k = 0; k < fields_.size(); ++k)
    fields_[k]->nearest(q, workspaces_[k], values_[k]);
  toGoal_ = goal_ - q;
  parameters_.cost.score(samples_, toGoal_, values_, costs_);
  Eigen::Index best = 0;
  costs_.minCoeff(&best);
  control_ = samples_.col(best);
  projectIntoLimits(q, lower_, upper_, parameters_.timeStep, control_);
  next = q + parameters_.timeStep * control_;
}

}  // namespace cdf_mppi
