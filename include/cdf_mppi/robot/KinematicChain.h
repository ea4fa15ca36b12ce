#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "cdf_mppi/robot/RobotModel.h"

namespace cdf_mppi {

/// The active joints of a RobotModel as a bare serial chain, for inner loops.
///
/// Fixed joints and held joints between two active joints are folded into one
/// constant transform, so forward kinematics costs one rotation per active
/// joint and can stop at any joint: what contact with link k needs, since only
/// joints 1..k move it. Frame j is the frame of the child link of active
/// joint j; every link is rigidly attached to the frame of the last active
/// joint that moves it (linkOffset). Revolute and continuous joints only.
class KinematicChain {
 public:
  /// Upper bound on dof() for the fixed-size buffers of callers.
  static constexpr int kMaxJoints = 16;

  struct Frame {
    Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
    Eigen::Vector3d origin = Eigen::Vector3d::Zero();
    Eigen::Vector3d operator*(const Eigen::Vector3d& p) const { return rotation * p + origin; }
  };

  /// Throws Error for prismatic or mimic joints in the chain, or too many joints.
  explicit KinematicChain(const RobotModel& robot);

  int dof() const { return static_cast<int>(joints_.size()); }
  /// Frames of joints 0..last at q (reads q[0..last]); `frames` holds last + 1.
  void forward(const double* q, int last, Frame* frames) const;
  /// Pose of a link, attached to frame lastMovingJoint(link), in that frame.
  const Eigen::Isometry3d& linkOffset(int link) const { return linkOffsets_[link]; }
  /// Frame of joint 0 at q0 = 0, in the base frame: its z axis is joint 0's axis.
  const Eigen::Isometry3d& firstJointFrame() const { return joints_.front().fixed; }
  /// World axis of joint j (unit).
  Eigen::Vector3d axis(const Frame* frames, int j) const {
    return frames[j].rotation * joints_[j].axis;
  }
  /// Distance between the origins of frames j - 1 and j (0 for j = 0):
  /// constant, because the origin of a revolute joint's frame is on its axis.
  double linkLength(int j) const { return joints_[j].fixed.translation().norm(); }

  /// d point / d q_j for j = 0..last, of a world point rigidly attached to
  /// frame `last`: column j into jacobian[3 j .. 3 j + 2].
  void pointJacobian(const Frame* frames, int last, const Eigen::Vector3d& point,
                     double* jacobian) const;

 private:
  struct Step {
    Eigen::Isometry3d fixed;  // from the previous frame (base for joint 0), at q_j = 0
    Eigen::Vector3d axis;     // in the joint's own frame
    bool axisIsZ = false;
    // Most arms turn by multiples of 90 degrees between joints: then the fixed
    // rotation only permutes and negates columns.
    bool permutes = false;
    int column[3] = {0, 1, 2};
    double sign[3] = {1, 1, 1};
  };
  std::vector<Step> joints_;
  std::vector<Eigen::Isometry3d> linkOffsets_;
};

}  // namespace cdf_mppi
