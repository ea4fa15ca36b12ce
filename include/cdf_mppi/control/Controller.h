#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>

namespace cdf_mppi {

/// A joint-space feedback law that drives the robot from a start to a goal
/// one control step at a time, under q_{t+1} = q_t + dt u (Eq. `dynamic`).
///
/// The paper's method and each baseline implement it, so that one episode
/// runner and one judge serve them all.
class Controller {
 public:
  virtual ~Controller() = default;

  /// Name used in tables and JSON: cdf_mppi, random_sampling, ...
  virtual std::string name() const = 0;
  /// Starts an episode: forgets all state; the sample stream restarts from `seed`.
  virtual void reset(const Eigen::VectorXd& start, const Eigen::VectorXd& goal,
                     std::uint64_t seed) = 0;
  /// One control step from q: writes q_{t+1}, inside the joint limits.
  virtual void step(const Eigen::VectorXd& q, Eigen::VectorXd& next) = 0;
};

/// Eq. `proj-step-box`: clips u so that q + dt u stays inside [lower, upper].
void projectIntoLimits(const Eigen::VectorXd& q, const Eigen::VectorXd& lower,
                       const Eigen::VectorXd& upper, double dt, Eigen::VectorXd& u);

}  // namespace cdf_mppi
