#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <set>
#include <sstream>

#include "TestRobots.h"
#include "cdf_mppi/Error.h"
#include "cdf_mppi/cdf/CapsuleModel.h"
#include "cdf_mppi/cdf/ContactLibraryCdf.h"
#include "cdf_mppi/cdf/GridCdf.h"
#include "cdf_mppi/collision/CollisionChecker.h"
#include "cdf_mppi/control/OneStepMppi.h"
#include "cdf_mppi/experiments/Scenarios.h"

using namespace cdf_mppi;

namespace {

struct Arm {
  std::shared_ptr<const RobotModel> robot;
  std::shared_ptr<const ContactLibrary> library;
};

/// The small preset, built once per robot for the whole suite.
const Arm& panda() {
  static const Arm arm = [] {
    auto robot = std::make_shared<const RobotModel>(test::panda());
    return Arm{robot, std::make_shared<const ContactLibrary>(
                          ContactLibrary::build(*robot, ContactLibrary::Options::small()))};
  }();
  return arm;
}

const Arm& twoLink() {
  static const Arm arm = [] {
    auto robot = std::make_shared<const RobotModel>(test::twoLink());
    return Arm{robot, std::make_shared<const ContactLibrary>(
                          ContactLibrary::build(*robot, ContactLibrary::Options::small()))};
  }();
  return arm;
}

/// A point near the Panda's hand at a random configuration: a reachable one.
Sphere pointNearTheArm(const RobotModel& robot, std::mt19937& rng, double offset) {
  const auto poses = robot.forwardKinematics(test::randomConfiguration(robot, rng));
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const int link = robot.findLink(rng() % 2 ? "panda_hand" : "panda_link5");
  return {poses[link] * Eigen::Vector3d(offset * unit(rng), offset * unit(rng), offset * unit(rng)),
          0.0, 0};
}

/// `count` of pointNearTheArm(), drawn in turn.
std::vector<Sphere> pointsNearTheArm(const RobotModel& robot, std::mt19937& rng, int count,
                                     double offset) {
  std::vector<Sphere> points;
  for (int k = 0; k < count; ++k)
    points.push_back(pointNearTheArm(robot, rng, offset));
  return points;
}

/// Moves q by 0.03 rad (a controller's step) in a direction drawn from
/// `normal`, within the joint limits.
void stepAtRandom(const RobotModel& robot, std::mt19937& rng,
                  std::normal_distribution<double>& normal, Eigen::VectorXd& q) {
  Eigen::VectorXd step(q.size());
  for (double& x : step)
    x = normal(rng);
  q = (q + 0.03 * step.normalized()).cwiseMax(robot.lowerLimits()).cwiseMin(robot.upperLimits());
}

/// The body (ContactSet) that holds the link's capsules.
int bodyOfLink(const ContactSet& contacts, int link) {
  for (int b = 0; b < contacts.bodyCount(); ++b)
    for (const Capsule& c : contacts.body(b).capsules)
      if (c.link == link) return b;
  return -1;
}

/// What a walk along a segment saw: steps that entered the field's bodies,
/// and steps the exact checker judged in collision.
struct Walk {
  int crossings = 0, judged = 0;
};

/// Walks the field from q0 to q1 in `steps` steps: its sign is that of
/// `inside` (q in the field's own bodies) wherever |value| exceeds
/// `signTolerance`, and it is never free where `checker` collides; `also`
/// gets each step's (index, q, value) for checks of its own.
template <class Inside, class Also>
void walk(const DistanceField& field, const CollisionChecker& checker, const Eigen::VectorXd& q0,
          const Eigen::VectorXd& q1, int steps, double signTolerance, const Inside& inside,
          const Also& also, Walk& seen) {
  double previous = field.nearest(q0).distance;
  for (int k = 1; k <= steps; ++k) {
    const Eigen::VectorXd q = q0 + (static_cast<double>(k) / steps) * (q1 - q0);
    const double value = field.nearest(q).distance;
    if (std::abs(value) > signTolerance) {
      EXPECT_EQ(value < 0, inside(q)) << "step " << k << " value " << value;
    }
    if (checker.inCollision(q)) {
      ++seen.judged;
      EXPECT_LT(value, 1e-6) << "step " << k << ": the judge collides, the field is free";
    }
    also(k, q, value);
    seen.crossings += previous > 0 && value <= 0;
    previous = value;
  }
}

std::string temporaryPath(const std::string& name) {
  return testing::TempDir() + "/" + name;
}

}  // namespace

// The field's lower bounds divide a body's clearance by its speed: at q
// (speedAt), growing as the arm moves away (radiansToMove). Along straight
// joint-space motions, random and along each capsule end's fastest
// direction, no end travels farther (the length of its path, which bounds
// how much any clearance can shrink) than the bound allows.
TEST(CapsuleModel, ABodysSpeedAtAConfigurationBoundsItsMotionFromThere) {
  const RobotModel robot = test::panda();
  const KinematicChain chain(robot);
  const CapsuleModel model(robot, chain);
  std::mt19937 rng(11);
  std::normal_distribution<double> normal;
  KinematicChain::Frame at[KinematicChain::kMaxJoints], moved[KinematicChain::kMaxJoints];
  double jacobian[3 * KinematicChain::kMaxJoints];
  const double step = 0.02;
  int motions = 0, slower = 0;
  double tightest = 0.0;
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::VectorXd q = test::randomConfiguration(robot, rng);
    chain.forward(q.data(), chain.dof() - 1, at);
    for (const CapsuleBody& body : model.bodies()) {
      const double speed = speedAt(body, chain, at);
      ASSERT_LE(speed, body.speedBound + 1e-12);
      slower += speed < 0.9 * body.speedBound;
      const int n = body.joint + 1;
      std::vector<Eigen::Vector3d> ends;
      for (const Capsule& capsule : body.capsules)
        ends.push_back(capsule.a), ends.push_back(capsule.b);
      std::vector<Eigen::VectorXd> directions;
      for (const Eigen::Vector3d& end : ends) {
        chain.pointJacobian(at, body.joint, at[body.joint] * end, jacobian);
        const Eigen::Map<const Eigen::Matrix<double, 3, Eigen::Dynamic>> j(jacobian, 3, n);
        directions.push_back(
            Eigen::JacobiSVD<Eigen::MatrixXd>(j, Eigen::ComputeFullV).matrixV().col(0));
      }
      Eigen::VectorXd random(n);
      for (double& x : random)
        x = normal(rng);
      directions.push_back(random.normalized());
      // Two joints at once: one may carry the body away from the other's
      // axis, so that the other moves it faster than at q.
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
          Eigen::VectorXd both = Eigen::VectorXd::Zero(n);
          both[i] = 1.0;
          if (j != i) both[j] = 0.5;
          directions.push_back(both.normalized());
        }
      for (const Eigen::VectorXd& direction : directions) {
        std::vector<Eigen::Vector3d> previous;
        for (const Eigen::Vector3d& end : ends)
          previous.push_back(at[body.joint] * end);
        std::vector<double> travelled(ends.size(), 0.0);
        for (int k = 1; k <= 150; ++k) {
          Eigen::VectorXd q1 = q;
          q1.head(n) += k * step * direction;
          chain.forward(q1.data(), body.joint, moved);
          for (std::size_t e = 0; e < ends.size(); ++e) {
            const Eigen::Vector3d p = moved[body.joint] * ends[e];
            travelled[e] += (p - previous[e]).norm();
            previous[e] = p;
          }
          if (k % 5 != 0 && k != 1) continue;
          const double t = k * step;
          const double farthest = *std::max_element(travelled.begin(), travelled.end());
          const double bound = radiansToMove(body, speed, farthest);
          EXPECT_LE(bound, t * (1 + 1e-9)) << "body of joint " << body.joint << ", t " << t;
          EXPECT_GE(bound, farthest / body.speedBound * (1 - 1e-12));
          tightest = std::max(tightest, bound / t);
          ++motions;
        }
      }
    }
  }
  // The bound at q is below the constant one at most configurations, and
  // some motions come near it (the test is not against a slack bound).
  EXPECT_GT(slower, 20 * 7 / 2);
  EXPECT_GT(tightest, 0.8);
  EXPECT_GT(motions, 10000);
}

