#pragma once

#include <ompl/base/Planner.h>
#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <vector>

#include "cdf_mppi/cdf/DistanceField.h"
#include "cdf_mppi/control/Controller.h"
#include "cdf_mppi/control/OneStepMppi.h"

namespace cdf_mppi::ompl {

/// CDF-MPPI as an OMPL planner: one-step MPPI driven by a configuration space
/// distance field, Algorithm 1 of Li, Miyazaki and Kawashima, "One-Step Model
/// Predictive Path Integral for Manipulator Motion Planning Using
/// Configuration Space Distance Fields".
///
/// A feedback law rather than a search: from the start, each iteration runs
/// one control step of OneStepMppi (sample N joint velocities, query the
/// field once at q_t, score the samples by the angle cost, update the
/// Gaussian, apply its mean projected into the joint limits) and validates
/// the motion to q_{t+1} with SpaceInformation::checkMotion. It ends at the
/// goal (an exact solution), or at the first invalid motion or the step
/// limit (an approximate solution: the path to the visited state nearest the
/// goal), or when the termination condition fires. Beyond the paper,
/// `restarts` begins a new attempt from the last valid state with a fresh
/// sample stream (seed + k) whenever an attempt ends early and time remains,
/// and `guided` runs GuidedMppi instead of OneStepMppi: at a stall, a guide
/// planned by RRTConnect over this space's validity checker (the escape must
/// then be off).
///
/// The state space must be a RealVectorStateSpace of the fields' joints
/// whose bounds are the joint limits. The goal is a GoalState or any
/// GoalSampleableRegion (a goal configuration is sampled from it); it is
/// reached within the goal's threshold when one is set, else within
/// `goal_tolerance` (rad). Every knob is an OMPL parameter (declareParam).
class CdfMppiPlanner : public ::ompl::base::Planner {
 public:
  /// `fields`: what the controller consults (obstacles, the robot itself).
  /// Misconfiguration is reported by setup() and solve(), never thrown.
  CdfMppiPlanner(const ::ompl::base::SpaceInformationPtr& si, DistanceFields fields,
                 const OneStepMppi::Parameters& parameters = OneStepMppi::Parameters());
  ~CdfMppiPlanner() override;

  /// Algorithm 1's control loop until the goal, the end of the attempt or
  /// `ptc`. EXACT_SOLUTION at the goal; APPROXIMATE_SOLUTION with the path
  /// to the state nearest the goal otherwise, TIMEOUT when no state came
  /// nearer than the start; INVALID_START / INVALID_GOAL for a start or goal
  /// that is not finite, leaves the bounds or is invalid; ABORT when the
  /// planner is misconfigured (the message says why). Called again on the
  /// same query, it goes on where it stopped.
  ::ompl::base::PlannerStatus solve(const ::ompl::base::PlannerTerminationCondition& ptc) override;
  using ::ompl::base::Planner::solve;
  /// Forgets the episode: the next solve() starts afresh from the start.
  void clear() override;
  void setup() override;
  void getPlannerData(::ompl::base::PlannerData& data) const override;

  // The controller's parameters (OneStepMppi::Parameters, the paper's
  // symbols in brackets). A setter throws std::invalid_argument on a value
  // OneStepMppi rejects, so ParamSet::setParam returns false for it.
  void setSamples(int samples);  ///< N
  int getSamples() const { return parameters_.samples; }
  void setTimeStep(double seconds);  ///< dt (s)
  double getTimeStep() const { return parameters_.timeStep; }
  void setMaxVelocity(double radiansPerSecond);
  double getMaxVelocity() const { return parameters_.maxVelocity; }
  void setInitialStd(double radiansPerSecond);  ///< Sigma_0 = initialStd^2 I
  double getInitialStd() const { return parameters_.initialStd; }
  void setObstacleAngleWeight(double weight);  ///< alpha_1
  double getObstacleAngleWeight() const { return parameters_.cost.obstacleAngleWeight; }
  void setGoalAngleWeight(double weight);  ///< alpha_2
  double getGoalAngleWeight() const { return parameters_.cost.goalAngleWeight; }
  void setActivationDistance(double radians);  ///< d_act
  double getActivationDistance() const { return parameters_.cost.activationDistance; }
  void setTemperature(double beta);  ///< beta
  double getTemperature() const { return parameters_.update.temperature; }
  void setMeanFilter(double alpha);  ///< alpha_mu
  double getMeanFilter() const { return parameters_.update.meanFilter; }
  void setCovarianceFilter(double alpha);  ///< alpha_Sigma
  double getCovarianceFilter() const { return parameters_.update.covarianceFilter; }
  void setCovarianceFloor(double floor);
  double getCovarianceFloor() const { return parameters_.update.covarianceFloor; }
  // Beyond the paper: the control barrier (OneStepMppi::Parameters::safetyRate).
  void setSafetyRate(double kappa);  ///< 1/s; 0: off, the paper
  double getSafetyRate() const { return parameters_.safetyRate; }
  void setSafetyMargin(double radians);
  double getSafetyMargin() const { return parameters_.safetyMargin; }
  void setSafetyDistance(double radians);
  double getSafetyDistance() const { return parameters_.safetyDistance; }
  // Beyond the paper: deadlock escape (OneStepMppi::Parameters::escapeWindow).
  void setEscapeWindow(int steps);  ///< 0: off, the paper
  int getEscapeWindow() const { return parameters_.escapeWindow; }
  void setEscapeProgress(double radians);
  double getEscapeProgress() const { return parameters_.escapeProgress; }
  // Beyond the paper: slowing on arrival (OneStepMppi::Parameters::goalGain).
  void setGoalGain(double perSecond);  ///< 0: off, the paper
  double getGoalGain() const { return parameters_.goalGain; }
  // The authors' code where it differs from the paper (DESIGN.md).
  void setApplyWeightedMean(bool apply);
  bool getApplyWeightedMean() const { return parameters_.applyWeightedMean; }
  void setHingeObstacleAngle(bool hinge);
  bool getHingeObstacleAngle() const { return parameters_.cost.hingeObstacleAngle; }
  void setDegrees(bool degrees);
  bool getDegrees() const { return parameters_.cost.degrees; }
  void setParameters(const OneStepMppi::Parameters& parameters);
  const OneStepMppi::Parameters& parameters() const { return parameters_; }

