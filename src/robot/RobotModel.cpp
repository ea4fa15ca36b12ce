#include "cdf_mppi/robot/RobotModel.h"

#include <Eigen/Geometry>
#include <cmath>
#include <cstring>
#include <sstream>

#include "cdf_mppi/Error.h"

namespace cdf_mppi {

namespace {

/// The active coordinate that drives `joint` and the factor it is scaled by,
/// or {-1, 0} for fixed and held joints.
std::pair<int, double> driver(const std::vector<Joint>& joints, const Joint& joint) {
  if (!joint.movable()) return {-1, 0.0};
  if (joint.activeIndex >= 0) return {joint.activeIndex, 1.0};
  if (joint.mimicOf >= 0 && joints[joint.mimicOf].activeIndex >= 0)
    return {joints[joint.mimicOf].activeIndex, joint.mimicMultiplier};
  return {-1, 0.0};
}

double jointValue(const std::vector<Joint>& joints, const Joint& joint, const Eigen::VectorXd& q) {
  if (joint.activeIndex >= 0) return q[joint.activeIndex];
  if (joint.mimicOf >= 0) {
    const Joint& master = joints[joint.mimicOf];
    const double m = master.activeIndex >= 0 ? q[master.activeIndex] : master.heldValue;
    return joint.mimicMultiplier * m + joint.mimicOffset;
  }
  return joint.heldValue;
}

}  // namespace

void RobotModel::finalize(int tip) {
  tip_ = tip;
  const std::size_t n = active_.size();
  lower_.resize(n);
  upper_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    lower_[i] = joints_[active_[i]].lower;
    upper_[i] = joints_[active_[i]].upper;
  }
  lastMoving_.assign(links_.size(), -1);
  moves_.assign(links_.size(), std::vector<bool>(n, false));
  for (std::size_t i = 1; i < links_.size(); ++i) {
    const Link& link = links_[i];
    moves_[i] = moves_[link.parent];
    const int d = driver(joints_, joints_[link.parentJoint]).first;
    if (d >= 0) moves_[i][d] = true;
    for (std::size_t j = 0; j < n; ++j)
      if (moves_[i][j]) lastMoving_[i] = static_cast<int>(j);
  }
}

std::vector<std::string> RobotModel::activeJointNames() const {
  std::vector<std::string> names;
  for (int j : active_)
    names.push_back(joints_[j].name);
  return names;
}

int RobotModel::findLink(const std::string& name) const {
  for (std::size_t i = 0; i < links_.size(); ++i)
    if (links_[i].name == name) return static_cast<int>(i);
  return -1;
}

RobotModel RobotModel::withFieldBodiesAsCollision() const {
  RobotModel copy = *this;
  for (Link& link : copy.links_) {
    if (link.fieldBodies.empty()) continue;
    link.collision.clear();
    for (const Capsule& c : link.fieldBodies) {
      const std::string name = link.name + "/body" + std::to_string(link.collision.size());
      if (c.disc > 0.0) {
        link.collision.push_back(
            {Shape::fromMesh(std::make_shared<const Mesh>(c.enclosingPolytope())),
             Eigen::Isometry3d::Identity(), name});
        continue;
      }
      for (const Eigen::Vector3d& end : {c.a, c.b})
        link.collision.push_back(
            {Shape::sphere(c.radius), Eigen::Isometry3d(Eigen::Translation3d(end)), name});
      const Eigen::Vector3d axis = c.b - c.a;
      if (axis.norm() < 1e-9) continue;
      Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
      pose.translation() = (c.a + c.b) / 2;
      pose.linear() =
          Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), axis).toRotationMatrix();
      link.collision.push_back({Shape::cylinder(c.radius, axis.norm()), pose, name});
    }
  }
  return copy;
}

int RobotModel::findJoint(const std::string& name) const {
  for (std::size_t i = 0; i < joints_.size(); ++i)
    if (joints_[i].name == name) return static_cast<int>(i);
  return -1;
}

bool RobotModel::jointMovesLink(int j, int link) const {
  return moves_[link][j];
}

void RobotModel::forwardKinematics(const Eigen::VectorXd& q,
                                   std::vector<Eigen::Isometry3d>& poses) const {
  poses.resize(links_.size());
  poses[0].setIdentity();
  for (std::size_t i = 1; i < links_.size(); ++i) {
    const Joint& joint = joints_[links_[i].parentJoint];
    Eigen::Isometry3d& pose = poses[i];
    pose = poses[links_[i].parent] * joint.origin;
    switch (joint.type) {
      case Joint::Type::Revolute:
      case Joint::Type::Continuous:
        pose.rotate(Eigen::AngleAxisd(jointValue(joints_, joint, q), joint.axis));
        break;
      case Joint::Type::Prismatic:
        pose.translate(jointValue(joints_, joint, q) * joint.axis);
        break;
      case Joint::Type::Fixed:
        break;
    }
  }
}

