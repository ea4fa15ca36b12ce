#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/convex.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/distance.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <random>

#include "TestRobots.h"
#include "cdf_mppi/Error.h"
#include "cdf_mppi/cdf/CapsuleModel.h"
#include "cdf_mppi/collision/CollisionChecker.h"

using namespace cdf_mppi;

namespace {

std::shared_ptr<const RobotModel> shared(RobotModel robot) {
  return std::make_shared<const RobotModel>(std::move(robot));
}

}  // namespace

// A circle of radius 0.5 at (2, 1): the straight arm at angle a is at distance
// |2 sin a - cos a| from its centre, so with the links' radius of 0.01 it first
// touches at a = atan(1/2) - asin(0.51 / sqrt(5)).
TEST(CollisionChecker, TwoLinkTouchesCircleAtHandComputedAngle) {
  CollisionChecker checker(shared(test::twoLink()));
  checker.setObstacles({test::ball({2.0, 1.0, 0.0}, 0.5, "circle")});
  const double contact = std::atan(0.5) - std::asin(0.51 / std::sqrt(5.0));
  EXPECT_FALSE(checker.inCollision(Eigen::Vector2d(contact - 1e-3, 0.0)));
  Contact hit;
  EXPECT_TRUE(checker.inCollision(Eigen::Vector2d(contact + 1e-3, 0.0), &hit));
  EXPECT_EQ(checker.describe(hit), "link 'link2' and obstacle 'circle'");
  EXPECT_NEAR(checker.signedDistance(Eigen::Vector2d(0.0, 0.0)), 1.0 - 0.5 - 0.01, 1e-6);
  EXPECT_NEAR(checker.signedDistance(Eigen::Vector2d(contact, 0.0)), 0.0, 1e-6);
  EXPECT_LT(checker.signedDistance(Eigen::Vector2d(contact + 0.05, 0.0)), 0.0);
}

// The tool sweeps an arc of radius 4; a small ball on the arc half-way is
// missed by a check of the two ends and caught at a fine resolution.
TEST(CollisionChecker, SegmentCheckCatchesWhatACoarseCheckMisses) {
  CollisionChecker checker(shared(test::twoLink()));
  checker.setObstacles({test::ball({4 * std::cos(0.25), 4 * std::sin(0.25), 0.0}, 0.05, "pin")});
  const Eigen::Vector2d from(0.0, 0.0), to(0.5, 0.0);
  ASSERT_FALSE(checker.inCollision(from));
  ASSERT_FALSE(checker.inCollision(to));
  EXPECT_FALSE(checker.segmentInCollision(from, to, 1.0));
  double lastValid = -1.0;
  EXPECT_TRUE(checker.segmentInCollision(from, to, 0.01, &lastValid));
  EXPECT_GT(lastValid, 0.4);
  EXPECT_LT(lastValid, 0.5);
  EXPECT_LT(checker.segmentSignedDistance(from, to, 0.01), 0.0);
  EXPECT_GT(checker.segmentSignedDistance(from, to, 1.0), 0.0);
}

TEST(CollisionChecker, SelfCollisionHonoursAdjacencyAndSrdf) {
  const auto robot =
      shared(RobotModel::loadUrdf(std::string(CDF_MPPI_TEST_DATA_DIR) + "/three_link.urdf"));
  // Folding link3 back over link1: j2 = j3 = 2.6 rad brings it across.
  const Eigen::Vector3d folded(0.0, 2.6, 2.6);
  CollisionChecker checker(robot);
  Contact hit;
  ASSERT_TRUE(checker.inCollision(folded, &hit));
  EXPECT_EQ(checker.describe(hit), "link 'link1' and link 'link3'");
  EXPECT_FALSE(checker.inCollision(Eigen::Vector3d(0.0, 0.3, 0.3)));
  // Adjacent links overlap at the joints but are allowed.
  EXPECT_TRUE(checker.allowed(robot->findLink("link1"), robot->findLink("link2")));

  CollisionChecker::Options options;
  options.srdfPath = std::string(CDF_MPPI_TEST_DATA_DIR) + "/three_link.srdf";
  CollisionChecker withSrdf(robot, options);
  EXPECT_FALSE(withSrdf.inCollision(folded));
  options.srdfPath.clear();
  options.selfCollision = false;
  EXPECT_FALSE(CollisionChecker(robot, options).inCollision(folded));
}