  // The planner's own knobs.
  /// Goal tolerance (rad) used when the goal sets no threshold of its own.
  void setGoalTolerance(double radians);
  double getGoalTolerance() const { return goalTolerance_; }
  /// Control steps per attempt.
  void setMaxSteps(int steps);
  int getMaxSteps() const { return maxSteps_; }
  /// Seed of the first attempt's sample stream; attempt k uses seed + k.
  void setSeed(std::uint64_t seed);
  std::uint64_t getSeed() const { return seed_; }
  void setRestarts(bool restarts);
  bool getRestarts() const { return restarts_; }
  void setGuided(bool guided);
  bool getGuided() const { return guided_; }

  /// What the last solve() calls since clear() did.
  struct Statistics {
    long steps = 0;               ///< control steps
    double controlSeconds = 0.0;  ///< in OneStepMppi::step alone
    /// Queries of the fields' nearest(): one per field and control step
    /// (OneStepMppi::queryField); the optional barrier's own are not counted.
    std::size_t fieldQueries = 0;
    int restarts = 0;
    /// Control steps per second of the loop alone (DESIGN.md's hz).
    double controlRate() const { return controlSeconds > 0 ? steps / controlSeconds : 0.0; }
  };
  const Statistics& statistics() const { return statistics_; }

 private:
  enum class AttemptEnd { Running, InvalidMotion, StepLimit };

  void declareParameters();
  /// Applies `change` to a copy of the parameters, validates it, keeps it.
  template <class Change>
  void changeParameters(Change change);
  /// Builds the controller from the fields, the parameters and the space's
  /// bounds; on failure leaves it null and the reason in configurationError_.
  void buildController();
  /// Why a start or goal state cannot be planned from or to, or null.
  const char* stateFault(const ::ompl::base::State* state) const;
  /// Reads the first start state and a goal configuration and begins a new
  /// episode unless they are those of the episode in progress. UNKNOWN when
  /// the query can be planned, else the status solve() reports.
  ::ompl::base::PlannerStatus readQuery();
  double goalToleranceFor(const ::ompl::base::Goal& goal) const;
  void beginAttempt();
  /// One control step, timed: writes q_{t+1} into candidate_.
  void stepController();
  bool candidateMotionValid() const;
  void acceptCandidate();
  ::ompl::base::PlannerStatus reportSolution();
  void freeStates();

  DistanceFields fields_;
  OneStepMppi::Parameters parameters_;
  double goalTolerance_ = 0.1;
  int maxSteps_ = 1000;
  std::uint64_t seed_ = 1;
  bool restarts_ = false, guided_ = false;

  std::unique_ptr<Controller> controller_;  // OneStepMppi, or GuidedMppi when guided_
  std::string configurationError_;

  // The episode: every state visited since the query began, q_0 first.
  std::vector<::ompl::base::State*> states_;
  ::ompl::base::State* candidate_ = nullptr;
  Eigen::VectorXd start_, goal_, q_, next_;
  const ::ompl::base::Goal* episodeGoal_ = nullptr;
  double tolerance_ = 0.0;
  std::size_t nearest_ = 0;  // index into states_ of the state nearest the goal
  double nearestDistance_ = 0.0;
  bool reached_ = false;
  AttemptEnd attemptEnd_ = AttemptEnd::Running;
  int attempt_ = 0, attemptSteps_ = 0;
  Statistics statistics_;
};

}  // namespace cdf_mppi::ompl
