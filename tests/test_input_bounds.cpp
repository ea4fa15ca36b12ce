// Bounds on the work an input may cause, and the inputs the fuzz targets
// (tests/fuzz/) found: each is refused with an Error that names what is at
// fault, before the work or the allocation it would have caused.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <string>

#include "TestRobots.h"
#include "cdf_mppi/Error.h"
#include "cdf_mppi/cdf/ContactLibrary.h"
#include "cdf_mppi/collision/CollisionChecker.h"
#include "cdf_mppi/robot/MeshLoader.h"
#include "cdf_mppi/scene/MoveItScene.h"
#include "cdf_mppi/scene/Scene.h"

using namespace cdf_mppi;

namespace {

constexpr auto npos = std::string::npos;

std::string fuzzInput(const std::string& name) {
  return std::string(CDF_MPPI_TEST_DATA_DIR) + "/fuzz/" + name;
}

std::string writeFile(const std::string& name, const std::string& text) {
  const std::string path = testing::TempDir() + "/" + name;
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

/// The message of the Error that `run` throws; a failure when it throws none.
template <class Run>
std::string errorOf(Run run) {
  try {
    run();
  } catch (const Error& e) {
    return e.what();
  }
  ADD_FAILURE() << "no Error";
  return "";
}

Obstacle box(const std::string& id, const Eigen::Vector3d& size) {
  Obstacle o;
  o.id = id;
  o.type = Obstacle::Type::Box;
  o.size = size;
  return o;
}

/// Balls spheres() puts on a box at `spacing`: two grids per axis.
std::size_t boxBalls(const Eigen::Vector3d& size, double spacing) {
  std::size_t count = 0;
  for (int axis = 0; axis < 3; ++axis) {
    const auto points = [&](double length) {
      return static_cast<std::size_t>(std::max(1.0, std::ceil(length / spacing))) + 1;
    };
    count += 2 * points(size[(axis + 1) % 3]) * points(size[(axis + 2) % 3]);
  }
  return count;
}

}  // namespace

TEST(SceneBounds, AHundredMetreBoxIsRefusedBeforeItsBallsAreMade) {
  const Scene scene = Scene::parse(
      R"({"obstacles": [{"id": "floor", "type": "box", "center": [0, 0, -0.05],
                         "size": [100, 100, 0.1]}]})",
      "floor.json");
  const auto began = std::chrono::steady_clock::now();
  const std::string what = errorOf([&] { scene.spheres(); });
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - began).count();
  std::printf("the 100 m x 100 m box refused in %.3f ms: %s\n", ms, what.c_str());
  EXPECT_NE(what.find("obstacle 'floor' (box of 100 x 100 x 0.1 m)"), npos) << what;
  const std::string count = std::to_string(boxBalls(Eigen::Vector3d(100, 100, 0.1), 0.02));
  EXPECT_NE(what.find("needs " + count + " balls at spacing 0.02 m"), npos) << what;
  EXPECT_NE(what.find("over the limit of 1000000"), npos) << what;
}

TEST(SceneBounds, ARaisedLimitLetsALargeSceneThrough) {
  const Eigen::Vector3d size(15, 15, 0.1);
  const Scene scene({box("floor", size)});
  const std::size_t expected = boxBalls(size, 0.02);
  ASSERT_GT(expected, Scene::kMaxSpheres);
  EXPECT_NE(errorOf([&] { scene.spheres(); }).find("obstacle 'floor'"), npos);
  EXPECT_EQ(scene.spheres(0.02, 2 * Scene::kMaxSpheres).size(), expected);
}

TEST(SceneBounds, TheLimitIsOnAllObstaclesTogether) {
  const Scene scene(
      {box("first", Eigen::Vector3d::Ones()), box("second", Eigen::Vector3d::Ones())});
  const std::size_t each = boxBalls(Eigen::Vector3d::Ones(), 0.02);
  EXPECT_EQ(scene.spheres(0.02, 2 * each).size(), 2 * each);
  const std::string what = errorOf([&] { scene.spheres(0.02, 2 * each - 1); });
  EXPECT_NE(what.find("obstacle 'second'"), npos) << what;
  EXPECT_NE(what.find(std::to_string(2 * each) + " with the obstacles before it"), npos) << what;
}

TEST(SceneBounds, CylindersAndCloudsAreCountedToo) {
  const Scene pole = Scene::parse(
      R"({"obstacles": [{"id": "tank", "type": "cylinder", "center": [0, 0, 0],
                         "radius": 50, "length": 100}]})",
      "tank.json");
  EXPECT_NE(errorOf([&] { pole.spheres(); }).find("obstacle 'tank' (cylinder of radius 50 m"),
            npos);
  const Scene cloud = Scene::parse(
      R"({"obstacles": [{"id": "scan", "type": "points", "points": [[0, 0, 0], [1, 0, 0], [2, 0, 0]]}]})",
      "scan.json");
  EXPECT_EQ(cloud.spheres(0.02, 3).size(), 3u);
  EXPECT_NE(errorOf([&] { cloud.spheres(0.02, 2); }).find("obstacle 'scan' (cloud of 3 points)"),
            npos);
}

