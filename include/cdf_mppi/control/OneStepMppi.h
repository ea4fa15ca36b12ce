#pragma once

#include <Eigen/Core>
#include <memory>
#include <optional>

#include "cdf_mppi/cdf/DistanceField.h"
#include "cdf_mppi/control/AngleCost.h"
#include "cdf_mppi/control/ControlBarrier.h"
#include "cdf_mppi/control/Controller.h"
#include "cdf_mppi/control/GaussianPolicy.h"
#include "cdf_mppi/control/NormalSampler.h"
#include "cdf_mppi/control/ParameterTable.h"
#include "cdf_mppi/control/ProgressWindow.h"

namespace cdf_mppi {

/// One-step MPPI driven by a configuration space distance field: Algorithm 1
/// of Li, Miyazaki and Kawashima, "One-Step Model Predictive Path Integral for
/// Manipulator Motion Planning Using Configuration Space Distance Fields".
///
/// Each control step samples N joint velocities from a Gaussian, scores each
/// by the angle cost (AngleCost) against the goal direction and the field's
/// gradient at q_t (one field query per step), updates the Gaussian by the
/// weighted samples, and applies its mean projected into the joint limits.
/// The fields are asked only for values below where the cost's obstacle term
/// switches off (DistanceField::trackBelow), which changes no score: a step
/// far from every obstacle searches no term.
class OneStepMppi : public Controller {
 public:
  struct Parameters {
    int samples = 200;         ///< N
    double timeStep = 0.01;    ///< dt (s)
    double maxVelocity = 3.0;  ///< samples are clipped to +-maxVelocity (rad/s)
    double initialStd = 1.0;   ///< Sigma_0 = initialStd^2 I (rad/s); mu_0 = 0
    AngleCost cost;
    PolicyUpdate update;
    /// Apply this step's weighted sample mean rather than the filtered mean
    /// mu_{t+1} (the authors' code does; the paper applies mu_{t+1}).
    bool applyWeightedMean = false;
    /// Beyond the paper: kappa (1/s) of a barrier on the applied control,
    /// grad f_i . u >= -kappa (f_i - safetyDistance) for every ball and self
    /// pair i whose own field is below safetyMargin (DistanceField::within),
    /// so that f_i - safetyDistance can fall no faster than exp(-kappa t) (a
    /// control barrier function; the distance absorbs what one step of dt
    /// moves beyond the linearisation). A goal closer to a field's contact
    /// set than safetyDistance would lie outside the safe set and could not
    /// be reached: that field's distance is lowered to half the goal's
    /// clearance. It costs these extra field queries. 0: off, the paper.
    double safetyRate = 0.0;
    /// Field value (rad) below which a ball or pair is in the barrier. A
    /// term above it is not constrained this step, and the mean's step moves
    /// the arm at most longestStep() (the field is 1-Lipschitz), so
    /// the margin must exceed safetyDistance by that much for the next step
    /// to find the term still outside the distance: 0.091 rad for the Panda
    /// at 2.7 rad/s. A term in the barrier costs a full search each step
    /// where the step's track() did not make one (DistanceField::trackWithin).
    /// 0.15, chosen on seed 2's problem families against 0.2, 0.12 and 0.1
    /// (README, Speed, "The barrier's margin").
    double safetyMargin = 0.15;
    double safetyDistance = 0.02;  ///< rad
    /// Beyond the paper: a reactive controller deadlocks where the goal lies
    /// straight behind an obstacle and the goal and obstacle angles balance
    /// (the weighted mean of symmetric samples is zero). When the distance to
    /// the goal has fallen by less than escapeProgress over escapeWindow
    /// steps, the goal direction of the cost is replaced for the next
    /// escapeWindow steps by a random direction, projected at each step onto
    /// the tangent plane of the nearest level set (following it), then
    /// restored; the escape starts from the initial covariance Sigma_0.
    /// 0: off, the paper.
    int escapeWindow = 0;
    double escapeProgress = 0.05;  ///< rad
    /// Beyond the paper: the angle cost sets only the direction of the
    /// motion, so the arm reaches the goal region at the sampled speed and,
    /// with the filtered mean lagging the turning goal direction, can circle
    /// the goal. The applied velocity's norm is capped at goalGain |q_f - q_t|
    /// (1/s), the paper's linear input u = k (q_f - q) near the goal, so that
    /// the arrival converges. 0: off, the paper.
    double goalGain = 0.0;
  };

