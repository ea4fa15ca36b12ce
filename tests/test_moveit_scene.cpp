// MoveIt PlanningScene YAML in: primitives and poses as MoveIt writes them,
// and every malformed input refused with a message naming the object.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iterator>
#include <random>
#include <string>

#include "TestRobots.h"
#include "cdf_mppi/DataPath.h"
#include "cdf_mppi/Error.h"
#include "cdf_mppi/experiments/ProblemFactory.h"
#include "cdf_mppi/experiments/Scenarios.h"
#include "cdf_mppi/robot/MeshLoader.h"
#include "cdf_mppi/scene/MoveItScene.h"

using namespace cdf_mppi;

namespace {

/// A scene of one collision object with one primitive.
std::string oneObject(const std::string& primitive,
                      const std::string& orientation = "x: 0.0, y: 0.0, z: 0.0, w: 1.0") {
  return "world:\n  collision_objects:\n    - id: thing\n      pose:\n        position: {x: 1.0, "
         "y: 0.0, z: 0.0}\n        orientation: {" +
         orientation + "}\n      primitives:\n        - " + primitive +
         "\n      primitive_poses:\n        - position: {x: 0.0, y: 0.5, z: 0.0}\n";
}

/// The message parseMoveItScene refuses `yaml` with.
std::string refusal(const std::string& yaml) {
  return test::messageOf([&] { parseMoveItScene(yaml, "scene.yaml"); });
}

}  // namespace

TEST(MoveItScene, ReadsBoxesSpheresAndCylindersWithTheirPoses) {
  // A table (object pose rotated 90 degrees about z) with a box top and a
  // cylinder leg placed relative to it, and a can.
  const std::string yaml = R"(
world:
  collision_objects:
    - header: {frame_id: panda_link0}
      id: table
      pose:
        position: {x: 0.5, y: 0.0, z: 0.0}
        orientation: {x: 0.0, y: 0.0, z: 0.7071068, w: 0.7071068}
      primitives:
        - type: 1
          dimensions: [0.8, 0.4, 0.02]
        - type: 3
          dimensions: [0.4, 0.02]
      primitive_poses:
        - position: {x: 0.0, y: 0.0, z: 0.4}
          orientation: {x: 0.0, y: 0.0, z: 0.0, w: 1.0}
        - position: {x: 0.3, y: 0.0, z: 0.2}
          orientation: {x: 0.0, y: 0.0, z: 0.0, w: 1.0}
      operation: 0
    - id: can
      primitives: [{type: 2, dimensions: [0.03]}]
      primitive_poses: [{position: {x: 0.4, y: 0.1, z: 0.45}}]
    - id: gone
      operation: 1
)";
  const Scene scene = parseMoveItScene(yaml, "table.yaml");
  ASSERT_EQ(scene.obstacles().size(), 3u);
  const Obstacle& top = scene.obstacles()[0];
  EXPECT_EQ(top.id, "table/0");
  EXPECT_EQ(top.type, Obstacle::Type::Box);
  EXPECT_TRUE(top.size.isApprox(Eigen::Vector3d(0.8, 0.4, 0.02)));
  EXPECT_TRUE(top.pose.translation().isApprox(Eigen::Vector3d(0.5, 0.0, 0.4)));
  // The box's local x runs along the base's y.
  EXPECT_TRUE(
      (top.pose.linear() * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY(), 1e-6));
  const Obstacle& leg = scene.obstacles()[1];
  EXPECT_EQ(leg.type, Obstacle::Type::Cylinder);
  EXPECT_DOUBLE_EQ(leg.length, 0.4);
  EXPECT_DOUBLE_EQ(leg.radius, 0.02);
  EXPECT_TRUE(leg.pose.translation().isApprox(Eigen::Vector3d(0.5, 0.3, 0.2), 1e-6));
  EXPECT_EQ(scene.obstacles()[2].id, "can");
  EXPECT_DOUBLE_EQ(scene.obstacles()[2].radius, 0.03);
}

TEST(MoveItScene, TheShippedTwoLinkSceneIsThePapers) {
  const Scene yaml = loadSceneFile(std::string(CDF_MPPI_TEST_DATA_DIR) + "/two_link_scene.yaml");
  EXPECT_EQ(yaml.toJson(), twoLinkScene().toJson());
}

