#include "cdf_mppi/cdf/CapsuleModel.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>

namespace cdf_mppi {

Capsule boundingCapsule(const std::vector<Eigen::Vector3d>& points) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : points)
    mean += p;
  mean /= static_cast<double>(points.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : points)
    cov += (p - mean) * (p - mean).transpose();
  const Eigen::Vector3d axis =
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov).eigenvectors().col(2);
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const auto& p : points) {
    lo = std::min(lo, (p - mean).dot(axis));
    hi = std::max(hi, (p - mean).dot(axis));
  }
  Capsule c{mean + lo * axis, mean + hi * axis, 0.0};
  for (const auto& p : points)
    c.radius = std::max(c.radius, (c.closestPoint(p) - p).norm());
  return c;
}

Capsule coveringCapsule(const PlacedShape& placed) {
  const Shape& s = placed.shape;
  const Eigen::Isometry3d& pose = placed.pose;
  switch (s.type) {
    case Shape::Type::Sphere:
      return {pose.translation(), pose.translation(), s.radius};
    case Shape::Type::Cylinder:
      return {pose * Eigen::Vector3d(0, 0, -s.length / 2),
              pose * Eigen::Vector3d(0, 0, s.length / 2), s.radius};
    case Shape::Type::Box: {
      int axis = 0;
      s.size.maxCoeff(&axis);
      Eigen::Vector3d half = Eigen::Vector3d::Zero();
      half[axis] = s.size[axis] / 2;
      Eigen::Vector3d cross = s.size / 2;
      cross[axis] = 0.0;
      return {pose * -half, pose * half, cross.norm()};
    }
    case Shape::Type::Mesh: {
      std::vector<Eigen::Vector3d> points;
      for (const auto& v : s.mesh->vertices)
        points.push_back(pose * v);
      return boundingCapsule(points);
    }
  }
  return {};
}

std::vector<ConvexSolid> staticLinkSolids(const RobotModel& robot, int link,
                                          const Eigen::Isometry3d& frame) {
  const Link& l = robot.links()[link];
  if (robot.lastMovingJoint(link) >= 0 || !l.fieldBodies.empty()) return {};
  std::vector<ConvexSolid> solids;
  for (const PlacedShape& s : l.collision) {
    const Eigen::Isometry3d pose = frame * s.pose;
    if (s.shape.type == Shape::Type::Box)
      solids.push_back(ConvexSolid::box(s.shape.size, pose));
    else if (s.shape.type == Shape::Type::Mesh)
      solids.push_back(ConvexSolid::mesh(*s.shape.mesh, pose));
    else
      return {};
    if (solids.back().normals.empty()) return {};  // not convex
    solids.back().link = link;
  }
  return solids;
}

std::vector<Capsule> linkCapsules(const RobotModel& robot, int link) {
  if (!robot.links()[link].fieldBodies.empty()) return robot.links()[link].fieldBodies;
  std::vector<Capsule> all;
  for (const PlacedShape& s : robot.links()[link].collision) {
    Capsule c = coveringCapsule(s);
    c.link = link;
    all.push_back(c);
  }
  // Largest first, so that a capsule is tested against those that may hold
  // it. A capsule written as a cylinder and two balls comes back as three,
  // its balls sticking out by rounding (a URDF stores 5 digits): a ball
  // within 0.1 mm of a capsule is dropped and the capsule grown to hold it.
  std::sort(all.begin(), all.end(),
            [](const Capsule& x, const Capsule& y) { return x.volume() > y.volume(); });
  std::vector<Capsule> kept;
  for (const Capsule& c : all) {
    const auto holder = std::find_if(kept.begin(), kept.end(), [&](const Capsule& k) {
      return k.signedDistance(c.a) + c.radius <= 1e-4 && k.signedDistance(c.b) + c.radius <= 1e-4;
    });
    if (holder == kept.end()) {
      kept.push_back(c);
      continue;
    }
    holder->radius += std::max(
        {0.0, holder->signedDistance(c.a) + c.radius, holder->signedDistance(c.b) + c.radius});
  }
  return kept;
}

