#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "cdf_mppi/control/NormalSampler.h"

namespace cdf_mppi {

/// How the sampling distribution follows the weighted samples (Eqs.
/// `mean_update`, `cov_update`): weights w_i = exp(-(C_i - min C) / beta).
struct PolicyUpdate {
  double temperature = 1.0;       ///< beta (cost units)
  double meanFilter = 0.5;        ///< alpha_mu
  double covarianceFilter = 0.5;  ///< alpha_Sigma
  /// Added to the covariance's diagonal after each update, so that sampling
  /// never collapses (the paper omits it; the authors' code has it as cov_reg).
  double covarianceFloor = 1e-3;
};

/// The Gaussian policy N(mean, covariance) over a control input of MPPI.
class GaussianPolicy {
 public:
  GaussianPolicy() = default;
  GaussianPolicy(const Eigen::VectorXd& mean, const Eigen::MatrixXd& covariance);

  const Eigen::VectorXd& mean() const { return mean_; }
  const Eigen::MatrixXd& covariance() const { return covariance_; }
  void setMean(const Eigen::VectorXd& mean) { mean_ = mean; }
  /// N(mean, variance I), keeping the buffers: no allocation once reserved.
  void restart(const Eigen::VectorXd& mean, double variance);
  /// Sizes the buffers of sample() and update() for the mean's dimension,
  /// so that neither allocates.
  void reserve();

  /// Draws samples into the columns of `samples` (its column count), each
  /// coordinate clipped to [-bound, bound].
  void sample(NormalSampler& rng, double bound, Eigen::MatrixXd& samples);

  /// Normalised MPPI weights exp(-(C_i - min C) / temperature).
  static void weightsFromCosts(const Eigen::VectorXd& costs, double temperature,
                               Eigen::VectorXd& weights);

  /// Updates mean and covariance from normalised sample weights; the
  /// covariance uses deviations from the old mean, as in Eq. `cov_update`.
  /// Returns the weighted sample mean before filtering.
  const Eigen::VectorXd& update(const Eigen::MatrixXd& samples, const Eigen::VectorXd& weights,
                                const PolicyUpdate& parameters);

 private:
  Eigen::VectorXd mean_, weightedMean_, deviation_;  // update()'s: one sample's deviation
  Eigen::MatrixXd covariance_, weightedCovariance_;
  // sample()'s scratch: the Cholesky factor (in place), one sample's N(0, I) draws.
  Eigen::MatrixXd factor_, draws_;
};

}  // namespace cdf_mppi
