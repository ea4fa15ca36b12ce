#pragma once

#include <Eigen/Geometry>
#include <vector>

#include "cdf_mppi/robot/RobotModel.h"
#include "cdf_mppi/scene/Scene.h"

namespace cdf_mppi {

/// The solid swept by a ball of `radius` along the segment [a, b].
struct Capsule {
  Eigen::Vector3d a = Eigen::Vector3d::Zero(), b = Eigen::Vector3d::Zero();
  double radius = 0.0;

  double volume() const;
  /// Point of the segment nearest to p.
  Eigen::Vector3d closestPoint(const Eigen::Vector3d& p) const;
  /// Signed distance from p to the capsule's surface (negative inside).
  double signedDistance(const Eigen::Vector3d& p) const { return (closestPoint(p) - p).norm() - radius; }
  bool contains(const Capsule& other) const;
};

/// Capsule around the points along their principal axis, just large enough.
Capsule boundingCapsule(const std::vector<Eigen::Vector3d>& points);

/// Capsule that covers a collision shape, in the shape's parent frame: exact
/// for spheres and capsule-capped cylinders, enclosing for boxes and meshes.
Capsule coveringCapsule(const PlacedShape& shape);

/// The robot's geometry as the distance fields see it: per link, capsules that
/// cover the link's URDF collision geometry (so "free" for the field is free
/// for the exact checker). Balls contained in another capsule of the same
/// link (the caps of a capsule written as cylinder + two balls) are dropped.
/// Links that no joint moves are left out: no motion can avoid them.
class CapsuleModel {
 public:
  explicit CapsuleModel(const RobotModel& robot);

  /// Links with capsules that some active joint moves, base first.
  const std::vector<int>& movingLinks() const { return movingLinks_; }
  /// Capsules of a link, in its frame.
  const std::vector<Capsule>& capsules(int link) const { return capsules_[link]; }

  /// Signed distance (m) between the ball and link `link` at the link pose.
  double linkClearance(const Eigen::Isometry3d& pose, int link, const Sphere& ball) const;
  /// Smallest signed distance (m) between the ball and any moving link;
  /// `link` receives which.
  double clearance(const std::vector<Eigen::Isometry3d>& poses, const Sphere& ball,
                   int* link = nullptr) const;

 private:
  std::vector<std::vector<Capsule>> capsules_;
  std::vector<int> movingLinks_;
};

}  // namespace cdf_mppi
