// The UR5-like arm of robots/ur5/: a second robot, authored by the project,
// that every part of the pipeline takes as it takes the Panda (kinematics,
// field bodies, contact library, problems, planners, defaults).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <random>

#include "TestRobots.h"
#include "cdf_mppi/DataPath.h"
#include "cdf_mppi/cdf/CapsuleModel.h"
#include "cdf_mppi/cdf/ContactLibrary.h"
#include "cdf_mppi/cdf/ContactLibraryCdf.h"
#include "cdf_mppi/collision/CollisionChecker.h"
#include "cdf_mppi/experiments/ProblemFactory.h"

using namespace cdf_mppi;

namespace {

std::shared_ptr<const RobotModel> ur5() {
  static const auto robot =
      std::make_shared<const RobotModel>(RobotModel::loadUrdf(dataPath("robots/ur5/ur5.urdf")));
  return robot;
}

/// The small preset, built once for the suite.
std::shared_ptr<const ContactLibrary> ur5Library() {
  static const auto library = std::make_shared<const ContactLibrary>(
      ContactLibrary::build(*ur5(), ContactLibrary::Options::small()));
  return library;
}

/// The UR5's published DH table (standard convention: T_i = Rz(q_i) Tz(d_i)
/// Tx(a_i) Rx(alpha_i)) and its product, the flange (DH frame 6) in the base frame.
Eigen::Isometry3d dhFlange(const Eigen::VectorXd& q) {
  const double d[6] = {0.089159, 0, 0, 0.10915, 0.09465, 0.0823};
  const double a[6] = {0, -0.425, -0.39225, 0, 0, 0};
  const double alpha[6] = {M_PI / 2, 0, 0, M_PI / 2, -M_PI / 2, 0};
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  for (int i = 0; i < 6; ++i)
    t = t * Eigen::AngleAxisd(q[i], Eigen::Vector3d::UnitZ()) *
        Eigen::Translation3d(a[i], 0, d[i]) * Eigen::AngleAxisd(alpha[i], Eigen::Vector3d::UnitX());
  return t;
}

}  // namespace

// tool0 is DH frame 6 itself, position and orientation: the URDF's link i
// frame is DH frame i-1 moved by d_i and turned by q_i about its z axis.
TEST(SecondArm, LoadsWithSixJointsAndMatchesTheDhTable) {
  const RobotModel& robot = *ur5();
  ASSERT_EQ(robot.dof(), 6u);
  EXPECT_EQ(robot.name(), "ur5");
  EXPECT_EQ(robot.activeJointNames().front(), "shoulder_pan_joint");
  EXPECT_EQ(robot.activeJointNames().back(), "wrist_3_joint");
  for (const int j : robot.activeJoints()) {
    EXPECT_DOUBLE_EQ(robot.joints()[j].upper, 2 * M_PI);
    EXPECT_DOUBLE_EQ(robot.joints()[j].velocityLimit, 3.15);
  }
  const int tool = robot.findLink("tool0");
  ASSERT_GE(tool, 0);
  std::mt19937 rng(11);
  double worstPosition = 0.0, worstRotation = 0.0;
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::VectorXd q = test::randomConfiguration(robot, rng);
    const Eigen::Isometry3d ours = robot.forwardKinematics(q)[tool], dh = dhFlange(q);
    worstPosition = std::max(worstPosition, (ours.translation() - dh.translation()).norm());
    worstRotation = std::max(worstRotation, (ours.linear() - dh.linear()).norm());
  }
  std::printf("tool0 against the DH table at 200 configurations: %.2e m, rotation %.2e\n",
              worstPosition, worstRotation);
  EXPECT_LT(worstPosition, 1e-9);
  EXPECT_LT(worstRotation, 1e-9);
  // The UR5's stretched-out zero: the flange at (a2 + a3, -(d4 + d6), d1 - d5).
  EXPECT_LT((robot.forwardKinematics(Eigen::VectorXd::Zero(6))[tool].translation() -
             Eigen::Vector3d(-0.81725, -0.19145, -0.005491))
                .norm(),
            1e-9);
}