  /// `lower`/`upper`: joint limits. Throws Error on invalid parameters.
  OneStepMppi(std::shared_ptr<const DistanceField> field, Eigen::VectorXd lower,
              Eigen::VectorXd upper, const Parameters& parameters);
  /// Several fields (obstacles, the robot itself), each queried once a step
  /// and each with its own theta_1 term (AngleCost).
  OneStepMppi(DistanceFields fields, Eigen::VectorXd lower, Eigen::VectorXd upper,
              const Parameters& parameters);

  std::string name() const override { return "cdf_mppi"; }
  void reset(const Eigen::VectorXd& start, const Eigen::VectorXd& goal,
             std::uint64_t seed) override;
  void step(const Eigen::VectorXd& q, Eigen::VectorXd& next) override;

  /// Steers at `waypoint` instead of the goal until clearWaypoint(): a
  /// planned guide's vertex, reachable in a straight line. With the barrier
  /// on, the cost keeps its goal angle alone (the obstacle angles would hold
  /// the arm off the way the guide found) and the barrier keeps the arm off
  /// the contact sets; without it the cost is unchanged. The arrival cap
  /// refers to the goal. Either call ends an escape.
  void setWaypoint(const Eigen::VectorXd& waypoint);
  void clearWaypoint();

  const Parameters& parameters() const { return parameters_; }
  const GaussianPolicy& policy() const { return policy_; }
  /// The goal direction the last step's cost used: goal (or waypoint) - q_t,
  /// or during an escape a tangent direction of the same length.
  const Eigen::VectorXd& goalDirection() const { return toGoal_; }
  /// The fields it consults, in the order it was given them.
  const DistanceFields& fields() const { return fields_; }
  /// Value of the first field at the last step's q_t, as the step asked it:
  /// at or above the obstacle term's switch, possibly only a bound there.
  const FieldValue& lastField() const { return values_.front(); }

  /// The longest joint-space step of the policy's mean, whose joints stay
  /// within +-maxVelocity: maxVelocity dt sqrt(dof) (rad). The barrier's
  /// margin should exceed safetyDistance by at least this.
  static double longestStep(const Parameters& parameters, Eigen::Index dof);
  /// Every knob of Parameters with its name and valid range.
  static const ParameterTable<Parameters>& parameterTable();
  /// Throws Error naming the first invalid parameter.
  static void validate(const Parameters& parameters);

 private:
  void sampleControls();
  /// Steering at a waypoint with the barrier on guard: the way to it is
  /// straight, and the cost keeps its goal angle alone (setWaypoint).
  bool goalAngleAlone() const { return waypoint_ && parameters_.safetyRate > 0; }
  /// Below what the cost needs the fields at this step (toGoal_ set): the
  /// obstacle term is off where they are at least that.
  double fieldCap() const;
  void queryField(const Eigen::VectorXd& q, double cap);
  /// Sets toGoal_ to the goal (or waypoint) direction; whether an escape
  /// from a deadlock steers this step instead (followEscape(), once the
  /// fields are queried), beginning one where progress has stalled.
  bool steer(const Eigen::VectorXd& q);
  /// Turns toGoal_ into the escape direction along the nearest level set.
  void followEscape();
  void beginEscape();
  void retarget();
  /// The Gaussian of mean `mean` and the initial covariance Sigma_0.
  void widenPolicy(const Eigen::VectorXd& mean);
  /// Keeps the escape direction tangent to the nearest level set at q_t.
  void followLevelSet();
  void scoreSamples();
  void updatePolicy();
  void projectAndStep(const Eigen::VectorXd& q, Eigen::VectorXd& next);
  void arrive(const Eigen::VectorXd& q);
  void applyBarrier(const Eigen::VectorXd& q);
  /// The barrier's delta for `field`, lowered where the goal is closer.
  double goalSafetyDistance(const DistanceField& field) const;

  DistanceFields fields_;
  Eigen::VectorXd lower_, upper_, goal_;
  Parameters parameters_;
  GaussianPolicy policy_;
  NormalSampler rng_;
  Eigen::MatrixXd samples_;
  Eigen::VectorXd costs_, weights_, control_, toGoal_;
  const Eigen::VectorXd* executed_ = nullptr;
  std::vector<FieldValue> values_;
  std::vector<FieldWorkspace> workspaces_;  // one per field; forgotten at each reset
  std::vector<double> safetyDistances_;     // per field, this episode's delta
  ControlBarrier barrier_;
  Eigen::VectorXd escapeDirection_;
  std::optional<Eigen::VectorXd> waypoint_;
  ProgressWindow progress_;
  int escapeLeft_ = 0;  // steps of the escape still to go
};

}  // namespace cdf_mppi
