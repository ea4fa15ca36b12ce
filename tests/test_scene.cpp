#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <random>

#include "TestRobots.h"
#include "cdf_mppi/DataPath.h"
#include "cdf_mppi/Error.h"
#include "cdf_mppi/cdf/CapsuleModel.h"
#include "cdf_mppi/cdf/ContactLibrary.h"
#include "cdf_mppi/collision/CollisionChecker.h"
#include "cdf_mppi/experiments/ProblemFactory.h"
#include "cdf_mppi/experiments/ProblemFamilies.h"
#include "cdf_mppi/experiments/Scenarios.h"
#include "cdf_mppi/scene/MoveItScene.h"
#include "cdf_mppi/scene/PointCloudFile.h"
#include "cdf_mppi/scene/Scene.h"

using namespace cdf_mppi;

namespace {

/// The message of the Error that parsing `text` throws, or "(accepted)".
std::string parseError(const std::string& text) {
  return test::messageOf([&] { Scene::parse(text, "scene.json"); });
}

}  // namespace

TEST(Scene, RoundTripsEveryObstacleType) {
  const std::string text = R"({"obstacles": [
    {"id": "ball", "type": "sphere", "center": [0.5, 0, 0.3], "radius": 0.05},
    {"id": "wall", "type": "box", "center": [0, 0.6, 0.4], "size": [1, 0.02, 0.8], "rpy": [0, 0, 0.3]},
    {"id": "pole", "type": "cylinder", "center": [-0.4, 0, 0.5], "radius": 0.03, "length": 1.0},
    {"id": "scan", "type": "points", "points": [[0.1, 0.2, 0.3], [0.1, 0.2, 0.35]], "radius": 0.01}
  ]})";
  const Scene scene = Scene::parse(text, "inline");
  ASSERT_EQ(scene.obstacles().size(), 4u);
  const std::string path = testing::TempDir() + "/scene_roundtrip.json";
  scene.save(path);
  const Scene again = Scene::load(path);
  ASSERT_EQ(again.obstacles().size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    const Obstacle &a = scene.obstacles()[i], &b = again.obstacles()[i];
    EXPECT_EQ(a.id, b.id);
    EXPECT_EQ(a.type, b.type);
    EXPECT_TRUE(a.pose.isApprox(b.pose, 1e-12));
    EXPECT_DOUBLE_EQ(a.radius, b.radius);
    EXPECT_TRUE(a.size.isApprox(b.size));
    EXPECT_EQ(a.points.size(), b.points.size());
  }
  EXPECT_EQ(scene.collisionShapes().size(), 5u);  // the cloud gives one ball per point
}

TEST(Scene, SpheresCoverBoxSurfaces) {
  Obstacle box;
  box.id = "box";
  box.type = Obstacle::Type::Box;
  box.size = Eigen::Vector3d(0.2, 0.1, 0.3);
  const Scene scene({box});
  const double spacing = 0.02;
  const std::vector<Sphere> balls = scene.spheres(spacing);
  ASSERT_FALSE(balls.empty());
  // Every point of the surface lies in some ball.
  for (double x = -0.1; x <= 0.1; x += 0.013) {
    for (double z = -0.15; z <= 0.15; z += 0.011) {
      const Eigen::Vector3d p(x, 0.05, z);
      double nearest = 1e9;
      for (const Sphere& s : balls)
        nearest = std::min(nearest, (s.centre - p).norm() - s.radius);
      EXPECT_LE(nearest, 0.0) << p.transpose();
    }
  }
}

