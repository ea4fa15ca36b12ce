#include "cdf_mppi/experiments/HorizonMppi.h"

#include <algorithm>
#include <cmath>

#include "cdf_mppi/Error.h"

namespace cdf_mppi {

HorizonMppi::HorizonMppi(DistanceFields fields, Eigen::VectorXd lower, Eigen::VectorXd upper,
                         const Parameters& parameters)
    : fields_(std::move(fields)),
      lower_(std::move(lower)),
      upper_(std::move(upper)),
      parameters_(parameters) {
  if (parameters_.samples < 1) throw Error("horizon MPPI: 'samples' must be at least 1");
  if (parameters_.horizon < 1) throw Error("horizon MPPI: 'horizon' must be at least 1");
  if (!(parameters_.update.temperature > 0))
    throw Error("horizon MPPI: 'temperature' must be positive");
  samples_.assign(parameters_.horizon, Eigen::MatrixXd(lower_.size(), parameters_.samples));
  costs_.resize(parameters_.samples);
  workspaces_ = makeWorkspaces(fields_);
}

void HorizonMppi::reset(const Eigen::VectorXd&, const Eigen::VectorXd& goal, std::uint64_t seed) {
  goal_ = goal;
  rng_.reseed(seed);
  const Eigen::Index n = lower_.size();
  policies_.assign(parameters_.horizon, GaussianPolicy(Eigen::VectorXd::Zero(n),
                                                       Eigen::MatrixXd::Identity(n, n) *
                                                           std::pow(parameters_.initialStd, 2)));
}

double HorizonMppi::rolloutCost(const Eigen::VectorXd& q, int i) {
  const Parameters& p = parameters_;
  state_ = q;
  double collision = 0.0, joint = 0.0, discount = 1.0;
  // Per field, how far the rollout may still move from where the field last
  // certified it free: within that no query is needed (the depth is 0).
  certified_.assign(fields_.size(), 0.0);
  for (int h = 0; h < p.horizon; ++h) {
    const double step = p.timeStep * samples_[h].col(i).norm();
    state_ += p.timeStep * samples_[h].col(i);
    for (std::size_t k = 0; k < fields_.size(); ++k) {
      certified_[k] -= step;
      if (certified_[k] > 0) continue;
      collision -= discount * fields_[k]->collisionDepth(state_, workspaces_[k], &certified_[k]);
    }
    joint += discount *
             ((lower_ - state_).cwiseMax(0.0) + (state_ - upper_).cwiseMax(0.0)).squaredNorm();
    if (h + 1 < p.horizon) discount *= p.discount;
  }
  const double goal = p.goalWeight * (state_ - goal_).norm();
  double stay = p.stayWeight * std::min(p.stayCap, 1.0 / ((state_ - q).norm() + p.stayEpsilon));
  if (p.stayTimesGoal) stay *= goal;
  return discount * (goal + stay) + p.collisionWeight * collision + p.jointLimitWeight * joint;
}

void HorizonMppi::step(const Eigen::VectorXd& q, Eigen::VectorXd& next) {
  for (int h = 0; h < parameters_.horizon; ++h)
    policies_[h].sample(rng_, parameters_.maxVelocity, samples_[h]);
  for (int i = 0; i < parameters_.samples; ++i)
    costs_[i] = rolloutCost(q, i);
  GaussianPolicy::weightsFromCosts(costs_, parameters_.update.temperature, weights_);
  for (int h = 0; h < parameters_.horizon; ++h)
    policies_[h].update(samples_[h], weights_, parameters_.update);
  control_ = policies_.front().mean();
  projectIntoLimits(q, lower_, upper_, parameters_.timeStep, control_);
  next = q + parameters_.timeStep * control_;
  shiftPolicies();
}

void HorizonMppi::shiftPolicies() {
  // The plan advances by one step; the last step keeps its distribution.
  if (parameters_.horizon < 2) return;
  std::rotate(policies_.begin(), policies_.begin() + 1, policies_.end());
  policies_.back() = policies_[policies_.size() - 2];
}

}  // namespace cdf_mppi
