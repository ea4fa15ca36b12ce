#include "cdf_mppi/control/Episode.h"

#include <chrono>

#include "cdf_mppi/Error.h"

namespace cdf_mppi {

const char* toString(Outcome outcome) {
  switch (outcome) {
    case Outcome::Running:
      return "running";
    case Outcome::Reached:
      return "reached";
    case Outcome::Collision:
      return "collision";
    case Outcome::JointLimit:
      return "joint_limit";
    case Outcome::StepLimit:
      return "step_limit";
    case Outcome::Stalled:
      return "stalled";
  }
  return "?";
}

EpisodeDriver::EpisodeDriver(Controller& controller, Eigen::VectorXd lower, Eigen::VectorXd upper,
                             MotionTest motionFree, const EpisodeOptions& options)
    : controller_(controller),
      lower_(std::move(lower)),
      upper_(std::move(upper)),
      motionFree_(std::move(motionFree)),
      options_(options) {
  if (options.maxSteps < 1 || !(options.goalTolerance > 0))
    throw Error("episode options: maxSteps and goalTolerance must be positive");
  if (!motionFree_) throw Error("episode: no test of the steps' motions");
}

void EpisodeDriver::begin(const Eigen::VectorXd& start, const Eigen::VectorXd& goal,
                          std::uint64_t seed) {
  controller_.reset(start, goal, seed);
  q_ = start;
  goal_ = goal;
  outcome_ = Outcome::Running;
  steps_ = resting_ = 0;
  pathLength_ = controlSeconds_ = 0.0;
}

Outcome EpisodeDriver::step() {
  if (outcome_ != Outcome::Running) return outcome_;
  using Clock = std::chrono::steady_clock;
  const Clock::time_point begin = Clock::now();
  controller_.step(q_, next_);
  lastStepSeconds_ = std::chrono::duration<double>(Clock::now() - begin).count();
  controlSeconds_ += lastStepSeconds_;
  ++steps_;
  const double slack = 1e-9;  // the projection keeps q inside, up to rounding
  if (!((next_.array() >= lower_.array() - slack).all() &&
        (next_.array() <= upper_.array() + slack).all()))
    return outcome_ = Outcome::JointLimit;
  if (!motionFree_(q_, next_)) return outcome_ = Outcome::Collision;
  const double stepLength = (next_ - q_).norm();
  pathLength_ += stepLength;
  resting_ = stepLength < options_.stallStep ? resting_ + 1 : 0;
  q_.swap(next_);
  if ((q_ - goal_).norm() < options_.goalTolerance) return outcome_ = Outcome::Reached;
  if (options_.stallSteps > 0 && resting_ >= options_.stallSteps)
    return outcome_ = Outcome::Stalled;
  if (steps_ >= options_.maxSteps) return outcome_ = Outcome::StepLimit;
  return Outcome::Running;
}

bool EpisodeDriver::resume() {
  if (outcome_ != Outcome::Collision) return false;
  outcome_ = Outcome::Running;
  return true;
}

EpisodeResult runEpisode(Controller& controller, const CollisionChecker& judge,
                         const Eigen::VectorXd& start, const Eigen::VectorXd& goal,
                         std::uint64_t seed, const EpisodeOptions& options) {
  const RobotModel& robot = judge.robot();
  robot.validateConfiguration(start, "episode start");
  robot.validateConfiguration(goal, "episode goal");
  Contact contact;
  if (judge.inCollision(start, &contact))
    throw Error("episode start is in collision: " + judge.describe(contact));
  if (judge.inCollision(goal, &contact))
    throw Error("episode goal is in collision: " + judge.describe(contact));
  if (!(options.checkResolution > 0))
    throw Error("episode options: checkResolution must be positive");
  EpisodeResult result;
  EpisodeDriver driver(
      controller, robot.lowerLimits(), robot.upperLimits(),
      [&](const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
        return !judge.segmentInCollision(a, b, options.checkResolution, nullptr, &result.contact);
      },
      options);
  driver.begin(start, goal, seed);
  if (options.recordTrajectory) result.trajectory.push_back(start);
  Outcome outcome = Outcome::Running;
  while (outcome == Outcome::Running) {
    outcome = driver.step();
    const bool moved = outcome != Outcome::Collision && outcome != Outcome::JointLimit;
    if (options.recordTrajectory && moved) result.trajectory.push_back(driver.state());
  }
  result.outcome = outcome;
  result.steps = driver.steps();
  result.pathLength = driver.pathLength();
  result.controlSeconds = driver.controlSeconds();
  return result;
}

}  // namespace cdf_mppi