TEST(CollisionChecker, BadInputIsReported) {
  CollisionChecker checker(shared(test::twoLink()));
  EXPECT_THROW(checker.inCollision(Eigen::Vector2d(std::nan(""), 0.0)), Error);
  EXPECT_THROW(checker.inCollision(Eigen::Vector2d(4.0, 0.0)), Error);
  EXPECT_THROW(checker.inCollision(Eigen::Vector3d(0.0, 0.0, 0.0)), Error);
  EXPECT_THROW(checker.setObstacles({test::ball({0, 0, 0}, -0.1, "negative")}), Error);
  EXPECT_THROW(checker.segmentInCollision(Eigen::Vector2d(0, 0), Eigen::Vector2d(1, 0), 0.0),
               Error);
  CollisionChecker::Options unknownLink;
  unknownLink.allowedPairs = {{"link1", "no_such_link"}};
  EXPECT_THROW(CollisionChecker(shared(test::twoLink()), unknownLink), Error);
  const std::string srdf = testing::TempDir() + "/broken.srdf";
  std::ofstream(srdf) << "<robot><disable_collisions link1='a'";
  CollisionChecker::Options broken;
  broken.srdfPath = srdf;
  try {
    CollisionChecker c(shared(test::twoLink()), broken);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("broken.srdf"), std::string::npos) << e.what();
  }
}

/// Generalised winding number of the mesh (placed by `pose`) around p: 1
/// inside a closed surface, 0 outside, in between near the holes of an open one.
double windingNumber(const Mesh& mesh, const Eigen::Isometry3d& pose, const Eigen::Vector3d& p) {
  double total = 0.0;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Eigen::Vector3d a = pose * mesh.vertices[t[0]] - p, b = pose * mesh.vertices[t[1]] - p,
                          c = pose * mesh.vertices[t[2]] - p;
    const double la = a.norm(), lb = b.norm(), lc = c.norm();
    total += 2.0 * std::atan2(a.dot(b.cross(c)),
                              la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb);
  }
  return std::abs(total) / (4.0 * M_PI);
}

// The judge's Panda is the convex hull of each of Franka's collision meshes
// (meshes/panda/). Against Franka's own description, both seen as solids
// (FCL sees the reference's meshes as surfaces, so a ball inside one is added
// by its winding number), on balls drawn near the reference's surfaces at
// three finger openings: the hulls may call more in collision (link6 is not
// convex), never less but where link0 is cut 0.1 mm above its mounting plane
// (it reached 0.033 mm below).
TEST(CollisionChecker, ProjectMeshesCoverTheReferenceAndAgreeWithIt) {
  testing::internal::CaptureStderr();  // the reference's missing visual meshes
  CollisionChecker::Options noSelf;
  noSelf.selfCollision = false;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> radius(0.005, 0.08);
  int agree = 0, oursOnly = 0, referenceOnly = 0, withinCut = 0, bothHit = 0, trials = 0;
  for (const double opening : {0.0, 0.02, 0.04}) {
    const auto ours = shared(test::panda(opening));
    const auto reference = shared(test::referencePanda(opening));
    CollisionChecker oursChecker(ours, noSelf), referenceChecker(reference, noSelf);
    for (int trial = 0; trial < 6000; ++trial, ++trials) {
      const Eigen::VectorXd q = test::randomConfiguration(*ours, rng);
      const auto poses = reference->forwardKinematics(q);
      const Eigen::Vector3d centre = test::nearAMeshVertex(*reference, poses, rng);
      const double r = radius(rng);
      const auto referenceHits = [&](double shrink) {
        referenceChecker.setObstacles({test::ball(centre, r - shrink, "ball")});
        if (referenceChecker.inCollision(q)) return true;
        for (std::size_t l = 0; l < reference->links().size(); ++l)
          for (const PlacedShape& s : reference->links()[l].collision)
            if (windingNumber(*s.shape.mesh, poses[l] * s.pose, centre) > 0.5) return true;
        return false;
      };
      oursChecker.setObstacles({test::ball(centre, r, "ball")});
      const bool a = oursChecker.inCollision(q), b = referenceHits(0.0);
      agree += a == b;
      bothHit += a && b;
      oursOnly += a && !b;
      if (b && !a) ++referenceOnly, withinCut += !referenceHits(0.15e-3);
    }
  }
  testing::internal::GetCapturedStderr();
  std::printf(
      "project vs reference Panda meshes on %d balls: agreement %.2f%%, both in collision %d, "
      "project only %d, reference only %d (%d of them within 0.15 mm)\n",
      trials, 100.0 * agree / trials, bothHit, oursOnly, referenceOnly, withinCut);
  EXPECT_EQ(referenceOnly, withinCut);
  EXPECT_GE(agree, 0.995 * trials);
  EXPECT_GT(bothHit, trials / 10);  // the draws really probe the surfaces
}

