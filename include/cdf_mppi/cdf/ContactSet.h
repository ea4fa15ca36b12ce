#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "cdf_mppi/cdf/CapsuleModel.h"
#include "cdf_mppi/robot/RobotModel.h"
#include "cdf_mppi/scene/Scene.h"

namespace cdf_mppi {

/// The configurations at which a robot link touches a ball: the zero set of
/// the workspace clearance g(q) between the link's capsules and the ball.
///
/// Distance fields measure how far q is from this set; this class gives them
/// g, its gradient in q, and the projection of q onto the set. The
/// projection iterates the nearest point of the linearised set,
///     x <- q - (g(x) + grad g(x) . (q - x)) grad g(x) / |grad g(x)|^2,
/// whose fixed points are the configurations x on the set with q - x normal
/// to it: the local minima of |q - x|. Which minimum it finds depends on the
/// start, so callers try several.
class ContactSet {
 public:
  /// Buffers one query writes; one per thread, allocated once.
  struct Workspace {
    std::vector<Eigen::Isometry3d> poses;
    Eigen::VectorXd x, gradient, residual, w, v, step, trial, trialGradient, change;
    Eigen::MatrixXd inverseHessian;
  };

  /// Result of a projection.
  struct Projection {
    Eigen::VectorXd q;       ///< contact configuration reached
    double distance = 0.0;   ///< |q_query - q| (rad)
    bool converged = false;  ///< |g| below tolerance at the end
  };

  ContactSet(const RobotModel& robot, const CapsuleModel& capsules);

  const RobotModel& robot() const { return robot_; }
  const CapsuleModel& capsules() const { return capsules_; }

  /// g(q) (m) for link `link` (or, when -1, the nearest moving link, written
  /// to `touching`); `gradient` (if given) receives dg/dq.
  double clearance(const Eigen::VectorXd& q, const Sphere& ball, int link, Workspace& ws,
                   Eigen::VectorXd* gradient = nullptr, int* touching = nullptr) const;

  /// Projects `query` onto the contact set of `link`, starting from `start`.
  /// Stops at a local nearest point (|g| < tolerance (m) and a vanishing
  /// step) or after `iterations`. Steps are limited to `maxStep` (rad) so that
  /// a start far from the set does not jump across it. Any converged result
  /// lies on the set, so its distance bounds the field from above.
  Projection project(const Eigen::VectorXd& query, const Eigen::VectorXd& start, const Sphere& ball,
                     int link, Workspace& ws, int iterations = 30, double tolerance = 1e-9,
                     double maxStep = 0.5) const;

 private:
  double linkClearance(const Sphere& ball, int link, Workspace& ws,
                       Eigen::VectorXd* gradient) const;

  const RobotModel& robot_;
  const CapsuleModel& capsules_;
};

}  // namespace cdf_mppi