TEST(ContactLibraryCdf, GradientHasUnitNormAndMatchesFiniteDifferences) {
  const Arm& arm = panda();
  std::mt19937 rng(21);
  int tested = 0, agreeing = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const ContactLibraryCdf field(arm.robot, arm.library, {pointNearTheArm(*arm.robot, rng, 0.15)});
    const Eigen::VectorXd q = test::randomConfiguration(*arm.robot, rng);
    const FieldValue v = field.nearest(q);
    if (!(std::abs(v.distance) > 0.02 && v.distance < 1.5)) continue;
    EXPECT_NEAR(v.gradient.norm(), 1.0, 1e-9);
    ++tested;
    agreeing += test::slopeAlongGradientIsOne(field, q, v);
  }
  EXPECT_GT(tested, 20);
  EXPECT_GT(agreeing, 0.9 * tested) << agreeing << " of " << tested;
}

// The field's sign is that of its own bodies (the capsules that cover the
// meshes): negative exactly where the point is inside one. And it never calls
// free what the exact checker, on the meshes, calls in collision.
TEST(ContactLibraryCdf, SignFlipsWhereItsBodiesTouchAndCoversTheExactChecker) {
  const Arm& arm = panda();
  CollisionChecker::Options noSelf;
  noSelf.selfCollision = false;
  CollisionChecker checker(arm.robot, noSelf);
  const auto insideBodies = [&](const Eigen::VectorXd& q, const Eigen::Vector3d& p) {
    const auto poses = arm.robot->forwardKinematics(q);
    for (std::size_t l = 0; l < arm.robot->links().size(); ++l) {
      if (arm.robot->lastMovingJoint(static_cast<int>(l)) < 0) continue;
      for (const Capsule& c : linkCapsules(*arm.robot, static_cast<int>(l)))
        if (c.placed(poses[l]).signedDistance(p) < 0) return true;
    }
    return false;
  };
  std::mt19937 rng(4);
  Walk seen;
  for (int trial = 0; trial < 40; ++trial) {
    // A point on the hand at q1: the segment from a random q0 to q1 ends in collision.
    const Eigen::VectorXd q0 = test::randomConfiguration(*arm.robot, rng);
    const Eigen::VectorXd q1 = test::randomConfiguration(*arm.robot, rng);
    const int hand = arm.robot->findLink("panda_hand");
    const Sphere point{arm.robot->forwardKinematics(q1)[hand].translation(), 0.0, 0};
    const ContactLibraryCdf field(arm.robot, arm.library, {point});
    checker.setObstacles(
        {{Shape::sphere(1e-9), Eigen::Isometry3d(Eigen::Translation3d(point.centre)), "p"}});
    if (insideBodies(q0, point.centre)) continue;
    walk(
        field, checker, q0, q1, 50, 1e-6,
        [&](const Eigen::VectorXd& q) { return insideBodies(q, point.centre); },
        [](int, const Eigen::VectorXd&, double) {}, seen);
  }
  EXPECT_GT(seen.crossings, 20);
  EXPECT_GT(seen.judged, 20);
}

// An arm driven into a joint limit (the controller's projection puts it
// there) must still see its near self pairs: the projection onto a pair's
// contact set holds the limited joint and moves the others. "Near": the
// capsules within 1 cm, and the free joints able to close the gap at
// 5 cm/rad, so that the contact lies within some 0.2 rad.
TEST(ContactLibraryCdf, SelfPairsNearAJointLimitHaveADirection) {
  const Arm& arm = panda();
  ContactLibraryCdf::Options options;
  options.selfPairs = CollisionChecker(arm.robot).selfCollisionPairs();
  const ContactLibraryCdf field(arm.robot, arm.library, {}, options);
  const ContactSet& contacts = field.contacts();
  ContactSet::Workspace ws;
  std::mt19937 rng(9);
  int near = 0, directed = 0;
  for (int trial = 0; trial < 200; ++trial) {
    Eigen::VectorXd q = test::randomConfiguration(*arm.robot, rng);
    q[3] = arm.robot->lowerLimits()[3];  // the elbow folded to its limit
    for (std::size_t k = 0; k < contacts.selfPairs().size(); ++k) {
      const ContactSet::Condition pair{nullptr, static_cast<int>(k)};
      const int n = contacts.dimension(pair);
      ContactSet::Vector gradient(n);
      const double gap = contacts.clearance(pair, q.data(), ws, gradient.data());
      gradient[3] = 0.0;
      if (!(gap > 0 && gap < 0.01 && gradient.norm() > 0.05)) continue;
      ++near;
      FieldValue v;
      FieldWorkspace fieldWs = field.makeWorkspace();
      field.evaluateSelfPair(q, k, fieldWs, v);
      directed += v.gradient.squaredNorm() > 0.5;
    }
  }
  EXPECT_GT(near, 20);
  EXPECT_GE(directed, 0.95 * near) << directed << " of " << near;
}

TEST(ContactLibraryCdf, SymmetricAboutTheFirstJoint) {
  const Arm& arm = panda();
  std::mt19937 rng(8);
  int compared = 0;
  for (int trial = 0; trial < 80; ++trial) {
    const Sphere point = pointNearTheArm(*arm.robot, rng, 0.1);
    Eigen::VectorXd q = test::randomConfiguration(*arm.robot, rng);
    q[0] = std::uniform_real_distribution<double>(-1.0, 1.0)(rng);
    const double turn = std::uniform_real_distribution<double>(-1.0, 1.0)(rng);
    Sphere turned = point;
    turned.centre = Eigen::AngleAxisd(turn, Eigen::Vector3d::UnitZ()) * point.centre;
    Eigen::VectorXd qTurned = q;
    qTurned[0] += turn;
    const FieldValue a = ContactLibraryCdf(arm.robot, arm.library, {point}).nearest(q);
    const FieldValue b = ContactLibraryCdf(arm.robot, arm.library, {turned}).nearest(qTurned);
    if (!(a.distance < 0.8)) continue;  // a nearest contact far away may sit at a joint-1 limit
    ++compared;
    EXPECT_NEAR(a.distance, b.distance, 1e-5) << trial;
  }
  EXPECT_GT(compared, 10);
}

TEST(ContactLibraryCdf, TwoLinkAgreesWithTheExactGridField) {
  const Arm& arm = twoLink();
  const Scene scene = twoLinkScene();
  const GridCdf grid(arm.robot, scene.spheres(), 512);
  const ContactLibraryCdf field(arm.robot, arm.library, scene.spheres());
  std::mt19937 rng(3);
  std::vector<double> differences;
  for (int trial = 0; trial < 400; ++trial) {
    const Eigen::VectorXd q = test::randomConfiguration(*arm.robot, rng);
    differences.push_back(std::abs(grid.nearest(q).distance - field.nearest(q).distance));
  }
  std::sort(differences.begin(), differences.end());
  const double median = differences[differences.size() / 2];
  const double p95 = differences[differences.size() * 95 / 100];
  std::printf(
      "two-link: |library field - grid field| on 400 draws: median %.1e, p95 %.1e, max %.1e rad\n",
      median, p95, differences.back());
  EXPECT_LT(median, 1e-4);
  EXPECT_LT(p95, 1e-3);
}