TEST(MoveItScene, RefusesMalformedInputNamingTheObject) {
  const auto expectRefusal = [](const std::string& yaml, const std::string& part) {
    const std::string message = refusal(yaml);
    EXPECT_NE(message.find("scene.yaml"), std::string::npos) << message;
    EXPECT_NE(message.find(part), std::string::npos) << message;
  };
  expectRefusal(oneObject("{type: 9, dimensions: [1.0]}"),
                "object 'thing': primitive 0: unknown primitive type 9");
  expectRefusal(oneObject("{type: 4, dimensions: [0.2]}"), "needs 2 dimensions");
  expectRefusal(oneObject("{type: 1, dimensions: [0.2, 0.1]}"), "needs 3 dimensions");
  expectRefusal(oneObject("{type: 1}"), "needs 3 dimensions");
  expectRefusal(oneObject("{type: 2, dimensions: [-0.1]}"), "dimension 0 must be positive");
  expectRefusal(oneObject("{type: 2, dimensions: [0.1]}", "x: 0.0, y: 0.0, z: 0.0, w: 2.0"),
                "object 'thing': pose: orientation: the quaternion's norm is 2");
  expectRefusal("world: {collision_objects: [{id: a, primitives: [{type: 2, dimensions: [0.1]}]}]}",
                "1 primitives but 0 primitive_poses");
  expectRefusal("world: {collision_objects: [{id: m, meshes: [{triangles: []}]}]}",
                "object 'm': 1 meshes but 0 mesh_poses");
  expectRefusal(
      "world: {collision_objects: [{id: m, meshes: [{vertices: [], triangles: []}], "
      "mesh_poses: [{}]}]}",
      "obstacle 'm': mesh has no triangles");
  expectRefusal("world: {collision_objects: [}", "malformed YAML");
  expectRefusal("name: nothing", "no 'world.collision_objects'");
  expectRefusal(oneObject("{type: 2, dimensions: [0.1]}") +
                    "    - id: thing\n      primitives: "
                    "[{type: 2, dimensions: [0.1]}]\n      primitive_poses: [{}]\n",
                "thing");  // a duplicate id
  EXPECT_THROW(loadSceneFile("scene.obj"), Error);
}

TEST(MoveItScene, NormalisesAQuaternionRoundedInExport) {
  const Scene scene = parseMoveItScene(
      oneObject("{type: 1, dimensions: [0.1, 0.2, 0.3]}", "x: 0.0, y: 0.0, z: 0.7071, w: 0.7071"),
      "rounded.yaml");
  const Eigen::Matrix3d r = scene.obstacles()[0].pose.linear();
  EXPECT_NEAR((r * r.transpose() - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-12);
}

// A user's gripper opening comes with the scene (MoveIt's robot state or the
// JSON's "joints") or the command line, and holds only joints not planned.
TEST(SceneRobot, HoldsTheJointsTheSceneGivesThatTheRobotDoesNotPlan) {
  const std::string dir = testing::TempDir();
  std::ofstream(dir + "/grip.yaml") << R"(robot_state:
  joint_state:
    name: [panda_joint1, panda_finger_joint1, panda_finger_joint2]
    position: [0.5, 0.02, 0.02]
world:
  collision_objects: []
)";
  const Scene scene = loadSceneFile(dir + "/grip.yaml");
  ASSERT_EQ(scene.jointValues().size(), 3u);
  const std::string urdf = dataPath("robots/panda/panda.urdf");
  const auto opening = [](const RobotModel& robot) {
    return robot.joints()[robot.findJoint("panda_finger_joint1")].heldValue;
  };
  const RobotModel robot = planning::sceneRobot(urdf, scene, {});
  EXPECT_EQ(robot.dof(), 7u);  // panda_joint1 stays planned
  EXPECT_DOUBLE_EQ(opening(robot), 0.02);
  EXPECT_DOUBLE_EQ(opening(planning::sceneRobot(urdf, scene, {{"panda_finger_joint1", 0.03}})),
                   0.03);
  EXPECT_DOUBLE_EQ(opening(planning::sceneRobot(urdf, Scene(), {})), 0.04);  // the URDF's
  // The JSON form, and what is refused: a joint the robot lacks, an opening
  // past the finger's limit.
  std::ofstream(dir + "/wide.json")
      << R"({"joints": {"panda_finger_joint1": 0.06}, "obstacles": []})";
  const Scene wide = loadSceneFile(dir + "/wide.json");
  EXPECT_DOUBLE_EQ(wide.jointValues().at("panda_finger_joint1"), 0.06);
  EXPECT_NE(Scene::parse(wide.toJson(), "round trip").jointValues().count("panda_finger_joint1"),
            0u);
  try {
    planning::sceneRobot(urdf, wide, {});
    ADD_FAILURE() << "an opening of 0.06 m was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("'panda_finger_joint1': value 0.06 is outside its limits"),
              std::string::npos)
        << e.what();
  }
  Scene stranger;
  stranger.setJointValue("tool_changer", 1.0);
  try {
    planning::sceneRobot(urdf, stranger, {});
    ADD_FAILURE() << "an unknown joint was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("joint 'tool_changer'"), std::string::npos) << e.what();
  }
}