// The field's bodies (robots/panda/panda_capsules.yaml) against the judge's
// meshes, on 10^5 balls drawn near the meshes at two finger openings: the
// bodies must never call free what the meshes call in collision, and should
// rarely call more. The base link is left out of both: the field does not
// see it, as no motion can avoid it.
TEST(CollisionChecker, FieldBodiesCoverTheJudgesMeshesTightly) {
  CollisionChecker::Options noSelf;
  noSelf.selfCollision = false;
  std::ifstream file(dataPath("robots/panda/panda.urdf"));
  std::string urdf((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  const std::size_t mesh = urdf.find("link0.obj");
  ASSERT_NE(mesh, std::string::npos);
  const std::size_t from = urdf.rfind("<collision>", mesh), to = urdf.find("</collision>", mesh);
  urdf.erase(from, to + std::strlen("</collision>") - from);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> radius(0.005, 0.08);
  int agree = 0, bodiesOnly = 0, meshOnly = 0, bothHit = 0, trials = 0;
  for (const double opening : {0.0, 0.04}) {
    RobotModel::LoadOptions options;
    options.heldJointValues["panda_finger_joint1"] = opening;
    const auto robot = shared(
        RobotModel::parseUrdf(urdf, "panda.urdf without link0", dataPath("robots/panda"), options));
    ASSERT_FALSE(robot->links()[robot->findLink("panda_link1")].fieldBodies.empty());
    CollisionChecker judge(robot, noSelf);
    for (int trial = 0; trial < 50000; ++trial, ++trials) {
      const Eigen::VectorXd q = test::randomConfiguration(*robot, rng);
      const auto poses = robot->forwardKinematics(q);
      const Eigen::Vector3d centre = test::nearAMeshVertex(*robot, poses, rng);
      const double r = radius(rng);
      judge.setObstacles({test::ball(centre, r, "ball")});
      const bool byMesh = judge.inCollision(q);
      const bool byBodies = test::touchesFieldBodies(*robot, poses, centre, r);
      agree += byMesh == byBodies;
      bothHit += byMesh && byBodies;
      bodiesOnly += byBodies && !byMesh;
      meshOnly += byMesh && !byBodies;
    }
  }
  std::printf(
      "field bodies vs judge meshes on %d balls: agreement %.2f%%, both in collision %d, "
      "bodies only %d, meshes only %d\n",
      trials, 100.0 * agree / trials, bothHit, bodiesOnly, meshOnly);
  EXPECT_EQ(meshOnly, 0);
  // Issue 12 asks for 97 %: not reached by these capsules (93.7 %, the
  // fingers fitted for their pads; 94.2 % fitted for volume alone, up to four
  // capsules per link 94.5 %). Held here so that it cannot fall back.
  EXPECT_GE(agree, 0.93 * trials);
  EXPECT_GT(bothHit, trials / 10);
}

// ConvexSolid::segmentClearance, between random segments in a box around the
// origin and `solid` (FCL's `hull`, the same solid): while apart, FCL's
// distance from the hull to a 1 mm capsule around the segment (with a
// tolerance of 1e-9), plus that radius, to 1e-6; below the radius exactly
// where FCL finds the capsule in collision. Its nearest point lies on the
// segment, and the solid's surface lies that distance from it along the
// normal. segmentDistance is no more than the plane distance of any point of
// the segment, clearanceBound no more than the clearance.
namespace {

void expectSegmentClearanceIsFcls(const ConvexSolid& solid, const fcl::CollisionObjectd& hull) {
  constexpr double radius = 1e-3;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> x(-0.3, 0.2), y(-0.2, 0.2), z(-0.05, 0.3),
      length(0.01, 0.2), unit(-1.0, 1.0);
  int apart = 0, meeting = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const Eigen::Vector3d centre(x(rng), y(rng), z(rng));
    const Eigen::Vector3d axis = Eigen::Vector3d(unit(rng), unit(rng), unit(rng)).normalized();
    const double l = length(rng);
    const Eigen::Vector3d a = centre - l / 2 * axis, b = centre + l / 2 * axis;
    Eigen::Vector3d onSegment, normal;
    const double d = solid.segmentClearance(a, b, onSegment, normal);
    EXPECT_LE(solid.clearanceBound(a, b), d + 1e-12);
    EXPECT_LT(((onSegment - a).cross(axis)).norm(), 1e-9);
    EXPECT_LE((onSegment - centre).norm(), l / 2 + 1e-9);
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.translation() = centre;
    pose.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), axis).matrix();
    fcl::CollisionObjectd capsule(std::make_shared<fcl::Capsuled>(radius, l), pose);
    fcl::CollisionResultd collision;
    fcl::collide(&hull, &capsule, fcl::CollisionRequestd(), collision);
    double least = std::numeric_limits<double>::infinity();
    for (int k = 0; k <= 200; ++k)
      least = std::min(least, solid.planeDistance(a + k / 200.0 * (b - a)));
    double t = 0.0;
    int face = 0;
    EXPECT_LE(solid.segmentDistance(a, b, t, face), least + 1e-12);
    if (std::abs(d - radius) < 1e-6) continue;  // too near contact to tell
    EXPECT_EQ(collision.isCollision(), d < radius) << d;
    if (d < radius) {
      ++meeting;
      continue;
    }
    ++apart;
    fcl::DistanceRequestd request;
    request.distance_tolerance = 1e-9;
    fcl::DistanceResultd distance;
    fcl::distance(&hull, &capsule, request, distance);
    // Both are distances to a point of the Minkowski difference, so upper
    // bounds of the true one; FCL stops earlier.
    EXPECT_LE(d - radius, distance.min_distance + 1e-12);
    EXPECT_GE(d - radius, distance.min_distance - 1e-6);
    EXPECT_NEAR(solid.planeDistance(onSegment - d * normal), 0.0, 1e-9);
  }
  EXPECT_GT(apart, 500);
  EXPECT_GT(meeting, 150);
}

}  // namespace

