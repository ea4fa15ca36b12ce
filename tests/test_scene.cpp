#include <gtest/gtest.h>

#include <fstream>

#include "cdf_mppi/DataPath.h"
#include "cdf_mppi/Error.h"
#include "cdf_mppi/experiments/Scenarios.h"
#include "cdf_mppi/scene/Scene.h"

using namespace cdf_mppi;

namespace {

/// The message of the Error that parsing `text` throws, or "" if none.
std::string parseError(const std::string& text) {
  try {
    Scene::parse(text, "scene.json");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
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
