#pragma once

#include <Eigen/Geometry>
#include <memory>
#include <string>
#include <vector>

namespace cdf_mppi {

/// A triangle mesh in its own frame, already scaled.
struct Mesh {
  std::string source;  ///< file it was loaded from, for messages
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector3i> triangles;
};

/// A solid primitive in its own frame. Cylinders run along their local z axis
/// and are centred on the origin, as in URDF.
struct Shape {
  enum class Type { Sphere, Box, Cylinder, Mesh };

  Type type = Type::Sphere;
  double radius = 0.0;                             ///< sphere, cylinder (m)
  double length = 0.0;                             ///< cylinder (m)
  Eigen::Vector3d size = Eigen::Vector3d::Zero();  ///< box full extents (m)
  std::shared_ptr<const cdf_mppi::Mesh> mesh;

  static Shape sphere(double radius);
  static Shape box(const Eigen::Vector3d& size);
  static Shape cylinder(double radius, double length);
  static Shape fromMesh(std::shared_ptr<const cdf_mppi::Mesh> mesh);

  /// Throws Error naming `what` when a dimension is negative, zero or not finite.
  void validate(const std::string& what) const;
};

/// A shape placed in some frame; `name` identifies it in messages and reports.
struct PlacedShape {
  Shape shape;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  std::string name;
};

/// The solid swept by a ball of `radius` along the segment [a, b]: the bodies
/// the distance fields see the robot as.
struct Capsule {
  Eigen::Vector3d a = Eigen::Vector3d::Zero(), b = Eigen::Vector3d::Zero();
  double radius = 0.0;
  int link = -1;  ///< robot link it covers

  double volume() const;
  /// Point of the segment nearest to p.
  Eigen::Vector3d closestPoint(const Eigen::Vector3d& p) const;
  /// Signed distance from p to the capsule's surface (negative inside).
  double signedDistance(const Eigen::Vector3d& p) const {
    return (closestPoint(p) - p).norm() - radius;
  }
};

/// "sphere", "box", "cylinder" or "mesh".
const char* toString(Shape::Type type);

}  // namespace cdf_mppi
