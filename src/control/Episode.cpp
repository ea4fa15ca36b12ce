#include "cdf_mppi/control/Episode.h"

#include <chrono>

#include "cdf_mppi/Error.h"

namespace cdf_mppi {

const char* toString(Outcome outcome) {
  switch (outcome) {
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

EpisodeResult runEpisode(Controller& controller, const CollisionChecker& judge,
                         const Eigen::VectorXd& start, const Eigen::VectorXd& goal,
                         std::uint64_t seed, const EpisodeOptions& options) {
  using Clock = std::chrono::steady_clock;
  const RobotModel& robot = judge.robot();
  robot.validateConfiguration(start, "episode start");
  robot.validateConfiguration(goal, "episode goal");
  Contact contact;
  if (judge.inCollision(start, &contact))
    throw Error("episode start is in collision: " + judge.describe(contact));
  if (judge.inCollision(goal, &contact))
    throw Error("episode goal is in collision: " + judge.describe(contact));
  if (options.maxSteps < 1 || !(options.goalTolerance > 0) || !(options.checkResolution > 0))
    throw Error("episode options: maxSteps, goalTolerance and checkResolution must be positive");
  EpisodeResult result;
  controller.reset(start, goal, seed);
  Eigen::VectorXd q = start, next;
  int resting = 0;
  if (options.recordTrajectory) result.trajectory.push_back(q);
  for (int t = 0; t < options.maxSteps; ++t) {
    const Clock::time_point begin = Clock::now();
    controller.step(q, next);
    result.controlSeconds += std::chrono::duration<double>(Clock::now() - begin).count();
    ++result.steps;
    if (!robot.withinLimits(next, 1e-9)) {
      result.outcome = Outcome::JointLimit;
      return result;
    }
    if (judge.segmentInCollision(q, next, options.checkResolution, nullptr, &result.contact)) {
      result.outcome = Outcome::Collision;
      return result;
    }
    const double stepLength = (next - q).norm();
    result.pathLength += stepLength;
    resting = stepLength < options.stallStep ? resting + 1 : 0;
    q = next;
    if (options.recordTrajectory) result.trajectory.push_back(q);
    if ((q - goal).norm() < options.goalTolerance) {
      result.outcome = Outcome::Reached;
      return result;
    }
    if (options.stallSteps > 0 && resting >= options.stallSteps) {
      result.outcome = Outcome::Stalled;
      return result;
    }
  }
  result.outcome = Outcome::StepLimit;
  return result;
}

}  // namespace cdf_mppi