TEST(Scene, WrongFieldsAreNamed) {
  EXPECT_NE(parseError(R"({"obstacles": [{"id": "a", "type": "sphere", "centre": [0,0,0],
            "radius": 0.1}]})")
                .find("obstacles[0] ('a'): unknown field 'centre'"),
            std::string::npos);
  EXPECT_NE(parseError(R"({"obstacles": [{"id": "a", "type": "sphere", "center": [0,0,0],
            "radius": -0.3}]})")
                .find("radius -0.3 is invalid"),
            std::string::npos);
  EXPECT_NE(parseError(R"({"obstacles": [{"id": "a", "type": "sphere", "center": [0,0],
            "radius": 0.1}]})")
                .find("field 'center' must be [x, y, z]"),
            std::string::npos);
  EXPECT_NE(parseError(R"({"obstacles": [{"id": "a", "type": "cone", "center": [0,0,0]}]})")
                .find("field 'type' must be sphere, box, cylinder, points or mesh"),
            std::string::npos);
  EXPECT_NE(parseError(R"({"obstacles": [{"id": "a", "type": "sphere", "center": [0,0,0]}]})")
                .find("field 'radius' is missing"),
            std::string::npos);
  EXPECT_NE(parseError(R"({"obstacles": [{"id": "a", "type": "sphere", "center": [0,0,0],
            "radius": "big"}]})")
                .find("field 'radius' must be a number"),
            std::string::npos);
  EXPECT_NE(parseError(R"({"obstacles": [
              {"id": "a", "type": "sphere", "center": [0,0,0], "radius": 0.1},
              {"id": "a", "type": "sphere", "center": [1,0,0], "radius": 0.1}]})")
                .find("obstacle id 'a' is used twice"),
            std::string::npos);
  EXPECT_NE(parseError(R"({"obstacles": [{"id": "s", "type": "points", "points": []}]})")
                .find("point cloud has no points"),
            std::string::npos);
  EXPECT_NE(parseError(R"({"obstacle": []})").find("expected an object with an array field"),
            std::string::npos);
  EXPECT_NE(parseError(R"({"obstacles": [)").find("scene.json: not valid JSON"), std::string::npos);
  EXPECT_THROW(Scene::load("/nonexistent/scene.json"), Error);
}

TEST(Scene, EmptySceneIsAllowed) {
  const Scene scene = Scene::parse(R"({"obstacles": []})", "empty");
  EXPECT_TRUE(scene.empty());
  EXPECT_TRUE(scene.spheres().empty());
}

// The installed examples read the paper's two circles from this file.
TEST(Scene, ShippedTwoLinkSceneIsThePapers) {
  const Scene shipped = Scene::load(dataPath("robots/two_link/paper_scene.json"));
  EXPECT_EQ(shipped.toJson(), twoLinkScene().toJson());
}

namespace {

/// A PCD file of the points, x y z as floats, ascii or binary.
void writePcd(const std::string& path, const std::vector<Eigen::Vector3d>& points, bool binary) {
  std::ofstream out(path, std::ios::binary);
  out << "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\n"
      << "WIDTH " << points.size() << "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS "
      << points.size() << "\nDATA " << (binary ? "binary" : "ascii") << "\n";
  for (const Eigen::Vector3d& p : points) {
    const float v[4] = {static_cast<float>(p.x()), static_cast<float>(p.y()),
                        static_cast<float>(p.z()), 0.0f};
    if (binary)
      out.write(reinterpret_cast<const char*>(v), sizeof v);
    else
      out << v[0] << ' ' << v[1] << ' ' << v[2] << " 0\n";
  }
}

}  // namespace

