#pragma once

#include <Eigen/Core>
#include <vector>

#include "cdf_mppi/cdf/DistanceField.h"

namespace cdf_mppi {

/// The one-step angle cost of the paper (Eqs. `cost_our_method` to
/// `obs_cost_2`): c = alpha_1 theta_1 + alpha_2 theta_2, both angles of the
/// motion q_next = dt u against a direction.
struct AngleCost {
  double obstacleAngleWeight = 20.0;  ///< alpha_1
  double goalAngleWeight = 10.0;      ///< alpha_2
  double activationDistance = 0.5;    ///< d_act (rad)
  /// theta_1 = max(0, theta_1* - pi/2) instead of the paper's theta_1* (the
  /// authors' code).
  bool hingeObstacleAngle = false;
  /// Angles in degrees instead of radians (the authors' code; their weights
  /// are then 2000 and 1000).
  bool degrees = false;

  /// Whether theta_1 is switched off for every motion at this state: the
  /// distance threshold (f >= d_act) and goal proximity (f >= |e|) rules.
  bool obstacleTermInactive(double fieldValue, double goalDistance) const {
    return fieldValue >= activationDistance || fieldValue >= goalDistance;
  }
  /// theta_1 for a motion whose angle to the field gradient has cosine
  /// `cosine`: zero when the motion leaves the obstacle (theta_1* < pi/2).
  double obstacleAngle(double cosine) const;
  /// Converts an angle in radians to the cost's unit.
  double unit(double radians) const;

  /// Costs of the candidate motions in the columns of `motions` (velocities or
  /// steps: the angles do not depend on their length) at a state whose goal
  /// direction is `toGoal` and whose field value is `field`.
  void score(const Eigen::MatrixXd& motions, const Eigen::VectorXd& toGoal, const FieldValue& field,
             Eigen::VectorXd& costs) const;
  /// The same with several fields (obstacles, the robot itself): one theta_1
  /// term per field, each under the three rules. With one field, the paper.
  void score(const Eigen::MatrixXd& motions, const Eigen::VectorXd& toGoal,
             const std::vector<FieldValue>& fields, Eigen::VectorXd& costs) const;

 private:
  void score(const Eigen::MatrixXd& motions, const Eigen::VectorXd& toGoal,
             const FieldValue* fields, int count, Eigen::VectorXd& costs) const;
};

/// Angle in [0, pi] between two vectors from their dot product and norms;
/// pi/2 when either is zero.
double angleFromDot(double dot, double normA, double normB);

}  // namespace cdf_mppi
