#pragma once

#include <ompl/base/ScopedState.h>
#include <ompl/base/SpaceInformation.h>
#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include "cdf_mppi/cdf/DistanceField.h"
#include "cdf_mppi/control/Controller.h"
#include "cdf_mppi/control/OneStepMppi.h"
#include "cdf_mppi/control/ProgressWindow.h"
#include "cdf_mppi/ompl/JointStateMap.h"

namespace cdf_mppi::planning {

/// Beyond the paper: CDF-MPPI with a guide for the local minima a reactive
/// law cannot leave.
///
/// OneStepMppi drives toward the goal. When the distance to its target has
/// fallen by less than `progress` over `window` steps, OMPL's RRTConnect
/// plans from q_t to the goal, its states judged by a given test (the exact
/// checker in bench_panda, the space's validity checker in CdfMppiPlanner;
/// the distance field is some hundred times slower per state), the path is
/// shortcut (greedily between vertices, then `shortcuts` times between random
/// points), and the controller steers at its vertices in turn
/// (OneStepMppi::setWaypoint), passing one within `waypointRadius`. The
/// executed motion is still the controller's, barrier included; the guide
/// only moves its target. Another stall plans again from where the arm is.
///
/// A guide's states are judged by the given test and, unless
/// `fieldBodies` is off, by the fields' bodies too: outside them, or no
/// deeper in them than the arm is where the guide starts (the barrier acts on
/// the field's estimate at discrete steps, so it may have let the arm in).
/// Where no such guide is found, one by the given test alone, and so the
/// episode's later plans (`judgeFallback`). A step the planner's checker
/// refused is followed by one straight along the guide (stepRefused).
///
/// The plan runs inside step() and is timed with it. Planning is seeded from
/// the episode's seed, so an episode repeats itself unless a plan runs into
/// `planSeconds` or is interrupted.
class GuidedMppi : public Controller {
 public:
  struct Parameters {
    int window = 50;              ///< steps of the progress window
    double progress = 0.05;       ///< rad the target distance must fall per window
    double resolution = 0.05;     ///< rad between the exact checks of a guide's segment
    double waypointRadius = 0.1;  ///< rad
    /// Time limit (s) of one plan. Where the bodies close the way, the plan
    /// runs to it before the judge's fallback: 0.3 s, chosen on seed 2's
    /// problem families (tables within 1 s: 87-89 % at 1 s, 90-91 % at 0.5,
    /// 94-95 % at 0.3; solved in 5 s 99, 100, 98-99 %; shelves and boxes the
    /// same), and measured on seed 1's (README, "Problem families").
    double planSeconds = 0.3;
    int shortcuts = 100;  ///< shortcut attempts between random points of a guide
    /// A guide's states must also be outside the fields' own bodies
    /// (DistanceField::collisionDepth 0, or no lower than at the guide's
    /// start): the controller's barrier keeps it there, so a guide that
    /// passes where only the judge's geometry fits (the fields' capsules
    /// stand outside the meshes) cannot always be followed.
    bool fieldBodies = true;
    /// Where no guide outside the bodies is found in planSeconds, plan once
    /// more by the given test alone, and so every later plan of the episode
    /// (the bodies' excess over the judge's geometry can close a passage):
    /// the controller follows such a guide as far as its barrier lets it.
    bool judgeFallback = true;
  };

  /// Whether a configuration is free: the judge of the guide's states.
  using FreeTest = std::function<bool(const Eigen::VectorXd&)>;

  /// `mppi`: the controller's parameters (its own escape must be off: the
  /// guide replaces it). Throws Error on invalid parameters or no test.
  GuidedMppi(DistanceFields fields, Eigen::VectorXd lower, Eigen::VectorXd upper,
             const OneStepMppi::Parameters& mppi, const Parameters& guide, FreeTest isFree);
  ~GuidedMppi() override;