TEST(ContactLibraryCdf, BallsOfARadiusAreFartherThanTheirCentres) {
  const Arm& arm = panda();
  std::mt19937 rng(6);
  for (int trial = 0; trial < 30; ++trial) {
    Sphere point = pointNearTheArm(*arm.robot, rng, 0.2);
    Sphere ball = point;
    ball.radius = 0.05;
    const Eigen::VectorXd q = test::randomConfiguration(*arm.robot, rng);
    const double p = ContactLibraryCdf(arm.robot, arm.library, {point}).nearest(q).distance;
    const double b = ContactLibraryCdf(arm.robot, arm.library, {ball}).nearest(q).distance;
    if (std::isfinite(p) && std::isfinite(b) && p < 1.0) {
      EXPECT_LE(b, p + 1e-6);
    }
  }
}

TEST(ContactLibrary, SavedLibraryLoadsBackIdentically) {
  const Arm& arm = panda();
  const std::string path = temporaryPath("roundtrip.cdflib");
  arm.library->save(path);
  const ContactLibrary loaded = ContactLibrary::load(path, *arm.robot);
  EXPECT_EQ(loaded.size(), arm.library->size());
  EXPECT_TRUE(loaded.builtWith(ContactLibrary::Options::small()));
  EXPECT_FALSE(loaded.builtWith(ContactLibrary::Options::full()));
  int a = 0, b = 0;
  const float* x = arm.library->cell(6, 0.5, 0.2, &a);
  const float* y = loaded.cell(6, 0.5, 0.2, &b);
  ASSERT_EQ(a, b);
  ASSERT_GT(a, 0);
  EXPECT_EQ(std::vector<float>(x, x + a * 7), std::vector<float>(y, y + b * 7));
}

TEST(ContactLibrary, BadCachesAreRefusedWithTheReason) {
  const Arm& arm = panda();
  const std::string path = temporaryPath("bad.cdflib");
  arm.library->save(path);
  const auto expectRefusal = [&](const std::string& file, const RobotModel& robot,
                                 const std::string& reason) {
    try {
      ContactLibrary::load(file, robot);
      FAIL() << "no error for " << reason;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(reason), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(file), std::string::npos) << e.what();
    }
  };
  // Built for another robot.
  expectRefusal(path, test::twoLink(), "was built for another robot model");
  // Truncated.
  const std::string truncated = temporaryPath("truncated.cdflib");
  std::filesystem::copy_file(path, truncated, std::filesystem::copy_options::overwrite_existing);
  std::filesystem::resize_file(truncated, std::filesystem::file_size(path) / 2);
  expectRefusal(truncated, *arm.robot, "truncated");
  // A flipped byte in the data.
  const std::string corrupt = temporaryPath("corrupt.cdflib");
  std::filesystem::copy_file(path, corrupt, std::filesystem::copy_options::overwrite_existing);
  {
    std::fstream f(corrupt, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(static_cast<std::streamoff>(std::filesystem::file_size(path) - 100));
    f.put('\x7f');
  }
  expectRefusal(corrupt, *arm.robot, "checksum");
  // Not a library, and another format version.
  const std::string other = temporaryPath("other.cdflib");
  std::ofstream(other) << "not a library at all";
  expectRefusal(other, *arm.robot, "is not a contact library file");
  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  bytes[8] = static_cast<char>(ContactLibrary::kVersion + 1);
  const std::string future = temporaryPath("future.cdflib");
  std::ofstream(future, std::ios::binary) << bytes;
  expectRefusal(future, *arm.robot, "format version");
}

TEST(ContactLibrary, LoadOrBuildRebuildsAStaleCache) {
  const Arm& arm = twoLink();
  const std::string path = temporaryPath("stale.cdflib");
  panda().library->save(path);  // a cache of the wrong robot
  std::ostringstream log;
  const ContactLibrary rebuilt =
      ContactLibrary::loadOrBuild(path, *arm.robot, ContactLibrary::Options::small(), log);
  EXPECT_NE(log.str().find("was built for another robot model"), std::string::npos) << log.str();
  EXPECT_NE(log.str().find("rebuilding"), std::string::npos);
  EXPECT_EQ(rebuilt.robotHash(), arm.robot->hash());
  std::ostringstream second;
  ContactLibrary::loadOrBuild(path, *arm.robot, ContactLibrary::Options::small(), second);
  EXPECT_NE(second.str().find("loaded"), std::string::npos) << second.str();
}

TEST(ContactLibraryCdf, RejectsALibraryOfAnotherRobot) {
  EXPECT_THROW(ContactLibraryCdf(panda().robot, twoLink().library, {}), Error);
}

// The field is immutable and its callers' state is in their workspaces: a
// cold query answers the same with a fresh workspace and with one that served
// other queries and a tracked episode, and a workspace serves only its field.
TEST(ContactLibraryCdf, AWorkspaceHoldsTheCallersStateAlone) {
  const Arm& arm = panda();
  std::mt19937 rng(11);
  const std::vector<Sphere> points = pointsNearTheArm(*arm.robot, rng, 20, 0.15);
  const ContactLibraryCdf field(arm.robot, arm.library, points);
  FieldWorkspace used = field.makeWorkspace();
  FieldValue reused, tracked;
  for (int trial = 0; trial < 30; ++trial) {
    const Eigen::VectorXd q = test::randomConfiguration(*arm.robot, rng);
    field.track(q, used, tracked);
    field.nearest(q, used, reused);
    const FieldValue fresh = field.nearest(q);
    EXPECT_EQ(reused.distance, fresh.distance) << q.transpose();
    EXPECT_EQ(reused.obstacle, fresh.obstacle);
    EXPECT_EQ((reused.gradient - fresh.gradient).norm(), 0.0) << q.transpose();
  }
  const ContactLibraryCdf other(arm.robot, arm.library, points);
  EXPECT_THROW(other.nearest(Eigen::VectorXd::Zero(7), used, reused), Error);
}

// Two controllers on the same fields, stepped in turn on one thread: each
// takes the trajectory it takes alone.
TEST(ContactLibraryCdf, ControllersSharingAFieldRepeatTheirTrajectoriesInterleaved) {
  const Arm& arm = panda();
  std::vector<Sphere> bar;
  for (int k = 0; k < 12; ++k)
    bar.push_back({Eigen::Vector3d(0.45, -0.3 + 0.05 * k, 0.55), 0.0, 0});
  const auto field = std::make_shared<ContactLibraryCdf>(arm.robot, arm.library, bar);
  OneStepMppi::Parameters p;
  p.update.temperature = 0.03;
  p.cost.activationDistance = 1.0;
  Eigen::VectorXd start(7), goal(7);
  start << -0.8, 0.3, 0.0, -1.8, 0.0, 2.0, 0.78;
  goal << 0.8, 0.3, 0.0, -1.8, 0.0, 2.0, 0.78;
  const auto make = [&] {
    return OneStepMppi(field, arm.robot->lowerLimits(), arm.robot->upperLimits(), p);
  };
  const int steps = 120;
  std::vector<Eigen::VectorXd> alone;
  {
    OneStepMppi a = make();
    a.reset(start, goal, 1);
    Eigen::VectorXd q = start, next;
    for (int t = 0; t < steps; ++t, q = next) {
      a.step(q, next);
      alone.push_back(next);
    }
  }
  OneStepMppi a = make(), b = make();
  a.reset(start, goal, 1);
  b.reset(goal, start, 2);
  Eigen::VectorXd qa = start, qb = goal, next;
  for (int t = 0; t < steps; ++t) {
    a.step(qa, next);
    qa = next;
    EXPECT_EQ((qa - alone[t]).norm(), 0.0) << "step " << t;
    b.step(qb, next);
    qb = next;
  }
}