// A mesh obstacle as users have one: a file (found beside the scene), inline
// in the JSON, or a MoveIt shape_msgs/Mesh. The checker sees the solid, the
// field balls on its surface no further apart than the spacing.
TEST(MeshObstacles, FromAFileInlineAndMoveItAgree) {
  const std::string dir = testing::TempDir();
  // A unit tetrahedron, scaled by 0.2 and moved to x = 1.
  std::ofstream(dir + "/tetra.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n"
                                       "f 1 3 2\nf 1 2 4\nf 2 3 4\nf 1 4 3\n";
  std::ofstream(dir + "/file.json") << R"({"obstacles": [{"id": "jig", "type": "mesh",
    "file": "tetra.obj", "scale": [0.2, 0.2, 0.2], "center": [1, 0, 0]}]})";
  std::ofstream(dir + "/inline.json") << R"({"obstacles": [{"id": "jig", "type": "mesh",
    "vertices": [[0, 0, 0], [0.2, 0, 0], [0, 0.2, 0], [0, 0, 0.2]],
    "triangles": [[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]], "center": [1, 0, 0]}]})";
  std::ofstream(dir + "/moveit.yaml") << R"(world:
  collision_objects:
    - id: jig
      pose: {position: {x: 1, y: 0, z: 0}, orientation: {x: 0, y: 0, z: 0, w: 1}}
      meshes:
        - vertices: [{x: 0, y: 0, z: 0}, {x: 0.2, y: 0, z: 0}, {x: 0, y: 0.2, z: 0}, {x: 0, y: 0, z: 0.2}]
          triangles: [{vertex_indices: [0, 2, 1]}, {vertex_indices: [0, 1, 3]},
                      {vertex_indices: [1, 2, 3]}, {vertex_indices: [0, 3, 2]}]
      mesh_poses: [{position: {x: 0, y: 0, z: 0}, orientation: {x: 0, y: 0, z: 0, w: 1}}]
)";
  for (const std::string file : {"file.json", "inline.json", "moveit.yaml"}) {
    const Scene scene = loadSceneFile(dir + "/" + file);
    ASSERT_EQ(scene.obstacles().size(), 1u) << file;
    const std::vector<PlacedShape> shapes = scene.collisionShapes();
    ASSERT_EQ(shapes.size(), 1u);
    EXPECT_EQ(shapes[0].shape.type, Shape::Type::Mesh);
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = -lo;
    for (const Eigen::Vector3d& v : shapes[0].shape.mesh->vertices)
      lo = lo.cwiseMin(shapes[0].pose * v), hi = hi.cwiseMax(shapes[0].pose * v);
    EXPECT_LT((lo - Eigen::Vector3d(1, 0, 0)).norm() + (hi - Eigen::Vector3d(1.2, 0.2, 0.2)).norm(),
              1e-9)
        << file;
    // Every surface point within the spacing of a ball: sample the faces.
    const double spacing = 0.02;
    const std::vector<Sphere> balls = scene.spheres(spacing);
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    double worst = 0.0;
    const auto& m = *shapes[0].shape.mesh;
    for (int k = 0; k < 2000; ++k) {
      const Eigen::Vector3i& t = m.triangles[k % m.triangles.size()];
      double u = unit(rng), v = unit(rng);
      if (u + v > 1) u = 1 - u, v = 1 - v;
      const Eigen::Vector3d p =
          shapes[0].pose * (m.vertices[t[0]] + u * (m.vertices[t[1]] - m.vertices[t[0]]) +
                            v * (m.vertices[t[2]] - m.vertices[t[0]]));
      double nearest = 1e9;
      for (const Sphere& b : balls)
        nearest = std::min(nearest, (b.centre - p).norm());
      worst = std::max(worst, nearest);
    }
    EXPECT_LT(worst, spacing / std::sqrt(3.0) + 1e-9) << file;
    // The round trip writes the mesh inline.
    EXPECT_EQ(Scene::parse(scene.toJson(), "round trip").obstacles()[0].mesh->triangles.size(), 4u);
  }
  // Refusals name the file and the field.
  std::ofstream(dir + "/missing.json") << R"({"obstacles": [{"id": "jig", "type": "mesh",
    "file": "nowhere.stl", "center": [0, 0, 0]}]})";
  std::ofstream(dir + "/badindex.yaml") << R"(world:
  collision_objects:
    - id: jig
      meshes:
        - vertices: [{x: 0, y: 0, z: 0}]
          triangles: [{vertex_indices: [0, 0, 7]}]
      mesh_poses: [{}]
)";
  for (const auto& [file, expected] :
       {std::pair<std::string, std::string>{"missing.json", "nowhere.stl' does not exist"},
        {"badindex.yaml", "vertex index 7 is not one of the 1 vertices"}}) {
    try {
      loadSceneFile(dir + "/" + file);
      ADD_FAILURE() << file << " was accepted";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(file), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
    }
  }
}

