#include "cdf_mppi/ompl/CdfMppiPlanner.h"

#include <ompl/base/PlannerData.h>
#include <ompl/base/goals/GoalSampleableRegion.h>
#include <ompl/base/goals/GoalState.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/util/String.h>
#include <algorithm>
#include <limits>
#include <stdexcept>
#include <type_traits>

#include "cdf_mppi/Error.h"
#include "cdf_mppi/ompl/CdfStateValidityChecker.h"

namespace cdf_mppi::planning {

namespace ob = ::ompl::base;

const ParameterTable<CdfMppiPlanner::Settings>& CdfMppiPlanner::settingsTable() {
  using S = Settings;
  constexpr double kAny = std::numeric_limits<double>::max();
  static const ParameterTable<S> table = {
      {"goal_tolerance", [](S& s) -> double& { return s.goalTolerance; }, 0, true, kAny,
       "0.001:0.01:1"},
      {"max_steps", [](S& s) -> int& { return s.maxSteps; }, 1, false, kAny, "1:100:100000"},
      {"seed", [](S& s) -> std::uint64_t& { return s.seed; }, 0, false, kAny, ""},
      {"restarts", [](S& s) -> bool& { return s.restarts; }, 0, false, 1, "0,1"},
      {"guided", [](S& s) -> bool& { return s.guided; }, 0, false, 1, "0,1"},
  };
  return table;
}

CdfMppiPlanner::CdfMppiPlanner(const ob::SpaceInformationPtr& si)
    : CdfMppiPlanner(si, DistanceFields{}) {}

CdfMppiPlanner::CdfMppiPlanner(const ob::SpaceInformationPtr& si, DistanceFields fields)
    : ob::Planner(si, "CDF-MPPI"), givenFields_(std::move(fields)) {
  specs_.approximateSolutions = true;
  specs_.directed = true;
  specs_.recognizedGoal = ob::GOAL_SAMPLEABLE_REGION;
  declareTable(OneStepMppi::parameterTable(), &CdfMppiPlanner::parameters_,
               &CdfMppiPlanner::setParameters);
  declareTable(GuidedMppi::parameterTable(), &CdfMppiPlanner::guide_,
               &CdfMppiPlanner::setGuideParameters);
  declareTable(settingsTable(), &CdfMppiPlanner::settings_, &CdfMppiPlanner::setSettings);
  addPlannerProgressProperty("distance to goal REAL",
                             [this] { return ::ompl::toString(progressDistance_.load()); });
  addPlannerProgressProperty("control steps INTEGER",
                             [this] { return std::to_string(progressSteps_.load()); });
  addPlannerProgressProperty("restarts INTEGER",
                             [this] { return std::to_string(progressRestarts_.load()); });
}

CdfMppiPlanner::~CdfMppiPlanner() {
  freeStates();
}

template <class P>
void CdfMppiPlanner::declareTable(const ParameterTable<P>& table, const P CdfMppiPlanner::*values,
                                  void (CdfMppiPlanner::*set)(const P&)) {
  for (const ParameterSpec<P>& spec : table)
    std::visit(
        [&](auto get) {
          using T = std::remove_reference_t<decltype(get(std::declval<P&>()))>;
          params_.declareParam<T>(
              spec.name,
              [this, get, values, set](T value) {
                P changed = this->*values;
                get(changed) = value;
                (this->*set)(changed);
              },
              [this, get, values] { return get(const_cast<P&>(this->*values)); });
          if (*spec.suggestion != '\0') params_[spec.name].setRangeSuggestion(spec.suggestion);
        },
        spec.field);
}

// ---------------------------------------------------------------- parameters

namespace {
/// Validates with `check` and rethrows as OMPL's ParamSet expects.
template <class P, class Check>
void validateForParamSet(const P& p, Check check, const std::string& who) {
  try {
    check(p);
  } catch (const Error& e) {
    throw std::invalid_argument(who + ": " + e.what());
  }
}
}  // namespace

void CdfMppiPlanner::setParameters(const OneStepMppi::Parameters& parameters) {
  validateForParamSet(parameters, OneStepMppi::validate, getName());
  parameters_ = parameters;
  controller_.reset();  // rebuilt with the new values by the next solve()
  clear();
}

void CdfMppiPlanner::setGuideParameters(const GuidedMppi::Parameters& guide) {
  validateForParamSet(guide, GuidedMppi::validate, getName());
  guide_ = guide;
  controller_.reset();
  clear();
}

void CdfMppiPlanner::setSettings(const Settings& settings) {
  validateForParamSet(
      settings, [](const Settings& s) { validateParameters(settingsTable(), s, "CDF-MPPI"); },
      getName());
  settings_ = settings;
  controller_.reset();
  clear();
}

// --------------------------------------------------------------- life cycle

void CdfMppiPlanner::setup() {
  ob::Planner::setup();
  buildController();
  if (!controller_) {
    OMPL_ERROR("%s: %s", getName().c_str(), configurationError_.c_str());
    return;
  }
  warnOfAShortBarrierMargin();
}

void CdfMppiPlanner::warnOfAShortBarrierMargin() const {
  const OneStepMppi::Parameters& p = parameters_;
  const double step = OneStepMppi::longestStep(p, joints_->lower().size());
  if (p.safetyRate <= 0 || p.safetyMargin >= p.safetyDistance + step) return;
  OMPL_WARN(
      "%s: safety_margin %g rad is less than safety_distance %g rad plus the longest step %g rad "
      "(max_velocity x time_step x sqrt(joints)): a ball can come inside the barrier's distance "
      "before the barrier holds it",
      getName().c_str(), p.safetyMargin, p.safetyDistance, step);
}

DistanceFields CdfMppiPlanner::fields() const {
  if (!givenFields_.empty()) return givenFields_;
  const auto* checker =
      dynamic_cast<const CdfStateValidityChecker*>(si_->getStateValidityChecker().get());
  if (checker == nullptr)
    throw Error(
        "no distance field: the space information's validity checker is not a "
        "CdfStateValidityChecker, and no fields were given to the constructor (give one of "
        "the two)");
  return checker->fields();
}

void CdfMppiPlanner::buildController() {
  clear();  // the episode's driver drives the old controller
  controller_.reset();
  guided_ = nullptr;
  try {
    joints_ = std::make_unique<JointStateMap>(si_->getStateSpace(), getName());
    const Eigen::VectorXd& lower = joints_->lower();
    const Eigen::VectorXd& upper = joints_->upper();
    if (!lower.allFinite() || !upper.allFinite() || !(lower.array() < upper.array()).all())
      throw Error("the state space's bounds must be finite with low < high (the joint limits)");
    const DistanceFields fields = this->fields();
    if (fields.empty()) throw Error("no distance field given");
    for (const auto& field : fields)
      if (!field) throw Error("a distance field is null");
    if (settings_.guided) {
      // The guide's states are judged as this planner's motions are.
      auto state = std::make_shared<ob::ScopedState<>>(si_);
      auto guided = std::make_unique<GuidedMppi>(
          fields, lower, upper, parameters_, guide_,
          [si = si_, joints = joints_.get(), state](const Eigen::VectorXd& q) {
            joints->toState(q, state->get());
            return si->isValid(state->get());
          });
      guided_ = guided.get();
      controller_ = std::move(guided);
    } else {
      controller_ = std::make_unique<OneStepMppi>(fields, lower, upper, parameters_);
    }
    fieldCount_ = fields.size();
    configurationError_.clear();
  } catch (const std::exception& e) {
    controller_.reset();
    guided_ = nullptr;
    configurationError_ = e.what();
  }
}

void CdfMppiPlanner::makeDriver() {
  EpisodeOptions options;
  options.goalTolerance = tolerance_;
  options.maxSteps = settings_.maxSteps;
  auto from = std::make_shared<ob::ScopedState<>>(si_);
  auto to = std::make_shared<ob::ScopedState<>>(si_);
  driver_ = std::make_unique<EpisodeDriver>(
      *controller_, joints_->lower(), joints_->upper(),
      [this, from, to](const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
        joints_->toState(a, from->get());
        joints_->toState(b, to->get());
        si_->enforceBounds(to->get());  // the projection keeps it inside, up to rounding
        return si_->checkMotion(from->get(), to->get());
      },
      options);
}

void CdfMppiPlanner::freeStates() {
  for (ob::State* s : states_)
    si_->freeState(s);
  states_.clear();
  if (goalState_ != nullptr) si_->freeState(goalState_);
  goalState_ = nullptr;
}

void CdfMppiPlanner::clear() {
  ob::Planner::clear();
  freeStates();
  driver_.reset();
  query_ = QueryKey();
  queryBegun_ = reached_ = approximateGiven_ = false;
  starts_.clear();
  nextStart_ = 0;
  attempt_ = 0;
  nearest_ = 0;
  statistics_ = Statistics();
  progressSteps_ = 0;
  progressRestarts_ = 0;
  progressDistance_ = 0.0;
}

// -------------------------------------------------------------------- query

bool CdfMppiPlanner::QueryKey::operator==(const QueryKey& other) const {
  return starts == other.starts && goal == other.goal &&
         goalState.size() == other.goalState.size() && goalState == other.goalState &&
         threshold == other.threshold;
}

CdfMppiPlanner::QueryKey CdfMppiPlanner::queryKey() const {
  QueryKey key;
  for (unsigned int i = 0; i < pdef_->getStartStateCount(); ++i)
    key.starts.push_back(joints_->configuration(pdef_->getStartState(i)));
  const ob::Goal* goal = pdef_->getGoal().get();
  if (const auto* state = dynamic_cast<const ob::GoalState*>(goal)) {
    key.goalState = joints_->configuration(state->getState());
    key.threshold = state->getThreshold();
  } else {
    key.goal = goal;
  }
  return key;
}

double CdfMppiPlanner::goalThreshold() const {
  // A GoalRegion's threshold defaults to machine epsilon: only a larger one
  // was set on purpose (SimpleSetup::setStartAndGoalStates(..., threshold)).
  const auto* region = static_cast<const ob::GoalRegion*>(pdef_->getGoal().get());
  if (region->getThreshold() > std::numeric_limits<double>::epsilon())
    return region->getThreshold();
  return settings_.goalTolerance;
}

void CdfMppiPlanner::logInvalidStarts() const {
  for (unsigned int i = 0; i < pdef_->getStartStateCount(); ++i) {
    const ob::State* s = pdef_->getStartState(i);
    const char* fault = !joints_->configuration(s).allFinite() ? "is not finite"
                        : !si_->satisfiesBounds(s)             ? "is outside the joint limits"
                        : !si_->isValid(s)                     ? "is invalid (in collision)"
                                                               : nullptr;
    if (fault != nullptr) OMPL_ERROR("%s: start state %u %s", getName().c_str(), i, fault);
  }
}

ob::PlannerStatus CdfMppiPlanner::readQuery(const ob::PlannerTerminationCondition& ptc) {
  if (!pdef_) {
    OMPL_ERROR("%s: no problem definition", getName().c_str());
    return ob::PlannerStatus::ABORT;
  }
  if (!pdef_->getGoal()) {
    OMPL_ERROR("%s: no goal", getName().c_str());
    return ob::PlannerStatus::INVALID_GOAL;
  }
  if (!pdef_->getGoal()->hasType(ob::GOAL_SAMPLEABLE_REGION)) {
    OMPL_ERROR(
        "%s: the goal must be a GoalSampleableRegion (a GoalState, GoalStates, "
        "GoalLazySamples, ...)",
        getName().c_str());
    return ob::PlannerStatus::UNRECOGNIZED_GOAL_TYPE;
  }
  const QueryKey key = queryKey();
  if (queryBegun_ && key == query_) return ob::PlannerStatus::UNKNOWN;  // go on with it
  clear();
  query_ = key;
  while (const ob::State* start = pis_.nextStart())
    if (joints_->configuration(start).allFinite()) starts_.push_back(start);
  if (starts_.empty()) {
    logInvalidStarts();
    OMPL_ERROR("%s: no valid start state", getName().c_str());
    return ob::PlannerStatus::INVALID_START;
  }
  const ob::State* goal = pis_.nextGoal(ptc);
  if (goal == nullptr || !joints_->configuration(goal).allFinite()) {
    OMPL_ERROR("%s: no valid goal state could be sampled%s", getName().c_str(),
               ptc ? " before the termination condition" : "");
    return ob::PlannerStatus::INVALID_GOAL;
  }
  goalState_ = si_->cloneState(goal);
  goal_ = joints_->configuration(goalState_);
  tolerance_ = goalThreshold();
  makeDriver();
  queryBegun_ = true;
  beginNextStart();
  return ob::PlannerStatus::UNKNOWN;
}

// -------------------------------------------------------------- Algorithm 1

bool CdfMppiPlanner::beginNextStart() {
  if (nextStart_ >= starts_.size()) return false;
  for (ob::State* s : states_)
    si_->freeState(s);
  states_.clear();
  const Eigen::VectorXd start = joints_->configuration(starts_[nextStart_++]);
  nearest_ = 0;
  nearestDistance_ = std::numeric_limits<double>::infinity();
  appendState(start);
  attempt_ = 0;
  beginAttempt(start);
  return true;
}

void CdfMppiPlanner::beginAttempt(const Eigen::VectorXd& from) {
  driver_->begin(from, goal_, settings_.seed + static_cast<std::uint64_t>(attempt_));
  if ((from - goal_).norm() < tolerance_) arrive();
}

bool CdfMppiPlanner::nextAttempt() {
  // A step the space's checker refused leaves the guided controller where it
  // is: a restart would drop the guide it follows and, from the same state,
  // often meet the same collision, again and again before any stall; going on
  // lets the guide plan anew from here once its window sees no progress.
  if (guided_ != nullptr && driver_->resume()) {
    guided_->stepRefused();
    ++statistics_.refusedSteps;
    return true;
  }
  if (settings_.restarts) {
    ++attempt_;  // from the last valid state, with sample stream seed + attempt
    ++statistics_.restarts;
    progressRestarts_ = statistics_.restarts;
    beginAttempt(driver_->state());
    return true;
  }
  if (nextStart_ >= starts_.size()) return false;
  reportApproximate();
  return beginNextStart();
}

void CdfMppiPlanner::appendState(const Eigen::VectorXd& q) {
  ob::State* state = si_->allocState();
  joints_->toState(q, state);
  si_->enforceBounds(state);
  states_.push_back(state);
  const double distance = (q - goal_).norm();
  if (distance < nearestDistance_) {
    nearestDistance_ = distance;
    nearest_ = states_.size() - 1;
  }
  progressDistance_ = nearestDistance_;
}

void CdfMppiPlanner::stepController() {
  // EpisodeDriver::step runs OneStepMppi::step, lines 3-8 of Algorithm 1
  // (sample the velocities, query the field at q_t, score, update the
  // Gaussian, project and step), and checks the motion to q_{t+1}.
  const int plansBefore = guided_ != nullptr ? guided_->plans() : 0;
  const long guideStepsBefore = guided_ != nullptr ? guided_->guideSteps() : 0;
  const Outcome outcome = driver_->step();
  const bool guideStep = guided_ != nullptr && guided_->guideSteps() > guideStepsBefore;
  if (guided_ != nullptr) statistics_.guidePlans += guided_->plans() - plansBefore;
  statistics_.guideSteps += guideStep;
  ++statistics_.steps;
  progressSteps_ = statistics_.steps;
  statistics_.controlSeconds += driver_->lastStepSeconds();
  // OneStepMppi queries each field once a step; a step along the guide, none.
  if (!guideStep) statistics_.fieldQueries += fieldCount_;
  if (outcome == Outcome::Collision || outcome == Outcome::JointLimit) return;  // the prefix stays
  appendState(driver_->state());
  if (outcome == Outcome::Reached) arrive();
}

void CdfMppiPlanner::arrive() {
  const ob::Goal& goal = *pdef_->getGoal();
  if (goal.isSatisfied(states_.back())) {
    reached_ = true;
    return;
  }
  if (si_->checkMotion(states_.back(), goalState_)) {
    states_.push_back(si_->cloneState(goalState_));
    nearest_ = states_.size() - 1;
    reached_ = goal.isSatisfied(states_.back());
  }
}

ob::PlannerStatus CdfMppiPlanner::solve(const ob::PlannerTerminationCondition& ptc) {
  if (!isSetup()) setup();
  if (!controller_) buildController();
  if (!controller_) {
    OMPL_ERROR("%s: %s", getName().c_str(), configurationError_.c_str());
    return ob::PlannerStatus::ABORT;
  }
  const ob::PlannerStatus query = readQuery(ptc);
  if (query != ob::PlannerStatus::UNKNOWN) return query;

  if (guided_ != nullptr) guided_->setInterruption([&ptc] { return ptc(); });
  while (!reached_ && !ptc) {
    if (driver_->outcome() != Outcome::Running && !nextAttempt()) break;
    stepController();
  }
  if (guided_ != nullptr) guided_->setInterruption(nullptr);
  return reportSolution();
}

std::shared_ptr<ob::Path> CdfMppiPlanner::pathTo(std::size_t last) const {
  auto path = std::make_shared<::ompl::geometric::PathGeometric>(si_);
  for (std::size_t i = 0; i <= last; ++i)
    path->append(states_[i]);
  return path;
}

void CdfMppiPlanner::reportApproximate() {
  // Nothing nearer the goal than the start: no solution worth the name.
  if (nearest_ == 0) return;
  const double difference =
      static_cast<const ob::GoalRegion&>(*pdef_->getGoal()).distanceGoal(states_[nearest_]);
  pdef_->addSolutionPath(pathTo(nearest_), true, difference, getName());
  approximateGiven_ = true;
}

ob::PlannerStatus CdfMppiPlanner::reportSolution() {
  if (reached_) {
    pdef_->addSolutionPath(pathTo(states_.size() - 1), false, 0.0, getName());
    return ob::PlannerStatus::EXACT_SOLUTION;
  }
  reportApproximate();
  return approximateGiven_ ? ob::PlannerStatus::APPROXIMATE_SOLUTION : ob::PlannerStatus::TIMEOUT;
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
  if (settings_.guided) {
    data.properties["guide plans INTEGER"] = std::to_string(s.guidePlans);
    data.properties["refused steps INTEGER"] = std::to_string(s.refusedSteps);
    data.properties["guide steps INTEGER"] = std::to_string(s.guideSteps);
  }
  data.properties["seed INTEGER"] = std::to_string(settings_.seed);
}

}  // namespace cdf_mppi::planning