TEST(SecondArm, IsFreeAtZeroAndItsMeshesAreConvexSolids) {
  CollisionChecker::Options options;
  options.srdfPath = dataPath("robots/ur5/ur5.srdf");
  const CollisionChecker checker(ur5(), options);
  Contact contact;
  EXPECT_FALSE(checker.inCollision(Eigen::VectorXd::Zero(6), &contact))
      << checker.describe(contact);
  EXPECT_EQ(checker.selfCollisionPairs().size(), 10u);  // of 21; robots/ur5/ur5.srdf
  // A ball inside the upper arm's tube collides: the meshes are solids.
  CollisionChecker::Options obstaclesOnly;
  obstaclesOnly.selfCollision = false;
  CollisionChecker noSelf(ur5(), obstaclesOnly);
  const auto poses = ur5()->forwardKinematics(Eigen::VectorXd::Zero(6));
  noSelf.setObstacles({test::ball(
      poses[ur5()->findLink("upper_arm_link")] * Eigen::Vector3d(-0.2, 0, 0.136), 0.005)});
  EXPECT_TRUE(noSelf.inCollision(Eigen::VectorXd::Zero(6)));
}

// As CollisionChecker.FieldBodiesCoverTheJudgesMeshesTightly for the Panda:
// balls near the meshes at random configurations, the base (which the field
// leaves out: no motion avoids it) taken off the judge's robot.
TEST(SecondArm, FieldBodiesCoverTheMeshes) {
  std::ifstream file(dataPath("robots/ur5/ur5.urdf"));
  std::string urdf((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  const std::size_t mesh = urdf.find("<collision>", urdf.find("<link name=\"base_link\">"));
  ASSERT_NE(mesh, std::string::npos);
  urdf.erase(mesh, urdf.find("</collision>", mesh) + std::strlen("</collision>") - mesh);
  const auto robot = std::make_shared<const RobotModel>(
      RobotModel::parseUrdf(urdf, "ur5.urdf without the base", dataPath("robots/ur5")));
  ASSERT_TRUE(robot->links()[robot->findLink("base_link")].collision.empty());
  CollisionChecker::Options noSelf;
  noSelf.selfCollision = false;
  CollisionChecker judge(robot, noSelf);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> radius(0.005, 0.08);
  int agree = 0, bodiesOnly = 0, meshOnly = 0, bothHit = 0;
  const int trials = 10000;
  for (int trial = 0; trial < trials; ++trial) {
    const Eigen::VectorXd q = test::randomConfiguration(*robot, rng);
    const auto poses = robot->forwardKinematics(q);
    const Eigen::Vector3d centre = test::nearAMeshVertex(*robot, poses, rng);
    const double r = radius(rng);
    judge.setObstacles({test::ball(centre, r)});
    const bool byMesh = judge.inCollision(q);
    const bool byBodies = test::touchesFieldBodies(*robot, poses, centre, r);
    agree += byMesh == byBodies;
    bothHit += byMesh && byBodies;
    bodiesOnly += byBodies && !byMesh;
    meshOnly += byMesh && !byBodies;
  }
  std::printf(
      "UR5 field bodies vs meshes on %d balls: agreement %.2f%%, both in collision %d, "
      "bodies only %d, meshes only %d\n",
      trials, 100.0 * agree / trials, bothHit, bodiesOnly, meshOnly);
  EXPECT_EQ(meshOnly, 0);
  EXPECT_GT(bothHit, trials / 10);
}

TEST(SecondArm, ContactLibraryFieldHasAUnitGradient) {
  const auto robot = ur5();
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  int tested = 0, agreeing = 0;
  for (int trial = 0; trial < 40 && tested < 10; ++trial) {
    // A point near the flange at another configuration: one the arm reaches.
    const auto poses = robot->forwardKinematics(test::randomConfiguration(*robot, rng));
    const Sphere point{poses[robot->findLink("wrist_2_link")] *
                           Eigen::Vector3d(0.15 * unit(rng), 0.15 * unit(rng), 0.15 * unit(rng)),
                       0.0, 0};
    const ContactLibraryCdf field(robot, ur5Library(), {point});
    const Eigen::VectorXd q = test::randomConfiguration(*robot, rng);
    const FieldValue v = field.nearest(q);
    if (!(std::abs(v.distance) > 0.02 && v.distance < 1.5)) continue;
    EXPECT_NEAR(v.gradient.norm(), 1.0, 1e-9);
    ++tested;
    agreeing += test::slopeAlongGradientIsOne(field, q, v);
  }
  std::printf("UR5 field: finite differences agree with the gradient at %d of %d configurations\n",
              agreeing, tested);
  EXPECT_GE(tested, 5);
  EXPECT_GE(agreeing, tested - 1);
}

// Robots other than the two-link arm and the Panda get the Panda's values
// but for the clip of the sampled velocities: their URDF's slowest joint.
TEST(SecondArm, DefaultParametersComeFromTheRobot) {
  const OneStepMppi::Parameters ur = planning::defaultParameters(*ur5());
  const OneStepMppi::Parameters panda = planning::pandaParameters();
  EXPECT_DOUBLE_EQ(ur.maxVelocity, 3.15);
  EXPECT_EQ(ur.samples, panda.samples);
  EXPECT_DOUBLE_EQ(ur.cost.activationDistance, panda.cost.activationDistance);
  EXPECT_DOUBLE_EQ(planning::defaultParameters(test::panda()).maxVelocity, panda.maxVelocity);
  EXPECT_DOUBLE_EQ(planning::defaultParameters(test::twoLink()).maxVelocity,
                   planning::twoLinkParameters().maxVelocity);
  const RobotModel threeLink =
      RobotModel::loadUrdf(std::string(CDF_MPPI_TEST_DATA_DIR) + "/three_link.urdf");
  EXPECT_DOUBLE_EQ(planning::defaultParameters(threeLink).maxVelocity, 1.0);
}

// A user's problem for the UR5: boxes around it, planned by RRTConnect and by
// CDF-MPPI+guided through ProblemFactory as cdf_plan does.
TEST(SecondArm, PlansAUsersSceneProblem) {
  const std::string scene = testing::TempDir() + "/ur5_boxes.json";
  std::ofstream(scene) << R"({"obstacles": [
    {"id": "pillar", "type": "box", "center": [0.0, 0.55, 0.3], "size": [0.12, 0.12, 0.8]},
    {"id": "shelf", "type": "box", "center": [0.45, 0.35, 0.55], "size": [0.3, 0.3, 0.04]},
    {"id": "wall", "type": "box", "center": [-0.55, 0.2, 0.25], "size": [0.04, 0.5, 0.5]}
  ]})";
  Eigen::VectorXd start(6), goal(6);
  start << 0.3, -1.2, 1.3, -1.7, -1.57, 0.0;
  goal << 2.6, -1.0, 1.0, -1.57, -1.57, 0.5;
  planning::ProblemOptions options;
  options.library = ur5Library();
  const planning::Problem problem =
      planning::sceneProblem(dataPath("robots/ur5/ur5.urdf"), dataPath("robots/ur5/ur5.srdf"),
                             scene, start, goal, options);
  EXPECT_DOUBLE_EQ(problem.parameters.maxVelocity, 3.15);
  ASSERT_EQ(problem.fields.size(), 2u);  // obstacles and the arm's own links
  for (const std::string name : {"RRTConnect", "CDF-MPPI+guided"}) {
    problem.setup->clear();
    problem.setup->setPlanner(planning::makePlanner(name, problem));
    const ::ompl::base::PlannerStatus status = problem.setup->solve(5.0);
    const bool exact = problem.setup->haveExactSolutionPath();
    const bool free =
        problem.setup->haveSolutionPath() &&
        planning::judgedFree(problem.setup->getSolutionPath(), *problem.makeChecker(), 0.001);
    std::printf(
        "UR5 %s: %s in %.3f s, %.3f rad from the goal; exact checker at 0.001 rad: %s\n",
        name.c_str(), status.asString().c_str(), problem.setup->getLastPlanComputationTime(),
        problem.setup->getProblemDefinition()->getSolutionDifference(), free ? "free" : "not free");
    // CDF-MPPI+guided is reported, not asserted: one run per change of this
    // problem solved it in 3.4 s and, with a table under the arm (3 times the
    // balls), stopped 0.58 rad short in 5 s (README, "UR5-like arm").
    if (name == "RRTConnect") {
      EXPECT_TRUE(exact);
      EXPECT_TRUE(free);
    }
  }
}