// A MoveIt CONE (height 0.2, radius 0.1, tip up) becomes a convex mesh that
// holds the cone and stands out of it by at most 0.5 % of the radius.
TEST(MoveItScene, AConeIsAConvexMeshAroundIt) {
  const Scene scene = parseMoveItScene(
      "world: {collision_objects: [{id: funnel, primitives: [{type: 4, dimensions: [0.2, 0.1]}], "
      "primitive_poses: [{position: {x: 0.5, y: 0, z: 0}}]}]}",
      "cone.yaml");
  ASSERT_EQ(scene.obstacles().size(), 1u);
  const PlacedShape shape = scene.collisionShapes()[0];
  ASSERT_EQ(shape.shape.type, Shape::Type::Mesh);
  requireClosed(*shape.shape.mesh);
  double lowest = 1e9, highest = -1e9, widest = 0;
  for (const Eigen::Vector3d& v : shape.shape.mesh->vertices) {
    lowest = std::min(lowest, v.z()), highest = std::max(highest, v.z());
    widest = std::max(widest, v.head<2>().norm());
  }
  EXPECT_DOUBLE_EQ(lowest, -0.1);  // the base below, the tip above
  EXPECT_DOUBLE_EQ(highest, 0.1);
  EXPECT_GE(widest, 0.1);
  EXPECT_LE(widest, 0.1 * 1.005);
  EXPECT_NEAR(shape.pose.translation().x(), 0.5, 1e-12);
}

// toMoveItYaml writes what parseMoveItScene reads: every obstacle comes back
// with its id, type, pose (to 1e-12), dimensions and mesh, and the joints.
TEST(MoveItSceneWriter, RoundTripsEveryObstacle) {
  const auto placed = [](double x, double y, double z, double angle, const Eigen::Vector3d& axis) {
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.translation() = Eigen::Vector3d(x, y, z);
    pose.linear() = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
    return pose;
  };
  Scene scene;
  scene.add(Obstacle::sphere("ball", Eigen::Vector3d(0.4, -0.1, 0.3), 0.05));
  Obstacle box;
  box.id = "table top";  // a space, and a quote below: ids are quoted
  box.type = Obstacle::Type::Box;
  box.size = Eigen::Vector3d(1.0, 0.8, 0.04);
  box.pose = placed(0.6, 0.1, 0.18, 0.3, Eigen::Vector3d(0.1, 0.2, 1.0));
  scene.add(box);
  Obstacle can;
  can.id = "can \"6 cm\"";
  can.type = Obstacle::Type::Cylinder;
  can.radius = 0.03;
  can.length = 0.12;
  can.pose = placed(0.5, 0.0, 0.26, 2.9, Eigen::Vector3d(1.0, -0.4, 0.2));
  scene.add(can);
  Obstacle tray;
  tray.id = "tray";
  tray.type = Obstacle::Type::Mesh;
  auto mesh = std::make_shared<Mesh>();
  mesh->vertices = {{0, 0, 0}, {0.2, 0, 0}, {0, 0.2, 0}, {0, 0, 0.2 / 3.0}};
  mesh->triangles = {{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {0, 3, 2}};
  tray.mesh = mesh;
  tray.pose = placed(-0.3, 0.7, 0.1, -1.1, Eigen::Vector3d(0.0, 1.0, 1.0));
  scene.add(tray);
  scene.setJointValue("panda_finger_joint1", 0.04);
  scene.setJointValue("panda_finger_joint2", 0.1 / 3.0);

  const std::string yaml = toMoveItYaml(scene);
  const Scene back = parseMoveItScene(yaml, "written.yaml");
  ASSERT_EQ(back.obstacles().size(), scene.obstacles().size()) << yaml;
  for (std::size_t i = 0; i < scene.obstacles().size(); ++i) {
    const Obstacle &a = scene.obstacles()[i], &b = back.obstacles()[i];
    EXPECT_EQ(b.id, a.id);
    EXPECT_EQ(b.type, a.type) << a.id;
    EXPECT_LT((b.pose.translation() - a.pose.translation()).norm(), 1e-12) << a.id;
    EXPECT_LT((b.pose.linear() - a.pose.linear()).norm(), 1e-12) << a.id;
    EXPECT_EQ(b.radius, a.radius) << a.id;
    EXPECT_EQ(b.length, a.length) << a.id;
    EXPECT_EQ(b.size, a.size) << a.id;
    if (a.type == Obstacle::Type::Mesh) {
      ASSERT_TRUE(b.mesh);
      EXPECT_EQ(b.mesh->vertices, a.mesh->vertices);
      EXPECT_EQ(b.mesh->triangles, a.mesh->triangles);
    }
  }
  EXPECT_EQ(back.jointValues(), scene.jointValues());
  // The same scene gives the same text; the file holds that text and reads
  // back as loadSceneFile finds it, by the extension.
  EXPECT_EQ(toMoveItYaml(scene), yaml);
  const std::string path = testing::TempDir() + "/written.yaml";
  saveMoveItScene(scene, path);
  std::ifstream file(path, std::ios::binary);
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(file), {}), yaml);
  EXPECT_EQ(loadSceneFile(path).obstacles().size(), scene.obstacles().size());

  // An empty scene is a scene of no objects.
  EXPECT_TRUE(parseMoveItScene(toMoveItYaml(Scene()), "empty.yaml").empty());
}

