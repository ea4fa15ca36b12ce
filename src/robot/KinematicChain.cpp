#include "cdf_mppi/robot/KinematicChain.h"

#include <cmath>

#include "cdf_mppi/Error.h"

namespace cdf_mppi {

KinematicChain::KinematicChain(const RobotModel& robot) {
  const int n = static_cast<int>(robot.dof());
  if (n > kMaxJoints)
    throw Error("robot '" + robot.name() + "' has " + std::to_string(n) + " joints; at most " +
                std::to_string(kMaxJoints) + " are supported");
  // Link poses at q = 0, which fold fixed and held joints into constants.
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(n);
  const std::vector<Eigen::Isometry3d> poses = robot.forwardKinematics(zero);
  std::vector<int> childLink(n);
  for (int j = 0; j < n; ++j) {
    const cdf_mppi::Joint& source = robot.joints()[robot.activeJoints()[j]];
    if (source.type == cdf_mppi::Joint::Type::Prismatic)
      throw Error("joint '" + source.name +
                  "' is prismatic; the kinematic chain of the distance "
                  "fields supports revolute joints only");
    for (const cdf_mppi::Joint& other : robot.joints())
      if (other.mimicOf == robot.activeJoints()[j])
        throw Error("joint '" + other.name + "' mimics active joint '" + source.name +
                    "'; mimic joints are not supported by the kinematic chain");
    childLink[j] = source.childLink;
    const Eigen::Isometry3d previous =
        j == 0 ? Eigen::Isometry3d::Identity() : poses[childLink[j - 1]];
    Step joint;
    joint.fixed = previous.inverse() * poses[childLink[j]];
    joint.axis = source.axis;
    joint.axisIsZ = (source.axis - Eigen::Vector3d::UnitZ()).norm() < 1e-15;
    const Eigen::Matrix3d r = joint.fixed.linear();
    joint.permutes = true;
    for (int c = 0; c < 3; ++c) {
      Eigen::Index row = 0;
      const double largest = r.col(c).cwiseAbs().maxCoeff(&row);
      joint.column[c] = static_cast<int>(row);
      joint.sign[c] = r(row, c) > 0 ? 1.0 : -1.0;
      joint.permutes = joint.permutes && std::abs(largest - 1.0) < 1e-12;
    }
    if (joint.permutes) {  // snap to the exact signed permutation
      Eigen::Matrix3d exact = Eigen::Matrix3d::Zero();
      for (int c = 0; c < 3; ++c)
        exact(joint.column[c], c) = joint.sign[c];
      joint.fixed.linear() = exact;
    }
    joints_.push_back(joint);
  }
  linkOffsets_.resize(robot.links().size());
  for (std::size_t l = 0; l < robot.links().size(); ++l) {
    const int j = robot.lastMovingJoint(static_cast<int>(l));
    linkOffsets_[l] = j < 0 ? poses[l] : poses[childLink[j]].inverse() * poses[l];
  }
}

void KinematicChain::forward(const double* q, int last, Frame* frames) const {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  for (int j = 0; j <= last; ++j) {
    const Step& joint = joints_[j];
    origin += rotation * joint.fixed.translation();
    if (joint.permutes) {
      const Eigen::Matrix3d previous = rotation;
      for (int c = 0; c < 3; ++c)
        rotation.col(c) = joint.sign[c] * previous.col(joint.column[c]);
    } else {
      rotation = rotation * joint.fixed.linear();
    }
    const double c = std::cos(q[j]), s = std::sin(q[j]);
    if (joint.axisIsZ) {
      // R * Rz(q): mix the first two columns.
      const Eigen::Vector3d x = rotation.col(0), y = rotation.col(1);
      rotation.col(0) = c * x + s * y;
      rotation.col(1) = c * y - s * x;
    } else {
      rotation = rotation * Eigen::AngleAxisd(q[j], joint.axis).toRotationMatrix();
    }
    frames[j].rotation = rotation;
    frames[j].origin = origin;
  }
}

void KinematicChain::pointJacobian(const Frame* frames, int last, const Eigen::Vector3d& point,
                                   double* jacobian) const {
  for (int j = 0; j <= last; ++j) {
    const Eigen::Vector3d column = axis(frames, j).cross(point - frames[j].origin);
    jacobian[3 * j] = column.x();
    jacobian[3 * j + 1] = column.y();
    jacobian[3 * j + 2] = column.z();
  }
}

}  // namespace cdf_mppi
