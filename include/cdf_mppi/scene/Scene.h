#pragma once

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <map>
#include <string>
#include <unordered_set>
#include <vector>

#include "cdf_mppi/robot/Shape.h"

namespace cdf_mppi {

/// One obstacle of a scene, in the robot's base frame.
struct Obstacle {
  enum class Type { Sphere, Box, Cylinder, PointCloud, Mesh };

  std::string id;
  Type type = Type::Sphere;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  ///< centre and orientation
  double radius = 0.0;  ///< sphere, cylinder, and the radius of every point of a cloud (m)
  double length = 0.0;  ///< cylinder, along its local z (m)
  Eigen::Vector3d size = Eigen::Vector3d::Zero();  ///< box full extents (m)
  std::vector<Eigen::Vector3d> points;             ///< point cloud, base frame
  std::shared_ptr<const Mesh> mesh;                ///< mesh, in its own frame (scaled)

  static Obstacle sphere(std::string id, const Eigen::Vector3d& centre, double radius);
};

/// A ball the distance field sees: an obstacle point when `radius` is 0.
struct Sphere {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double radius = 0.0;
  int obstacle = -1;  ///< index of the scene obstacle it stands for
};

/// A box or a cylinder the distance field sees whole, by its exact
/// distance: as balls on its faces, a table top within a Panda's reach
/// costs the field some 15 000 terms, each its own projection; as itself, one.
struct FieldSolid {
  enum class Type { Box, Cylinder };

  Type type = Type::Box;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  ///< centre and orientation
  /// Half extents (m); a cylinder's are (radius, radius, half length), its axis z.
  Eigen::Vector3d half = Eigen::Vector3d::Zero();
  int obstacle = -1;  ///< index of the scene obstacle it stands for

  /// Signed distance (m) from p to the surface, negative inside; `normal`
  /// (if given) receives its gradient, the unit outward direction at the
  /// nearest surface point (the nearest face's normal inside).
  double signedDistance(const Eigen::Vector3d& p, Eigen::Vector3d* normal = nullptr) const;
  /// signedDistance() of a point given in the solid's own frame: a convex
  /// function of the point, as the solid is convex.
  double localSignedDistance(const Eigen::Vector3d& local) const {
    if (type == Type::Cylinder) {
      const Eigen::Vector2d excess(std::hypot(local.x(), local.y()) - half.x(),
                                   std::abs(local.z()) - half.z());
      return excess.cwiseMax(0.0).norm() + std::min(excess.maxCoeff(), 0.0);
    }
    const Eigen::Vector3d excess = local.cwiseAbs() - half;
    return excess.cwiseMax(0.0).norm() + std::min(excess.maxCoeff(), 0.0);
  }
};

/// What the contact-library field is given of a scene: boxes and cylinders
/// whole, every other obstacle as balls (Scene::fieldObstacles).
struct FieldObstacles {
  std::vector<Sphere> balls;
  std::vector<FieldSolid> solids;
};

/// A ball of space that holds every point a robot's field bodies can reach
/// (CapsuleModel::reach): an obstacle ball outside it can never be touched,
/// so its field is infinite and the field needs no ball there.
struct Reach {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double radius = std::numeric_limits<double>::infinity();  ///< m; unbounded by default

  /// Whether a ball of radius `r` at `c` may touch the reach.
  bool touches(const Eigen::Vector3d& c, double r) const {
    return (c - centre).norm() <= radius + r;
  }
};

/// The obstacles around a robot, read from and written to JSON files.
///
/// File format (all lengths in metres, angles in radians):
///
///     {"obstacles": [
///       {"id": "ball", "type": "sphere",   "center": [x, y, z], "radius": r},
///       {"id": "wall", "type": "box",      "center": [x, y, z], "size": [sx, sy, sz],
///        "rpy": [roll, pitch, yaw]},
///       {"id": "pole", "type": "cylinder", "center": [x, y, z], "radius": r, "length": l,
///        "rpy": [roll, pitch, yaw]},
///       {"id": "scan", "type": "points",   "points": [[x, y, z], ...], "radius": r},
///       {"id": "cam",  "type": "points",   "file": "cloud.pcd", "voxel": 0.01},
///       {"id": "jig",  "type": "mesh",     "file": "jig.stl", "scale": [sx, sy, sz],
///        "center": [x, y, z], "rpy": [roll, pitch, yaw]},
///       {"id": "tray", "type": "mesh",     "vertices": [[x, y, z], ...],
///        "triangles": [[i, j, k], ...], "center": [x, y, z]}
///     ]}
///
/// A cloud file (PCD or PLY, loadPointCloud) is thinned to one point per
/// `voxel` cube when that is given (voxelDownsample). A mesh file (STL, OBJ,
/// DAE, PLY: anything assimp reads) and a cloud file are found relative to
/// the scene file's folder; `scale` is optional (default 1). The exact
/// checker sees a convex mesh as the solid it bounds, any other mesh as its
/// surface; the field sees balls on its triangles.
///
/// `rpy` is optional (default 0); a point cloud's `radius` is optional (default
/// 0: bare points). Ids must be unique. Unknown fields are errors, so that a
/// misspelt field is never silently ignored.
class Scene {
 public:
  Scene() = default;
  explicit Scene(std::vector<Obstacle> obstacles);