// A depth camera's cloud of a table top, 50 000 points, as PCD (ascii and
// binary) and PLY, thinned by a voxel grid inside a scene file.
TEST(PointClouds, PcdAndPlyLoadAndThin) {
  const std::string dir = testing::TempDir();
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> x(0.3, 0.9), y(-0.4, 0.4);
  std::vector<Eigen::Vector3d> table;
  for (int i = 0; i < 50000; ++i)
    table.emplace_back(x(rng), y(rng), 0.2);
  writePcd(dir + "/table.pcd", table, true);
  writePcd(dir + "/table_ascii.pcd", {table.begin(), table.begin() + 100}, false);
  {
    std::ofstream ply(dir + "/few.ply");
    ply << "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
           "property float z\nelement face 0\nproperty list uchar int vertex_indices\n"
           "end_header\n0.1 0.2 0.3\nnan 0 0\n";
  }
  const auto binary = loadPointCloud(dir + "/table.pcd");
  ASSERT_EQ(binary.size(), 50000u);
  EXPECT_LT((binary[7] - table[7]).norm(), 1e-6);
  const auto ascii = loadPointCloud(dir + "/table_ascii.pcd");
  ASSERT_EQ(ascii.size(), 100u);
  EXPECT_LT((ascii[99] - table[99]).norm(), 1e-5);
  const auto ply = loadPointCloud(dir + "/few.ply");
  ASSERT_EQ(ply.size(), 1u);  // the camera's "no return" is dropped
  EXPECT_LT((ply[0] - Eigen::Vector3d(0.1, 0.2, 0.3)).norm(), 1e-6);
  // 0.6 x 0.8 m at 2 cm: 30 x 40 cubes, one point each, the mean of its own.
  std::ofstream(dir + "/cloud.json")
      << R"({"obstacles": [{"id": "cam", "type": "points", "file": "table.pcd", "voxel": 0.02}]})";
  const Scene scene = loadSceneFile(dir + "/cloud.json");
  const std::size_t kept = scene.obstacles()[0].points.size();
  EXPECT_GE(kept, 1200u);
  EXPECT_LE(kept, 31u * 41u);
  // Truncated: the header promises 50 000 points, the body holds fewer.
  std::ifstream in(dir + "/table.pcd", std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::ofstream(dir + "/cut.pcd", std::ios::binary) << bytes.substr(0, bytes.size() - 100);
  try {
    loadPointCloud(dir + "/cut.pcd");
    ADD_FAILURE() << "a truncated PCD was read";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("cut.pcd': truncated: the header promises 50000 points"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(voxelDownsample(table, 0.0), Error);
}

namespace {

/// The balls of `scene` at `spacing` that touch `reach`, filtered from all of them.
std::vector<Sphere> touchingFromAll(const Scene& scene, double spacing, const Reach& reach) {
  std::vector<Sphere> kept;
  for (const Sphere& s : scene.spheres(spacing))
    if (reach.touches(s.centre, s.radius)) kept.push_back(s);
  return kept;
}

std::vector<std::array<double, 4>> sorted(const std::vector<Sphere>& balls) {
  std::vector<std::array<double, 4>> out;
  for (const Sphere& s : balls)
    out.push_back({s.centre.x(), s.centre.y(), s.centre.z(), s.radius});
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

TEST(Scene, SpheresInAReachAreThoseOfTheWholeSurfaceThatTouchIt) {
  const Scene scene = Scene::parse(R"({"obstacles": [
    {"id": "wall", "type": "box", "center": [0.3, 0.6, 0.4], "size": [1.5, 0.05, 0.8], "rpy": [0.2, 0.1, 0.3]},
    {"id": "pole", "type": "cylinder", "center": [-0.4, 0.1, 0.5], "radius": 0.2, "length": 1.4,
     "rpy": [0.5, 0, 0]},
    {"id": "tray", "type": "mesh", "vertices": [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]],
     "triangles": [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]], "center": [0.2, -0.5, 0.1]},
    {"id": "ball", "type": "sphere", "center": [0.5, 0, 0.3], "radius": 0.05},
    {"id": "far", "type": "sphere", "center": [5, 0, 0.3], "radius": 0.05}
  ]})",
                                   "inline");
  const Reach reach{Eigen::Vector3d(0.1, 0.2, 0.3), 0.6};
  const std::vector<Sphere> clipped = scene.spheres(0.02, Scene::kMaxSpheres, reach);
  const std::vector<Sphere> expected = touchingFromAll(scene, 0.02, reach);
  ASSERT_GT(expected.size(), 1000u);
  EXPECT_LT(expected.size(), scene.spheres(0.02).size());
  EXPECT_EQ(sorted(clipped), sorted(expected));
}

TEST(Scene, AFloorOfAnySizeCostsTheFieldTheDiscItsRobotReaches) {
  const Reach reach = fieldReach(test::panda());
  std::vector<std::size_t> counts;
  for (double side : {1.0, 4.0, 100.0, 1e5}) {
    Obstacle floor;
    floor.id = "floor";
    floor.type = Obstacle::Type::Box;
    floor.size = Eigen::Vector3d(side, side, 0.02);
    floor.pose.translation() = Eigen::Vector3d(0, 0, -0.011);
    const Scene scene({floor});
    const std::vector<Sphere> balls = scene.spheres(0.02, Scene::kMaxSpheres, reach);
    for (const Sphere& s : balls)
      ASSERT_TRUE(reach.touches(s.centre, s.radius));
    counts.push_back(balls.size());
  }
  // Two faces' discs of radius R + 2 cm at 2 cm, at most: the bound Scene.h states.
  const double bound = 2 * std::pow(2 * (reach.radius + 0.02) / 0.02 + 2, 2);
  EXPECT_LT(counts[0], counts[1]);  // the 1 m floor lies inside the reach
  EXPECT_EQ(counts[1], counts[2]);  // beyond the reach, size changes nothing
  EXPECT_EQ(counts[2], counts[3]);
  EXPECT_LT(static_cast<double>(counts[3]), bound);
}