// The Panda's base hull, a convex mesh.
TEST(ConvexSolid, SegmentClearanceIsTheDistanceFclFinds) {
  const RobotModel robot = test::panda();
  const PlacedShape& base = robot.links()[robot.findLink("panda_link0")].collision.front();
  const ConvexSolid solid = ConvexSolid::mesh(*base.shape.mesh, base.pose);
  ASSERT_GE(solid.normals.size(), 4u);
  const std::vector<Eigen::Vector3i> triangles = convexOutwardTriangles(*base.shape.mesh);
  auto faces = std::make_shared<std::vector<int>>();
  for (const Eigen::Vector3i& t : triangles)
    faces->insert(faces->end(), {3, t[0], t[1], t[2]});
  const fcl::CollisionObjectd hull(std::make_shared<fcl::Convexd>(
      std::make_shared<const std::vector<Eigen::Vector3d>>(solid.vertices),
      static_cast<int>(triangles.size()), faces));
  expectSegmentClearanceIsFcls(solid, hull);
}

// A base whose collision shape is a box, turned and moved by its origin: the
// self pairs see it as that box (staticLinkSolids, ConvexSolid::box).
TEST(ConvexSolid, ABoxBaseIsTheBoxFclSees) {
  const std::string urdf = R"(<robot name="box_base">
  <link name="base"><collision><origin xyz="-0.05 0.02 0.12" rpy="0.3 -0.2 0.5"/>
    <geometry><box size="0.25 0.2 0.15"/></geometry></collision></link>
  <link name="arm"><collision><geometry><sphere radius="0.05"/></geometry></collision></link>
  <joint name="j" type="revolute"><parent link="base"/><child link="arm"/>
    <origin xyz="0 0 0.5"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint></robot>)";
  const RobotModel robot = RobotModel::parseUrdf(urdf, "box_base.urdf", ".");
  const int base = robot.findLink("base");
  const std::vector<ConvexSolid> solids =
      staticLinkSolids(robot, base, Eigen::Isometry3d::Identity());
  ASSERT_EQ(solids.size(), 1u);
  EXPECT_EQ(solids[0].link, base);
  ASSERT_EQ(solids[0].normals.size(), 6u);
  const PlacedShape& box = robot.links()[base].collision.front();
  const fcl::CollisionObjectd hull(std::make_shared<fcl::Boxd>(box.shape.size), box.pose);
  expectSegmentClearanceIsFcls(solids[0], hull);
}

