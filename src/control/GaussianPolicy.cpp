#include "cdf_mppi/control/GaussianPolicy.h"

#include <algorithm>
#include <cmath>

#include "cdf_mppi/control/FixedSize.h"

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
  draws_.resize(n, 1);
  deviations_.resize(n, samples);
  weightedDeviations_.resize(n, samples);
}

void GaussianPolicy::sample(NormalSampler& rng, double bound, Eigen::MatrixXd& samples) {
  factor_ = covariance_;
  // In place: the lower triangle of factor_ becomes L.
  const Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>> cholesky(factor_);
  draws_.resize(mean_.size(), 1);
  // L z + mean a sample at a time, in the order Eigen's triangular product
  // over all of them sums (SSE2: from zero, in panels of four columns of L,
  // each from zero): the same numbers, without the product's block packing
  // and dynamic-size loops, which cost more than its arithmetic for a
  // handful of joints.
  withFixedSize(mean_.size(), [&](auto size) {
    constexpr int N = decltype(size)::value;
    constexpr Eigen::Index kPanel = 4;
    const Eigen::Index n = fixedOr<N>(mean_.size());
    const double *L = factor_.data(), *mean = mean_.data();
    double* z = draws_.data();
    for (Eigen::Index i = 0; i < samples.cols(); ++i) {
      for (Eigen::Index k = 0; k < n; ++k)
        z[k] = rng();
      double* s = samples.data() + i * n;
      for (Eigen::Index r = 0; r < n; ++r) {
        double v = 0.0;
        for (Eigen::Index c0 = 0; c0 <= r; c0 += kPanel) {
          double panel = 0.0;
          for (Eigen::Index c = c0; c <= std::min(r, c0 + kPanel - 1); ++c)
            panel += L[c * n + r] * z[c];
          v += panel;
        }
        s[r] = std::clamp(v + mean[r], -bound, bound);
      }
    }
  });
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
