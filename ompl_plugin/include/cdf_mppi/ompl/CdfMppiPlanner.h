#pragma once

#include <ompl/base/Planner.h>
#include <Eigen/Core>
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "cdf_mppi/cdf/DistanceField.h"
#include "cdf_mppi/control/Controller.h"
#include "cdf_mppi/control/Episode.h"
#include "cdf_mppi/control/OneStepMppi.h"
#include "cdf_mppi/control/ParameterTable.h"
#include "cdf_mppi/ompl/GuidedMppi.h"
#include "cdf_mppi/ompl/JointStateMap.h"

namespace cdf_mppi::planning {

/// CDF-MPPI as an OMPL planner: one-step MPPI driven by a configuration space
/// distance field, Algorithm 1 of Li, Miyazaki and Kawashima, "One-Step Model
/// Predictive Path Integral for Manipulator Motion Planning Using
/// Configuration Space Distance Fields".
///
/// A feedback law rather than a search: from a start, each iteration runs one
/// control step of OneStepMppi (sample N joint velocities, query the field
/// once at q_t, score the samples by the angle cost, update the Gaussian,
/// apply its mean projected into the joint limits) and validates the motion
/// to q_{t+1} with SpaceInformation::checkMotion (EpisodeDriver, the loop
/// the benchmarks run too). Near the goal configuration (within the goal's
/// threshold, else `goal_tolerance`) the goal state itself is appended when
/// the motion to it is valid: a path reported EXACT_SOLUTION ends in a state
/// that satisfies the goal. An attempt that ends early (an invalid motion,
/// the step limit) is followed, while `ptc` allows, by a restart from its
/// last valid state with a fresh sample stream (seed + k) when `restarts` is
/// on, else by an attempt from the next start state; when none is left the
/// path to the visited state nearest the goal is an APPROXIMATE_SOLUTION.
/// With `guided`, GuidedMppi replaces OneStepMppi: at a stall, a guide
/// planned by RRTConnect over this space's validity checker, under `ptc`.
///
/// Made from a SpaceInformation alone, it takes its fields from the space's
/// validity checker, which must then be a CdfStateValidityChecker; other
/// checkers give no field, and the planner refuses them in setup() unless
/// fields were given to the constructor. States are any space that
/// JointStateMap maps (RealVectorStateSpace, or a compound of them), its
/// bounds the joint limits. Starts and goals come through OMPL's
/// PlannerInputStates (every start; a lazy goal is waited for under `ptc`);
/// the goal is any GoalSampleableRegion. Every knob is an OMPL parameter,
/// declared from the tables of OneStepMppi, GuidedMppi and Settings.
class CdfMppiPlanner : public ::ompl::base::Planner {
 public:
  /// The planner's own knobs, beside the controller's and the guide's.
  struct Settings {
    double goalTolerance = 0.1;  ///< rad, where the goal sets no threshold
    int maxSteps = 1000;         ///< control steps per attempt
    std::uint64_t seed = 1;      ///< attempt k draws from seed + k
    bool restarts = false;       ///< restart from the last valid state
    bool guided = false;         ///< GuidedMppi instead of OneStepMppi
  };
  static const ParameterTable<Settings>& settingsTable();

  /// Fields from the space's validity checker (a CdfStateValidityChecker).
  explicit CdfMppiPlanner(const ::ompl::base::SpaceInformationPtr& si);
  /// `fields`: what the controller consults (obstacles, the robot itself),
  /// whatever judges the states.
  CdfMppiPlanner(const ::ompl::base::SpaceInformationPtr& si, DistanceFields fields);
  ~CdfMppiPlanner() override;

  /// Control steps until the goal, the end of the last attempt or `ptc`.
  /// INVALID_START / INVALID_GOAL when no start or goal is valid (the log
  /// says why); ABORT when the planner is misconfigured (the message says
  /// why). Called again on the same query (the same start values and goal),
  /// it goes on where it stopped; on another, it starts afresh.
  ::ompl::base::PlannerStatus solve(const ::ompl::base::PlannerTerminationCondition& ptc) override;
  using ::ompl::base::Planner::solve;
  /// Forgets the episode: the next solve() starts afresh.
  void clear() override;
  void setup() override;
  void getPlannerData(::ompl::base::PlannerData& data) const override;

  /// Each setter validates the whole struct and throws std::invalid_argument
  /// naming the knob at fault (so ParamSet::setParam returns false for it).
  void setParameters(const OneStepMppi::Parameters& parameters);
  const OneStepMppi::Parameters& parameters() const { return parameters_; }
  void setGuideParameters(const GuidedMppi::Parameters& guide);
  const GuidedMppi::Parameters& guideParameters() const { return guide_; }
  void setSettings(const Settings& settings);
  const Settings& settings() const { return settings_; }