std::vector<Eigen::Isometry3d> RobotModel::forwardKinematics(const Eigen::VectorXd& q) const {
  std::vector<Eigen::Isometry3d> poses;
  forwardKinematics(q, poses);
  return poses;
}

Eigen::Matrix3Xd RobotModel::pointJacobian(const std::vector<Eigen::Isometry3d>& poses, int link,
                                           const Eigen::Vector3d& point) const {
  Eigen::Matrix3Xd jacobian = Eigen::Matrix3Xd::Zero(3, dof());
  for (int l = link; l > 0; l = links_[l].parent) {
    const Joint& joint = joints_[links_[l].parentJoint];
    const auto [column, factor] = driver(joints_, joint);
    if (column < 0) continue;
    const Eigen::Vector3d axis = poses[l].linear() * joint.axis;
    if (joint.type == Joint::Type::Prismatic)
      jacobian.col(column) += factor * axis;
    else
      jacobian.col(column) += factor * axis.cross(point - poses[l].translation());
  }
  return jacobian;
}

void RobotModel::validateConfiguration(const Eigen::VectorXd& q, const std::string& what,
                                       double tolerance) const {
  std::ostringstream msg;
  if (static_cast<std::size_t>(q.size()) != dof()) {
    msg << what << ": configuration has " << q.size() << " values, robot '" << name_ << "' has "
        << dof() << " joints";
    throw Error(msg.str());
  }
  for (std::size_t i = 0; i < dof(); ++i) {
    const std::string& joint = joints_[active_[i]].name;
    if (!std::isfinite(q[i])) {
      msg << what << ": joint '" << joint << "' value " << q[i] << " is not finite";
      throw Error(msg.str());
    }
    if (q[i] < lower_[i] - tolerance || q[i] > upper_[i] + tolerance) {
      msg << what << ": joint '" << joint << "' value " << q[i] << " is outside its limits ["
          << lower_[i] << ", " << upper_[i] << "]";
      throw Error(msg.str());
    }
  }
}

bool RobotModel::withinLimits(const Eigen::VectorXd& q, double tolerance) const {
  return static_cast<std::size_t>(q.size()) == dof() && q.allFinite() &&
         ((q - lower_).array() >= -tolerance).all() && ((upper_ - q).array() >= -tolerance).all();
}

Eigen::VectorXd RobotModel::clampToLimits(const Eigen::VectorXd& q) const {
  return q.cwiseMax(lower_).cwiseMin(upper_);
}

namespace {

/// FNV-1a over the bytes of what describes the robot.
class Digest {
 public:
  void add(const void* data, std::size_t size) {
    const auto* bytes = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < size; ++i)
      value_ = (value_ ^ bytes[i]) * 1099511628211ull;
  }
  void add(double v) { add(&v, sizeof v); }
  void add(int v) { add(&v, sizeof v); }
  void add(const std::string& s) { add(s.data(), s.size()); }
  void add(const Eigen::Isometry3d& t) { add(t.matrix().data(), sizeof(double) * 16); }
  std::uint64_t value() const { return value_; }

 private:
  std::uint64_t value_ = 1469598103934665603ull;
};

}  // namespace

std::uint64_t RobotModel::hash() const {
  Digest d;
  for (std::size_t i = 0; i < links_.size(); ++i) {
    const Link& link = links_[i];
    d.add(link.name);
    d.add(link.parent);
    for (const PlacedShape& s : link.collision) {
      d.add(static_cast<int>(s.shape.type));
      d.add(s.pose);
      d.add(s.shape.radius);
      d.add(s.shape.length);
      d.add(s.shape.size.data(), sizeof(double) * 3);
      if (s.shape.mesh)
        d.add(s.shape.mesh->vertices.data(),
              sizeof(Eigen::Vector3d) * s.shape.mesh->vertices.size());
    }
    for (const Capsule& c : link.fieldBodies) {
      d.add(c.a.data(), sizeof(double) * 3);
      d.add(c.b.data(), sizeof(double) * 3);
      d.add(c.radius);
      if (c.disc != 0.0) d.add(c.disc);  // capsules keep the digests of their cached tables
    }
  }
  for (const Joint& j : joints_) {
    d.add(static_cast<int>(j.type));
    d.add(j.origin);
    d.add(j.axis.data(), sizeof(double) * 3);
    d.add(j.lower);
    d.add(j.upper);
    d.add(j.activeIndex);
    d.add(j.heldValue);
    d.add(j.mimicOf);
    d.add(j.mimicMultiplier);
    d.add(j.mimicOffset);
  }
  return d.value();
}

}  // namespace cdf_mppi