TEST(Scene, TheFieldReachHoldsEveryFieldBodyInEveryConfiguration) {
  const RobotModel robot = test::panda();
  const Reach reach = fieldReach(robot);
  std::mt19937 rng(7);
  double furthest = 0.0;
  for (int trial = 0; trial < 2000; ++trial) {
    const std::vector<Eigen::Isometry3d> poses =
        robot.forwardKinematics(test::randomConfiguration(robot, rng));
    for (std::size_t link = 0; link < robot.links().size(); ++link) {
      if (robot.lastMovingJoint(static_cast<int>(link)) < 0) continue;
      for (const Capsule& c : linkCapsules(robot, static_cast<int>(link)))
        for (const Eigen::Vector3d& end : {c.a, c.b}) {
          const double d = (poses[link] * end - reach.centre).norm() + c.radius;
          ASSERT_LE(d, reach.radius + 1e-9) << robot.links()[link].name;
          furthest = std::max(furthest, d);
        }
    }
  }
  // Not a vacuous bound: sampled configurations come within 15 % of it.
  EXPECT_GT(furthest, 0.85 * reach.radius) << "reach " << reach.radius << " m";
}

// A user's depth camera: a tabletop problem of the generator seen as a cloud
// of 50 000 points on its surfaces, written as binary PCD, thinned to 1 cm
// by the scene file, planned through and checked against that cloud.
TEST(PointClouds, ATabletopCloudLoadsThinsAndPlans) {
  CollisionChecker::Options checkerOptions;
  checkerOptions.srdfPath = dataPath("robots/panda/panda.srdf");
  const auto robot = std::make_shared<const RobotModel>(test::panda());
  CollisionChecker judge(robot, checkerOptions);
  const std::unique_ptr<CollisionChecker> bodies = fieldBodiesChecker(judge);
  const FamilyProblem made = tableProblem(judge, *bodies, 1, 0);
  std::vector<Eigen::Vector3d> surface;
  for (const Sphere& s : made.trial.scene.spheres(0.004))
    surface.push_back(s.centre);
  ASSERT_GE(surface.size(), 50000u);
  std::mt19937 rng(3);
  std::shuffle(surface.begin(), surface.end(), rng);
  surface.resize(50000);
  const std::string dir = testing::TempDir();
  writePcd(dir + "/tabletop.pcd", surface, true);
  std::ofstream(dir + "/tabletop_cloud.json")
      << R"({"obstacles": [{"id": "camera", "type": "points", "file": "tabletop.pcd", "voxel": 0.01}]})";
  planning::ProblemOptions options;
  options.library = std::make_shared<const ContactLibrary>(
      ContactLibrary::build(*robot, ContactLibrary::Options::small()));
  const planning::Problem problem = planning::sceneProblem(
      dataPath("robots/panda/panda.urdf"), checkerOptions.srdfPath, dir + "/tabletop_cloud.json",
      made.trial.start, made.trial.goal, options);
  const std::size_t kept = problem.scene.obstacles().at(0).points.size();
  EXPECT_LT(kept, 50000u / 2);
  EXPECT_GT(kept, 2000u);
  problem.setup->setPlanner(planning::makePlanner("RRTConnect", problem));
  ASSERT_TRUE(problem.setup->solve(30.0)) << "no path through the cloud";
  ASSERT_TRUE(problem.setup->haveExactSolutionPath());
  // Free as densely as the planner checks motions (the problem's 0.01 rad);
  // bare points are thinner than that, so the judge's 0.001 rad is not
  // promised (README: point clouds).
  EXPECT_TRUE(planning::judgedFree(problem.setup->getSolutionPath(), *problem.makeChecker(),
                                   problem.checkResolution));
}

namespace {

/// A solid's distance as the distance to its nearest point (the point
/// clamped into it) outside and to its nearest face inside.
double clampedDistance(const FieldSolid& solid, const Eigen::Vector3d& local) {
  if (solid.type == FieldSolid::Type::Box) {
    const Eigen::AlignedBox3d box(-solid.half, solid.half);
    return box.contains(local) ? -(solid.half - local.cwiseAbs()).minCoeff()
                               : box.exteriorDistance(local);
  }
  const double radial = local.head<2>().norm(), r = solid.half.x(), h = solid.half.z();
  if (radial <= r && std::abs(local.z()) <= h)
    return -std::min(r - radial, h - std::abs(local.z()));
  Eigen::Vector3d nearest = local;
  if (radial > r) nearest.head<2>() *= r / radial;
  nearest.z() = std::clamp(local.z(), -h, h);
  return (local - nearest).norm();
}

}  // namespace