// A cloud with a radius becomes spheres of that radius at its points; bare
// points have no MoveIt shape and are refused, naming the obstacle.
TEST(MoveItSceneWriter, WritesACloudAsSpheresAndRefusesBarePoints) {
  Obstacle cloud;
  cloud.id = "scan";
  cloud.type = Obstacle::Type::PointCloud;
  cloud.radius = 0.01;
  cloud.points = {{0.5, 0.0, 0.2}, {0.5, 0.1, 0.2}, {0.1 / 3.0, -0.7, 1.3}};
  const Scene back = parseMoveItScene(toMoveItYaml(Scene({cloud})), "cloud.yaml");
  ASSERT_EQ(back.obstacles().size(), 3u);
  for (std::size_t k = 0; k < 3; ++k) {
    const Obstacle& ball = back.obstacles()[k];
    EXPECT_EQ(ball.id, "scan/" + std::to_string(k));
    EXPECT_EQ(ball.type, Obstacle::Type::Sphere);
    EXPECT_EQ(ball.radius, 0.01);
    EXPECT_LT((ball.pose.translation() - cloud.points[k]).norm(), 1e-12);
  }
  cloud.radius = 0.0;
  try {
    toMoveItYaml(Scene({cloud}));
    ADD_FAILURE() << "a cloud of bare points was written";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("'scan'"), std::string::npos) << e.what();
  }
}

// ------------------------------------------------- MoveIt's .scene text

namespace {

/// A table (object pose rotated 90 degrees about z) of five shapes, every
/// type, as MoveIt >= 1.1 writes it, and a can of one shape.
const char* kNewScene = R"(table scene
* table
0.5 0 0
0 0 0.7071068 0.7071068
5
box
0.8 0.4 0.02
0 0 0.4
0 0 0 1
0.5 0.5 0.5 1
cylinder
0.02 0.4
0.3 0 0.2
0 0 0 1
0 0 0 0
sphere
0.05
-0.3 0 0.5
0 0 0 1
0 0 0 0
cone
0.1 0.2
0 0.1 0.5
0 0 0 1
0 0 0 0
mesh
4 4
0 0 0
0.2 0 0
0 0.2 0
0 0 0.2
0 2 1
0 1 3
1 2 3
0 3 2
0 -0.1 0.45
0 0 0 1
0 0 0 0
1
grasp
0 0 0.45
0 0 0 1
* can
0.4 0.1 0.45
0 0 0 1
1
sphere
0.03
0 0 0
0 0 0 1
0 0 0 0
0
.
)";

