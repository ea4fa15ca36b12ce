#include "cdf_mppi/control/GaussianPolicy.h"

#include <cmath>

namespace cdf_mppi {

GaussianPolicy::GaussianPolicy(const Eigen::VectorXd& mean, const Eigen::MatrixXd& covariance)
    : mean_(mean), covariance_(covariance) {}

void GaussianPolicy::restart(const Eigen::VectorXd& mean, double variance) {
  mean_ = mean;
  covariance_.setIdentity(mean.size(), mean.size());
  covariance_ *= variance;
}

void GaussianPolicy::reserve(Eigen::Index samples) {
  const Eigen::Index n = mean_.size();
  factor_.resize(n, n);
  weightedCovariance_.resize(n, n);
  weightedMean_.resize(n);
  draws_.resize(n, samples);
  deviations_.resize(n, samples);
  weightedDeviations_.resize(n, samples);
}

void GaussianPolicy::sample(NormalSampler& rng, double bound, Eigen::MatrixXd& samples) {
  factor_ = covariance_;
  const Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>> cholesky(factor_);
  const Eigen::Index n = mean_.size();
  draws_.resize(n, samples.cols());
  for (Eigen::Index i = 0; i < samples.cols(); ++i)
    for (Eigen::Index k = 0; k < n; ++k)
      draws_(k, i) = rng();
  // Into samples directly: the product of an expression would be evaluated
  // into a temporary, allocated at every call.
  samples.noalias() = cholesky.matrixL() * draws_;
  samples.colwise() += mean_;
  samples = samples.cwiseMax(-bound).cwiseMin(bound);
}

void GaussianPolicy::weightsFromCosts(const Eigen::VectorXd& costs, double temperature,
                                      Eigen::VectorXd& weights) {
  // Below e^-700 the exponential is subnormal, which costs x86 processors
  // some hundred cycles an operation, here and in update()'s products; held
  // at e^-700, such weights still add nothing to sums whose largest term is 1.
  constexpr double kLeastExponent = -700.0;
  const double best = costs.minCoeff();
  weights = (-(costs.array() - best) / temperature).max(kLeastExponent).exp();
  weights /= weights.sum();
}

const Eigen::VectorXd& GaussianPolicy::update(const Eigen::MatrixXd& samples,
                                              const Eigen::VectorXd& weights,
                                              const PolicyUpdate& p) {
  weightedMean_.noalias() = samples * weights;
  deviations_ = samples.colwise() - mean_;
  // In two products: the first, nested in the second, would be evaluated
  // into a temporary allocated at every call.
  weightedDeviations_ = deviations_ * weights.asDiagonal();
  weightedCovariance_.noalias() = weightedDeviations_ * deviations_.transpose();
  mean_ = (1.0 - p.meanFilter) * mean_ + p.meanFilter * weightedMean_;
  covariance_ = (1.0 - p.covarianceFilter) * covariance_ + p.covarianceFilter * weightedCovariance_;
  covariance_.diagonal().array() += p.covarianceFloor;
  return weightedMean_;
}

}  // namespace cdf_mppi
