#include "cdf_mppi/collision/CollisionChecker.h"

#include <fcl/broadphase/broadphase_dynamic_AABB_tree.h>
#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/convex.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/distance.h>
#include <boost/property_tree/ptree.hpp>
#include <boost/property_tree/xml_parser.hpp>
#include <cmath>
#include <limits>
#include <set>
#include <sstream>

#include "cdf_mppi/Error.h"
#include "cdf_mppi/robot/MeshLoader.h"

namespace cdf_mppi {

namespace {

using GeometryPtr = std::shared_ptr<fcl::CollisionGeometryd>;

/// The mesh as FCL's convex solid when it bounds one (convexOutwardTriangles),
/// else null. FCL sees any other mesh as a surface of triangles, whose inside
/// is free: a ball inside a hull would pass unseen.
GeometryPtr convexSolid(const Mesh& mesh) {
  const std::vector<Eigen::Vector3i> triangles = convexOutwardTriangles(mesh);
  if (triangles.empty()) return nullptr;
  auto faces = std::make_shared<std::vector<int>>();
  for (const Eigen::Vector3i& t : triangles)
    faces->insert(faces->end(), {3, t[0], t[1], t[2]});
  return std::make_shared<fcl::Convexd>(
      std::make_shared<const std::vector<Eigen::Vector3d>>(mesh.vertices),
      static_cast<int>(triangles.size()), faces);
}

GeometryPtr makeGeometry(const Shape& shape) {
  switch (shape.type) {
    case Shape::Type::Sphere:
      return std::make_shared<fcl::Sphered>(shape.radius);
    case Shape::Type::Box:
      return std::make_shared<fcl::Boxd>(shape.size);
    case Shape::Type::Cylinder:
      return std::make_shared<fcl::Cylinderd>(shape.radius, shape.length);
    case Shape::Type::Mesh: {
      if (GeometryPtr solid = convexSolid(*shape.mesh)) return solid;
      auto model = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
      std::vector<fcl::Triangle> triangles;
      triangles.reserve(shape.mesh->triangles.size());
      for (const Eigen::Vector3i& t : shape.mesh->triangles)
        triangles.emplace_back(t[0], t[1], t[2]);
      model->beginModel();
      model->addSubModel(shape.mesh->vertices, triangles);
      model->endModel();
      return model;
    }
  }
  return nullptr;
}

/// A robot or obstacle body inside FCL; the tag says which it is.
struct Body {
  int link = -1;
  int obstacle = -1;
  Eigen::Isometry3d local = Eigen::Isometry3d::Identity();  // shape in link frame
  std::unique_ptr<fcl::CollisionObjectd> object;
};

/// Signed distance of one pair: the penetration depth (negative) when the
/// pair overlaps, else the separation. Works for meshes, whose FCL distance is
/// unsigned.
double pairSignedDistance(const fcl::CollisionObjectd& a, const fcl::CollisionObjectd& b) {
  fcl::CollisionRequestd request(16, true);
  fcl::CollisionResultd result;
  if (fcl::collide(&a, &b, request, result) > 0) {
    double depth = 0.0;
    for (std::size_t i = 0; i < result.numContacts(); ++i)
      depth = std::max(depth, result.getContact(i).penetration_depth);
    return -depth;
  }
  fcl::DistanceRequestd distanceRequest;
  fcl::DistanceResultd distanceResult;
  return fcl::distance(&a, &b, distanceRequest, distanceResult);
}

bool pairCollides(const fcl::CollisionObjectd& a, const fcl::CollisionObjectd& b) {
  fcl::CollisionRequestd request;
  fcl::CollisionResultd result;
  return fcl::collide(&a, &b, request, result) > 0;
}

std::vector<std::pair<std::string, std::string>> readSrdfAllowedPairs(const std::string& path) {
  namespace pt = boost::property_tree;
  const std::string text = readFileWithin(path, kMaxRobotFileBytes, "SRDF");
  requireXmlNesting(text, path + ": malformed SRDF");
  std::istringstream in(text);
  pt::ptree tree;
  try {
    pt::read_xml(in, tree);
  } catch (const pt::xml_parser_error& e) {
    throw Error(path + ": malformed SRDF: " + e.what());
  }
  std::vector<std::pair<std::string, std::string>> pairs;
  const auto robot = tree.get_child_optional("robot");
  if (!robot) throw Error(path + ": SRDF has no <robot> element");
  for (const auto& [tag, node] : *robot) {
    if (tag != "disable_collisions") continue;
    const auto a = node.get_optional<std::string>("<xmlattr>.link1");
    const auto b = node.get_optional<std::string>("<xmlattr>.link2");
    if (!a || !b) throw Error(path + ": <disable_collisions> needs link1 and link2");
    pairs.emplace_back(*a, *b);
  }
  return pairs;
}

}  // namespace

struct CollisionChecker::Impl {
  std::vector<Body> robotBodies;
  std::vector<Body> obstacleBodies;
  std::vector<std::pair<int, int>> selfPairs;  // indices into robotBodies
  fcl::DynamicAABBTreeCollisionManagerd obstacleManager;
  std::vector<Eigen::Isometry3d> poses;
};

CollisionChecker::CollisionChecker(std::shared_ptr<const RobotModel> robot)
    : CollisionChecker(std::move(robot), Options()) {}

CollisionChecker::CollisionChecker(std::shared_ptr<const RobotModel> robot, const Options& options)
    : robot_(std::move(robot)), options_(options), impl_(std::make_unique<Impl>()) {
  const std::vector<Link>& links = robot_->links();
  const std::size_t n = links.size();
  allowed_.assign(n, std::vector<bool>(n, false));
  for (std::size_t i = 0; i < n; ++i) {
    allowed_[i][i] = true;
    if (links[i].parent >= 0) allowed_[i][links[i].parent] = allowed_[links[i].parent][i] = true;
  }
  std::vector<std::pair<std::string, std::string>> pairs = options_.allowedPairs;
  if (!options_.srdfPath.empty()) {
    const auto srdf = readSrdfAllowedPairs(options_.srdfPath);
    pairs.insert(pairs.end(), srdf.begin(), srdf.end());
  }
  for (const auto& [a, b] : pairs) {
    const int ia = robot_->findLink(a), ib = robot_->findLink(b);
    if (ia < 0 || ib < 0)
      throw Error("allowed collision pair ('" + a + "', '" + b + "'): link '" + (ia < 0 ? a : b) +
                  "' is not part of robot '" + robot_->name() + "'");
    allowed_[ia][ib] = allowed_[ib][ia] = true;
  }

  for (std::size_t l = 0; l < n; ++l) {
    for (const PlacedShape& s : links[l].collision) {
      Body body;
      body.link = static_cast<int>(l);
      body.local = s.pose;
      body.object = std::make_unique<fcl::CollisionObjectd>(makeGeometry(s.shape));
      impl_->robotBodies.push_back(std::move(body));
    }
  }
  for (std::size_t a = 0; a < impl_->robotBodies.size(); ++a)
    for (std::size_t b = a + 1; b < impl_->robotBodies.size(); ++b)
      if (!allowed(impl_->robotBodies[a].link, impl_->robotBodies[b].link))
        impl_->selfPairs.emplace_back(static_cast<int>(a), static_cast<int>(b));
  impl_->obstacleManager.setup();
}

CollisionChecker::~CollisionChecker() = default;

std::unique_ptr<CollisionChecker> CollisionChecker::clone() const {
  auto copy = std::make_unique<CollisionChecker>(robot_, options_);
  copy->setObstacles(obstacles_);
  return copy;
}

bool CollisionChecker::allowed(int linkA, int linkB) const {
  return allowed_[linkA][linkB];
}

std::vector<std::pair<int, int>> CollisionChecker::selfCollisionPairs() const {
  std::vector<std::pair<int, int>> pairs;
  if (!options_.selfCollision) return pairs;
  const std::vector<Link>& links = robot_->links();
  for (std::size_t a = 0; a < links.size(); ++a)
    for (std::size_t b = a + 1; b < links.size(); ++b)
      if (!allowed_[a][b] && !links[a].collision.empty() && !links[b].collision.empty())
        pairs.emplace_back(static_cast<int>(a), static_cast<int>(b));
  return pairs;
}

void CollisionChecker::setObstacles(std::vector<PlacedShape> obstacles) {
  for (std::size_t i = 0; i < obstacles.size(); ++i)
    obstacles[i].shape.validate("obstacle '" + obstacles[i].name + "'");
  obstacles_ = std::move(obstacles);
  impl_->obstacleManager.clear();
  impl_->obstacleBodies.clear();
  std::vector<fcl::CollisionObjectd*> objects;
  for (std::size_t i = 0; i < obstacles_.size(); ++i) {
    Body body;
    body.obstacle = static_cast<int>(i);
    body.object = std::make_unique<fcl::CollisionObjectd>(makeGeometry(obstacles_[i].shape),
                                                          obstacles_[i].pose);
    body.object->computeAABB();
    impl_->obstacleBodies.push_back(std::move(body));
  }
  for (Body& body : impl_->obstacleBodies) {
    body.object->setUserData(&body);
    objects.push_back(body.object.get());
  }
  impl_->obstacleManager.registerObjects(objects);
  impl_->obstacleManager.setup();
}

void CollisionChecker::place(const Eigen::VectorXd& q) const {
  robot_->validateConfiguration(q, "collision check", 1e-6);
  ++checks_;
  robot_->forwardKinematics(q, impl_->poses);
  for (Body& body : impl_->robotBodies) {
    body.object->setTransform(impl_->poses[body.link] * body.local);
    body.object->computeAABB();
  }
}

bool CollisionChecker::inCollision(const Eigen::VectorXd& q, Contact* contact) const {
  place(q);
  for (const Body& body : impl_->robotBodies) {
    struct Query {
      const Body* hit = nullptr;
    } query;
    impl_->obstacleManager.collide(
        body.object.get(), &query,
        [](fcl::CollisionObjectd* a, fcl::CollisionObjectd* b, void* data) {
          auto* query = static_cast<Query*>(data);
          if (!pairCollides(*a, *b)) return false;
          const auto* bodyA = static_cast<const Body*>(a->getUserData());
          query->hit = bodyA ? bodyA : static_cast<const Body*>(b->getUserData());
          return true;
        });
    if (query.hit) {
      if (contact) *contact = Contact{body.link, -1, query.hit->obstacle, 0.0};
      return true;
    }
  }
  if (!options_.selfCollision) return false;
  for (const auto& [a, b] : impl_->selfPairs) {
    const Body& bodyA = impl_->robotBodies[a];
    const Body& bodyB = impl_->robotBodies[b];
    if (!bodyA.object->getAABB().overlap(bodyB.object->getAABB())) continue;
    if (pairCollides(*bodyA.object, *bodyB.object)) {
      if (contact) *contact = Contact{bodyA.link, bodyB.link, -1, 0.0};
      return true;
    }
  }
  return false;
}

std::vector<std::pair<int, int>> CollisionChecker::collidingLinkPairs(
    const Eigen::VectorXd& q) const {
  place(q);
  std::set<std::pair<int, int>> pairs;
  const auto& bodies = impl_->robotBodies;
  for (std::size_t a = 0; a < bodies.size(); ++a)
    for (std::size_t b = a + 1; b < bodies.size(); ++b) {
      if (bodies[a].link == bodies[b].link) continue;
      if (!bodies[a].object->getAABB().overlap(bodies[b].object->getAABB())) continue;
      if (pairCollides(*bodies[a].object, *bodies[b].object))
        pairs.insert(std::minmax(bodies[a].link, bodies[b].link));
    }
  return {pairs.begin(), pairs.end()};
}

double CollisionChecker::signedDistance(const Eigen::VectorXd& q, Contact* nearest) const {
  place(q);
  Contact best;
  best.distance = std::numeric_limits<double>::infinity();
  for (const Body& body : impl_->robotBodies) {
    for (const Body& obstacle : impl_->obstacleBodies) {
      const double d = pairSignedDistance(*body.object, *obstacle.object);
      if (d < best.distance) best = Contact{body.link, -1, obstacle.obstacle, d};
    }
  }
  if (options_.selfCollision) {
    for (const auto& [a, b] : impl_->selfPairs) {
      const Body& bodyA = impl_->robotBodies[a];
      const Body& bodyB = impl_->robotBodies[b];
      const double d = pairSignedDistance(*bodyA.object, *bodyB.object);
      if (d < best.distance) best = Contact{bodyA.link, bodyB.link, -1, d};
    }
  }
  if (nearest) *nearest = best;
  return best.distance;
}

namespace {
int segmentSteps(const Eigen::VectorXd& from, const Eigen::VectorXd& to, double resolution) {
  if (!(resolution > 0.0)) throw Error("segment check: resolution must be positive");
  return std::max(1, static_cast<int>(std::ceil((to - from).norm() / resolution)));
}
}  // namespace

bool CollisionChecker::segmentInCollision(const Eigen::VectorXd& from, const Eigen::VectorXd& to,
                                          double resolution, double* lastValid,
                                          Contact* contact) const {
  const int steps = segmentSteps(from, to, resolution);
  for (int i = 0; i <= steps; ++i) {
    const double t = static_cast<double>(i) / steps;
    if (inCollision(from + t * (to - from), contact)) {
      if (lastValid) *lastValid = i == 0 ? 0.0 : static_cast<double>(i - 1) / steps;
      return true;
    }
  }
  if (lastValid) *lastValid = 1.0;
  return false;
}

double CollisionChecker::segmentSignedDistance(const Eigen::VectorXd& from,
                                               const Eigen::VectorXd& to, double resolution) const {
  const int steps = segmentSteps(from, to, resolution);
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i <= steps; ++i)
    best = std::min(best, signedDistance(from + (static_cast<double>(i) / steps) * (to - from)));
  return best;
}

std::string CollisionChecker::describe(const Contact& contact) const {
  const auto linkName = [&](int l) {
    return l >= 0 ? "link '" + robot_->links()[l].name + "'" : std::string("no link");
  };
  if (contact.obstacle >= 0)
    return linkName(contact.link) + " and obstacle '" + obstacles_[contact.obstacle].name + "'";
  if (contact.otherLink >= 0) return linkName(contact.link) + " and " + linkName(contact.otherLink);
  return "nothing";
}

Eigen::VectorXd sampleFreeConfiguration(const CollisionChecker& checker, std::mt19937_64& rng,
                                        int maxTries) {
  const RobotModel& robot = checker.robot();
  Eigen::VectorXd q(robot.dof());
  for (int attempt = 0; attempt < maxTries; ++attempt) {
    for (std::size_t i = 0; i < robot.dof(); ++i)
      q[i] = std::uniform_real_distribution<double>(robot.lowerLimits()[i],
                                                    robot.upperLimits()[i])(rng);
    if (!checker.inCollision(q)) return q;
  }
  throw Error("no collision-free configuration of '" + robot.name() + "' in " +
              std::to_string(maxTries) + " draws: is the scene filling the workspace?");
}

}  // namespace cdf_mppi