// The cells are a shortcut only: a field that visits every ball at every
// query (one cell) answers every query the same, and a controller on either
// takes the same trajectory.
TEST(ContactLibraryCdf, CellsGiveTheAnswersOfVisitingEveryBall) {
  const Arm& arm = panda();
  std::mt19937 rng(5);
  Scene scene = Scene::parse(R"({"obstacles": [
    {"id": "floor", "type": "box", "center": [0, 0, -0.02], "size": [3, 3, 0.02]},
    {"id": "board", "type": "box", "center": [0.55, 0, 0.4], "size": [0.3, 0.8, 0.02]},
    {"id": "post", "type": "cylinder", "center": [0.4, 0.4, 0.5], "radius": 0.04, "length": 1}
  ]})",
                             "inline");
  std::vector<Sphere> balls = scene.spheres(0.04, Scene::kMaxSpheres, fieldReach(*arm.robot));
  const std::vector<Sphere> near = pointsNearTheArm(*arm.robot, rng, 20, 0.15);
  balls.insert(balls.end(), near.begin(), near.end());
  ContactLibraryCdf::Options every;
  every.cellSize = std::numeric_limits<double>::infinity();
  // And a box's and a cylinder's terms, queued beside the cells.
  FieldSolid shelf, can;
  shelf.pose.translation() = Eigen::Vector3d(0.3, -0.4, 0.6);
  shelf.half = Eigen::Vector3d(0.15, 0.1, 0.01);
  can.type = FieldSolid::Type::Cylinder;
  can.pose.translation() = Eigen::Vector3d(0.5, 0.3, 0.2);
  can.half = Eigen::Vector3d(0.03, 0.03, 0.06);
  const auto cells = std::make_shared<ContactLibraryCdf>(arm.robot, arm.library, balls,
                                                         std::vector<FieldSolid>{shelf, can},
                                                         ContactLibraryCdf::Options());
  const auto plain = std::make_shared<ContactLibraryCdf>(
      arm.robot, arm.library, balls, std::vector<FieldSolid>{shelf, can}, every);
  FieldWorkspace wc = cells->makeWorkspace(), wp = plain->makeWorkspace();
  FieldValue a, b;
  std::vector<FieldValue> nearA, nearB;
  int colliding = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const Eigen::VectorXd q = test::randomConfiguration(*arm.robot, rng);
    cells->nearest(q, wc, a);
    plain->nearest(q, wp, b);
    EXPECT_EQ(a.distance, b.distance) << q.transpose();
    EXPECT_EQ(a.obstacle, b.obstacle);
    EXPECT_EQ(a.solid, b.solid);
    EXPECT_LE((a.gradient - b.gradient).norm(), 1e-12);
    EXPECT_EQ(cells->certifiedDistance(q, wc), plain->certifiedDistance(q, wp));
    double certifiedA = 0, certifiedB = 0;
    const double depth = cells->collisionDepth(q, wc, &certifiedA);
    EXPECT_EQ(depth, plain->collisionDepth(q, wp, &certifiedB));
    EXPECT_EQ(certifiedA, certifiedB);
    // Asked for no certificate, the depth prunes at touching: the same depth.
    EXPECT_EQ(cells->collisionDepth(q, wc), depth);
    EXPECT_EQ(plain->collisionDepth(q, wp), depth);
    colliding += depth < 0;
    cells->within(q, 0.2, wc, nearA);
    plain->within(q, 0.2, wp, nearB);
    ASSERT_EQ(nearA.size(), nearB.size());
    for (std::size_t k = 0; k < nearA.size(); ++k) {
      EXPECT_EQ(nearA[k].obstacle, nearB[k].obstacle);
      EXPECT_EQ(nearA[k].distance, nearB[k].distance);
    }
  }
  EXPECT_GT(colliding, 0) << "no configuration drawn collides: the depths are all 0";
  OneStepMppi::Parameters p;
  p.cost.activationDistance = 1.0;
  Eigen::VectorXd start(7), goal(7);
  start << -0.8, 0.3, 0.0, -1.8, 0.0, 2.0, 0.78;
  goal << 0.8, 0.5, 0.0, -1.6, 0.0, 2.0, 0.78;
  OneStepMppi ca(cells, arm.robot->lowerLimits(), arm.robot->upperLimits(), p);
  OneStepMppi pa(plain, arm.robot->lowerLimits(), arm.robot->upperLimits(), p);
  ca.reset(start, goal, 3);
  pa.reset(start, goal, 3);
  Eigen::VectorXd qc = start, qp = start, next;
  for (int t = 0; t < 150; ++t) {
    ca.step(qc, next);
    qc = next;
    pa.step(qp, next);
    qp = next;
    ASSERT_EQ((qc - qp).norm(), 0.0) << "step " << t;
  }
  EXPECT_GT(balls.size(), 3000u);
}

namespace {

/// A solid or a cylinder (every other draw) of random size (2 to 12 cm
/// across) and orientation around a point of the Panda's hand or link 5 at
/// a random configuration.
FieldSolid solidNearTheArm(const RobotModel& robot, std::mt19937& rng) {
  std::uniform_real_distribution<double> side(0.01, 0.06), unit(-1.0, 1.0);
  FieldSolid solid;
  solid.type = rng() % 2 ? FieldSolid::Type::Box : FieldSolid::Type::Cylinder;
  solid.pose = Eigen::Translation3d(pointNearTheArm(robot, rng, 0.1).centre) *
               Eigen::AngleAxisd(M_PI * unit(rng),
                                 Eigen::Vector3d(unit(rng), unit(rng), unit(rng)).normalized());
  solid.half = Eigen::Vector3d(side(rng), side(rng), side(rng));
  if (solid.type == FieldSolid::Type::Cylinder) solid.half.y() = solid.half.x();
  return solid;
}

/// The scene obstacle a solid stands for.
Obstacle obstacleOf(const FieldSolid& solid) {
  Obstacle o;
  o.id = "solid";
  o.pose = solid.pose;
  if (solid.type == FieldSolid::Type::Box) {
    o.type = Obstacle::Type::Box;
    o.size = 2 * solid.half;
  } else {
    o.type = Obstacle::Type::Cylinder;
    o.radius = solid.half.x();
    o.length = 2 * solid.half.z();
  }
  return o;
}

/// The least over body b's capsules of the solid's distance along the axis,
/// sampled at 4001 points and again at 2001 between the least one's two
/// neighbours (the distance is convex along the axis, so its least lies
/// there), less the radius: within some 3e-7 m above the exact value (axes
/// under 0.3 m).
double sampledClearance(const ContactSet& contacts, const FieldSolid& solid, int b,
                        const ContactSet::Workspace& ws) {
  const CapsuleBody& body = contacts.body(b);
  const KinematicChain::Frame& frame = ws.frames[body.joint];
  double best = std::numeric_limits<double>::infinity();
  for (const Capsule& c : body.capsules) {
    const auto at = [&](double t) {
      return solid.signedDistance(frame * (c.a + t * (c.b - c.a))) - c.radius;
    };
    int least = 0;
    double leastValue = at(0.0);
    for (int k = 1; k <= 4000; ++k)
      if (const double value = at(k / 4000.0); value < leastValue) least = k, leastValue = value;
    const double from = std::max(0, least - 1) / 4000.0, to = std::min(4000, least + 1) / 4000.0;
    for (int k = 0; k <= 2000; ++k)
      best = std::min(best, at(from + (to - from) * k / 2000.0));
  }
  return best;
}

}  // namespace

