#pragma once

#include <Eigen/Geometry>
#include <vector>

#include "cdf_mppi/robot/KinematicChain.h"
#include "cdf_mppi/robot/RobotModel.h"
#include "cdf_mppi/scene/Scene.h"

namespace cdf_mppi {

/// Capsule around the points along their principal axis, just large enough.
Capsule boundingCapsule(const std::vector<Eigen::Vector3d>& points);

/// Capsule that covers a collision shape, in the shape's parent frame: exact
/// for spheres and capsule-capped cylinders, enclosing for boxes and meshes.
Capsule coveringCapsule(const PlacedShape& shape);

/// The capsules the field sees one link as, in the link frame: its fitted
/// field bodies (Link::fieldBodies) when it has them, else capsules covering
/// its collision geometry. Of the latter, balls within 0.1 mm of another
/// capsule of the link (the caps of a capsule written as cylinder + two
/// balls) are dropped, that capsule grown to hold them.
std::vector<Capsule> linkCapsules(const RobotModel& robot, int link);

/// A link no joint moves, with no field bodies, whose collision shapes are
/// all boxes and convex meshes: those shapes as solids, placed by `frame`
/// (the link's frame in the one wanted); empty for any other link. The
/// fields' self pairs see such a link as it is (ContactSet::staticSolids).
std::vector<ConvexSolid> staticLinkSolids(const RobotModel& robot, int link,
                                          const Eigen::Isometry3d& frame);

/// What moves with exactly joints 0..joint: the capsules of every link whose
/// last moving joint is `joint`, in that joint's frame (KinematicChain).
struct CapsuleBody {
  int joint = -1;
  std::vector<Capsule> capsules;
  /// No point of the body moves faster than this (m per rad of joint-space
  /// motion), in any configuration: a body s metres from a ball is at least
  /// s / speedBound radians from touching it.
  double speedBound = 0.0;
  /// jointReach[i], i = 0..joint: no point of the body is farther than this
  /// from joint i's axis, in any configuration (m), so joint i moves none of
  /// them faster per radian.
  std::vector<double> jointReach;
  /// How fast the speed bound at a configuration (speedAt) may grow per
  /// radian moved from it: the joints past i carry the body away from joint
  /// i's axis no faster than the root sum of squares of their reaches, and
  /// these rates add over i in squares again.
  double speedGrowth = 0.0;
};

/// The body's speed bound at one configuration (m/rad), `frames` the chain's
/// frames there (KinematicChain::forward): the root sum of squares over the
/// joints that move it of each one's farthest capsule point from its axis,
/// no more than speedBound.
double speedAt(const CapsuleBody& body, const KinematicChain& chain,
               const KinematicChain::Frame* frames);

/// The least joint-space distance (rad) from a configuration where the
/// body's speed bound is `speed` (speedAt) to any where one of its points
/// has moved `gap` metres: moving t rad, it moves no faster than
/// min(speed + speedGrowth t, speedBound). For gap <= 0, gap / speedBound.
double radiansToMove(const CapsuleBody& body, double speed, double gap);

/// The robot's geometry as the distance fields see it: capsules that cover the
/// URDF collision geometry of every link (so "free" for the field is free for
/// the exact checker), grouped into bodies by the joints that move them
/// (linkCapsules). Links no joint moves are left out: no motion can avoid them.
/// Held joints (a gripper's opening) are folded into the link offsets, so the
/// bodies follow them.
class CapsuleModel {
 public:
  CapsuleModel(const RobotModel& robot, const KinematicChain& chain);

  /// Bodies in joint order; joints that carry no geometry have none.
  const std::vector<CapsuleBody>& bodies() const { return bodies_; }
  /// A ball that holds every body in every configuration: around joint 0's
  /// origin (on its axis, so it never moves), each body's extent from its
  /// frame plus the link lengths down to joint 0. Obstacles beyond it are
  /// out of the field's concern (Scene::spheres).
  const Reach& reach() const { return reach_; }

 private:
  std::vector<CapsuleBody> bodies_;
  Reach reach_;
};

/// CapsuleModel(robot, KinematicChain(robot)).reach(): where the fields of
/// the robot need obstacle balls (Scene::spheres).
Reach fieldReach(const RobotModel& robot);

}  // namespace cdf_mppi
