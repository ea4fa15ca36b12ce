#pragma once

#include <Eigen/Core>
#include <memory>

#include "cdf_mppi/cdf/DistanceField.h"
#include "cdf_mppi/control/AngleCost.h"
#include "cdf_mppi/control/Controller.h"
#include "cdf_mppi/control/NormalSampler.h"

namespace cdf_mppi {

/// The paper's "random sampling" baseline: at every step, N controls drawn
/// afresh from N(0, initialStd^2 I), scored by the same angle cost as
/// OneStepMppi, and the cheapest one applied. Nothing is carried from step to
/// step: it shows what the distribution update of MPPI contributes.
class RandomSampling : public Controller {
 public:
  struct Parameters {
    int samples = 200;
    double timeStep = 0.01;
    double maxVelocity = 3.0;
    double initialStd = 1.0;
    AngleCost cost;
  };

  RandomSampling(DistanceFields fields, Eigen::VectorXd lower, Eigen::VectorXd upper,
                 const Parameters& parameters);

  std::string name() const override { return "random_sampling"; }
  void reset(const Eigen::VectorXd& start, const Eigen::VectorXd& goal,
             std::uint64_t seed) override;
  void step(const Eigen::VectorXd& q, Eigen::VectorXd& next) override;

 private:
  DistanceFields fields_;
  std::vector<FieldWorkspace> workspaces_;  // one per field
  Eigen::VectorXd lower_, upper_, goal_;
  Parameters parameters_;
  NormalSampler rng_;
  Eigen::MatrixXd samples_;
  Eigen::VectorXd costs_, control_, toGoal_;
  std::vector<FieldValue> values_;
};

}  // namespace cdf_mppi