/// The same scene as MoveIt 1.0 writes it: no object poses (the shapes'
/// poses are in the base frame), no subframes.
const char* kOldScene = R"(table scene
* table
5
box
0.8 0.4 0.02
0.5 0 0.4
0 0 0.7071068 0.7071068
0.5 0.5 0.5 1
cylinder
0.02 0.4
0.5 0.3 0.2
0 0 0.7071068 0.7071068
0 0 0 0
sphere
0.05
0.5 -0.3 0.5
0 0 0.7071068 0.7071068
0 0 0 0
cone
0.1 0.2
0.4 0 0.5
0 0 0.7071068 0.7071068
0 0 0 0
mesh
4 4
0 0 0
0.2 0 0
0 0.2 0
0 0 0.2
0 2 1
0 1 3
1 2 3
0 3 2
0.6 0 0.45
0 0 0.7071068 0.7071068
0 0 0 0
* can
1
sphere
0.03
0.4 0.1 0.45
0 0 0 1
0 0 0 0
.
)";

/// The same scene as a moveit_msgs/PlanningScene in YAML.
const char* kYamlScene = R"(name: table scene
world:
  collision_objects:
    - id: table
      pose:
        position: {x: 0.5, y: 0, z: 0}
        orientation: {x: 0, y: 0, z: 0.7071068, w: 0.7071068}
      primitives:
        - {type: 1, dimensions: [0.8, 0.4, 0.02]}
        - {type: 3, dimensions: [0.4, 0.02]}
        - {type: 2, dimensions: [0.05]}
        - {type: 4, dimensions: [0.2, 0.1]}
      primitive_poses:
        - position: {x: 0, y: 0, z: 0.4}
        - position: {x: 0.3, y: 0, z: 0.2}
        - position: {x: -0.3, y: 0, z: 0.5}
        - position: {x: 0, y: 0.1, z: 0.5}
      meshes:
        - vertices: [{x: 0, y: 0, z: 0}, {x: 0.2, y: 0, z: 0}, {x: 0, y: 0.2, z: 0}, {x: 0, y: 0, z: 0.2}]
          triangles: [{vertex_indices: [0, 2, 1]}, {vertex_indices: [0, 1, 3]},
                      {vertex_indices: [1, 2, 3]}, {vertex_indices: [0, 3, 2]}]
      mesh_poses:
        - position: {x: 0, y: -0.1, z: 0.45}
    - id: can
      pose: {position: {x: 0.4, y: 0.1, z: 0.45}}
      primitives: [{type: 2, dimensions: [0.03]}]
      primitive_poses: [{}]
)";

/// Expects the same obstacles in both scenes: ids, types, dimensions,
/// poses (to `tolerance`) and mesh geometry.
void expectSameObstacles(const Scene& a, const Scene& b, double tolerance) {
  ASSERT_EQ(a.obstacles().size(), b.obstacles().size());
  for (std::size_t i = 0; i < a.obstacles().size(); ++i) {
    const Obstacle &x = a.obstacles()[i], &y = b.obstacles()[i];
    EXPECT_EQ(x.id, y.id);
    EXPECT_EQ(x.type, y.type) << x.id;
    EXPECT_NEAR(x.radius, y.radius, 1e-12) << x.id;
    EXPECT_NEAR(x.length, y.length, 1e-12) << x.id;
    EXPECT_LT((x.size - y.size).norm(), 1e-12) << x.id;
    EXPECT_LE((x.pose.matrix() - y.pose.matrix()).norm(), tolerance) << x.id;
    ASSERT_EQ(x.mesh == nullptr, y.mesh == nullptr) << x.id;
    if (!x.mesh) continue;
    ASSERT_EQ(x.mesh->vertices.size(), y.mesh->vertices.size()) << x.id;
    for (std::size_t v = 0; v < x.mesh->vertices.size(); ++v)
      EXPECT_LT((x.mesh->vertices[v] - y.mesh->vertices[v]).norm(), 1e-12) << x.id;
    EXPECT_EQ(x.mesh->triangles, y.mesh->triangles) << x.id;
  }
}

/// One object of one shape, new format; its lines: 1 name, 2 `* thing`,
/// 3-4 object pose, 5 count, 6 type, 7 dimensions, 8-9 pose, 10 colour,
/// 11 subframes, 12 `.`.
std::string oneShape(const std::string& shape, const std::string& quaternion = "0 0 0 1") {
  return "scene\n* thing\n1 0 0\n0 0 0 1\n1\n" + shape + "\n0 0.5 0\n" + quaternion +
         "\n0 0 0 0\n0\n.\n";
}

/// The message parseMoveItSceneText refuses `text` with.
std::string textRefusal(const std::string& text) {
  return test::messageOf([&] { parseMoveItSceneText(text, "scene.scene"); });
}

}  // namespace