TEST(SceneBounds, ASpacingThatIsNoLengthIsRefused) {
  const Scene scene({box("b", Eigen::Vector3d::Ones())});
  for (const double spacing : {0.0, -1.0, std::numeric_limits<double>::quiet_NaN(),
                               std::numeric_limits<double>::infinity()})
    EXPECT_NE(errorOf([&] { scene.spheres(spacing); }).find("spacing must be positive and finite"),
              npos)
        << spacing;
}

TEST(SceneBounds, ManyObstaclesAreAddedInLinearTime) {
  std::string text = R"({"obstacles": [)";
  const int count = 50000;  // 3 s to read when each id was compared with every other
  for (int i = 0; i < count; ++i)
    text += (i ? ", " : "") + std::string(R"({"type": "sphere", "radius": 0.01, "id": "ball_)") +
            std::to_string(i) + R"(", "center": [0, 0, 0]})";
  text += "]}";
  const auto began = std::chrono::steady_clock::now();
  const Scene scene = Scene::parse(text, "many.json");
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - began).count();
  std::printf("%d obstacles (%zu bytes of JSON) read in %.2f s\n", count, text.size(), s);
  EXPECT_EQ(scene.obstacles().size(), static_cast<std::size_t>(count));
  EXPECT_NE(errorOf([&] {
              Scene::parse(
                  text.substr(0, text.size() - 2) +
                      R"(, {"type": "sphere", "radius": 1, "id": "ball_7", "center": [0, 0, 0]}]})",
                  "many.json");
            }).find("obstacle id 'ball_7' is used twice"),
            npos);
}

TEST(FileBounds, AnOversizedSceneFileIsRefusedWithItsPath) {
  const std::string path = writeFile(
      "bounds_scene.json",
      R"({"obstacles": [{"id": "ball", "type": "sphere", "center": [0, 0, 0], "radius": 0.1}]})");
  EXPECT_EQ(Scene::load(path).obstacles().size(), 1u);
  const std::string what = errorOf([&] { Scene::load(path, 50); });
  EXPECT_NE(what.find(path + ": scene file is " + std::to_string(std::filesystem::file_size(path)) +
                      " bytes, over the limit of 50 bytes"),
            npos)
      << what;
}

TEST(FileBounds, AFileWithoutASizeIsReadUpToTheLimit) {
  // /proc files report no size: like a pipe, they are read until the limit.
  const std::string what = errorOf([] { Scene::load("/proc/self/maps", 100); });
  EXPECT_NE(what.find("/proc/self/maps: scene file holds more than the limit of 100 bytes"), npos)
      << what;
}

TEST(FileBounds, AnOversizedUrdfIsRefusedBeforeItIsRead) {
  // A sparse file: its size is there without its bytes.
  const std::string path = testing::TempDir() + "/bounds_huge.urdf";
  std::ofstream(path).close();
  std::filesystem::resize_file(path, kMaxRobotFileBytes + 1);
  const auto began = std::chrono::steady_clock::now();
  const std::string what = errorOf([&] { RobotModel::loadUrdf(path); });
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - began).count();
  std::printf("a %ju-byte URDF refused in %.3f ms: %s\n", kMaxRobotFileBytes + 1, ms, what.c_str());
  EXPECT_NE(what.find(path + ": URDF file is " + std::to_string(kMaxRobotFileBytes + 1) +
                      " bytes, over the limit of " + std::to_string(kMaxRobotFileBytes)),
            npos)
      << what;
  std::filesystem::remove(path);
}

TEST(FileBounds, AnOversizedContactLibraryIsRefusedWithItsPath) {
  const std::string path = fuzzInput("contact_library_empty_array.cdflib");
  const std::string what =
      errorOf([&] { ContactLibrary::load(path, test::panda(), /*maxBytes=*/1000); });
  EXPECT_NE(what.find(path + ": contact library file is"), npos) << what;
  EXPECT_NE(what.find("over the limit of 1000 bytes"), npos) << what;
}

