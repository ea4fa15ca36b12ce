#pragma once

#include <Eigen/Core>
#include <memory>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "cdf_mppi/robot/RobotModel.h"
#include "cdf_mppi/robot/Shape.h"

namespace cdf_mppi {

/// The bodies involved in a collision or a nearest distance.
struct Contact {
  int link = -1;          ///< robot link
  int otherLink = -1;     ///< second robot link for a self-collision, else -1
  int obstacle = -1;      ///< obstacle index for a robot-obstacle pair, else -1
  double distance = 0.0;  ///< signed distance of the pair (m), negative when penetrating
};

/// The exact collision checker: the robot's URDF collision geometry against
/// obstacles and against itself, on FCL. Every success rate the project
/// reports is judged by this class.
///
/// Shapes are solids: a convex mesh (every corner inside every face's plane)
/// (to 1e-5 of its size) is FCL's convex solid, so that a ball inside it collides; any other mesh
/// is a surface of triangles, as FCL and MoveIt see meshes.
///
/// Self-collision is checked between links that are neither adjacent (joined
/// by a joint) nor listed as allowed (options or an SRDF's
/// `disable_collisions`). An instance keeps FCL objects that it moves for
/// every query: use one per thread.
class CollisionChecker {
 public:
  struct Options {
    bool selfCollision = true;
    std::vector<std::pair<std::string, std::string>> allowedPairs;
    std::string srdfPath;  ///< optional; its `disable_collisions` pairs are allowed
  };

  explicit CollisionChecker(std::shared_ptr<const RobotModel> robot);
  CollisionChecker(std::shared_ptr<const RobotModel> robot, const Options& options);
  ~CollisionChecker();
  CollisionChecker(const CollisionChecker&) = delete;
  CollisionChecker& operator=(const CollisionChecker&) = delete;

  const RobotModel& robot() const { return *robot_; }
  const Options& options() const { return options_; }
  /// A checker of the same robot, options and obstacles, with FCL objects of
  /// its own: for another thread.
  std::unique_ptr<CollisionChecker> clone() const;
  void setObstacles(std::vector<PlacedShape> obstacles);
  const std::vector<PlacedShape>& obstacles() const { return obstacles_; }

  /// Whether q collides with an obstacle or (if enabled) with itself. Throws
  /// Error when q is malformed or outside the joint limits.
  bool inCollision(const Eigen::VectorXd& q, Contact* contact = nullptr) const;
  /// Smallest signed distance (m) over robot-obstacle and self pairs;
  /// +infinity when there is nothing to be near.
  double signedDistance(const Eigen::VectorXd& q, Contact* nearest = nullptr) const;

  /// Checks the straight joint-space segment at configurations no further
  /// apart than `resolution` (joint-space norm), both ends included. On a
  /// collision, `lastValid` receives the fraction of the segment known free.
  bool segmentInCollision(const Eigen::VectorXd& from, const Eigen::VectorXd& to, double resolution,
                          double* lastValid = nullptr, Contact* contact = nullptr) const;
  /// Smallest signed distance along the segment, sampled as above.
  double segmentSignedDistance(const Eigen::VectorXd& from, const Eigen::VectorXd& to,
                               double resolution) const;

  /// Whether the self-collision of these two links is ignored.
  bool allowed(int linkA, int linkB) const;
  /// Link pairs (a < b, both with geometry) whose contact is a self-collision;
  /// empty when self-collision is off.
  std::vector<std::pair<int, int>> selfCollisionPairs() const;
  /// Every pair of links (a < b) whose geometry collides at q, allowed and
  /// adjacent pairs included: what deciding the allowed pairs needs.
  std::vector<std::pair<int, int>> collidingLinkPairs(const Eigen::VectorXd& q) const;
  /// Number of configurations checked since construction.
  std::size_t checkCount() const { return checks_; }
  /// "link 'panda_link5' and obstacle 'sphere_12'", for reports.
  std::string describe(const Contact& contact) const;

 private:
  struct Impl;
  void place(const Eigen::VectorXd& q) const;

  std::shared_ptr<const RobotModel> robot_;
  Options options_;
  std::vector<PlacedShape> obstacles_;
  std::vector<std::vector<bool>> allowed_;
  std::unique_ptr<Impl> impl_;
  mutable std::size_t checks_ = 0;
};

/// A configuration drawn uniformly inside the joint limits until the checker
/// finds it free; throws Error after `maxTries` draws in collision.
Eigen::VectorXd sampleFreeConfiguration(const CollisionChecker& checker, std::mt19937_64& rng,
                                        int maxTries = 100000);

}  // namespace cdf_mppi