// A box's and a cylinder's distance against the distance to the clamped
// point, and the normal against central differences.
TEST(FieldSolid, SignedDistanceIsExactAndItsNormalIsItsGradient) {
  for (const FieldSolid::Type type : {FieldSolid::Type::Box, FieldSolid::Type::Cylinder}) {
    FieldSolid solid;
    solid.type = type;
    solid.pose = Eigen::Translation3d(0.3, -0.1, 0.2) *
                 Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized());
    solid.half = type == FieldSolid::Type::Box ? Eigen::Vector3d(0.2, 0.05, 0.1)
                                               : Eigen::Vector3d(0.08, 0.08, 0.15);
    std::mt19937 rng(9);
    std::uniform_real_distribution<double> unit(-0.25, 0.25);
    int inside = 0, smooth = 0;
    for (int k = 0; k < 2000; ++k) {
      const Eigen::Vector3d p = solid.pose * Eigen::Vector3d(unit(rng), unit(rng), unit(rng));
      const Eigen::Vector3d l = solid.pose.inverse() * p;
      const double expected = clampedDistance(solid, l);
      Eigen::Vector3d normal;
      const double d = solid.signedDistance(p, &normal);
      EXPECT_NEAR(d, expected, 1e-12) << l.transpose();
      EXPECT_NEAR(solid.localSignedDistance(l), expected, 1e-12);
      EXPECT_NEAR(normal.norm(), 1.0, 1e-12);
      inside += d < 0;
      // The gradient jumps where two faces are equally near inside, and on
      // a cylinder's axis: skip there.
      const double h = 1e-7;
      bool kink = l.head<2>().norm() < 1e-3;
      for (int i = 0; i < 3; ++i) {
        const Eigen::Vector3d e = h * 1e3 * Eigen::Vector3d::Unit(i);
        kink = kink ||
               std::abs(solid.signedDistance(p + e) + solid.signedDistance(p - e) - 2 * d) > 1e-6;
      }
      if (kink) continue;
      ++smooth;
      Eigen::Vector3d numeric;
      for (int i = 0; i < 3; ++i)
        numeric[i] = (solid.signedDistance(p + h * Eigen::Vector3d::Unit(i)) -
                      solid.signedDistance(p - h * Eigen::Vector3d::Unit(i))) /
                     (2 * h);
      EXPECT_LE((numeric - normal).norm(), 1e-5) << l.transpose();
    }
    EXPECT_GT(inside, 50);
    EXPECT_GT(smooth, 1500);
  }
}

// A box or cylinder within the reach is given whole, any other obstacle as
// balls; a floor of any size is one box.
TEST(Scene, FieldObstaclesGiveSolidsWhole) {
  Scene scene = Scene::parse(R"({"obstacles": [
    {"id": "floor", "type": "box", "center": [0, 0, -0.02], "size": [100, 100, 0.02]},
    {"id": "far", "type": "box", "center": [40, 0, 0], "size": [0.1, 0.1, 0.1]},
    {"id": "can", "type": "cylinder", "center": [0.5, 0, 0.1], "radius": 0.03, "length": 0.12},
    {"id": "ball", "type": "sphere", "center": [0.4, 0.2, 0.1], "radius": 0.05}
  ]})",
                             "inline");
  const Reach reach{Eigen::Vector3d::Zero(), 1.5};
  const FieldObstacles field = scene.fieldObstacles(0.02, Scene::kMaxSpheres, reach);
  ASSERT_EQ(field.solids.size(), 2u);
  EXPECT_EQ(field.solids[0].obstacle, 0);
  EXPECT_EQ(field.solids[0].type, FieldSolid::Type::Box);
  EXPECT_EQ(field.solids[0].half, Eigen::Vector3d(50, 50, 0.01));
  EXPECT_EQ(field.solids[1].obstacle, 2);
  EXPECT_EQ(field.solids[1].type, FieldSolid::Type::Cylinder);
  EXPECT_EQ(field.solids[1].half, Eigen::Vector3d(0.03, 0.03, 0.06));
  ASSERT_EQ(field.balls.size(), 1u);
  EXPECT_EQ(field.balls[0].obstacle, 3);
  EXPECT_EQ(field.balls[0].radius, 0.05);
}