TEST(MeshBounds, MeshFilesAreRefusedOverTheirSizeOrTriangles) {
  const std::string path = writeFile("bounds_two_triangles.obj",
                                     "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 2 4\n");
  EXPECT_EQ(loadMesh(path)->triangles.size(), 2u);
  MeshLimits small;
  small.fileBytes = 10;
  std::string what = errorOf([&] { loadMesh(path, Eigen::Vector3d::Ones(), small); });
  EXPECT_NE(what.find("mesh file '" + path + "' is"), npos) << what;
  EXPECT_NE(what.find("over the limit of 10 bytes"), npos) << what;
  MeshLimits few;
  few.triangles = 1;
  what = errorOf([&] { loadMesh(path, Eigen::Vector3d::Ones(), few); });
  EXPECT_NE(what.find("mesh file '" + path + "' has 2 triangles"), npos) << what;
  EXPECT_NE(what.find("over the limit of 1 triangles"), npos) << what;
}

// What the fuzz targets found, from the inputs they found it with.

TEST(FuzzFindings, ANumberTooLargeForADoubleIsAnError) {
  // fuzz_scene: nlohmann's out_of_range escaped Scene::parse.
  const std::string what = errorOf([] { Scene::load(fuzzInput("scene_number_overflow.json")); });
  EXPECT_NE(what.find("scene_number_overflow.json: not valid JSON"), npos) << what;
  EXPECT_NE(what.find("number overflow parsing '7777e555554'"), npos) << what;
}

TEST(FuzzFindings, AnObstacleBeyondTheBoundIsRefused) {
  // fuzz_scene: FCL's bounding-box tree crashed (a null pointer) on a
  // cylinder 6.7e154 m away.
  const std::string what = errorOf([] { Scene::load(fuzzInput("scene_far_cylinder.json")); });
  EXPECT_NE(what.find("obstacle 'pol_': center (-0.4, 6.66667e+154, 0.5) is more than 1e+06 m "
                      "from the base"),
            npos)
      << what;
  EXPECT_NE(
      errorOf([] {
        Scene({box("slab", Eigen::Vector3d(1e157, 1, 1))});
      }).find("obstacle 'slab': size 1e+157 is invalid (must be positive and at most 1e+06 m)"),
      npos);
  // At the bound the checker still works.
  Obstacle far = box("far", Eigen::Vector3d::Constant(Scene::kMaxLength));
  far.pose.translation() = Eigen::Vector3d::Constant(Scene::kMaxLength);
  const Scene scene({far, Obstacle::sphere("near", Eigen::Vector3d(0, 0, 3), 0.1)});
  CollisionChecker checker(std::make_shared<RobotModel>(test::twoLink()));
  checker.setObstacles(scene.collisionShapes());
  EXPECT_TRUE(std::isfinite(checker.signedDistance(Eigen::VectorXd::Zero(2))));
}

TEST(FuzzFindings, AnIdThatIsNotUtf8IsRefused) {
  // fuzz_moveit_scene: YAML let a byte 0xFF into an id, and nlohmann's
  // type_error escaped Scene::toJson.
  const std::string what =
      errorOf([] { loadMoveItScene(fuzzInput("moveit_scene_invalid_utf8.yaml")); });
  EXPECT_NE(what.find("moveit_scene_invalid_utf8.yaml: "), npos) << what;
  EXPECT_NE(what.find("is not valid UTF-8"), npos) << what;
  EXPECT_NE(errorOf([] {
              Scene({Obstacle::sphere("ball\xFF", Eigen::Vector3d::Zero(), 0.1)});
            }).find("obstacle id \"ball\xEF\xBF\xBD\" is not valid UTF-8"),
            npos);
}

TEST(FuzzFindings, AnEmptyArrayInAContactLibraryIsRead) {
  // fuzz_contact_library: an array of length 0 gave memcpy a null pointer
  // (UBSan in the sanitized build); it is now read, and the file refused.
  const std::string path = fuzzInput("contact_library_empty_array.cdflib");
  const std::string what = errorOf([&] { ContactLibrary::load(path, test::panda()); });
  EXPECT_NE(what.find("contact library '" + path + "'"), npos) << what;
}

TEST(FuzzFindings, AJointLoopIsRefusedBeforeUrdfdomLeaksIt) {
  // fuzz_urdf: a joint from link2 to itself; urdfdom reported two roots and
  // leaked the loop (LeakSanitizer in the sanitized build).
  const std::string what = errorOf([] { RobotModel::loadUrdf(fuzzInput("urdf_joint_loop.urdf")); });
  EXPECT_NE(what.find("urdf_joint_loop.urdf: link 'link2' is the child of two joints, 'j2' and "
                      "'j3'"),
            npos)
      << what;
  // A loop apart from the tree, whose links have one parent each: urdfdom
  // found the one root, kept the loop out of the tree and leaked it.
  const std::string loop = errorOf([] {
    RobotModel::parseUrdf(R"(<robot name="r"><link name="base"/><link name="x"/><link name="y"/>
      <joint name="xy" type="fixed"><parent link="x"/><child link="y"/></joint>
      <joint name="yx" type="fixed"><parent link="y"/><child link="x"/></joint></robot>)",
                          "loop.urdf", ".");
  });
  EXPECT_NE(loop.find("loop.urdf: joint 'yx' makes link 'x' its own ancestor"), npos) << loop;
}

