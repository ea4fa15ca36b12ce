#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <vector>

#include "cdf_mppi/collision/CollisionChecker.h"
#include "cdf_mppi/control/Controller.h"

namespace cdf_mppi {

/// How one run of a controller from a start to a goal is refereed.
struct EpisodeOptions {
  double goalTolerance = 0.1;  ///< allow_range (rad)
  int maxSteps = 1000;
  /// Every control step's segment is checked by the exact checker at this
  /// joint-space resolution (rad), both ends included.
  double checkResolution = 0.01;
  /// An episode whose every step over the last stallSteps steps was shorter
  /// than stallStep (rad) ends as Stalled (0 disables): a deterministic
  /// controller at rest at a fixed point (the QP trapped at its barrier) would
  /// never move again and only burn the step limit. Sampling controllers
  /// never rest that still.
  int stallSteps = 20;
  double stallStep = 1e-6;
  bool recordTrajectory = false;
};

/// How an episode ended; Running while it goes on.
enum class Outcome { Running, Reached, Collision, JointLimit, StepLimit, Stalled };
const char* toString(Outcome outcome);

struct EpisodeResult {
  Outcome outcome = Outcome::StepLimit;
  int steps = 0;
  double pathLength = 0.0;                  ///< Eq. `path-len` (rad)
  double controlSeconds = 0.0;              ///< time spent in Controller::step alone
  Contact contact;                          ///< what collided, for Outcome::Collision
  std::vector<Eigen::VectorXd> trajectory;  ///< q_0 .. q_T when recorded

  bool success() const { return outcome == Outcome::Reached; }
  /// Control steps per second of the planning loop.
  double hz() const { return controlSeconds > 0 ? steps / controlSeconds : 0.0; }
};

/// The one loop that drives a controller from a start toward a goal, a
/// control step at a time, for runEpisode and CdfMppiPlanner alike: one rule
/// for timing (Controller::step alone), judging (joint limits, then the
/// step's motion) and stopping (goal tolerance, step limit, stall).
class EpisodeDriver {
 public:
  /// Whether the motion of one control step is free: the exact checker's
  /// segment test in runEpisode, SpaceInformation::checkMotion in the planner.
  using MotionTest = std::function<bool(const Eigen::VectorXd& from, const Eigen::VectorXd& to)>;

  /// `lower`/`upper`: the joint limits a step must stay inside (1e-9 rad of
  /// rounding allowed). Only goalTolerance, maxSteps and the stall rule of
  /// `options` apply here.
  EpisodeDriver(Controller& controller, Eigen::VectorXd lower, Eigen::VectorXd upper,
                MotionTest motionFree, const EpisodeOptions& options);

  /// Starts an attempt from `start`: the controller is reset with `seed`,
  /// the step count, path length and time restart. A restart from the
  /// current state is begin(state(), goal, another seed).
  void begin(const Eigen::VectorXd& start, const Eigen::VectorXd& goal, std::uint64_t seed);
  /// One control step. The state moves on unless the step left the limits
  /// or its motion was not free (JointLimit, Collision). Running while the
  /// attempt goes on; a step after the end changes nothing.
  Outcome step();
  /// After a Collision outcome: the refused step is dropped and the attempt
  /// goes on from the same state, with the controller as it was (no reset).
  /// Returns false, changing nothing, after any other outcome.
  bool resume();

  const Eigen::VectorXd& state() const { return q_; }  ///< q_t
  Outcome outcome() const { return outcome_; }
  int steps() const { return steps_; }
  double pathLength() const { return pathLength_; }  ///< Eq. `path-len` (rad)
  double controlSeconds() const { return controlSeconds_; }
  double lastStepSeconds() const { return lastStepSeconds_; }

 private:
  Controller& controller_;
  Eigen::VectorXd lower_, upper_, goal_, q_, next_;
  MotionTest motionFree_;
  EpisodeOptions options_;
  Outcome outcome_ = Outcome::Running;
  int steps_ = 0, resting_ = 0;
  double pathLength_ = 0.0, controlSeconds_ = 0.0, lastStepSeconds_ = 0.0;
};

/// Runs the controller from `start` until it is within the goal tolerance, the
/// judge finds a collision on a step's segment, a joint limit is left, or the
/// step or stall limit ends it. Only Controller::step is timed. Throws Error
/// when start or goal is malformed, outside the limits or in collision.
EpisodeResult runEpisode(Controller& controller, const CollisionChecker& judge,
                         const Eigen::VectorXd& start, const Eigen::VectorXd& goal,
                         std::uint64_t seed, const EpisodeOptions& options);

}  // namespace cdf_mppi
