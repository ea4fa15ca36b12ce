#include "cdf_mppi/control/OneStepMppi.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "cdf_mppi/Error.h"

namespace cdf_mppi {

const ParameterTable<OneStepMppi::Parameters>& OneStepMppi::parameterTable() {
  using P = Parameters;
  constexpr bool kOpen = true;
  constexpr double kAny = std::numeric_limits<double>::max();
  static const ParameterTable<P> table = {
      {"samples", [](P& p) -> int& { return p.samples; }, 1, false, kAny, "1:1:10000"},
      {"time_step", [](P& p) -> double& { return p.timeStep; }, 0, kOpen, kAny, "0.001:0.001:0.1"},
      {"max_velocity", [](P& p) -> double& { return p.maxVelocity; }, 0, kOpen, kAny, "0.1:0.1:10"},
      {"initial_std", [](P& p) -> double& { return p.initialStd; }, 0, kOpen, kAny, "0.1:0.1:5"},
      {"obstacle_angle_weight", [](P& p) -> double& { return p.cost.obstacleAngleWeight; }, 0,
       false, kAny, "0:1:100"},
      {"goal_angle_weight", [](P& p) -> double& { return p.cost.goalAngleWeight; }, 0, false, kAny,
       "0:1:100"},
      {"activation_distance", [](P& p) -> double& { return p.cost.activationDistance; }, 0, false,
       kAny, "0:0.1:3"},
      {"temperature", [](P& p) -> double& { return p.update.temperature; }, 0, kOpen, kAny,
       "0.001:0.01:10"},
      {"mean_filter", [](P& p) -> double& { return p.update.meanFilter; }, 0, kOpen, 1,
       "0.05:0.05:1"},
      {"covariance_filter", [](P& p) -> double& { return p.update.covarianceFilter; }, 0, false, 1,
       "0:0.05:1"},
      {"covariance_floor", [](P& p) -> double& { return p.update.covarianceFloor; }, 0, false, kAny,
       "0:0.001:0.1"},
      // A negative rate, margin or distance would turn the barrier inside out.
      {"safety_rate", [](P& p) -> double& { return p.safetyRate; }, 0, false, kAny, "0:1:50"},
      {"safety_margin", [](P& p) -> double& { return p.safetyMargin; }, 0, false, kAny, "0:0.05:1"},
      {"safety_distance", [](P& p) -> double& { return p.safetyDistance; }, 0, false, kAny,
       "0:0.01:0.2"},
      {"escape_window", [](P& p) -> int& { return p.escapeWindow; }, 0, false, kAny, "0:10:500"},
      {"escape_progress", [](P& p) -> double& { return p.escapeProgress; }, 0, false, kAny,
       "0:0.01:0.5"},
      {"goal_gain", [](P& p) -> double& { return p.goalGain; }, 0, false, kAny, "0:1:50"},
      {"apply_weighted_mean", [](P& p) -> bool& { return p.applyWeightedMean; }, 0, false, 1,
       "0,1"},
      {"hinge_obstacle_angle", [](P& p) -> bool& { return p.cost.hingeObstacleAngle; }, 0, false, 1,
       "0,1"},
      {"degrees", [](P& p) -> bool& { return p.cost.degrees; }, 0, false, 1, "0,1"},
  };
  return table;
}

double OneStepMppi::longestStep(const Parameters& p, Eigen::Index dof) {
  return p.maxVelocity * p.timeStep * std::sqrt(static_cast<double>(dof));
}

void OneStepMppi::validate(const Parameters& p) {
  validateParameters(parameterTable(), p, "MPPI");
}

OneStepMppi::OneStepMppi(std::shared_ptr<const DistanceField> field, Eigen::VectorXd lower,
                         Eigen::VectorXd upper, const Parameters& parameters)
    : OneStepMppi(DistanceFields{std::move(field)}, std::move(lower), std::move(upper),
                  parameters) {}

OneStepMppi::OneStepMppi(DistanceFields fields, Eigen::VectorXd lower, Eigen::VectorXd upper,
                         const Parameters& parameters)
    : fields_(std::move(fields)),
      lower_(std::move(lower)),
      upper_(std::move(upper)),
      parameters_(parameters),
      values_(fields_.size()),
      progress_(parameters.escapeWindow, parameters.escapeProgress) {
  validate(parameters_);
  if (lower_.size() == 0) throw Error("OneStepMppi: the robot needs a joint");
  if (fields_.empty()) throw Error("OneStepMppi: at least one distance field is needed");
  for (const auto& field : fields_)
    if (field->dof() != static_cast<std::size_t>(lower_.size()))
      throw Error("OneStepMppi: a field has " + std::to_string(field->dof()) +
                  " joints, the limits " + std::to_string(lower_.size()));
  // Every buffer of step() sized once: the control loop allocates nothing.
  const Eigen::Index n = lower_.size();
  samples_.resize(n, parameters_.samples);
  costs_.resize(parameters_.samples);
  weights_.resize(parameters_.samples);
  control_.resize(n);
  toGoal_.resize(n);
  escapeDirection_.resize(n);
  for (FieldValue& v : values_)
    v.gradient.setZero(n);
  workspaces_ = makeWorkspaces(fields_);
  barrier_ = ControlBarrier(n, fields_.size());
  widenPolicy(Eigen::VectorXd::Zero(n));
  policy_.reserve();
}

void OneStepMppi::reset(const Eigen::VectorXd&, const Eigen::VectorXd& goal, std::uint64_t seed) {
  goal_ = goal;
  waypoint_.reset();
  escapeLeft_ = 0;
  progress_.restart();
  rng_.reseed(seed);
  safetyDistances_.clear();
  for (std::size_t k = 0; k < fields_.size(); ++k) {
    workspaces_[k].forget();
    safetyDistances_.push_back(goalSafetyDistance(*fields_[k]));
  }
  widenPolicy(Eigen::VectorXd::Zero(lower_.size()));
}

double OneStepMppi::goalSafetyDistance(const DistanceField& field) const {
  if (parameters_.safetyRate == 0) return parameters_.safetyDistance;
  // f - |f|/2: half the clearance, and below the value where the field says
  // the goal collides, so that h = f - delta is positive at the goal.
  const double clearance = field.nearest(goal_).distance;
  return std::min(parameters_.safetyDistance, clearance - 0.5 * std::abs(clearance));
}

void OneStepMppi::widenPolicy(const Eigen::VectorXd& mean) {
  policy_.restart(mean, std::pow(parameters_.initialStd, 2));
}

void OneStepMppi::step(const Eigen::VectorXd& q, Eigen::VectorXd& next) {
  sampleControls();
  const bool escaping = steer(q);
  queryField(q, escaping ? std::numeric_limits<double>::infinity() : fieldCap());
  if (escaping) followEscape();
  scoreSamples();
  updatePolicy();
  projectAndStep(q, next);
}

void OneStepMppi::sampleControls() {
  policy_.sample(rng_, parameters_.maxVelocity, samples_);
}

double OneStepMppi::fieldCap() const {
  if (goalAngleAlone()) return 0.0;
  // At or above either, the obstacle term is off (AngleCost::obstacleTermInactive).
  return std::min(parameters_.cost.activationDistance, toGoal_.norm());
}

void OneStepMppi::queryField(const Eigen::VectorXd& q, double cap) {
  for (std::size_t k = 0; k < fields_.size(); ++k)
    fields_[k]->trackBelow(q, cap, workspaces_[k], values_[k]);
}

void OneStepMppi::setWaypoint(const Eigen::VectorXd& waypoint) {
  if (waypoint.size() != lower_.size())
    throw Error("OneStepMppi::setWaypoint: " + std::to_string(waypoint.size()) +
                " coordinates for " + std::to_string(lower_.size()) + " joints");
  waypoint_ = waypoint;
  retarget();
}

void OneStepMppi::clearWaypoint() {
  waypoint_.reset();
  retarget();
}

void OneStepMppi::retarget() {
  escapeLeft_ = 0;
  progress_.restart();
}

bool OneStepMppi::steer(const Eigen::VectorXd& q) {
  toGoal_ = (waypoint_ ? *waypoint_ : goal_) - q;
  if (parameters_.escapeWindow == 0) return false;
  if (escapeLeft_ == 0) {
    if (!progress_.stalled(toGoal_.norm())) return false;
    beginEscape();
  }
  return true;
}

void OneStepMppi::followEscape() {
  // The cost's rules compare the field with the goal distance: keep it.
  const double distance = toGoal_.norm();
  followLevelSet();
  toGoal_ = distance * escapeDirection_;
  --escapeLeft_;
}

void OneStepMppi::beginEscape() {
  for (Eigen::Index i = 0; i < escapeDirection_.size(); ++i)
    escapeDirection_[i] = rng_();
  escapeLeft_ = parameters_.escapeWindow;
  // At a deadlock the covariance has shrunk onto the balanced mean: the
  // escape needs the initial spread to find its way.
  widenPolicy(policy_.mean());
}

void OneStepMppi::followLevelSet() {
  const FieldValue* nearest = nullptr;
  for (const FieldValue& v : values_)
    if (v.hasDirection(toGoal_.size()) && (nearest == nullptr || v.distance < nearest->distance))
      nearest = &v;
  if (nearest != nullptr)
    escapeDirection_ -= escapeDirection_.dot(nearest->gradient) / nearest->gradient.squaredNorm() *
                        nearest->gradient;
  escapeDirection_.normalize();
}

void OneStepMppi::scoreSamples() {
  if (goalAngleAlone()) {
    AngleCost track = parameters_.cost;
    track.obstacleAngleWeight = 0.0;
    track.score(samples_, toGoal_, values_, costs_);
    return;
  }
  parameters_.cost.score(samples_, toGoal_, values_, costs_);
}

void OneStepMppi::updatePolicy() {
  GaussianPolicy::weightsFromCosts(costs_, parameters_.update.temperature, weights_);
  const Eigen::VectorXd& weighted = policy_.update(samples_, weights_, parameters_.update);
  executed_ = parameters_.applyWeightedMean ? &weighted : &policy_.mean();
}

void OneStepMppi::projectAndStep(const Eigen::VectorXd& q, Eigen::VectorXd& next) {
  control_ = *executed_;
  if (parameters_.goalGain > 0) arrive(q);
  if (parameters_.safetyRate > 0) applyBarrier(q);
  projectIntoLimits(q, lower_, upper_, parameters_.timeStep, control_);
  next = q + parameters_.timeStep * control_;
}

void OneStepMppi::arrive(const Eigen::VectorXd& q) {
  const double cap = parameters_.goalGain * (goal_ - q).norm(), speed = control_.norm();
  if (speed > cap) control_ *= cap / speed;
}

void OneStepMppi::applyBarrier(const Eigen::VectorXd& q) {
  // The nearest control to the MPPI mean that the barrier allows.
  barrier_.constrain(fields_, workspaces_, q, parameters_.safetyRate, parameters_.safetyMargin,
                     safetyDistances_);
  barrier_.limit(q, lower_, upper_, parameters_.timeStep);
  barrier_.project(control_);
}

}  // namespace cdf_mppi