  /// What the solve() calls since clear() did.
  struct Statistics {
    long steps = 0;               ///< control steps, guide steps included
    double controlSeconds = 0.0;  ///< in Controller::step alone
    /// Queries of the fields' nearest(): one per field and control step
    /// (OneStepMppi::queryField); the optional barrier's own are not counted.
    std::size_t fieldQueries = 0;
    int restarts = 0;
    int guidePlans = 0;  ///< plans GuidedMppi made (when guided)
    /// Steps the space's checker refused that the guided controller went on
    /// from (EpisodeDriver::resume) instead of restarting.
    int refusedSteps = 0;
    /// Of the steps, those the guided controller took straight along its
    /// guide after a refused step (GuidedMppi::stepRefused).
    long guideSteps = 0;
    /// Control steps per second of the loop alone (docs/design.md's hz).
    double controlRate() const { return controlSeconds > 0 ? steps / controlSeconds : 0.0; }
  };
  const Statistics& statistics() const { return statistics_; }

 private:
  /// What makes two solve() calls one query: the start states' values and
  /// the goal (for a GoalState its state and threshold, else the object).
  struct QueryKey {
    std::vector<Eigen::VectorXd> starts;
    const ::ompl::base::Goal* goal = nullptr;
    Eigen::VectorXd goalState;
    double threshold = 0.0;
    bool operator==(const QueryKey& other) const;
  };

  template <class P>
  void declareTable(const ParameterTable<P>& table, const P CdfMppiPlanner::*values,
                    void (CdfMppiPlanner::*set)(const P&));
  /// The fields given, or those of the space's validity checker.
  DistanceFields fields() const;
  /// Builds the controller; on failure leaves it null and the reason in
  /// configurationError_.
  void buildController();
  /// Warns where the barrier's margin does not cover one step of the arm
  /// (OneStepMppi::Parameters::safetyMargin): a ball could then come inside
  /// the barrier's distance before the barrier holds it.
  void warnOfAShortBarrierMargin() const;
  /// The episode driver for this query's goal tolerance.
  void makeDriver();
  QueryKey queryKey() const;
  /// Begins a new query unless this is the one in progress. UNKNOWN when it
  /// can be planned, else the status solve() reports.
  ::ompl::base::PlannerStatus readQuery(const ::ompl::base::PlannerTerminationCondition& ptc);
  void logInvalidStarts() const;
  double goalThreshold() const;
  /// Episode from the next start; false when none is left.
  bool beginNextStart();
  void beginAttempt(const Eigen::VectorXd& from);
  /// After an attempt ended early: a restart or the next start; false: done.
  bool nextAttempt();
  /// One control step; appends the state reached unless the step failed.
  void stepController();
  void appendState(const Eigen::VectorXd& q);
  /// Near the goal configuration: the goal satisfied, with the goal state
  /// appended where the motion to it is valid.
  void arrive();
  /// The episode's path to `last` (index into states_).
  std::shared_ptr<::ompl::base::Path> pathTo(std::size_t last) const;
  /// Gives the finished episode's approximate path to the problem definition.
  void reportApproximate();
  ::ompl::base::PlannerStatus reportSolution();
  void freeStates();

  DistanceFields givenFields_;
  OneStepMppi::Parameters parameters_;
  GuidedMppi::Parameters guide_;
  Settings settings_;

  std::unique_ptr<JointStateMap> joints_;
  std::unique_ptr<Controller> controller_;  // OneStepMppi, or GuidedMppi when guided
  GuidedMppi* guided_ = nullptr;            // controller_ when it is a GuidedMppi
  std::unique_ptr<EpisodeDriver> driver_;
  std::size_t fieldCount_ = 0;
  std::string configurationError_;

  // The query, and its current episode: every state visited from the
  // episode's start, that start first.
  QueryKey query_;
  std::vector<const ::ompl::base::State*> starts_;  // valid starts, in order (pdef_'s)
  std::size_t nextStart_ = 0;
  ::ompl::base::State* goalState_ = nullptr;  // the goal configuration steered to
  Eigen::VectorXd goal_;
  std::vector<::ompl::base::State*> states_;
  double tolerance_ = 0.0;
  std::size_t nearest_ = 0;  // index into states_ of the state nearest the goal
  double nearestDistance_ = 0.0;
  bool reached_ = false, approximateGiven_ = false, queryBegun_ = false;
  int attempt_ = 0;
  Statistics statistics_;
  // Read by the benchmark's progress thread while solve() runs.
  std::atomic<double> progressDistance_{0.0};
  std::atomic<long> progressSteps_{0};
  std::atomic<int> progressRestarts_{0};
};

}  // namespace cdf_mppi::planning