// A body's clearance of a solid is the capsules' least distance to it, and its
// gradient that of the clearance (central differences, where smooth).
TEST(ContactSet, ABodysClearanceOfASolidIsItsCapsulesLeastDistance) {
  const Arm& arm = panda();
  const ContactSet contacts(*arm.robot);
  ContactSet::Workspace ws;
  std::mt19937 rng(31);
  int compared = 0, smooth = 0, agreeing = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const FieldSolid solid = solidNearTheArm(*arm.robot, rng);
    const Eigen::VectorXd q = test::randomConfiguration(*arm.robot, rng);
    contacts.place(q.data(), ws);
    for (int b = 0; b < contacts.bodyCount(); ++b) {
      const double g = contacts.bodyClearance(solid, b, ws);
      const double sampled = sampledClearance(contacts, solid, b, ws);
      EXPECT_LE(g, sampled + 1e-9);
      EXPECT_GE(g, sampled - 1e-6);
      ++compared;
      if (g < 0 || g > 0.3) continue;
      ++smooth;
      double gradient[ContactSet::kMax];
      const int n = contacts.dimension(b);
      contacts.clearance(ContactSet::Condition{nullptr, b, &solid}, q.data(), ws, gradient);
      Eigen::VectorXd numeric(n);
      for (int j = 0; j < n; ++j) {
        Eigen::VectorXd ahead = q, behind = q;
        ahead[j] += 1e-6, behind[j] -= 1e-6;
        const ContactSet::Condition c{nullptr, b, &solid};
        numeric[j] =
            (contacts.clearance(c, ahead.data(), ws) - contacts.clearance(c, behind.data(), ws)) /
            2e-6;
      }
      agreeing += (numeric - Eigen::Map<Eigen::VectorXd>(gradient, n)).norm() < 1e-4;
      contacts.place(q.data(), ws);
    }
  }
  EXPECT_GT(compared, 400);
  EXPECT_GT(smooth, 30);
  EXPECT_GT(agreeing, 0.9 * smooth) << agreeing << " of " << smooth;
}

// A base without field bodies is seen by the self pairs as its mesh is (the
// Panda's, a convex hull), not as a capsule around it: nothing of it below
// the mounting plane, a base pair's clearance no more than zero wherever the
// judge finds the base in collision with that pair's links, and its
// gradient the clearance's slope. (The Panda's moving links, without their
// field bodies too, are the capsules around their meshes.)
TEST(ContactSet, ABaseWithoutFieldBodiesIsItsHullToTheSelfPairs) {
  RobotModel::LoadOptions bare;
  bare.fieldBodies = "none";
  const auto robot = std::make_shared<const RobotModel>(
      RobotModel::loadUrdf(dataPath("robots/panda/panda.urdf"), bare));
  CollisionChecker::Options options;
  options.srdfPath = dataPath("robots/panda/panda.srdf");
  const CollisionChecker judge(robot, options);
  const std::vector<std::pair<int, int>> checked = judge.selfCollisionPairs();
  const ContactSet contacts(*robot, checked);
  EXPECT_TRUE(contacts.staticCapsules().empty());
  ASSERT_EQ(contacts.staticSolids().size(), 1u);
  double lowest = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3d& v : contacts.staticSolids().front().vertices)
    lowest = std::min(lowest, v.z());
  EXPECT_GE(lowest, 0.0);
  const int base = robot->findLink("panda_link0");
  ContactSet::Workspace ws;
  std::mt19937 rng(12);
  int judgedInCollision = 0, near = 0, agreeing = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    const Eigen::VectorXd q = test::randomConfiguration(*robot, rng);
    contacts.place(q.data(), ws);
    double least = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < contacts.selfPairs().size(); ++k) {
      if (contacts.selfPairs()[k].proximal >= 0) continue;
      const double g = contacts.pairClearance(static_cast<int>(k), ws);
      least = std::min(least, g);
      if (!(g > 0.005 && g < 0.1)) continue;
      ++near;
      const ContactSet::Condition pair{nullptr, static_cast<int>(k)};
      const int n = contacts.dimension(pair);
      double gradient[ContactSet::kMax];
      contacts.clearance(pair, q.data(), ws, gradient);
      Eigen::VectorXd numeric(n);
      for (int j = 0; j < n; ++j) {
        Eigen::VectorXd ahead = q, behind = q;
        ahead[j] += 1e-6, behind[j] -= 1e-6;
        numeric[j] = (contacts.clearance(pair, ahead.data(), ws) -
                      contacts.clearance(pair, behind.data(), ws)) /
                     2e-6;
      }
      agreeing += (numeric - Eigen::Map<Eigen::VectorXd>(gradient, n)).norm() < 1e-4;
      contacts.place(q.data(), ws);
    }
    for (const auto& [a, b] : judge.collidingLinkPairs(q)) {
      if (a != base ||
          std::find(checked.begin(), checked.end(), std::make_pair(a, b)) == checked.end())
        continue;
      ++judgedInCollision;
      EXPECT_LE(least, 0.0) << "the judge has link0 on link " << b << " at " << q.transpose();
    }
  }
  std::printf("base pairs: %d judged in collision, %d near (gradient agreeing %d)\n",
              judgedInCollision, near, agreeing);
  EXPECT_GT(judgedInCollision, 20);
  EXPECT_GT(near, 100);
  EXPECT_GT(agreeing, 0.95 * near) << agreeing << " of " << near;
}

// A solid term against bare points on its surface at 1 cm: the same field, up
// to the points' spacing and the basins either search misses. Its
// gradient has unit norm and the field's slope along it is one.
TEST(ContactLibraryCdf, ASolidIsTheLimitOfPointsOnItsSurface) {
  const Arm& arm = panda();
  std::mt19937 rng(32);
  int tested = 0, close = 0, sloped = 0;
  for (int trial = 0; trial < 30; ++trial) {
    const FieldSolid solid = solidNearTheArm(*arm.robot, rng);
    std::vector<Sphere> points = Scene({obstacleOf(solid)}).spheres(0.01);
    for (Sphere& p : points)
      p.radius = 0.0;
    const ContactLibraryCdf whole(arm.robot, arm.library, {}, {solid},
                                  ContactLibraryCdf::Options());
    const ContactLibraryCdf sampled(arm.robot, arm.library, points);
    const Eigen::VectorXd q = test::randomConfiguration(*arm.robot, rng);
    const FieldValue v = whole.nearest(q);
    if (!(v.distance > 0.02 && v.distance < 1.5)) continue;
    ++tested;
    EXPECT_EQ(v.solid, 0);
    EXPECT_EQ(v.obstacle, -1);
    EXPECT_NEAR(v.gradient.norm(), 1.0, 1e-9);
    close += std::abs(v.distance - sampled.nearest(q).distance) < 0.02;
    sloped += test::slopeAlongGradientIsOne(whole, q, v);
  }
  EXPECT_GT(tested, 10);
  EXPECT_GE(close, 0.8 * tested) << close << " of " << tested;
  EXPECT_GE(sloped, 0.8 * tested) << sloped << " of " << tested;
}

// As for balls: negative exactly where a body is inside the solid, and never
// free where the exact checker, on the meshes, finds the solid.
TEST(ContactLibraryCdf, ASolidsSignIsItsBodiesAndCoversTheExactChecker) {
  const Arm& arm = panda();
  CollisionChecker::Options noSelf;
  noSelf.selfCollision = false;
  CollisionChecker checker(arm.robot, noSelf);
  const ContactSet contacts(*arm.robot);
  ContactSet::Workspace ws;
  std::mt19937 rng(33);
  Walk seen;
  for (int trial = 0; trial < 30; ++trial) {
    const Eigen::VectorXd q0 = test::randomConfiguration(*arm.robot, rng);
    const Eigen::VectorXd q1 = test::randomConfiguration(*arm.robot, rng);
    const int hand = arm.robot->findLink("panda_hand");
    FieldSolid solid;
    solid.type = trial % 2 ? FieldSolid::Type::Box : FieldSolid::Type::Cylinder;
    solid.pose = arm.robot->forwardKinematics(q1)[hand];
    solid.half = Eigen::Vector3d(0.02, trial % 2 ? 0.03 : 0.02, 0.01);
    const ContactLibraryCdf field(arm.robot, arm.library, {}, {solid},
                                  ContactLibraryCdf::Options());
    FieldWorkspace fieldWs = field.makeWorkspace();
    checker.setObstacles(Scene({obstacleOf(solid)}).collisionShapes());
    const auto insideBodies = [&](const Eigen::VectorXd& q) {
      contacts.place(q.data(), ws);
      for (int b = 0; b < contacts.bodyCount(); ++b)
        if (sampledClearance(contacts, solid, b, ws) < 0) return true;
      return false;
    };
    if (insideBodies(q0)) continue;
    walk(
        field, checker, q0, q1, 40, 1e-3, insideBodies,
        [&](int k, const Eigen::VectorXd& q, double value) {
          double certified = 0;
          const double depth = field.collisionDepth(q, fieldWs, &certified);
          if (std::abs(value) > 1e-3) {
            EXPECT_EQ(depth < 0, value < 0) << "step " << k;
          }
          if (value > 0) {
            EXPECT_LE(certified, value + 1e-9);
          }
        },
        seen);
  }
  EXPECT_GT(seen.crossings, 15);
  EXPECT_GT(seen.judged, 15);
}

