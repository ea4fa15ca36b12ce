// Problem sets: written with paths relative to the file and read back the
// same, sliced for job arrays, and every malformed file refused naming the
// file, the problem and the field.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "TestRobots.h"
#include "cdf_mppi/Error.h"
#include "cdf_mppi/experiments/ProblemSet.h"

using namespace cdf_mppi;
using namespace cdf_mppi::planning;
namespace fs = std::filesystem;

namespace {

ProblemSpec spec(const std::string& name, const fs::path& folder) {
  ProblemSpec p;
  p.name = name;
  p.urdf = (folder / "robots" / "arm.urdf").string();
  p.srdf = (folder / "robots" / "arm.srdf").string();
  p.scene = (folder / "scenes" / (name + ".yaml")).string();
  p.start = Eigen::Vector3d(0.1, -0.2, 0.3);
  p.goal = Eigen::Vector3d(-1.5, 0.25, 2.0);
  return p;
}

/// The names of a set's problems, in order.
std::vector<std::string> names(const ProblemSet& set) {
  std::vector<std::string> out;
  for (const ProblemSpec& p : set.problems())
    out.push_back(p.name);
  return out;
}

/// The message ProblemSet::parse refuses `yaml` with.
std::string refusal(const std::string& yaml) {
  return test::messageOf([&] { ProblemSet::parse(yaml, "set.yaml", "/data"); });
}

const char* kOne = R"(robot: {urdf: arm.urdf}
problems:
  - name: table_003
    scene: table.yaml
    start: [0, 0.5]
    goal: [1, -0.5]
)";

}  // namespace

TEST(ProblemSet, SavesPathsRelativeToTheFileAndReadsThemBack) {
  const fs::path root = fs::path(testing::TempDir()) / "problem_set_round_trip";
  fs::remove_all(root);
  fs::create_directories(root / "sets");
  ProblemSpec held = spec("held", root);
  held.heldJoints = {{"finger", 0.02}, {"wrist", -0.5}};
  ProblemSpec bare = spec("bare", root);
  bare.srdf.clear();
  const ProblemSet set({held, bare});
  const std::string file = (root / "sets" / "set.yaml").string();
  set.save(file);

  std::ifstream in(file);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_NE(text.str().find("../robots/arm.urdf"), std::string::npos) << text.str();
  EXPECT_NE(text.str().find("../scenes/held.yaml"), std::string::npos) << text.str();
  EXPECT_EQ(text.str().find(root.string()), std::string::npos) << "an absolute path was written";

  // Moved elsewhere with what it names, it still finds them.
  const fs::path moved = fs::path(testing::TempDir()) / "problem_set_moved";
  fs::remove_all(moved);
  fs::rename(root, moved);
  const ProblemSet back = ProblemSet::load((moved / "sets" / "set.yaml").string());
  ASSERT_EQ(back.size(), 2u);
  const ProblemSpec &a = back.problems()[0], &b = back.problems()[1];
  EXPECT_EQ(a.name, "held");
  EXPECT_EQ(fs::path(a.urdf), (moved / "robots" / "arm.urdf").lexically_normal());
  EXPECT_EQ(fs::path(a.srdf), (moved / "robots" / "arm.srdf").lexically_normal());
  EXPECT_EQ(fs::path(a.scene), (moved / "scenes" / "held.yaml").lexically_normal());
  EXPECT_EQ(a.start, held.start);
  EXPECT_EQ(a.goal, held.goal);
  EXPECT_EQ(a.heldJoints, held.heldJoints);
  EXPECT_EQ(b.name, "bare");
  EXPECT_TRUE(b.srdf.empty());
  EXPECT_TRUE(b.heldJoints.empty());
  fs::remove_all(moved);
}

TEST(ProblemSet, ReadsTheSetsRobotAndAProblemsOwn) {
  const ProblemSet set = ProblemSet::parse(R"(robot: {urdf: arm.urdf, srdf: arm.srdf}
problems:
  - {name: a, scene: s.yaml, start: [0, 1], goal: [1, 0], joints: {finger: 0.04}}
  - {name: b, scene: /abs/s.json, start: [0, 1], goal: [1, 0], urdf: other.urdf}
)",
                                           "set.yaml", "/data");
  ASSERT_EQ(set.size(), 2u);
  EXPECT_EQ(set.problems()[0].urdf, "/data/arm.urdf");
  EXPECT_EQ(set.problems()[0].srdf, "/data/arm.srdf");
  EXPECT_EQ(set.problems()[0].scene, "/data/s.yaml");
  EXPECT_DOUBLE_EQ(set.problems()[0].heldJoints.at("finger"), 0.04);
  EXPECT_EQ(set.problems()[1].urdf, "/data/other.urdf");
  EXPECT_TRUE(set.problems()[1].srdf.empty()) << "another robot does not keep the set's SRDF";
  EXPECT_EQ(set.problems()[1].scene, "/abs/s.json");
}

