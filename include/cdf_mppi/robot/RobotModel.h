#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "cdf_mppi/robot/Shape.h"

namespace cdf_mppi {

/// A rigid body of the robot with its collision geometry (in the link frame).
struct Link {
  std::string name;
  int parent = -1;       ///< parent link index, -1 for the base
  int parentJoint = -1;  ///< joint that connects it to `parent`
  std::vector<PlacedShape> collision;
  /// Capsules the distance fields see the link as, in the link frame, fitted
  /// to `collision` so that they cover it; empty: the fields cover
  /// `collision` themselves (CapsuleModel).
  std::vector<Capsule> fieldBodies;
};

/// A URDF joint. Movable joints of the planning chain are *active*, but for
/// those held; every other movable joint (a gripper finger, say) is held at a
/// fixed value too (MoveIt's "other joints" of a robot state).
struct Joint {
  enum class Type { Revolute, Continuous, Prismatic, Fixed };

  std::string name;
  Type type = Type::Fixed;
  int parentLink = -1;
  int childLink = -1;
  Eigen::Isometry3d origin =
      Eigen::Isometry3d::Identity();                ///< child frame in parent frame at q = 0
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  ///< unit axis in the child frame
  double lower = 0.0, upper = 0.0;                  ///< position limits (rad or m)
  /// The URDF's <limit velocity> (rad/s or m/s); infinity where the URDF
  /// gives none or 0 (urdfdom asks every <limit> for one, and files write 0
  /// for "not given"). Not part of hash(): no cached table depends on it.
  double velocityLimit = std::numeric_limits<double>::infinity();
  int activeIndex = -1;    ///< coordinate in q, or -1
  double heldValue = 0.0;  ///< position of a movable joint that is not active
  int mimicOf = -1;        ///< active joint this one mimics, or -1
  double mimicMultiplier = 1.0, mimicOffset = 0.0;

  bool movable() const { return type != Type::Fixed; }
};

/// Kinematic and collision model of a serial arm, loaded from URDF.
///
/// Immutable after loading and safe to share across threads. The planning
/// chain runs from a base link to a tip link; q holds the positions of the
/// chain's movable joints that are not held, base first. All links of the
/// tree below the base are kept (gripper fingers, tool frames) and move
/// rigidly with their parents. Poses are expressed in the base link frame.
///
/// Besides urdfdom's elements, a URDF may carry the project's own defaults
/// in one top-level element, which other URDF readers ignore:
///
///     <cdf_mppi field_bodies="panda_capsules.yaml">
///       <held_joint name="panda_finger_joint1" value="0.04"/>
///     </cdf_mppi>
///
/// `field_bodies` names a file of fitted capsules (path relative to the
/// URDF): per link, a list of [ax, ay, az, bx, by, bz, radius] in the link
/// frame (m), or [ax, ay, az, bx, by, bz, radius, disc] for a rounded
/// cylinder (Capsule), which must hold every vertex of the link's collision geometry;
/// `held_joint` holds a joint at a value unless LoadOptions says otherwise.
class RobotModel {
 public:
  struct LoadOptions {
    std::string baseLink;  ///< default: the URDF root
    std::string tipLink;   ///< default: end of the chain with the most movable joints
    /// Folders searched for `package://NAME/...` (as DIR/NAME/...). The URDF's
    /// folder and its parent are always searched last.
    std::vector<std::string> packagePaths;
    /// Joints held still at these positions, even on the chain; they override
    /// the URDF's held_joint defaults. Movable joints off the chain that
    /// neither names are held at 0 clamped into their limits. An unknown
    /// joint, a fixed or mimic joint, or a value outside the joint's limits
    /// is an error naming it.
    std::map<std::string, double> heldJointValues;
    /// File of the field's capsules, replacing the one the URDF names; "none":
    /// no fitted bodies (the field covers the collision geometry itself).
    std::string fieldBodies;
    /// Refuse collision meshes that are not closed (requireClosed). Franka's
    /// own link6 mesh is an open surface; reading it needs false.
    bool requireClosedMeshes = true;
  };