  std::string name() const override { return "cdf_mppi_guided"; }
  void reset(const Eigen::VectorXd& start, const Eigen::VectorXd& goal,
             std::uint64_t seed) override;
  void step(const Eigen::VectorXd& q, Eigen::VectorXd& next) override;
  /// The last step was refused by a judge finer than the fields' bodies (the
  /// planner's checker, on the robot's meshes), and the arm stayed where it
  /// was. While a guide is followed, the next steps go straight at its
  /// vertex, a controller step long each, as far as the vertex and while the
  /// guide's test finds them free (where the first is not, a guide is
  /// planned from where the arm stands and followed so); then the
  /// controller's again.
  void stepRefused() { refused_ = true; }
  /// A plan also ends, without a guide, as soon as `interrupted` returns true
  /// (CdfMppiPlanner passes its solve()'s termination condition); empty: never.
  void setInterruption(std::function<bool()> interrupted) { interrupted_ = std::move(interrupted); }

  const OneStepMppi& controller() const { return mppi_; }
  /// Plans made and plans that found a path, this episode.
  int plans() const { return plans_; }
  int guides() const { return guides_; }
  /// Whether the bodies closed the way this episode (judgeFallback), so that
  /// plans are by the given test alone.
  bool plansByJudgeAlone() const { return judgeAlone_; }
  /// Steps taken straight along a guide (stepRefused), not the controller's.
  long guideSteps() const { return guideSteps_; }
  /// The guide being followed (its vertices after q_t at planning), or empty.
  const std::vector<Eigen::VectorXd>& waypoints() const { return waypoints_; }

  /// Every knob of Parameters with its name and valid range.
  static const ParameterTable<Parameters>& parameterTable();
  /// Throws Error naming the first invalid parameter.
  static void validate(const Parameters& parameters);

 private:
  /// Plans from q to the goal; on success the controller follows the path.
  void plan(const Eigen::VectorXd& q);
  /// One RRTConnect plan from q to the goal by si_'s test, shortcut; empty
  /// if none was found in time.
  std::vector<Eigen::VectorXd> solve(const Eigen::VectorXd& q) const;
  /// Writes a step from q straight at the guide's vertex, as long as a
  /// controller step; false if no guide is followed or the motion is not free.
  bool stepAlongGuide(const Eigen::VectorXd& q, Eigen::VectorXd& next) const;
  /// Moves the controller's target on past the vertices within reach.
  void advance(const Eigen::VectorXd& q);
  /// The path shortened by greedy and random shortcuts, both ends kept.
  std::vector<Eigen::VectorXd> shortcut(const std::vector<Eigen::VectorXd>& path) const;
  bool motionFree(const Eigen::VectorXd& a, const Eigen::VectorXd& b) const;
  /// Whether q is no deeper in any field's bodies than allowedDepth_.
  bool noDeeperInFieldBodies(const Eigen::VectorXd& q) const;
  /// The least DistanceField::collisionDepth of q over the fields (<= 0).
  double fieldBodiesDepth(const Eigen::VectorXd& q) const;

  OneStepMppi mppi_;
  mutable std::vector<FieldWorkspace> workspaces_;  // the guide's queries of mppi_'s fields
  Parameters parameters_;
  ::ompl::base::SpaceInformationPtr si_;
  std::unique_ptr<JointStateMap> joints_;                   // of si_'s space
  std::unique_ptr<::ompl::base::ScopedState<>> from_, to_;  // motionFree's states
  ProgressWindow progress_;
  Eigen::VectorXd goal_;
  std::vector<Eigen::VectorXd> waypoints_;
  std::size_t next_ = 0;     // index of the vertex being steered at
  bool refused_ = false;     // the last step was refused (stepRefused)
  bool judgeAlone_ = false;  // the bodies closed the way: plans by the judge alone
  bool alongGuide_ = false;  // stepping straight along the guide (stepRefused)
  long guideSteps_ = 0;
  std::uint64_t seed_ = 0;
  int plans_ = 0, guides_ = 0;
  // Collision depth a guide's states may have: the plan's start's; -infinity
  // for the judge's test alone.
  double allowedDepth_ = 0.0;
  std::function<bool()> interrupted_;
};

}  // namespace cdf_mppi::planning