TEST(ProblemSet, ShardsAreInterleavedSlicesThatCoverTheSet) {
  std::vector<ProblemSpec> ten;
  for (int i = 0; i < 10; ++i)
    ten.push_back(spec("p" + std::to_string(i), "/data"));
  const ProblemSet set(ten);
  // --shard 3/3: 0-based slice 2 of 3.
  const auto [index, count] = parseShard("3/3");
  EXPECT_EQ(index, 2u);
  EXPECT_EQ(count, 3u);
  EXPECT_EQ(names(set.shard(index, count)), (std::vector<std::string>{"p2", "p5", "p8"}));
  EXPECT_EQ(names(set.shard(0, 3)), (std::vector<std::string>{"p0", "p3", "p6", "p9"}));
  EXPECT_EQ(names(set.shard(1, 3)), (std::vector<std::string>{"p1", "p4", "p7"}));
  EXPECT_EQ(names(set.shard(0, 1)), names(set));
  EXPECT_EQ(set.shard(11, 12).size(), 0u) << "more slices than problems: some are empty";
  EXPECT_THROW(set.shard(3, 3), Error);
  EXPECT_THROW(set.shard(0, 0), Error);
  EXPECT_EQ(parseShard("1/1"), (std::pair<std::size_t, std::size_t>{0, 1}));
  EXPECT_EQ(parseShard("8/8"), (std::pair<std::size_t, std::size_t>{7, 8}));
}

TEST(ProblemSet, RefusesABadShardNamingIt) {
  for (const std::string bad :
       {"0/4", "5/4", "a/b", "1/0", "-1/4", "1/-4", "2", "1/4x", "1 4", ""}) {
    try {
      parseShard(bad);
      ADD_FAILURE() << "'" << bad << "' was accepted";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("--shard '" + bad + "'"), std::string::npos) << e.what();
    }
  }
}

TEST(ProblemSet, RefusesMalformedSetsNamingTheFileProblemAndField) {
  ASSERT_EQ(refusal(kOne), "(accepted)");
  const auto expectRefusal = [](const std::string& yaml, const std::string& part) {
    const std::string message = refusal(yaml);
    EXPECT_EQ(message.rfind("set.yaml: ", 0), 0u) << message;
    EXPECT_NE(message.find(part), std::string::npos) << message;
  };
  const auto edited = [](const std::string& from, const std::string& to) {
    std::string yaml = kOne;
    const std::size_t at = yaml.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return yaml.replace(at, from.size(), to);
  };
  expectRefusal(edited("    goal:", "    gaol: [1, 1]\n    goal:"),
                "problem 0 ('table_003'): unknown field 'gaol'");
  expectRefusal(edited("robot: {urdf: arm.urdf}", "robot: {urdf: arm.urdf, srfd: a.srdf}"),
                "robot: unknown field 'srfd'");
  expectRefusal(edited("    start: [0, 0.5]\n", ""),
                "problem 0 ('table_003'): 'start' must be a list of joint values");
  expectRefusal(edited("[0, 0.5]", "[0, half]"),
                "problem 0 ('table_003'): start value 1 is not a number");
  expectRefusal(edited("[1, -0.5]", "[1, .nan]"), "goal value 1 is not finite");
  expectRefusal(std::string(kOne) + "  - {name: table_003, scene: b.yaml, start: [0], goal: [1]}\n",
                "two problems are named 'table_003'");
  expectRefusal(edited("robot: {urdf: arm.urdf}\n", ""), "no 'urdf'");
  expectRefusal(edited("    scene: table.yaml\n", ""), "'scene' must be a non-empty string");
  expectRefusal("problems: []", "'problems' must be a non-empty list");
  expectRefusal("problems: [", "not YAML");
  EXPECT_THROW(ProblemSet::load("/nonexistent/set.yaml"), Error);
}
