// MoveIt PlanningScene YAML in: primitives and poses as MoveIt writes them,
// and every malformed input refused with a message naming the object.
#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "cdf_mppi/DataPath.h"
#include "cdf_mppi/Error.h"
#include "cdf_mppi/experiments/ProblemFactory.h"
#include "cdf_mppi/experiments/Scenarios.h"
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
  try {
    parseMoveItScene(yaml, "scene.yaml");
  } catch (const Error& e) {
    return e.what();
  }
  return "(accepted)";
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
  expectRefusal(oneObject("{type: 4, dimensions: [0.2, 0.1]}"), "CONE");
  expectRefusal(oneObject("{type: 1, dimensions: [0.2, 0.1]}"), "needs 3 dimensions");
  expectRefusal(oneObject("{type: 1}"), "needs 3 dimensions");
  expectRefusal(oneObject("{type: 2, dimensions: [-0.1]}"), "dimension 0 must be positive");
  expectRefusal(oneObject("{type: 2, dimensions: [0.1]}", "x: 0.0, y: 0.0, z: 0.0, w: 2.0"),
                "object 'thing': pose: orientation: the quaternion's norm is 2");
  expectRefusal("world: {collision_objects: [{id: a, primitives: [{type: 2, dimensions: [0.1]}]}]}",
                "1 primitives but 0 primitive_poses");
  expectRefusal("world: {collision_objects: [{id: m, meshes: [{triangles: []}]}]}",
                "object 'm': 'meshes' are not supported yet");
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
