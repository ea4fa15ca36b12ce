#include "TwoLinkMethods.h"

#include "cdf_mppi/DataPath.h"
#include "cdf_mppi/Error.h"
#include "cdf_mppi/cdf/GridCdf.h"
#include "cdf_mppi/experiments/CdfQp.h"
#include "cdf_mppi/experiments/HorizonMppi.h"
#include "cdf_mppi/experiments/ProblemFactory.h"
#include "cdf_mppi/experiments/RandomSampling.h"
#include "cdf_mppi/experiments/Scenarios.h"

namespace cdf_mppi::bench {

OneStepMppi::Parameters tunedOneStep(double temperature) {
  OneStepMppi::Parameters p = cdf_mppi::planning::twoLinkParameters();
  p.update.temperature = temperature;
  return p;
}

OneStepMppi::Parameters paperOneStep() {
  OneStepMppi::Parameters p = tunedOneStep(1.0);
  p.update.covarianceFloor = 0.0;
  return p;
}

OneStepMppi::Parameters authorsCodeOneStep() {
  OneStepMppi::Parameters p = tunedOneStep(1.0);
  p.cost.hingeObstacleAngle = true;
  p.cost.degrees = true;
  p.cost.obstacleAngleWeight = 2000.0;
  p.cost.goalAngleWeight = 1000.0;
  p.applyWeightedMean = true;
  return p;
}

Setup twoLinkSetup(int resolution, double temperature) {
  Setup s;
  s.robot = std::make_shared<const RobotModel>(
      RobotModel::loadUrdf(dataPath("robots/two_link/two_link.urdf")));
  s.scene = twoLinkScene();
  s.field = std::make_shared<GridCdf>(s.robot, s.scene.spheres(), resolution);
  s.temperature = temperature;
  return s;
}

EpisodeOptions twoLinkEpisodeOptions() {
  EpisodeOptions options;
  options.goalTolerance = 0.1;
  options.maxSteps = 1000;
  return options;
}

std::unique_ptr<CollisionChecker> makeJudge(const Setup& setup) {
  auto judge = std::make_unique<CollisionChecker>(setup.robot);
  judge->setObstacles(setup.scene.collisionShapes());
  return judge;
}

std::unique_ptr<Controller> makeController(const std::string& method, const Setup& s) {
  const Eigen::VectorXd lo = s.robot->lowerLimits(), hi = s.robot->upperLimits();
  if (method == "cdf_mppi")
    return std::make_unique<OneStepMppi>(s.field, lo, hi, tunedOneStep(s.temperature));
  if (method == "cdf_mppi_paper")
    return std::make_unique<OneStepMppi>(s.field, lo, hi, paperOneStep());
  if (method == "cdf_mppi_authors")
    return std::make_unique<OneStepMppi>(s.field, lo, hi, authorsCodeOneStep());
  if (method == "random_sampling") {
    RandomSampling::Parameters p;
    p.cost = tunedOneStep(s.temperature).cost;
    return std::make_unique<RandomSampling>(DistanceFields{s.field}, lo, hi, p);
  }
  if (method == "mppi_original")
    return std::make_unique<HorizonMppi>(DistanceFields{s.field}, lo, hi,
                                         HorizonMppi::Parameters());
  if (method == "mppi_original_code_stay") {
    HorizonMppi::Parameters p;
    p.stayTimesGoal = true;
    p.stayCap = 10.0;
    return std::make_unique<HorizonMppi>(DistanceFields{s.field}, lo, hi, p);
  }
  if (method == "qp_ipopt") {
    CdfQp::Parameters p;
    p.trackingWeights = Eigen::Vector2d(100.0, 35.0);
    p.effortWeights = Eigen::Vector2d(0.01, 0.01);
    return std::make_unique<CdfQp>(s.field, lo, hi, p);
  }
  throw Error("unknown method '" + method +
              "' (cdf_mppi, cdf_mppi_paper, cdf_mppi_authors, random_sampling, mppi_original, "
              "mppi_original_code_stay, qp_ipopt)");
}

}  // namespace cdf_mppi::bench