TEST(FuzzFindings, ALinkWithTwoParentJointsIsRefused) {
  // Beside the loop: urdfdom would have hung the link under both parents.
  const std::string what = errorOf([] {
    RobotModel::parseUrdf(R"(<robot name="r"><link name="a"/><link name="b"/><link name="c"/>
      <joint name="ab" type="fixed"><parent link="a"/><child link="b"/></joint>
      <joint name="ac" type="fixed"><parent link="a"/><child link="c"/></joint>
      <joint name="cb" type="fixed"><parent link="c"/><child link="b"/></joint></robot>)",
                          "two_parents.urdf", ".");
  });
  EXPECT_NE(what.find("two_parents.urdf: link 'b' is the child of two joints, 'ab' and 'cb'"), npos)
      << what;
}

// Found by reading the parsers rather than by fuzzing: both recurse once per
// element, so a deep enough file, larger than the fuzzers' inputs, overflowed
// the stack.

TEST(XmlNesting, DeepUrdfAndSrdfAreRefusedWithoutOverflowingTheStack) {
  const int levels = 200000;
  std::string deep = "<robot name=\"deep\">";
  for (int i = 0; i < levels; ++i)
    deep += "<a>";
  for (int i = 0; i < levels; ++i)
    deep += "</a>";
  deep += "</robot>";
  std::string what = errorOf([&] { RobotModel::parseUrdf(deep, "deep.urdf", "."); });
  EXPECT_NE(what.find("deep.urdf: malformed URDF: line 1: elements nest deeper than 256"), npos)
      << what;
  const std::string srdf = writeFile("bounds_deep.srdf", deep);
  CollisionChecker::Options options;
  options.srdfPath = srdf;
  what = errorOf([&] { CollisionChecker(std::make_shared<RobotModel>(test::panda()), options); });
  EXPECT_NE(what.find(srdf + ": malformed SRDF: line 1: elements nest deeper than 256"), npos)
      << what;
}

TEST(XmlNesting, WhatParsersDelimitAlikePasses) {
  // Comments, CDATA, declarations and quoted '<' and '>' hide no element.
  EXPECT_NO_THROW(
      requireXmlNesting("\xEF\xBB\xBF<?xml version=\"1.0\" encoding='UTF-8'?>\n<!DOCTYPE robot>\n"
                        "<robot name=\"r\"><!-- <a><a> --><link name='a&lt;b>c' x = \"</a>\"/>"
                        "<![CDATA[<a><a>]]><ns:b-c.d/>text > text</robot  >",
                        "ok.urdf"));
  std::string deepest;
  for (int i = 0; i < kMaxXmlDepth; ++i)
    deepest += "<a>";
  EXPECT_NO_THROW(requireXmlNesting(deepest, "deepest.urdf"));
  EXPECT_THROW(requireXmlNesting(deepest + "<a>", "deeper.urdf"), Error);
}

TEST(XmlNesting, WhatParsersDelimitDifferentlyIsRefused) {
  // Each would let one parser count elements the other does not see.
  const std::pair<std::string, std::string> cases[] = {
      {"<?pi ><a>?>", "line 1: '>' inside a processing instruction"},
      {"<?xml version=\"?></a>\"?>", "line 1: an unpaired quote in a processing instruction"},
      {"<?xml a=\"x version='\" ?>", "line 1: a quote inside a quote in a processing instruction"},
      {"<!DOCTYPE r [<!ENTITY e \"></a>\">]><r/>",
       "line 1: a document type with an internal subset"},
      {"<robot name=r>", "line 1: an unquoted attribute value"},
      {"<robot name>", "line 1: an attribute without a value"},
      {"< robot>", "line 1: '<' not followed by an element name"},
      {"<robot></ robot>", "line 1: '</' not followed by an element name"},
      {"<robot></robot x>", "line 1: an end tag with more than a name"},
      {"<robot \"x\">", "line 1: '\"' in a tag"},
      {std::string("<robot>\n<a/>\n\0</robot>", 22), "line 3: a NUL byte"},
  };
  for (const auto& [xml, reason] : cases) {
    const std::string& text = xml;  // C++17 lambdas cannot capture a structured binding
    const std::string what = errorOf([&] { requireXmlNesting(text, "odd.xml"); });
    EXPECT_NE(what.find("odd.xml: " + reason), npos) << xml << " -> " << what;
  }
}
