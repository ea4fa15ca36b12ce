#include "cdf_mppi/ompl/GuidedMppi.h"

#include <ompl/base/ScopedState.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/datastructures/NearestNeighborsLinear.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <utility>

#include "cdf_mppi/Error.h"

namespace cdf_mppi::planning {

namespace ob = ::ompl::base;
namespace og = ::ompl::geometric;

namespace {

/// OMPL's uniform sampler with a seed of its own: OMPL seeds samplers from
/// one process-wide sequence, so a plan would depend on what else ran first.
class SeededSampler : public ob::RealVectorStateSampler {
 public:
  SeededSampler(const ob::StateSpace* space, std::uint_fast32_t seed)
      : ob::RealVectorStateSampler(space) {
    rng_.setLocalSeed(seed);
  }
};

}  // namespace

const ParameterTable<GuidedMppi::Parameters>& GuidedMppi::parameterTable() {
  using P = Parameters;
  constexpr double kAny = std::numeric_limits<double>::max();
  static const ParameterTable<P> table = {
      {"guide_window", [](P& p) -> int& { return p.window; }, 1, false, kAny, "10:10:500"},
      {"guide_progress", [](P& p) -> double& { return p.progress; }, 0, false, kAny, "0:0.01:0.5"},
      {"guide_resolution", [](P& p) -> double& { return p.resolution; }, 0, true, kAny,
       "0.001:0.001:0.1"},
      {"guide_waypoint_radius", [](P& p) -> double& { return p.waypointRadius; }, 0, true, kAny,
       "0.01:0.01:1"},
      {"guide_plan_seconds", [](P& p) -> double& { return p.planSeconds; }, 0, true, kAny,
       "0.1:0.1:10"},
      {"guide_shortcuts", [](P& p) -> int& { return p.shortcuts; }, 0, false, kAny, "0:10:1000"},
      {"guide_field_bodies", [](P& p) -> bool& { return p.fieldBodies; }, 0, false, 1, "0,1"},
      {"guide_judge_fallback", [](P& p) -> bool& { return p.judgeFallback; }, 0, false, 1, "0,1"},
  };
  return table;
}

void GuidedMppi::validate(const Parameters& p) {
  validateParameters(parameterTable(), p, "GuidedMppi");
}

GuidedMppi::GuidedMppi(DistanceFields fields, Eigen::VectorXd lower, Eigen::VectorXd upper,
                       const OneStepMppi::Parameters& mppi, const Parameters& guide,
                       FreeTest isFree)
    : mppi_(std::move(fields), lower, upper, mppi),
      workspaces_(makeWorkspaces(mppi_.fields())),
      parameters_(guide),
      progress_(guide.window, guide.progress) {
  validate(guide);
  if (mppi.escapeWindow != 0)
    throw Error(
        "GuidedMppi: the controller's own escape must be off (escapeWindow 0): "
        "the guide replaces it");
  if (!isFree) throw Error("GuidedMppi: no test of the guide's states");
  const auto space = jointSpace(lower, upper);
  joints_ = std::make_unique<JointStateMap>(space, "GuidedMppi");
  space->setStateSamplerAllocator([this](const ob::StateSpace* s) {
    return std::make_shared<SeededSampler>(
        s, static_cast<std::uint_fast32_t>(seed_ * 7919u + static_cast<std::uint64_t>(plans_)));
  });
  si_ = std::make_shared<ob::SpaceInformation>(space);
  si_->setStateValidityChecker([this, isFree = std::move(isFree)](const ob::State* s) {
    const Eigen::VectorXd q = joints_->configuration(s);
    return isFree(q) && (!parameters_.fieldBodies || noDeeperInFieldBodies(q));
  });
  si_->setStateValidityCheckingResolution(guide.resolution / space->getMaximumExtent());
  si_->setup();
  from_ = std::make_unique<ob::ScopedState<>>(si_);
  to_ = std::make_unique<ob::ScopedState<>>(si_);
}

GuidedMppi::~GuidedMppi() = default;

bool GuidedMppi::noDeeperInFieldBodies(const Eigen::VectorXd& q) const {
  if (allowedDepth_ == -std::numeric_limits<double>::infinity()) return true;  // judge alone
  const DistanceFields& fields = mppi_.fields();
  for (std::size_t k = 0; k < fields.size(); ++k)
    if (fields[k]->collisionDepth(q, workspaces_[k]) < allowedDepth_) return false;
  return true;
}

double GuidedMppi::fieldBodiesDepth(const Eigen::VectorXd& q) const {
  const DistanceFields& fields = mppi_.fields();
  double depth = 0.0;
  for (std::size_t k = 0; k < fields.size(); ++k)
    depth = std::min(depth, fields[k]->collisionDepth(q, workspaces_[k]));
  return depth;
}

void GuidedMppi::reset(const Eigen::VectorXd& start, const Eigen::VectorXd& goal,
                       std::uint64_t seed) {
  mppi_.reset(start, goal, seed);
  goal_ = goal;
  seed_ = seed;
  waypoints_.clear();
  progress_.restart();
  plans_ = guides_ = 0;
  refused_ = judgeAlone_ = alongGuide_ = false;
  guideSteps_ = 0;
}

void GuidedMppi::step(const Eigen::VectorXd& q, Eigen::VectorXd& next) {
  advance(q);
  const Eigen::VectorXd& target = waypoints_.empty() ? goal_ : waypoints_[next_];
  if (progress_.stalled((target - q).norm())) plan(q);
  // After a refused step the arm goes straight along the guide, as far as
  // its vertex: from where it stands the barrier, acting on the bodies'
  // estimate, may steer into the same collision again. From the plan's start
  // that motion was checked when the guide was planned; from elsewhere it
  // may not be free, and then a guide is planned from here.
  if (std::exchange(refused_, false) && !waypoints_.empty()) {
    alongGuide_ = stepAlongGuide(q, next);
    if (!alongGuide_) {
      plan(q);
      alongGuide_ = stepAlongGuide(q, next);
    }
  } else if (alongGuide_) {
    alongGuide_ = stepAlongGuide(q, next);
  }
  if (alongGuide_) {
    ++guideSteps_;
    return;
  }
  mppi_.step(q, next);
}

bool GuidedMppi::stepAlongGuide(const Eigen::VectorXd& q, Eigen::VectorXd& next) const {
  if (waypoints_.empty()) return false;
  const Eigen::VectorXd toVertex = waypoints_[next_] - q;
  const double length = mppi_.parameters().maxVelocity * mppi_.parameters().timeStep;
  const double distance = toVertex.norm();
  next = distance <= length ? waypoints_[next_] : q + (length / distance) * toVertex;
  return motionFree(q, next);
}

void GuidedMppi::advance(const Eigen::VectorXd& q) {
  if (waypoints_.empty()) return;
  const std::size_t before = next_;
  while (next_ < waypoints_.size() && (waypoints_[next_] - q).norm() < parameters_.waypointRadius)
    ++next_;
  if (next_ == before) return;
  progress_.restart();
  alongGuide_ = false;
  if (next_ < waypoints_.size()) {
    mppi_.setWaypoint(waypoints_[next_]);
  } else {  // the last vertex is the goal: steer at it as the controller does
    waypoints_.clear();
    mppi_.clearWaypoint();
  }
}

void GuidedMppi::plan(const Eigen::VectorXd& q) {
  ++plans_;
  std::vector<Eigen::VectorXd> guide;
  if (!judgeAlone_) {
    // The barrier acts on the field's estimate at discrete steps, so the arm
    // can be in the bodies where the judge finds it free: the guide may lead
    // out from there, no deeper than it starts.
    allowedDepth_ = parameters_.fieldBodies ? fieldBodiesDepth(q) : 0.0;
    guide = solve(q);
    // Where no guide keeps out of the bodies (their excess over the meshes
    // can close a passage the meshes leave open), this plan and the later
    // ones of the episode are by the judge alone: the passage stays closed,
    // and the controller follows such a guide as far as its barrier lets it.
    judgeAlone_ = guide.empty() && parameters_.fieldBodies && parameters_.judgeFallback &&
                  !(interrupted_ && interrupted_());
  }
  if (guide.empty() && judgeAlone_) {
    allowedDepth_ = -std::numeric_limits<double>::infinity();
    guide = solve(q);
  }
  if (guide.empty()) return;
  waypoints_.assign(guide.begin() + 1, guide.end());
  next_ = 0;
  ++guides_;
  progress_.restart();
  mppi_.setWaypoint(waypoints_.front());
}

std::vector<Eigen::VectorXd> GuidedMppi::solve(const Eigen::VectorXd& q) const {
  ob::ScopedState<> start(si_), goal(si_);
  joints_->toState(q, start.get());
  joints_->toState(goal_, goal.get());
  auto problem = std::make_shared<ob::ProblemDefinition>(si_);
  problem->setStartAndGoalStates(start, goal);
  auto planner = std::make_shared<og::RRTConnect>(si_);
  // OMPL's default neighbour structure draws its pivots from the process-wide
  // seed; a linear scan is exact and, for a few thousand states, cheap.
  planner->setNearestNeighbors<::ompl::NearestNeighborsLinear>();
  planner->setProblemDefinition(problem);
  ob::PlannerTerminationCondition ptc =
      ob::timedPlannerTerminationCondition(parameters_.planSeconds);
  if (interrupted_)
    ptc = ob::plannerOrTerminationCondition(ptc, ob::PlannerTerminationCondition(interrupted_));
  if (planner->solve(ptc) != ob::PlannerStatus::EXACT_SOLUTION) return {};
  const auto& path = static_cast<const og::PathGeometric&>(*problem->getSolutionPath());
  std::vector<Eigen::VectorXd> vertices;
  for (std::size_t i = 0; i < path.getStateCount(); ++i)
    vertices.push_back(joints_->configuration(path.getState(i)));
  return shortcut(vertices);
}

bool GuidedMppi::motionFree(const Eigen::VectorXd& a, const Eigen::VectorXd& b) const {
  joints_->toState(a, from_->get());
  joints_->toState(b, to_->get());
  return si_->checkMotion(from_->get(), to_->get());
}

std::vector<Eigen::VectorXd> GuidedMppi::shortcut(const std::vector<Eigen::VectorXd>& path) const {
  // Greedy: from each kept vertex, straight to the farthest later vertex it
  // sees.
  std::vector<Eigen::VectorXd> kept = {path.front()};
  for (std::size_t i = 0; i + 1 < path.size();) {
    std::size_t j = path.size() - 1;
    while (j > i + 1 && !motionFree(path[i], path[j]))
      --j;
    kept.push_back(path[j]);
    i = j;
  }
  // Then OMPL's shortcutting, with the episode's seed (OMPL's simplifier
  // draws from the process-wide one): two points drawn along the path by arc
  // length are joined straight where that motion is free.
  std::mt19937_64 rng(seed_ * 104729u + static_cast<std::uint64_t>(plans_));
  for (int attempt = 0; attempt < parameters_.shortcuts && kept.size() > 2; ++attempt) {
    std::vector<double> along = {0.0};  // arc length at each vertex
    for (std::size_t i = 1; i < kept.size(); ++i)
      along.push_back(along.back() + (kept[i] - kept[i - 1]).norm());
    std::uniform_real_distribution<double> draw(0.0, along.back());
    double s1 = draw(rng), s2 = draw(rng);
    if (s1 > s2) std::swap(s1, s2);
    const auto segment = [&](double s) {
      return static_cast<std::size_t>(std::upper_bound(along.begin(), along.end() - 1, s) -
                                      along.begin() - 1);
    };
    const std::size_t i = segment(s1), j = segment(s2);
    if (i == j) continue;  // one straight segment already
    const auto point = [&](std::size_t k, double s) -> Eigen::VectorXd {
      const double t = (s - along[k]) / std::max(along[k + 1] - along[k], 1e-12);
      return kept[k] + t * (kept[k + 1] - kept[k]);
    };
    const Eigen::VectorXd a = point(i, s1), b = point(j, s2);
    if (!motionFree(a, b)) continue;
    std::vector<Eigen::VectorXd> shorter(kept.begin(), kept.begin() + static_cast<long>(i) + 1);
    shorter.push_back(a);
    shorter.push_back(b);
    shorter.insert(shorter.end(), kept.begin() + static_cast<long>(j) + 1, kept.end());
    kept = std::move(shorter);
  }
  return kept;
}

}  // namespace cdf_mppi::planning