// Along a controller's path (steps of 0.02 rad), the projection that starts
// from the last contact with the last projection's model of the curvature
// reaches the contact the identity's does, in fewer iterations: what makes a
// tracked field's warm searches cheap without changing its answers.
TEST(ContactSet, AWarmModelReachesTheIdentitysContactInFewerIterations) {
  const Arm& arm = panda();
  const ContactSet contacts(*arm.robot);
  ContactSet::Workspace ws;
  std::mt19937 rng(41);
  std::normal_distribution<double> normal;
  const int hand = contacts.bodyCount() - 1;
  const int n = contacts.dimension(hand);
  int compared = 0, agreeing = 0, warmIterations = 0, plainIterations = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const Sphere point = pointNearTheArm(*arm.robot, rng, 0.15);
    Eigen::VectorXd q = test::randomConfiguration(*arm.robot, rng);
    ContactSet::Projection last = contacts.project(q.head(n), q.head(n), point, hand, ws, 100);
    if (!last.converged) continue;
    Eigen::VectorXd direction(q.size());
    for (Eigen::Index j = 0; j < direction.size(); ++j)
      direction[j] = normal(rng);
    direction *= 0.02 / direction.norm();
    for (int step = 0; step < 20; ++step) {
      q = (q + direction).cwiseMax(arm.robot->lowerLimits()).cwiseMin(arm.robot->upperLimits());
      const ContactSet::Vector query = q.head(n);
      const ContactSet::Projection warm =
          contacts.project(query, last.q, ContactSet::Condition{&point, hand}, ws, 25, 1e-9,
                           ContactSet::kMaxStep, &last.model);
      const ContactSet::Projection plain = contacts.project(query, last.q, point, hand, ws, 25);
      if (!warm.converged || !plain.converged) break;
      warmIterations += warm.iterations;
      plainIterations += plain.iterations;
      last = plain;
      // At the iteration cap a projection is still sliding along the set:
      // both are upper bounds, neither the nearest contact.
      if (warm.iterations == 25 || plain.iterations == 25) continue;
      ++compared;
      agreeing += std::abs(warm.distance - plain.distance) < 1e-6;
    }
  }
  std::printf(
      "warm model: %d of %d finished projections at the identity's contact to 1e-6; "
      "iterations %d against %d\n",
      agreeing, compared, warmIterations, plainIterations);
  EXPECT_GT(compared, 300);
  EXPECT_GT(agreeing, 0.99 * compared) << agreeing << " of " << compared;
  EXPECT_LT(warmIterations, 0.7 * plainIterations) << warmIterations << " vs " << plainIterations;
}

// A workspace keeps the models of the terms projected last: a term finds its
// own in its slot until as many others as there are slots have stored theirs.
TEST(FieldWorkspace, ModelSlotsKeepTheLatestTermsModels) {
  FieldWorkspace::ModelSlots slots;
  slots.resize(2);
  const ContactSet::Matrix a = ContactSet::Matrix::Identity(3, 3), b = 2 * a, c = 3 * a;
  const int slotA = slots.store(5, -1, a), slotB = slots.store(6, -1, b);
  EXPECT_NE(slotA, slotB);
  ASSERT_NE(slots.find(5, slotA), nullptr);
  EXPECT_EQ(*slots.find(5, slotA), a);
  EXPECT_EQ(slots.find(6, slotA), nullptr);    // another term's slot
  EXPECT_EQ(slots.store(6, slotB, c), slotB);  // a term keeps its slot
  EXPECT_EQ(*slots.find(6, slotB), c);
  EXPECT_EQ(slots.store(7, -1, b), slotA);  // the oldest goes
  EXPECT_EQ(slots.find(5, slotA), nullptr);
  slots.clear();
  EXPECT_EQ(slots.find(6, slotB), nullptr);
}

namespace {

// At q: track() then trackWithin() in `ws`, as OneStepMppi::step calls them
// (into `tracked`), and within() from a fresh workspace (into `cold`).
void trackedAndCold(const ContactLibraryCdf& field, const Eigen::VectorXd& q, double radius,
                    FieldWorkspace& ws, std::vector<FieldValue>& tracked,
                    std::vector<FieldValue>& cold) {
  FieldValue nearest;
  field.track(q, ws, nearest);
  field.trackWithin(q, radius, ws, tracked);
  FieldWorkspace fresh = field.makeWorkspace();
  field.within(q, radius, fresh, cold);
}

}  // namespace

// A barrier's query along a controller's path: trackWithin, after track() at
// each state as OneStepMppi::step calls them, finds within()'s terms (a cold
// search from a fresh workspace) with their values to 1e-6, from what the
// workspace remembers.
TEST(ContactLibraryCdf, TrackWithinFindsWithinsTermsAlongAPath) {
  const Arm& arm = panda();
  std::vector<Sphere> bar;
  for (int k = 0; k < 12; ++k)
    bar.push_back({Eigen::Vector3d(0.45, -0.3 + 0.05 * k, 0.55), 0.0, 0});
  const ContactLibraryCdf field(arm.robot, arm.library, bar);
  FieldWorkspace tracked = field.makeWorkspace();
  Eigen::VectorXd q(7), goal(7);
  q << -0.8, 0.3, 0.0, -1.8, 0.0, 2.0, 0.78;
  goal << 0.8, 0.3, 0.0, -1.8, 0.0, 2.0, 0.78;
  const Eigen::VectorXd step = 0.02 * (goal - q).normalized();
  std::vector<FieldValue> remembered, cold;
  int terms = 0, matched = 0;
  for (int t = 0; t < 80; ++t, q += step) {
    trackedAndCold(field, q, 0.5, tracked, remembered, cold);
    for (const FieldValue& c : cold) {
      ++terms;
      for (const FieldValue& r : remembered)
        if (r.obstacle == c.obstacle && r.selfPair == c.selfPair &&
            std::abs(r.distance - c.distance) < 1e-6 && (r.gradient - c.gradient).norm() < 1e-4)
          ++matched;
    }
  }
  EXPECT_GT(terms, 200);
  EXPECT_GT(matched, 0.95 * terms) << matched << " of " << terms;
}