  /// Loads a URDF file; meshes are resolved against its folder. Throws Error.
  static RobotModel loadUrdf(const std::string& path, const LoadOptions& options);
  static RobotModel loadUrdf(const std::string& path) { return loadUrdf(path, LoadOptions()); }
  /// Parses URDF text; `sourceName` names it in messages, `baseDir` resolves meshes.
  static RobotModel parseUrdf(const std::string& xml, const std::string& sourceName,
                              const std::string& baseDir, const LoadOptions& options);
  static RobotModel parseUrdf(const std::string& xml, const std::string& sourceName,
                              const std::string& baseDir) {
    return parseUrdf(xml, sourceName, baseDir, LoadOptions());
  }

  const std::string& name() const { return name_; }
  const std::string& source() const { return source_; }
  std::size_t dof() const { return active_.size(); }
  const std::vector<Link>& links() const { return links_; }
  const std::vector<Joint>& joints() const { return joints_; }
  /// Index into joints() by name, or -1.
  int findJoint(const std::string& name) const;
  /// Indices into joints() of the active joints, in q order.
  const std::vector<int>& activeJoints() const { return active_; }
  const Eigen::VectorXd& lowerLimits() const { return lower_; }
  const Eigen::VectorXd& upperLimits() const { return upper_; }
  std::vector<std::string> activeJointNames() const;
  int baseLink() const { return 0; }
  int tipLink() const { return tip_; }
  /// Link index by name, or -1.
  int findLink(const std::string& name) const;
  /// Highest q index whose motion moves `link`, or -1 for links fixed to the base.
  int lastMovingJoint(int link) const { return lastMoving_[link]; }
  /// Whether active joint `j` moves `link` (it lies between the base and the link).
  bool jointMovesLink(int j, int link) const;

  /// Poses of every link in the base frame, indexed like links().
  void forwardKinematics(const Eigen::VectorXd& q, std::vector<Eigen::Isometry3d>& poses) const;
  std::vector<Eigen::Isometry3d> forwardKinematics(const Eigen::VectorXd& q) const;

  /// 3 x dof() Jacobian of the world point `point`, rigidly attached to `link`,
  /// with respect to q; `poses` come from forwardKinematics at the same q.
  Eigen::Matrix3Xd pointJacobian(const std::vector<Eigen::Isometry3d>& poses, int link,
                                 const Eigen::Vector3d& point) const;

  /// Throws Error naming `what` when q has the wrong size, is not finite, or
  /// leaves the joint limits by more than `tolerance`.
  void validateConfiguration(const Eigen::VectorXd& q, const std::string& what,
                             double tolerance = 1e-9) const;
  bool withinLimits(const Eigen::VectorXd& q, double tolerance = 1e-9) const;
  Eigen::VectorXd clampToLimits(const Eigen::VectorXd& q) const;

  /// This robot with each link's field bodies as its collision geometry (a
  /// cylinder capped by two balls per capsule, the enclosing polytope of a
  /// rounded cylinder, within 0.6 % of its width; links without bodies keep
  /// theirs): the robot as the field sees it, for the exact checker to judge.
  RobotModel withFieldBodiesAsCollision() const;

  /// Stable digest of kinematics, limits and collision geometry, for caches.
  std::uint64_t hash() const;

 private:
  friend class UrdfReader;
  RobotModel() = default;
  void finalize(int tip);

  std::string name_, source_;
  std::vector<Link> links_;    // topological order, base first
  std::vector<Joint> joints_;  // joints_[i] is the parent joint of links_[i + 1]
  std::vector<int> active_;
  std::vector<int> lastMoving_;
  std::vector<std::vector<bool>> moves_;  // moves_[link][j]
  Eigen::VectorXd lower_, upper_;
  int tip_ = 0;
};

}  // namespace cdf_mppi
