#pragma once

#include <Eigen/Core>
#include <limits>
#include <memory>
#include <vector>

#include "cdf_mppi/cdf/DistanceField.h"
#include "cdf_mppi/control/Controller.h"
#include "cdf_mppi/control/GaussianPolicy.h"
#include "cdf_mppi/control/NormalSampler.h"

namespace cdf_mppi {

/// The "original" MPPI baseline (Bhardwaj et al., STORM) in joint space, with
/// the paper's cost (Eq. `cost_mpc_2d` and the appendix): every step samples
/// N control sequences of H steps, rolls them out, and scores each by
///   alpha_g |q_H - q_f| + alpha_c sum_h max(0, -d_h)
///   + alpha_j sum_h |joint-limit violation of q_h|^2 + alpha_s / (|q_H - q_0| + eps),
/// d_h being the distance field at every predicted q_h. The per-step
/// Gaussians are updated by the weighted sequences, the first mean is applied,
/// and the sequence is shifted by one step for the next control step.
class HorizonMppi : public Controller {
 public:
  struct Parameters {
    int samples = 200;                ///< N
    int horizon = 50;                 ///< H
    double timeStep = 0.01;           ///< dt (s)
    double maxVelocity = 3.0;         ///< samples clipped to +-maxVelocity (rad/s)
    double initialStd = 1.0;          ///< Sigma_0 = initialStd^2 I
    double goalWeight = 10.0;         ///< alpha_g
    double collisionWeight = 100.0;   ///< alpha_c
    double jointLimitWeight = 100.0;  ///< alpha_j
    double stayWeight = 10.0;         ///< alpha_s
    double stayEpsilon = 1e-3;        ///< eps of c_stay (rad), the authors' code's value
    /// The authors' code instead scores alpha_s (alpha_g |q_H - q_f|)
    /// min(stayCap, 1 / (|q_H - q_0| + eps)): the stay term fades at the goal.
    /// With the paper's term the controller cannot settle at the goal.
    bool stayTimesGoal = false;
    double stayCap = std::numeric_limits<double>::infinity();
    double discount = 1.0;  ///< gamma
    PolicyUpdate update{2.0, 0.5, 0.3, 1e-3};
  };

  /// The collision cost sums the depths of every field (obstacles, the robot itself).
  HorizonMppi(DistanceFields fields, Eigen::VectorXd lower, Eigen::VectorXd upper,
              const Parameters& parameters);

  std::string name() const override { return "mppi_original"; }
  void reset(const Eigen::VectorXd& start, const Eigen::VectorXd& goal,
             std::uint64_t seed) override;
  void step(const Eigen::VectorXd& q, Eigen::VectorXd& next) override;

 private:
  double rolloutCost(const Eigen::VectorXd& q, int sample);
  void shiftPolicies();

  DistanceFields fields_;
  std::vector<FieldWorkspace> workspaces_;  // one per field
  Eigen::VectorXd lower_, upper_, goal_;
  Parameters parameters_;
  std::vector<GaussianPolicy> policies_;  // one per horizon step
  std::vector<Eigen::MatrixXd> samples_;  // samples_[h]: n x N
  NormalSampler rng_;
  Eigen::VectorXd costs_, weights_, state_, control_;
  std::vector<double> certified_;
};

}  // namespace cdf_mppi