TEST(MoveItSceneText, ReadsEveryShapeWithItsPoseInTheNewFormat) {
  const Scene scene = parseMoveItSceneText(kNewScene, "table.scene");
  ASSERT_EQ(scene.obstacles().size(), 6u);
  const std::vector<Obstacle>& o = scene.obstacles();
  for (int k = 0; k < 5; ++k)
    EXPECT_EQ(o[k].id, "table/" + std::to_string(k));
  EXPECT_EQ(o[5].id, "can");  // one shape keeps the object's id

  EXPECT_EQ(o[0].type, Obstacle::Type::Box);
  EXPECT_TRUE(o[0].size.isApprox(Eigen::Vector3d(0.8, 0.4, 0.02)));
  EXPECT_TRUE(o[0].pose.translation().isApprox(Eigen::Vector3d(0.5, 0.0, 0.4), 1e-6));
  // The object's rotation turns the box's local x onto the base's y.
  EXPECT_TRUE(
      (o[0].pose.linear() * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY(), 1e-6));
  // Radius first, then length, as .scene writes a cylinder.
  EXPECT_EQ(o[1].type, Obstacle::Type::Cylinder);
  EXPECT_DOUBLE_EQ(o[1].radius, 0.02);
  EXPECT_DOUBLE_EQ(o[1].length, 0.4);
  EXPECT_TRUE(o[1].pose.translation().isApprox(Eigen::Vector3d(0.5, 0.3, 0.2), 1e-6));
  EXPECT_EQ(o[2].type, Obstacle::Type::Sphere);
  EXPECT_DOUBLE_EQ(o[2].radius, 0.05);
  EXPECT_TRUE(o[2].pose.translation().isApprox(Eigen::Vector3d(0.5, -0.3, 0.5), 1e-6));
  // The cone (radius 0.1, length 0.2) as the YAML reader's convex mesh.
  ASSERT_EQ(o[3].type, Obstacle::Type::Mesh);
  double lowest = 1e9, highest = -1e9, widest = 0;
  for (const Eigen::Vector3d& v : o[3].mesh->vertices) {
    lowest = std::min(lowest, v.z()), highest = std::max(highest, v.z());
    widest = std::max(widest, v.head<2>().norm());
  }
  EXPECT_DOUBLE_EQ(lowest, -0.1);
  EXPECT_DOUBLE_EQ(highest, 0.1);
  EXPECT_GE(widest, 0.1);
  EXPECT_LE(widest, 0.1 * 1.005);
  EXPECT_TRUE(o[3].pose.translation().isApprox(Eigen::Vector3d(0.4, 0.0, 0.5), 1e-6));
  ASSERT_EQ(o[4].type, Obstacle::Type::Mesh);
  EXPECT_EQ(o[4].mesh->vertices.size(), 4u);
  ASSERT_EQ(o[4].mesh->triangles.size(), 4u);
  EXPECT_EQ(o[4].mesh->triangles[0], Eigen::Vector3i(0, 2, 1));
  EXPECT_TRUE(o[4].mesh->vertices[1].isApprox(Eigen::Vector3d(0.2, 0, 0)));
  EXPECT_TRUE(o[4].pose.translation().isApprox(Eigen::Vector3d(0.6, 0.0, 0.45), 1e-6));
  EXPECT_DOUBLE_EQ(o[5].radius, 0.03);
  EXPECT_TRUE(o[5].pose.translation().isApprox(Eigen::Vector3d(0.4, 0.1, 0.45)));
  // Every shape reaches the exact checker.
  EXPECT_EQ(scene.collisionShapes().size(), 6u);
}

TEST(MoveItSceneText, TheOldFormatTheNewAndTheYamlGiveTheSameObstacles) {
  const Scene fresh = parseMoveItSceneText(kNewScene, "new.scene");
  // The old format's poses were composed to 7 digits, as MoveIt prints them.
  expectSameObstacles(parseMoveItSceneText(kOldScene, "old.scene"), fresh, 1e-6);
  expectSameObstacles(parseMoveItScene(kYamlScene, "scene.yaml"), fresh, 1e-12);
  // loadSceneFile picks the reader by the extension.
  const std::string path = testing::TempDir() + "/table.scene";
  std::ofstream(path) << kNewScene;
  expectSameObstacles(loadSceneFile(path), fresh, 0.0);
  // An empty scene, with and without a name; the text after the '.' is not read.
  EXPECT_TRUE(parseMoveItSceneText("empty\n.\n", "empty.scene").empty());
  EXPECT_TRUE(parseMoveItSceneText("\n.\nanything", "unnamed.scene").empty());
  // An object of no shapes adds none; tokens may run across lines, as MoveIt reads them.
  EXPECT_TRUE(parseMoveItSceneText("s\n* nothing\n0\n.\n", "old.scene").empty());
  EXPECT_EQ(parseMoveItSceneText("s\n* b\n1\nbox 0.1 0.2 0.3\n0 0 0 0 0 0 1 0 0 0 0\n.", "b.scene")
                .obstacles()[0]
                .size,
            Eigen::Vector3d(0.1, 0.2, 0.3));
}

