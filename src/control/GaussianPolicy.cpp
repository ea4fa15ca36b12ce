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

void GaussianPolicy::reserve() {
  const Eigen::Index n = mean_.size();
  factor_.resize(n, n);
  weightedCovariance_.resize(n, n);
  weightedMean_.resize(n);
  draws_.resize(n, 1);
  deviation_.resize(n);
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
  const Eigen::Index n = mean_.size();
  weightedMean_.setZero(n);
  weightedCovariance_.setZero(n, n);
  deviation_.resize(n);
  // One pass over the samples for the weighted mean and the lower triangle
  // of sum w_i d_i d_i^T (d_i from the old mean): for a handful of joints,
  // Eigen's general products spend more on packing and dispatch than on
  // the arithmetic.
  withFixedSize(n, [&](auto size) {
    constexpr int N = decltype(size)::value;
    const Eigen::Index k = fixedOr<N>(n);
    // Sums and the deviation in locals where the size is known (registers,
    // not stores the compiler must assume alias the inputs), else in members.
    constexpr int kLocal = N == Eigen::Dynamic ? 1 : N;
    double localSum[kLocal] = {}, localCovariance[kLocal * kLocal] = {}, localDeviation[kLocal];
    const bool local = N != Eigen::Dynamic;
    double* sum = local ? localSum : weightedMean_.data();
    double* c = local ? localCovariance : weightedCovariance_.data();
    double* d = local ? localDeviation : deviation_.data();
    const double *mean = mean_.data(), *w = weights.data();
    for (Eigen::Index i = 0; i < samples.cols(); ++i) {
      const double* x = samples.data() + i * k;
      for (Eigen::Index r = 0; r < k; ++r) {
        sum[r] += w[i] * x[r];
        d[r] = x[r] - mean[r];
      }
      for (Eigen::Index col = 0; col < k; ++col) {
        const double wd = w[i] * d[col];
        for (Eigen::Index r = col; r < k; ++r)
          c[col * k + r] += wd * d[r];
      }
    }
    if (local) {
      std::copy(sum, sum + k, weightedMean_.data());
      std::copy(c, c + k * k, weightedCovariance_.data());
    }
  });
  weightedCovariance_.triangularView<Eigen::StrictlyUpper>() = weightedCovariance_.transpose();
  mean_ = (1.0 - p.meanFilter) * mean_ + p.meanFilter * weightedMean_;
  covariance_ = (1.0 - p.covarianceFilter) * covariance_ + p.covarianceFilter * weightedCovariance_;
  covariance_.diagonal().array() += p.covarianceFloor;
  return weightedMean_;
}

}  // namespace cdf_mppi