// A term's field is the least over its bodies, so a barrier that constrains
// only the nearest body lets the arm drive another into the ball where the
// two nearly tie (bench_panda scenario 2, seed 1, trial 15: link 6 and link
// 7 on one wall ball). trackWithin, the barrier's query, gives every body
// within the radius its own contact: the least of a ball's values is its
// field, each lies on its own body's contact set, and balls near two bodies
// do occur in these draws.
TEST(ContactLibraryCdf, TrackWithinGivesEveryBodyNearABallItsOwnContact) {
  const Arm& arm = panda();
  const ContactSet contacts(*arm.robot);
  std::mt19937 rng(31);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const char* const links[] = {"panda_link4", "panda_link5", "panda_link6", "panda_hand"};
  int outside = 0, onTheirSets = 0, severalBodies = 0;
  for (int trial = 0; trial < 60; ++trial) {
    // A point some 10 cm from a distal link at q: near one body or several.
    const Eigen::VectorXd q = test::randomConfiguration(*arm.robot, rng);
    const auto poses = arm.robot->forwardKinematics(q);
    const Eigen::Vector3d offset(unit(rng), unit(rng), unit(rng));
    const Sphere ball{poses[arm.robot->findLink(links[rng() % 4])] * (0.15 * offset), 0.0, 0};
    const ContactLibraryCdf field(arm.robot, arm.library, {ball});
    FieldWorkspace ws = field.makeWorkspace();
    std::vector<FieldValue> near;
    FieldValue nearest;
    field.track(q, ws, nearest);
    field.trackWithin(q, 0.5, ws, near);
    if (near.empty()) continue;
    double least = near.front().distance;
    std::set<int> seen;
    for (const FieldValue& v : near) {
      least = std::min(least, v.distance);
      EXPECT_TRUE(seen.insert(v.link).second) << "link " << v.link << " twice";
      EXPECT_LT(v.distance, 0.5);
      if (!(v.distance > 1e-6)) continue;  // inside: its depth, not a contact
      ++outside;
      // Its contact: q moved back along the gradient by the distance.
      const Eigen::VectorXd contact = q - v.distance * v.gradient;
      ContactSet::Workspace cws;
      const ContactSet::Condition own{&ball, bodyOfLink(contacts, v.link), nullptr, v.link};
      onTheirSets += std::abs(contacts.clearance(own, contact.data(), cws)) < 1e-6;
    }
    severalBodies += near.size() > 1;
    EXPECT_NEAR(least, nearest.distance, 1e-9);
  }
  std::printf("trackWithin: %d balls near several bodies; %d of %d contacts on their body's set\n",
              severalBodies, onTheirSets, outside);
  EXPECT_GT(severalBodies, 10);
  EXPECT_GT(onTheirSets, 0.95 * outside) << onTheirSets << " of " << outside;
}

// A ball between the open fingers: the hand's body touches it with either
// finger, and its field is the lesser of the two, whose gradient jumps
// where they tie. A barrier on the nearest finger alone pushes it out and
// lets the other in; trackWithin gives each finger its own contact
// (bench_panda scenario 2, seed 1, trial 11: the fingers took turns as the
// nearest at a wall's ball until one was in).
TEST(ContactLibraryCdf, TrackWithinGivesEachLinkOfABodyNearABallItsOwnContact) {
  const Arm& arm = panda();
  const RobotModel& robot = *arm.robot;
  const ContactSet contacts(robot);
  const int left = robot.findLink("panda_leftfinger"), right = robot.findLink("panda_rightfinger"),
            hand = robot.findLink("panda_hand");
  std::mt19937 rng(41);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  int cases = 0, both = 0, onTheirSets = 0, contactsSeen = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::VectorXd q = test::randomConfiguration(robot, rng);
    const auto poses = robot.forwardKinematics(q);
    // Between the pads, 3 cm out from the fingers' bases, a few millimetres off the middle.
    const Eigen::Vector3d middle = 0.5 * (poses[left].translation() + poses[right].translation());
    const Eigen::Vector3d centre =
        middle + poses[hand].linear() * Eigen::Vector3d(0.005 * unit(rng), 0.005 * unit(rng), 0.03);
    const Sphere ball{centre, 0.0, 0};
    const ContactLibraryCdf field(arm.robot, arm.library, {ball});
    FieldWorkspace ws = field.makeWorkspace();
    FieldValue nearest;
    field.track(q, ws, nearest);
    if (!(nearest.distance > 0)) continue;
    ++cases;
    std::vector<FieldValue> near;
    field.trackWithin(q, 0.5, ws, near);
    const FieldValue* byLink[2] = {nullptr, nullptr};
    for (const FieldValue& v : near) {
      if (v.link == left) byLink[0] = &v;
      if (v.link == right) byLink[1] = &v;
    }
    if (!byLink[0] || !byLink[1]) continue;
    ++both;
    // Each on its own finger's contact set, pointing its own way.
    for (const FieldValue* v : byLink) {
      ++contactsSeen;
      const Eigen::VectorXd contact = q - v->distance * v->gradient;
      ContactSet::Workspace cws;
      const ContactSet::Condition own{&ball, bodyOfLink(contacts, v->link), nullptr, v->link};
      onTheirSets += std::abs(contacts.clearance(own, contact.data(), cws)) < 1e-6;
    }
    EXPECT_LT(byLink[0]->gradient.dot(byLink[1]->gradient), 0.9);
  }
  EXPECT_GE(cases, 15);
  EXPECT_EQ(both, cases);
  EXPECT_GT(onTheirSets, 0.95 * contactsSeen) << onTheirSets << " of " << contactsSeen;
}

// The barrier's terms are never farther than within()'s (a cold search from a
// fresh workspace) on random walks of the controller's step length near
// balls: one it holds too far, it leaves out. track()'s warm-only projections
// between its full searches can stay in a basin a nearer one has overtaken;
// trackWithin took their values once (bench_panda scenario 2, seed 1, trial
// 11: the barrier let a finger into a wall), and was farther on 26 of the
// 1 075 terms of seed 11's walks. It also took track()'s full search when
// that search had stopped at the bodies whose bound passed its best value:
// one term of seed 13's walks, 0.23 rad away on such a body, was left out.
TEST(ContactLibraryCdf, TrackWithinIsNeverFartherThanWithinOnRandomWalks) {
  const Arm& arm = panda();
  const RobotModel& robot = *arm.robot;
  std::normal_distribution<double> normal;
  std::vector<FieldValue> tracked, cold;
  int terms = 0, farther = 0;
  for (const unsigned seed : {11u, 13u}) {
    std::mt19937 rng(seed);
    const std::vector<Sphere> balls = pointsNearTheArm(robot, rng, 30, 0.15);
    const ContactLibraryCdf field(arm.robot, arm.library, balls);
    for (int walk = 0; walk < 5; ++walk) {
      FieldWorkspace ws = field.makeWorkspace();
      Eigen::VectorXd q = test::randomConfiguration(robot, rng), drift(7), jitter(7);
      for (double& x : drift)
        x = normal(rng);
      drift.normalize();
      for (int t = 0; t < 100; ++t) {
        for (double& x : jitter)
          x = normal(rng);
        q += 0.03 * (drift + 0.7 * jitter.normalized()).normalized();
        q = q.cwiseMax(robot.lowerLimits()).cwiseMin(robot.upperLimits());
        trackedAndCold(field, q, 0.3, ws, tracked, cold);
        for (const FieldValue& c : cold) {
          ++terms;
          farther += std::none_of(tracked.begin(), tracked.end(), [&](const FieldValue& r) {
            return r.obstacle == c.obstacle && r.selfPair == c.selfPair &&
                   r.distance < c.distance + 1e-6;
          });
        }
      }
    }
  }
  EXPECT_GT(terms, 1000);
  EXPECT_EQ(farther, 0) << "of " << terms;
}