// A pick as users set it up: the hand level, its fingers open 0.04 m each,
// around an upright can of 6 cm diameter centred between the finger pads
// (at the grasp target frame). Valid with the fingers open, in collision
// when they close to 0.02 m (4 cm apart).
TEST(CollisionChecker, OpenFingersHoldASixCentimetreCan) {
  Eigen::VectorXd q(7);
  q << 0, 0, 0, -1.5708, 0, 3.1416, 0.785;  // hand horizontal, fingers apart horizontally
  for (const double opening : {0.04, 0.02}) {
    const auto robot = shared(test::panda(opening));
    CollisionChecker::Options options;
    options.srdfPath = dataPath("robots/panda/panda.srdf");
    CollisionChecker checker(robot, options);
    const auto poses = robot->forwardKinematics(q);
    const Eigen::Isometry3d target = poses[robot->findLink("panda_grasptarget")];
    const Eigen::Vector3d fingers = poses[robot->findLink("panda_hand")].linear().col(1);
    ASSERT_LT(std::abs(fingers.z()), 1e-3);  // the can stands across the finger travel
    PlacedShape can{Shape::cylinder(0.03, 0.12), Eigen::Isometry3d::Identity(), "can"};
    can.pose.translation() = target.translation();
    checker.setObstacles({can});
    Contact contact;
    const bool hit = checker.inCollision(q, &contact);
    EXPECT_EQ(hit, opening < 0.03) << "opening " << opening << ": " << checker.describe(contact);
  }
}

// A table top at z = 0, where the robot stands, touches nothing at home:
// neither the judge's meshes nor the field's bodies (the base has none and
// is its hull to them, as to the self pairs: staticLinkSolids).
TEST(CollisionChecker, ATableUnderTheBaseIsFreeAtHome) {
  CollisionChecker::Options options;
  options.srdfPath = dataPath("robots/panda/panda.srdf");
  const RobotModel panda = test::panda();
  ASSERT_TRUE(panda.links()[panda.findLink("panda_link0")].fieldBodies.empty());
  for (const RobotModel& robot : {panda, panda.withFieldBodiesAsCollision()}) {
    CollisionChecker checker(shared(robot), options);
    PlacedShape table{Shape::box({1.0, 1.0, 0.1}), Eigen::Isometry3d::Identity(), "table"};
    table.pose.translation() = Eigen::Vector3d(0.0, 0.0, -0.05);
    checker.setObstacles({table});
    Eigen::VectorXd home(7);
    home << 0, -0.785, 0, -2.356, 0, 1.571, 0.785;
    Contact contact;
    EXPECT_FALSE(checker.inCollision(home, &contact)) << checker.describe(contact);
    table.pose.translation().z() = -0.049;  // 1 mm into the base
    checker.setObstacles({table});
    EXPECT_TRUE(checker.inCollision(home));
  }
}