  /// The largest length (m) of an obstacle, and the furthest its centre or
  /// points may be from the base, in any coordinate: 1000 km, far past any
  /// arm's room, short of where the exact checker's bounding-box arithmetic
  /// (FCL) overflows and crashes (a cylinder 6.7e154 m away did).
  static constexpr double kMaxLength = 1e6;
  /// The largest scene file load() reads by default: 64 MiB, some two
  /// million points of a cloud, far more than the field takes (kMaxSpheres).
  static constexpr std::uintmax_t kMaxFileBytes = std::uintmax_t{64} << 20;
  /// The most balls spheres() makes by default: the field's work grows with
  /// them, and 10^6 cover some 400 m^2 of surface at the default spacing (a
  /// 2 m cube takes 61206).
  static constexpr std::size_t kMaxSpheres = 1000000;
  /// The default spacing (m) of the balls on a surface.
  static constexpr double kSpacing = 0.02;

  /// Reads a scene file; throws Error naming the file, the obstacle and the
  /// field, or, before reading it, the file's size when it is over `maxBytes`.
  static Scene load(const std::string& path, std::uintmax_t maxBytes = kMaxFileBytes);
  /// Parses scene JSON text; `source` names it in messages.
  static Scene parse(const std::string& text, const std::string& source);
  void save(const std::string& path) const;
  std::string toJson() const;

  /// Adds an obstacle after checking it; throws Error on a bad dimension or a duplicate id.
  void add(Obstacle obstacle);
  const std::vector<Obstacle>& obstacles() const { return obstacles_; }
  bool empty() const { return obstacles_.empty(); }

  /// Positions of the robot's joints the scene states (JSON's "joints": {name:
  /// value}; MoveIt's robot_state.joint_state): a gripper's opening, say.
  /// Those of joints the robot does not plan hold them (sceneRobot).
  const std::map<std::string, double>& jointValues() const { return jointValues_; }
  /// Throws Error when the value is not finite.
  void setJointValue(const std::string& joint, double value);

  /// Shapes for the exact checker; a point cloud becomes one ball per point.
  std::vector<PlacedShape> collisionShapes() const;
  /// Balls for the distance field: spheres as they are, a cloud's points with
  /// its radius, boxes, cylinders and meshes as balls of radius `spacing` on
  /// a surface grid of that spacing (which covers the surface). Their number is counted
  /// from the obstacles' dimensions before any is made (for a cylinder's caps,
  /// the square grid around them): past `maxSpheres` in all it throws Error
  /// naming the obstacle that passes the limit, its size and its count.
  std::vector<Sphere> spheres(double spacing = kSpacing,
                              std::size_t maxSpheres = kMaxSpheres) const;
  /// The balls of spheres() that touch `reach`, made and counted only there:
  /// each plane face, cylinder side or cap and triangle is cut to the part
  /// the reach's ball meets before its grid is laid, so that a face costs at
  /// most (2 (R + spacing) / spacing + 2)^2 balls however large it is (R the
  /// reach's radius; a Panda's 1.2 m reach and 2 cm: 15 600). The balls kept
  /// are those spheres() makes at the same places.
  std::vector<Sphere> spheres(double spacing, std::size_t maxSpheres, const Reach& reach) const;
  /// The boxes and cylinders that may touch `reach` as FieldSolid, the other
  /// obstacles as spheres(spacing, maxSpheres, reach) makes them: for a
  /// field that takes solids whole (ContactLibraryCdf), whose work then does
  /// not grow with a solid's size.
  FieldObstacles fieldObstacles(double spacing, std::size_t maxSpheres, const Reach& reach) const;

 private:
  /// spheres(), the boxes and cylinders left out when `solids` is false.
  std::vector<Sphere> balls(double spacing, std::size_t maxSpheres, const Reach& reach,
                            bool solids) const;
  std::vector<Obstacle> obstacles_;
  // For add(): a scan of obstacles_ for each made n obstacles cost n^2 / 2
  // comparisons (50000 took 3 s to load, a million would take 20 minutes).
  std::unordered_set<std::string> ids_;
  std::map<std::string, double> jointValues_;
};

}  // namespace cdf_mppi