// trackBelow on random walks near balls, against track() from a copy of the
// same workspace at each state: below the cap, track()'s value and
// direction; at or above it, a bound between the cap and track()'s value,
// with no direction. (Not always below a cold search's value: like track(),
// it trusts remembered distances less the way moved, which may stand a
// fraction of a millimetre-radian above the field.)
TEST(ContactLibraryCdf, TrackBelowGivesTracksValueBelowTheCapAndABoundAbove) {
  const Arm& arm = panda();
  const RobotModel& robot = *arm.robot;
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::vector<Sphere> balls;
  for (int k = 0; k < 6; ++k) {  // 15 cm from the hand or link 5, drawn in sequence
    const auto poses = robot.forwardKinematics(test::randomConfiguration(robot, rng));
    const int link = robot.findLink(k % 2 ? "panda_hand" : "panda_link5");
    Eigen::Vector3d offset;
    for (double& x : offset)
      x = 0.15 * unit(rng);
    balls.push_back({poses[link] * offset, 0.0, 0});
  }
  const ContactLibraryCdf field(arm.robot, arm.library, balls);
  std::normal_distribution<double> normal;
  int below = 0, bounded = 0;
  for (int walk = 0; walk < 4; ++walk) {
    const double cap = 0.1 + 0.1 * walk;
    FieldWorkspace ws = field.makeWorkspace();
    Eigen::VectorXd q = test::randomConfiguration(robot, rng);
    for (int t = 0; t < 60; ++t) {
      stepAtRandom(robot, rng, normal, q);
      FieldWorkspace copy = ws;
      FieldValue capped, tracked;
      field.track(q, copy, tracked);
      field.trackBelow(q, cap, ws, capped);
      if (tracked.distance < cap) {
        ++below;
        ASSERT_EQ(capped.distance, tracked.distance) << "walk " << walk << ", step " << t;
        ASSERT_EQ(capped.gradient, tracked.gradient) << "walk " << walk << ", step " << t;
        continue;
      }
      ASSERT_GE(capped.distance, cap) << "walk " << walk << ", step " << t;
      ASSERT_LE(capped.distance, tracked.distance) << "walk " << walk << ", step " << t;
      if (capped.obstacle >= 0 || capped.selfPair >= 0) continue;
      ++bounded;
      ASSERT_FALSE(capped.hasDirection(7)) << "walk " << walk << ", step " << t;
    }
  }
  EXPECT_GT(below, 20);
  EXPECT_GT(bounded, 20);
}

// A projection from the query moves outwards to the contact set: told that
// no contact beyond some distance is wanted, it stops there, and what it
// returns is never nearer than what it finds in full.
TEST(ContactSet, AProjectionFromTheQueryGivesUpBeyondWhatItIsAskedFor) {
  const Arm& arm = panda();
  const ContactSet contacts(*arm.robot);
  ContactSet::Workspace ws;
  std::mt19937 rng(43);
  const int hand = contacts.bodyCount() - 1;
  const int n = contacts.dimension(hand);
  const double inf = std::numeric_limits<double>::infinity();
  int far = 0, fullIterations = 0, shortIterations = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const Sphere point = pointNearTheArm(*arm.robot, rng, 0.3);
    const ContactSet::Vector q = test::randomConfiguration(*arm.robot, rng).head(n);
    const ContactSet::Condition c{&point, hand};
    const ContactSet::Projection full = contacts.project(q, q, c, ws, 25, 1e-9);
    const ContactSet::Projection unbounded =
        contacts.project(q, q, c, ws, 25, 1e-9, ContactSet::kMaxStep, nullptr, inf);
    ASSERT_EQ(unbounded.converged, full.converged);
    ASSERT_EQ(unbounded.distance, full.distance);
    ASSERT_EQ(unbounded.iterations, full.iterations);
    if (!full.converged || full.distance < 0.2) continue;
    const ContactSet::Projection cut =
        contacts.project(q, q, c, ws, 25, 1e-9, ContactSet::kMaxStep, nullptr, full.distance / 2);
    ++far;
    fullIterations += full.iterations;
    shortIterations += cut.iterations;
    ASSERT_LE(cut.iterations, full.iterations) << "trial " << trial;
    if (cut.converged) {
      ASSERT_GE(cut.distance, full.distance) << "trial " << trial;
    }
  }
  std::printf("%d projections 0.2 rad or more: %d iterations in full, %d giving up halfway\n", far,
              fullIterations, shortIterations);
  EXPECT_GT(far, 20);
  EXPECT_LT(shortIterations, 0.6 * fullIterations);
}

// The field gives up projections from q past what a query needs
// (Options::giveUpMargin): nearest() finds the value and the term it finds
// without giving up.
TEST(ContactLibraryCdf, GivingUpFarProjectionsKeepsTheNearestValue) {
  const Arm& arm = panda();
  std::mt19937 rng(47);
  const std::vector<Sphere> balls = pointsNearTheArm(*arm.robot, rng, 40, 0.3);
  ContactLibraryCdf::Options never;
  never.giveUpMargin = std::numeric_limits<double>::infinity();
  const ContactLibraryCdf field(arm.robot, arm.library, balls);
  const ContactLibraryCdf plain(arm.robot, arm.library, balls, never);
  FieldWorkspace wf = field.makeWorkspace(), wp = plain.makeWorkspace();
  FieldValue a, b;
  for (int trial = 0; trial < 300; ++trial) {
    const Eigen::VectorXd q = test::randomConfiguration(*arm.robot, rng);
    field.nearest(q, wf, a);
    plain.nearest(q, wp, b);
    ASSERT_EQ(a.distance, b.distance) << "trial " << trial;
    ASSERT_EQ(a.obstacle, b.obstacle) << "trial " << trial;
    ASSERT_EQ(a.gradient, b.gradient) << "trial " << trial;
  }
}

// Between full searches track() answers a remembered term with the
// projection from its last contact, and that value, less the way moved,
// bounds the term: a term it keeps above the best is not projected again.
// Projecting every such term again (their memory marked as before warm
// values bounded anything) gives the same answers along random walks.
TEST(ContactLibraryCdf, AWarmValueBoundsItsTermAsProjectingItAgainWould) {
  const Arm& arm = panda();
  const RobotModel& robot = *arm.robot;
  std::mt19937 rng(53);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::normal_distribution<double> normal;
  int bounded = 0, steps = 0;
  for (int walk = 0; walk < 4; ++walk) {
    // 40 points 5 to 40 cm around links 4 to 7 where the walk starts.
    Eigen::VectorXd q = test::randomConfiguration(robot, rng);
    const auto poses = robot.forwardKinematics(q);
    std::vector<Sphere> balls;
    while (balls.size() < 40) {
      const int link = robot.findLink("panda_link" + std::to_string(4 + balls.size() % 4));
      const Eigen::Vector3d offset(unit(rng), unit(rng), unit(rng));
      if (offset.norm() > 1.0) continue;
      balls.push_back(
          {poses[link] * ((0.05 + 0.35 * offset.norm()) * offset.normalized()), 0.0, 0});
    }
    const ContactLibraryCdf field(arm.robot, arm.library, balls);
    FieldWorkspace ws = field.makeWorkspace();
    for (int t = 0; t < 60; ++t) {
      stepAtRandom(robot, rng, normal, q);
      FieldWorkspace every = ws;
      for (FieldWorkspace::Remembered& m : every.remembered) {
        if (m.valid && !m.found.complete) {  // a warm-only value
          m.valid = false;
          ++bounded;
        }
      }
      FieldValue skipping, projecting;
      field.track(q, ws, skipping);
      field.track(q, every, projecting);
      ++steps;
      ASSERT_NEAR(skipping.distance, projecting.distance, 1e-6)
          << "walk " << walk << ", step " << t;
      ASSERT_EQ(skipping.obstacle, projecting.obstacle) << "walk " << walk << ", step " << t;
    }
  }
  std::printf("%d warm-only values bounding their terms over %d steps\n", bounded, steps);
  // How many depends on the compiler: a warm projection is settled when it
  // stops short of the iteration cap, which takes a last step below 1e-10
  // rad (gcc's Release build: 211 over these 240 steps; clang's sanitized
  // RelWithDebInfo build: 65).
  EXPECT_GT(bounded, steps / 8);
}
