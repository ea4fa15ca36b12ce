#pragma once

#include <Eigen/Core>
#include <cstdint>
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

enum class Outcome { Reached, Collision, JointLimit, StepLimit, Stalled };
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

/// Runs the controller from `start` until it is within the goal tolerance, the
/// judge finds a collision on a step's segment, a joint limit is left, or the
/// step or stall limit ends it. Only Controller::step is timed. Throws Error
/// when start or goal is malformed, outside the limits or in collision.
EpisodeResult runEpisode(Controller& controller, const CollisionChecker& judge,
                         const Eigen::VectorXd& start, const Eigen::VectorXd& goal,
                         std::uint64_t seed, const EpisodeOptions& options);

}  // namespace cdf_mppi
