// The Panda problem families: every problem valid for the judge and the
// field's bodies with a blocked straight line, the same from the same seed,
// the table's can really between the fingers, and the files written reload.
#include <gtest/gtest.h>

#include <filesystem>
#include <memory>
#include <string>

#include "TestRobots.h"
#include "cdf_mppi/DataPath.h"
#include "cdf_mppi/Error.h"
#include "cdf_mppi/experiments/ProblemFamilies.h"
#include "cdf_mppi/experiments/ProblemSet.h"
#include "cdf_mppi/scene/MoveItScene.h"

using namespace cdf_mppi;
namespace fs = std::filesystem;

namespace {

constexpr std::uint64_t kSeed = 1;
constexpr std::size_t kProblems = 3;

std::unique_ptr<CollisionChecker> pandaChecker(double opening) {
  CollisionChecker::Options options;
  options.srdfPath = dataPath("robots/panda/panda.srdf");
  return std::make_unique<CollisionChecker>(
      std::make_shared<const RobotModel>(test::panda(opening)), options);
}

const Obstacle* find(const Scene& scene, const std::string& id) {
  for (const Obstacle& o : scene.obstacles())
    if (o.id == id) return &o;
  return nullptr;
}

int indexOf(const Scene& scene, const std::string& id) {
  for (std::size_t i = 0; i < scene.obstacles().size(); ++i)
    if (scene.obstacles()[i].id == id) return static_cast<int>(i);
  return -1;
}

class ProblemFamilies : public testing::TestWithParam<ProblemFamily> {
 protected:
  static void SetUpTestSuite() {
    judge_ = pandaChecker(0.04).release();
    bodies_ = fieldBodiesChecker(*judge_).release();
  }
  static void TearDownTestSuite() {
    delete bodies_;
    delete judge_;
  }
  static FamilyProblem problem(std::size_t index) {
    return familyProblem(GetParam(), *judge_, *bodies_, kSeed, index);
  }
  /// The hand's pose at q.
  static Eigen::Isometry3d hand(const Eigen::VectorXd& q) {
    return judge_->robot().forwardKinematics(q)[judge_->robot().findLink("panda_hand")];
  }
  /// The held can stands between the open fingers (centre within 5 mm of the
  /// pad midpoint, axis across the closing direction) and the fingers closed
  /// to 0.02 m each (a 4 cm gap) press into it.
  static void expectHeld(const FamilyProblem& p) {
    const Obstacle* can = find(p.trial.scene, p.heldObject);
    ASSERT_NE(can, nullptr) << p.heldObject;
    EXPECT_EQ(can->type, Obstacle::Type::Cylinder);
    EXPECT_EQ(can->radius, 0.03);
    EXPECT_GE(can->length, 0.10 - 1e-6);
    EXPECT_LE(can->length, 0.14 + 1e-6);
    const Eigen::Isometry3d h = hand(p.trial.goal);
    EXPECT_LT((can->pose.translation() - h * pandaPadMidpoint()).norm(), 0.005);
    const Eigen::Vector3d axis = can->pose.linear().col(2), closing = h.linear().col(1);
    EXPECT_LT(std::abs(axis.dot(closing)), 1e-6);
    EXPECT_NEAR(axis.z(), 1.0, 1e-12);  // upright

    const std::unique_ptr<CollisionChecker> closed = pandaChecker(0.02);
    closed->setObstacles({p.trial.scene.collisionShapes()[indexOf(p.trial.scene, p.heldObject)]});
    Contact contact;
    EXPECT_TRUE(closed->inCollision(p.trial.goal, &contact));
    const std::string link = closed->robot().links()[contact.link].name;
    EXPECT_TRUE(link == "panda_leftfinger" || link == "panda_rightfinger")
        << closed->describe(contact);
  }

  static CollisionChecker* judge_;
  static CollisionChecker* bodies_;
};

CollisionChecker* ProblemFamilies::judge_ = nullptr;
CollisionChecker* ProblemFamilies::bodies_ = nullptr;

std::string familyName(const testing::TestParamInfo<ProblemFamily>& info) {
  return toString(info.param);
}

}  // namespace

TEST_P(ProblemFamilies, StartAndGoalAreFreeForBothAndTheStraightLineCollides) {
  const RobotModel& robot = judge_->robot();
  for (std::size_t i = 0; i < kProblems; ++i) {
    const FamilyProblem p = problem(i);
    const ScenarioTrial& t = p.trial;
    SCOPED_TRACE("problem " + std::to_string(i));
    ASSERT_TRUE(robot.withinLimits(t.start) && robot.withinLimits(t.goal));
    EXPECT_LE((t.start - pandaReadyPose()).cwiseAbs().maxCoeff(), 0.1 + 1e-12);
    judge_->setObstacles(t.scene.collisionShapes());
    bodies_->setObstacles(t.scene.collisionShapes());
    Contact contact;
    EXPECT_FALSE(judge_->inCollision(t.start, &contact)) << judge_->describe(contact);
    EXPECT_FALSE(judge_->inCollision(t.goal, &contact)) << judge_->describe(contact);
    EXPECT_FALSE(bodies_->inCollision(t.start, &contact)) << bodies_->describe(contact);
    EXPECT_FALSE(bodies_->inCollision(t.goal, &contact)) << bodies_->describe(contact);
    EXPECT_TRUE(judge_->segmentInCollision(t.start, t.goal, 0.01));
    EXPECT_EQ(t.scene.jointValues().at("panda_finger_joint1"), 0.04);
    EXPECT_GE(p.draws.candidates, 1u);
    // Boxes and cylinders only, as MoveIt users have.
    for (const Obstacle& o : t.scene.obstacles())
      EXPECT_TRUE(o.type == Obstacle::Type::Box || o.type == Obstacle::Type::Cylinder) << o.id;
  }
}