TEST(MoveItSceneText, RefusesMalformedInputNamingTheLineAndTheObject) {
  ASSERT_EQ(textRefusal(oneShape("sphere\n0.1")), "(accepted)");
  const auto expectRefusal = [](const std::string& text, const std::string& part) {
    const std::string message = textRefusal(text);
    EXPECT_EQ(message.rfind("scene.scene: line ", 0), 0u) << message << "\nexpected: " << part;
    EXPECT_NE(message.find(part), std::string::npos) << message << "\nexpected: " << part;
  };
  expectRefusal(oneShape("torus\n0.1 0.2"),
                "line 6: object 'thing': shape 0: unknown shape type 'torus'");
  expectRefusal(oneShape("plane\n0 0 1 0"), "shape 0 (plane): a plane is infinite");
  expectRefusal(oneShape("sphere\n-0.1"),
                "line 7: object 'thing': shape 0 (sphere): dimension 0 must be positive");
  expectRefusal(oneShape("cylinder\n0.1 0"),
                "line 7: object 'thing': shape 0 (cylinder): dimension 1 must be positive");
  // A box of two dimensions takes the pose's x, 0, as its third.
  expectRefusal(oneShape("box\n0.1 0.2"), "shape 0 (box): dimension 2 must be positive");
  expectRefusal(oneShape("box\n0.1 abc 0.3"),
                "line 7: object 'thing': shape 0 (box): dimension 1: "
                "'abc' is not a number");
  expectRefusal(oneShape("sphere\n1e999"), "dimension 0: '1e999' is not finite");
  expectRefusal(oneShape("sphere\n0.1", "0 0 0 2"),
                "line 9: object 'thing': shape 0: pose: the quaternion's norm is 2, not 1");
  expectRefusal("s\n* thing\n1 0 0\n0 0 1 1\n0\n0\n.\n",
                "line 4: object 'thing': pose: the quaternion's norm is 1.41");
  expectRefusal(oneShape("mesh\n3 1\n0 0 0\n1 0 0\n0 1 0\n0 1 7"),
                "shape 0 (mesh): triangle 0: vertex index 7 is not one of the 3 vertices");
  expectRefusal(oneShape("mesh\n3 1\n0 0 0\n1 0 0\n0 1 0\n0 1 -1"),
                "vertex index -1 is not one of the 3 vertices");
  expectRefusal(oneShape("mesh\n3 1\n0 0 0\n1 0 0\n0 1 0\n0 1 1.5"), "'1.5' is not an integer");
  expectRefusal(oneShape("mesh\n3 0\n0 0 0\n1 0 0\n0 1 0"), "mesh has no triangles");
  // Truncated: no closing '.', or the end inside a shape.
  std::string open = kNewScene;
  open.resize(open.rfind('.'));
  expectRefusal(open, "truncated: the file ends without the '.' that closes the scene");
  expectRefusal(
      "s\n* thing\n1\nbox\n0.1 0.2",
      "line 5: object 'thing': shape 0 (box): truncated: the file ends before dimension 2");
  expectRefusal("s\n", "line 2: truncated: the file ends without the '.' that closes the scene");
  expectRefusal("s\n* thing\nsome\n",
                "object 'thing': the number of shapes: 'some' is not an integer");
  expectRefusal("s\n* thing\n-2\n", "the number of shapes: -2 is negative");
  expectRefusal("s\n# a comment\n.\n",
                "line 2: expected '* <object id>' or the closing '.', not '#'");
  expectRefusal("s\n*\n0\n.\n", "line 2: an object without an id");
  std::string twice = kNewScene;
  expectRefusal(twice.replace(twice.find("* can"), 5, "* table"),
                "line 43: object 'table' appears twice");
  // Ids are unique among obstacles too: an object named as another's shape.
  twice = kNewScene;
  expectRefusal(twice.replace(twice.find("* can"), 5, "* table/4"),
                "obstacle id 'table/4' is used twice");
}
