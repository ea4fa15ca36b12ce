#include "cdf_mppi/ompl/CdfMppiPlanner.h"

#include <ompl/base/PlannerData.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/goals/GoalSampleableRegion.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/util/String.h>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "StateConversion.h"
#include "cdf_mppi/Error.h"
#include "cdf_mppi/ompl/GuidedMppi.h"

namespace {
// OMPL's logging macros name `ompl::msg` unqualified, which inside
// cdf_mppi::ompl would mean that namespace: log from outside it.
void logError(const std::string& message) {
  OMPL_ERROR("%s", message.c_str());
}
}  // namespace

namespace cdf_mppi::ompl {

namespace ob = ::ompl::base;

namespace {

/// Goal samples tried before a sampleable region is declared unreachable.
constexpr unsigned int kGoalSamples = 100;

}  // namespace

CdfMppiPlanner::CdfMppiPlanner(const ob::SpaceInformationPtr& si, DistanceFields fields,
                               const OneStepMppi::Parameters& parameters)
    : ob::Planner(si, "CDF-MPPI"), fields_(std::move(fields)), parameters_(parameters) {
  specs_.approximateSolutions = true;
  specs_.directed = true;
  declareParameters();
}

CdfMppiPlanner::~CdfMppiPlanner() {
  freeStates();
  if (candidate_ != nullptr) si_->freeState(candidate_);
}

void CdfMppiPlanner::declareParameters() {
  using P = CdfMppiPlanner;
  declareParam<int>("samples", this, &P::setSamples, &P::getSamples, "1:1:10000");
  declareParam<double>("time_step", this, &P::setTimeStep, &P::getTimeStep, "0.001:0.001:0.1");
  declareParam<double>("max_velocity", this, &P::setMaxVelocity, &P::getMaxVelocity, "0.1:0.1:10");
  declareParam<double>("initial_std", this, &P::setInitialStd, &P::getInitialStd, "0.1:0.1:5");
  declareParam<double>("obstacle_angle_weight", this, &P::setObstacleAngleWeight,
                       &P::getObstacleAngleWeight, "0:1:100");
  declareParam<double>("goal_angle_weight", this, &P::setGoalAngleWeight, &P::getGoalAngleWeight,
                       "0:1:100");
  declareParam<double>("activation_distance", this, &P::setActivationDistance,
                       &P::getActivationDistance, "0:0.1:3");
  declareParam<double>("temperature", this, &P::setTemperature, &P::getTemperature,
                       "0.001:0.01:10");
  declareParam<double>("mean_filter", this, &P::setMeanFilter, &P::getMeanFilter, "0.05:0.05:1");
  declareParam<double>("covariance_filter", this, &P::setCovarianceFilter, &P::getCovarianceFilter,
                       "0:0.05:1");
  declareParam<double>("covariance_floor", this, &P::setCovarianceFloor, &P::getCovarianceFloor,
                       "0:0.001:0.1");
  declareParam<double>("safety_rate", this, &P::setSafetyRate, &P::getSafetyRate, "0:1:50");
  declareParam<double>("safety_margin", this, &P::setSafetyMargin, &P::getSafetyMargin, "0:0.05:1");
  declareParam<double>("safety_distance", this, &P::setSafetyDistance, &P::getSafetyDistance,
                       "0:0.01:0.2");
  declareParam<int>("escape_window", this, &P::setEscapeWindow, &P::getEscapeWindow, "0:10:500");
  declareParam<double>("escape_progress", this, &P::setEscapeProgress, &P::getEscapeProgress,
                       "0:0.01:0.5");
  declareParam<double>("goal_gain", this, &P::setGoalGain, &P::getGoalGain, "0:1:50");
  declareParam<bool>("apply_weighted_mean", this, &P::setApplyWeightedMean,
                     &P::getApplyWeightedMean, "0,1");
  declareParam<bool>("hinge_obstacle_angle", this, &P::setHingeObstacleAngle,
                     &P::getHingeObstacleAngle, "0,1");
  declareParam<bool>("degrees", this, &P::setDegrees, &P::getDegrees, "0,1");
  declareParam<double>("goal_tolerance", this, &P::setGoalTolerance, &P::getGoalTolerance,
                       "0.001:0.01:1");
  declareParam<int>("max_steps", this, &P::setMaxSteps, &P::getMaxSteps, "1:100:100000");
  declareParam<std::uint64_t>("seed", this, &P::setSeed, &P::getSeed);
  declareParam<bool>("restarts", this, &P::setRestarts, &P::getRestarts, "0,1");
  declareParam<bool>("guided", this, &P::setGuided, &P::getGuided, "0,1");
}

// ---------------------------------------------------------------- parameters

template <class Change>
void CdfMppiPlanner::changeParameters(Change change) {
  OneStepMppi::Parameters candidate = parameters_;
  change(candidate);
  try {
    OneStepMppi::validate(candidate, std::max(1u, si_->getStateDimension()));
  } catch (const Error& e) {
    throw std::invalid_argument(getName() + ": " + e.what());
  }
  parameters_ = candidate;
  controller_.reset();  // rebuilt with the new parameters by the next solve()
  clear();
}

void CdfMppiPlanner::setSamples(int n) {
  changeParameters([&](auto& p) { p.samples = n; });
}
void CdfMppiPlanner::setTimeStep(double dt) {
  changeParameters([&](auto& p) { p.timeStep = dt; });
}
void CdfMppiPlanner::setMaxVelocity(double v) {
  changeParameters([&](auto& p) { p.maxVelocity = v; });
}
void CdfMppiPlanner::setInitialStd(double s) {
  changeParameters([&](auto& p) { p.initialStd = s; });
}
void CdfMppiPlanner::setObstacleAngleWeight(double w) {
  changeParameters([&](auto& p) { p.cost.obstacleAngleWeight = w; });
}
void CdfMppiPlanner::setGoalAngleWeight(double w) {
  changeParameters([&](auto& p) { p.cost.goalAngleWeight = w; });
}
void CdfMppiPlanner::setActivationDistance(double d) {
  changeParameters([&](auto& p) { p.cost.activationDistance = d; });
}
void CdfMppiPlanner::setTemperature(double beta) {
  changeParameters([&](auto& p) { p.update.temperature = beta; });
}
void CdfMppiPlanner::setMeanFilter(double a) {
  changeParameters([&](auto& p) { p.update.meanFilter = a; });
}
void CdfMppiPlanner::setCovarianceFilter(double a) {
  changeParameters([&](auto& p) { p.update.covarianceFilter = a; });
}
void CdfMppiPlanner::setCovarianceFloor(double f) {
  changeParameters([&](auto& p) { p.update.covarianceFloor = f; });
}
void CdfMppiPlanner::setSafetyRate(double kappa) {
  changeParameters([&](auto& p) { p.safetyRate = kappa; });
}
void CdfMppiPlanner::setSafetyMargin(double radians) {
  changeParameters([&](auto& p) { p.safetyMargin = radians; });
}
void CdfMppiPlanner::setSafetyDistance(double radians) {
  changeParameters([&](auto& p) { p.safetyDistance = radians; });
}
void CdfMppiPlanner::setEscapeWindow(int steps) {
  changeParameters([&](auto& p) { p.escapeWindow = steps; });
}
void CdfMppiPlanner::setEscapeProgress(double radians) {
  changeParameters([&](auto& p) { p.escapeProgress = radians; });
}
void CdfMppiPlanner::setGoalGain(double perSecond) {
  changeParameters([&](auto& p) { p.goalGain = perSecond; });
}
void CdfMppiPlanner::setApplyWeightedMean(bool apply) {
  changeParameters([&](auto& p) { p.applyWeightedMean = apply; });
}
void CdfMppiPlanner::setHingeObstacleAngle(bool hinge) {
  changeParameters([&](auto& p) { p.cost.hingeObstacleAngle = hinge; });
}
void CdfMppiPlanner::setDegrees(bool degrees) {
  changeParameters([&](auto& p) { p.cost.degrees = degrees; });
}
void CdfMppiPlanner::setParameters(const OneStepMppi::Parameters& parameters) {
  changeParameters([&](auto& p) { p = parameters; });
}

void CdfMppiPlanner::setGoalTolerance(double radians) {
  if (!(radians > 0) || !std::isfinite(radians))
    throw std::invalid_argument(getName() + ": goal_tolerance must be positive");
  goalTolerance_ = radians;
  clear();
}
void CdfMppiPlanner::setMaxSteps(int steps) {
  if (steps < 1) throw std::invalid_argument(getName() + ": max_steps must be at least 1");
  maxSteps_ = steps;
  clear();
}
void CdfMppiPlanner::setSeed(std::uint64_t seed) {
  seed_ = seed;
  clear();
}
void CdfMppiPlanner::setRestarts(bool restarts) {
  restarts_ = restarts;
  clear();
}
void CdfMppiPlanner::setGuided(bool guided) {
  guided_ = guided;
  controller_.reset();
  clear();
}

// --------------------------------------------------------------- life cycle

void CdfMppiPlanner::setup() {
  ob::Planner::setup();
  buildController();
  if (!controller_) logError(getName() + ": " + configurationError_);
}

void CdfMppiPlanner::buildController() {
  controller_.reset();
  try {
    Eigen::VectorXd lower, upper;
    detail::realVectorBounds(*si_->getStateSpace(), getName(), lower, upper);
    if (!lower.allFinite() || !upper.allFinite() || !(lower.array() < upper.array()).all())
      throw Error("the state space's bounds must be finite with low < high (the joint limits)");
    if (fields_.empty()) throw Error("no distance field given");
    for (const auto& field : fields_)
      if (!field) throw Error("a distance field is null");
    OneStepMppi::validate(parameters_, lower.size());
    if (guided_) {
      // The guide's states are judged as this planner's motions are.
      const auto state = std::make_shared<ob::ScopedState<>>(si_);
      controller_ =
          std::make_unique<GuidedMppi>(fields_, lower, upper, parameters_, GuidedMppi::Parameters(),
                                       [si = si_, state](const Eigen::VectorXd& q) {
                                         detail::copyToState(q, state->get());
                                         return si->isValid(state->get());
                                       });
    } else {
      controller_ = std::make_unique<OneStepMppi>(fields_, lower, upper, parameters_);
    }
    configurationError_.clear();
  } catch (const std::exception& e) {
    configurationError_ = e.what();
  }
}

void CdfMppiPlanner::freeStates() {
  for (ob::State* s : states_)
    si_->freeState(s);
  states_.clear();
}

void CdfMppiPlanner::clear() {
  ob::Planner::clear();
  freeStates();
  episodeGoal_ = nullptr;
  reached_ = false;
  attemptEnd_ = AttemptEnd::Running;
  attempt_ = attemptSteps_ = 0;
  nearest_ = 0;
  statistics_ = Statistics();
}

// -------------------------------------------------------------------- query

double CdfMppiPlanner::goalToleranceFor(const ob::Goal& goal) const {
  // A GoalRegion's threshold defaults to machine epsilon: only a larger one
  // was set on purpose (SimpleSetup::setStartAndGoalStates(..., threshold)).
  const auto* region = dynamic_cast<const ob::GoalRegion*>(&goal);
  if (region != nullptr && region->getThreshold() > std::numeric_limits<double>::epsilon())
    return region->getThreshold();
  return goalTolerance_;
}

const char* CdfMppiPlanner::stateFault(const ob::State* state) const {
  if (!detail::configuration(state, si_->getStateDimension()).allFinite()) return "is not finite";
  if (!si_->satisfiesBounds(state)) return "is outside the joint limits";
  if (!si_->isValid(state)) return "is invalid (in collision)";
  return nullptr;
}

ob::PlannerStatus CdfMppiPlanner::readQuery() {
  const unsigned int n = si_->getStateDimension();
  if (!pdef_) {
    logError(getName() + ": no problem definition");
    return ob::PlannerStatus::ABORT;
  }
  if (pdef_->getStartStateCount() == 0) {
    logError(getName() + ": no start state");
    return ob::PlannerStatus::INVALID_START;
  }
  const ob::State* start = pdef_->getStartState(0);
  const Eigen::VectorXd q0 = detail::configuration(start, n);
  const char* startFault = stateFault(start);
  if (startFault != nullptr) {
    logError(getName() + ": the start state " + startFault);
    return ob::PlannerStatus::INVALID_START;
  }
  const ob::Goal* goal = pdef_->getGoal().get();
  if (goal == nullptr) {
    logError(getName() + ": no goal");
    return ob::PlannerStatus::INVALID_GOAL;
  }
  const auto* sampleable = dynamic_cast<const ob::GoalSampleableRegion*>(goal);
  if (sampleable == nullptr) {
    logError(getName() + ": the goal must be a GoalState or a GoalSampleableRegion");
    return ob::PlannerStatus::UNRECOGNIZED_GOAL_TYPE;
  }
  // The same query as the episode in progress: go on with it (OMPL's
  // contract for repeated solve() calls).
  if (!states_.empty() && goal == episodeGoal_ && q0 == start_) return ob::PlannerStatus::UNKNOWN;

  if (candidate_ == nullptr) candidate_ = si_->allocState();
  // A GoalState yields its one state; a region gets a few draws at a valid one.
  const char* goalFault = "cannot be sampled";
  const unsigned int tries =
      sampleable->couldSample() ? std::min(kGoalSamples, sampleable->maxSampleCount()) : 0u;
  for (unsigned int i = 0; i < tries && goalFault != nullptr; ++i) {
    sampleable->sampleGoal(candidate_);
    goalFault = stateFault(candidate_);
  }
  if (goalFault != nullptr) {
    logError(getName() + ": the goal state " + goalFault);
    return ob::PlannerStatus::INVALID_GOAL;
  }

  clear();
  goal_ = detail::configuration(candidate_, n);
  start_ = q0;
  episodeGoal_ = goal;
  tolerance_ = goalToleranceFor(*goal);
  states_.push_back(si_->cloneState(start));
  nearestDistance_ = (q0 - goal_).norm();
  reached_ = nearestDistance_ < tolerance_;
  beginAttempt();
  return ob::PlannerStatus::UNKNOWN;
}

// -------------------------------------------------------------- Algorithm 1

void CdfMppiPlanner::beginAttempt() {
  q_ = detail::configuration(states_.back(), si_->getStateDimension());
  controller_->reset(q_, goal_, seed_ + static_cast<std::uint64_t>(attempt_));
  attemptSteps_ = 0;
  attemptEnd_ = AttemptEnd::Running;
}

void CdfMppiPlanner::stepController() {
  // OneStepMppi::step is lines 3-8 of Algorithm 1: sample the velocities,
  // query the field at q_t, score, update the Gaussian, project and step.
  using Clock = std::chrono::steady_clock;
  const Clock::time_point begin = Clock::now();
  controller_->step(q_, next_);
  statistics_.controlSeconds += std::chrono::duration<double>(Clock::now() - begin).count();
  ++statistics_.steps;
  statistics_.fieldQueries += fields_.size();  // OneStepMppi queries each field once a step
  ++attemptSteps_;
  detail::copyToState(next_, candidate_);
  si_->enforceBounds(candidate_);  // the projection keeps it inside, up to rounding
}

bool CdfMppiPlanner::candidateMotionValid() const {
  return si_->checkMotion(states_.back(), candidate_);
}

void CdfMppiPlanner::acceptCandidate() {
  states_.push_back(si_->cloneState(candidate_));
  q_ = detail::configuration(candidate_, si_->getStateDimension());
  const double distance = (q_ - goal_).norm();
  if (distance < nearestDistance_) {
    nearestDistance_ = distance;
    nearest_ = states_.size() - 1;
  }
  reached_ = distance < tolerance_;
}

ob::PlannerStatus CdfMppiPlanner::solve(const ob::PlannerTerminationCondition& ptc) {
  if (!isSetup()) setup();
  if (!controller_) buildController();
  if (!controller_) {
    logError(getName() + ": " + configurationError_);
    return ob::PlannerStatus::ABORT;
  }
  const ob::PlannerStatus query = readQuery();
  if (query != ob::PlannerStatus::UNKNOWN) return query;

  while (!reached_ && !ptc) {
    if (attemptEnd_ != AttemptEnd::Running) {
      if (!restarts_) break;
      ++attempt_;  // from the last valid state, with sample stream seed + attempt
      ++statistics_.restarts;
      beginAttempt();
    }
    stepController();
    if (!candidateMotionValid()) {
      attemptEnd_ = AttemptEnd::InvalidMotion;  // the valid prefix stays
      continue;
    }
    acceptCandidate();
    if (!reached_ && attemptSteps_ >= maxSteps_) attemptEnd_ = AttemptEnd::StepLimit;
  }
  return reportSolution();
}

ob::PlannerStatus CdfMppiPlanner::reportSolution() {
  // Nothing nearer the goal than the start: no solution worth the name.
  if (!reached_ && nearest_ == 0) return ob::PlannerStatus::TIMEOUT;
  const std::size_t last = reached_ ? states_.size() - 1 : nearest_;
  auto path = std::make_shared<::ompl::geometric::PathGeometric>(si_);
  for (std::size_t i = 0; i <= last; ++i)
    path->append(states_[i]);
  const double difference =
      reached_ ? 0.0
               : static_cast<const ob::GoalRegion*>(episodeGoal_)->distanceGoal(states_[last]);
  pdef_->addSolutionPath(path, !reached_, difference, getName());
  return reached_ ? ob::PlannerStatus::EXACT_SOLUTION : ob::PlannerStatus::APPROXIMATE_SOLUTION;
}

void CdfMppiPlanner::getPlannerData(ob::PlannerData& data) const {
  ob::Planner::getPlannerData(data);
  if (!states_.empty()) {
    data.addStartVertex(ob::PlannerDataVertex(states_.front()));
    for (std::size_t i = 1; i < states_.size(); ++i)
      data.addEdge(ob::PlannerDataVertex(states_[i - 1]), ob::PlannerDataVertex(states_[i]));
    if (reached_) data.markGoalState(states_.back());
  }
  const Statistics& s = statistics_;
  data.properties["control steps INTEGER"] = std::to_string(s.steps);
  data.properties["control rate hz REAL"] = ::ompl::toString(s.controlRate());
  data.properties["field queries INTEGER"] = std::to_string(s.fieldQueries);
  data.properties["restarts INTEGER"] = std::to_string(s.restarts);
  data.properties["seed INTEGER"] = std::to_string(seed_);
}

}  // namespace cdf_mppi::ompl