TEST_P(ProblemFamilies, TheSameSeedGivesTheSameProblem) {
  for (std::size_t i = 0; i < kProblems; ++i) {
    const FamilyProblem a = problem(i), b = problem(i);
    EXPECT_EQ(toMoveItYaml(a.trial.scene), toMoveItYaml(b.trial.scene));
    EXPECT_EQ(a.trial.start, b.trial.start);
    EXPECT_EQ(a.trial.goal, b.trial.goal);
    EXPECT_EQ(a.trial.seed, b.trial.seed);
  }
  EXPECT_NE(toMoveItYaml(problem(0).trial.scene), toMoveItYaml(problem(1).trial.scene));
  EXPECT_NE(problem(0).trial.goal,
            familyProblem(GetParam(), *judge_, *bodies_, kSeed + 1, 0).trial.goal);
}

TEST_P(ProblemFamilies, WrittenFilesReloadWithTheSameValues) {
  const fs::path dir =
      fs::path(testing::TempDir()) / (std::string("families_") + toString(GetParam()));
  fs::create_directories(dir);
  std::vector<planning::ProblemSpec> specs;
  std::vector<FamilyProblem> made;
  for (std::size_t i = 0; i < kProblems; ++i) {
    made.push_back(problem(i));
    planning::ProblemSpec spec;
    spec.name = std::string(toString(GetParam())) + "_00" + std::to_string(i);
    spec.urdf = dataPath("robots/panda/panda.urdf");
    spec.srdf = dataPath("robots/panda/panda.srdf");
    spec.scene = (dir / (spec.name + ".yaml")).string();
    spec.start = made.back().trial.start;
    spec.goal = made.back().trial.goal;
    spec.heldJoints = {{"panda_finger_joint1", 0.04}};
    saveMoveItScene(made.back().trial.scene, spec.scene);
    specs.push_back(spec);
  }
  const std::string setPath = (dir / "set.yaml").string();
  planning::ProblemSet(specs).save(setPath);

  const planning::ProblemSet set = planning::ProblemSet::load(setPath);
  ASSERT_EQ(set.size(), kProblems);
  for (std::size_t i = 0; i < kProblems; ++i) {
    const planning::ProblemSpec& p = set.problems()[i];
    EXPECT_EQ(p.name, specs[i].name);
    EXPECT_EQ(p.start, specs[i].start);
    EXPECT_EQ(p.goal, specs[i].goal);
    EXPECT_EQ(p.heldJoints, specs[i].heldJoints);
    EXPECT_TRUE(fs::equivalent(p.scene, specs[i].scene));
    EXPECT_TRUE(fs::equivalent(p.urdf, specs[i].urdf));
    const Scene& original = made[i].trial.scene;
    const Scene scene = loadSceneFile(p.scene);
    ASSERT_EQ(scene.obstacles().size(), original.obstacles().size());
    EXPECT_EQ(scene.jointValues(), original.jointValues());
    for (std::size_t k = 0; k < scene.obstacles().size(); ++k) {
      const Obstacle &a = original.obstacles()[k], &b = scene.obstacles()[k];
      EXPECT_EQ(b.id, a.id);
      EXPECT_EQ(b.type, a.type);
      EXPECT_EQ(b.size, a.size);
      EXPECT_EQ(b.radius, a.radius);
      EXPECT_EQ(b.length, a.length);
      EXPECT_LT((b.pose.matrix() - a.pose.matrix()).cwiseAbs().maxCoeff(), 1e-12) << a.id;
    }
    // Read back, the problem is as valid as it was made.
    judge_->setObstacles(scene.collisionShapes());
    bodies_->setObstacles(scene.collisionShapes());
    for (const Eigen::VectorXd& q : {p.start, p.goal})
      EXPECT_FALSE(judge_->inCollision(q) || bodies_->inCollision(q));
    EXPECT_TRUE(judge_->segmentInCollision(p.start, p.goal, 0.01));
  }
}