CapsuleModel::CapsuleModel(const RobotModel& robot, const KinematicChain& chain) {
  std::vector<std::vector<Capsule>> perJoint(chain.dof());
  for (std::size_t l = 0; l < robot.links().size(); ++l) {
    const int link = static_cast<int>(l);
    const int joint = robot.lastMovingJoint(link);
    if (joint < 0) continue;
    std::vector<Capsule> kept = linkCapsules(robot, link);
    for (Capsule& c : kept) {
      c.a = chain.linkOffset(link) * c.a;
      c.b = chain.linkOffset(link) * c.b;
    }
    perJoint[joint].insert(perJoint[joint].end(), kept.begin(), kept.end());
  }
  double reachRadius = 0.0;
  for (int j = 0; j < chain.dof(); ++j) {
    if (perJoint[j].empty()) continue;
    CapsuleBody body;
    body.joint = j;
    body.capsules = perJoint[j];
    // A point of the body is at most `extent` from frame j's origin, and that
    // origin at most the sum of the link lengths from frame i's, which lies on
    // joint i's axis: so joint i moves it at most reach_i per radian.
    double extent = 0.0;
    for (const Capsule& c : body.capsules)
      extent = std::max(extent, c.farthestFrom(Eigen::Vector3d::Zero()));
    double sum = 0.0, reach = extent, growth = 0.0;
    body.jointReach.assign(j + 1, 0.0);
    for (int i = j; i >= 0; --i) {
      growth += sum;  // the joints past i: sum of their reaches' squares
      sum += reach * reach;
      body.jointReach[i] = reach;
      reach += chain.linkLength(i);
    }
    body.speedBound = std::sqrt(sum);
    body.speedGrowth = std::sqrt(growth);
    bodies_.push_back(std::move(body));
    // The loop's last step added joint 0's offset from the base, which does
    // not separate the body from joint 0's origin.
    reachRadius = std::max(reachRadius, reach - chain.linkLength(0));
  }
  reach_.centre = chain.firstJointFrame().translation();
  reach_.radius = reachRadius;
}

double speedAt(const CapsuleBody& body, const KinematicChain& chain,
               const KinematicChain::Frame* frames) {
  // A point's distance from an axis is convex along a segment: a capsule's
  // farthest is at an end.
  double reach[KinematicChain::kMaxJoints] = {};
  const KinematicChain::Frame& frame = frames[body.joint];
  for (const Capsule& capsule : body.capsules)
    for (const Eigen::Vector3d& end : {frame * capsule.a, frame * capsule.b})
      for (int i = 0; i <= body.joint; ++i)
        reach[i] = std::max(reach[i], (end - frames[i].origin).cross(chain.axis(frames, i)).norm() +
                                          capsule.radius);
  double sum = 0.0;
  for (int i = 0; i <= body.joint; ++i) {
    const double r = std::min(reach[i], body.jointReach[i]);
    sum += r * r;
  }
  return std::sqrt(sum);
}

double radiansToMove(const CapsuleBody& body, double speed, double gap) {
  const double k = body.speedGrowth, top = body.speedBound;
  if (!(gap > 0 && gap < std::numeric_limits<double>::infinity()) || !(speed < top))
    return gap / top;
  if (k == 0) return gap / speed;
  // At speed s + k t it moves s t + k t^2 / 2 until the speed reaches the top.
  const double reachedTop = (top - speed) / k, moved = (speed + top) / 2 * reachedTop;
  return gap <= moved ? 2 * gap / (speed + std::sqrt(speed * speed + 2 * k * gap))
                      : reachedTop + (gap - moved) / top;
}

Reach fieldReach(const RobotModel& robot) {
  const KinematicChain chain(robot);
  return CapsuleModel(robot, chain).reach();
}

}  // namespace cdf_mppi
