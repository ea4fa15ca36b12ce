#pragma once

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "cdf_mppi/cdf/DistanceField.h"
#include "cdf_mppi/control/Controller.h"

namespace cdf_mppi {

/// The CDF-constrained QP baseline (Li et al., "Configuration Space Distance
/// Fields for Manipulation Planning", RSS 2024), as in the paper's appendix,
/// solved every control step with IPOPT:
///   min_u  e^T H e + u^T R u,  e = q + dt u - q_f,
///   s.t.   u in U,  q + dt u in Q,
///          -grad f_c(p, q) . u dt <= ln(f_c(p, q) + gamma)  for every obstacle p.
/// When IPOPT finds no feasible point (deep inside an obstacle, where the
/// right-hand side is very negative) the controller applies IPOPT's last
/// iterate, clipped into the bounds.
class CdfQp : public Controller {
 public:
  struct Parameters {
    Eigen::VectorXd trackingWeights;  ///< diagonal of H
    Eigen::VectorXd effortWeights;    ///< diagonal of R
    double maxVelocity = 3.0;         ///< U = [-maxVelocity, maxVelocity]^n (rad/s)
    double safetyMargin = 0.6;        ///< gamma
    double timeStep = 0.01;           ///< dt (s)
    int maxIterations = 100;          ///< IPOPT iterations per step
  };

  CdfQp(std::shared_ptr<const DistanceField> field, Eigen::VectorXd lower, Eigen::VectorXd upper,
        const Parameters& parameters);
  ~CdfQp() override;

  std::string name() const override { return "qp_ipopt"; }
  void reset(const Eigen::VectorXd& start, const Eigen::VectorXd& goal,
             std::uint64_t seed) override;
  void step(const Eigen::VectorXd& q, Eigen::VectorXd& next) override;

  /// Steps at which IPOPT did not report an optimal solution.
  int failedSolves() const { return failedSolves_; }

  struct Problem;  // the data of one step's QP, read by the IPOPT interface

 private:
  struct Solver;
  std::shared_ptr<const DistanceField> distanceField_;
  Eigen::VectorXd lower_, upper_, goal_;
  Parameters parameters_;
  std::unique_ptr<Problem> problem_;
  std::unique_ptr<Solver> solver_;
  FieldWorkspace workspace_;
  std::vector<FieldValue> near_;  // the balls whose constraints can bind
  int failedSolves_ = 0;
};

}  // namespace cdf_mppi