TEST_P(ProblemFamilies, TheGoalDoesTheFamilysTask) {
  for (std::size_t i = 0; i < kProblems; ++i) {
    SCOPED_TRACE("problem " + std::to_string(i));
    const FamilyProblem p = problem(i);
    const Scene& scene = p.trial.scene;
    const Eigen::Isometry3d h = hand(p.trial.goal);
    const Eigen::Vector3d approach = h.linear().col(2);
    switch (GetParam()) {
      case ProblemFamily::Table: {
        // A side grasp of the can, on the table among 3-8 objects.
        EXPECT_EQ(p.heldObject, "target_can");
        EXPECT_LT(std::abs(approach.z()), 1e-6);
        expectHeld(p);
        const Obstacle* table = find(scene, "table");
        ASSERT_NE(table, nullptr);
        const Obstacle* can = find(scene, "target_can");
        const double top = table->pose.translation().z() + table->size.z() / 2;
        EXPECT_NEAR(can->pose.translation().z() - can->length / 2, top, 1e-6);
        EXPECT_LE(top, -0.03);  // below the base plane (ProblemFamilies.h says why)
        EXPECT_GE(scene.obstacles().size(), 2u + 3u);
        EXPECT_LE(scene.obstacles().size(), 2u + 8u);
        break;
      }
      case ProblemFamily::Shelf: {
        // Pointing horizontally into a compartment, 5-10 cm above a board.
        EXPECT_LT(std::abs(approach.z()), 1e-6);
        const Obstacle* back = find(scene, "shelf_back");
        const Obstacle* side = find(scene, "shelf_side_left");
        ASSERT_TRUE(back && side);
        const Eigen::Vector3d grasp = h * pandaGraspCentre();
        const Eigen::Vector3d inBack = back->pose.inverse() * grasp;
        EXPECT_LT(inBack.x(), 0.0);                           // in front of the back
        EXPECT_GT(inBack.x(), -side->size.x());               // behind the open front
        EXPECT_LT(std::abs(inBack.y()), back->size.y() / 2);  // between the sides
        EXPECT_GT(approach.dot(back->pose.linear().col(0)), std::cos(0.25) - 1e-9);
        bool aboveABoard = false;
        for (const Obstacle& o : scene.obstacles()) {
          if (o.id.rfind("shelf_board_", 0) != 0) continue;
          const double above = grasp.z() - (o.pose.translation().z() + o.size.z() / 2);
          aboveABoard = aboveABoard || (above > 0.05 - 1e-6 && above < 0.10 + 1e-6);
        }
        EXPECT_TRUE(aboveABoard);
        if (!p.heldObject.empty()) expectHeld(p);
        break;
      }
      case ProblemFamily::Box: {
        // Pointing down, the fingertips inside the walls and below the rim.
        EXPECT_GT(-approach.z(), 1 - 1e-9);
        EXPECT_TRUE(p.heldObject.empty());
        const Obstacle* bottom = find(scene, "box_bottom");
        const Obstacle* wall = find(scene, "box_wall_0");
        ASSERT_TRUE(bottom && wall);
        const Eigen::Vector3d tips = bottom->pose.inverse() * (h * pandaFingertips());
        const double t = bottom->size.z();
        EXPECT_LT(std::abs(tips.x()), bottom->size.x() / 2 - t);
        EXPECT_LT(std::abs(tips.y()), bottom->size.y() / 2 - t);
        EXPECT_GT(tips.z(), t / 2);
        const double rim = wall->pose.translation().z() + wall->size.z() / 2;
        EXPECT_LT((h * pandaFingertips()).z(), rim - 0.03 + 1e-6);
        break;
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Panda, ProblemFamilies,
                         testing::Values(ProblemFamily::Table, ProblemFamily::Shelf,
                                         ProblemFamily::Box),
                         familyName);

TEST(ProblemFamilyNames, ReadBackAndRefuseOthers) {
  for (const ProblemFamily f : {ProblemFamily::Table, ProblemFamily::Shelf, ProblemFamily::Box})
    EXPECT_EQ(parseProblemFamily(toString(f)), f);
  EXPECT_THROW(parseProblemFamily("kitchen"), Error);
}

// solveHandPose reaches a pose the robot has (the hand at a random
// configuration) from the ready pose, to its tolerance.
TEST(SolveHandPose, ReachesAReachablePose) {
  const RobotModel robot = test::panda();
  const int hand = robot.findLink("panda_hand");
  std::mt19937 rng(5);
  int reached = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::VectorXd truth = test::randomConfiguration(robot, rng);
    const Eigen::Isometry3d target = robot.forwardKinematics(truth)[hand];
    bool ok = false;
    for (int start = 0; start < 4 && !ok; ++start) {
      Eigen::VectorXd q = start == 0 ? pandaReadyPose() : test::randomConfiguration(robot, rng);
      ok = solveHandPose(robot, hand, Eigen::Isometry3d::Identity(), target, q);
      if (ok) {
        const Eigen::Isometry3d at = robot.forwardKinematics(q)[hand];
        EXPECT_LT((at.translation() - target.translation()).norm(), 1e-6);
        EXPECT_LT((at.linear() - target.linear()).norm(), 1e-6);
        EXPECT_TRUE(robot.withinLimits(q));
      }
    }
    reached += ok;
  }
  EXPECT_GE(reached, 18);
}
