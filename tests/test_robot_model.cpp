#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>

#include "TestRobots.h"
#include "cdf_mppi/Error.h"
#include "cdf_mppi/robot/KinematicChain.h"
#include "cdf_mppi/robot/RobotModel.h"

using namespace cdf_mppi;

namespace {

Eigen::Vector3d toolPosition(const RobotModel& robot, const Eigen::VectorXd& q) {
  return robot.forwardKinematics(q)[robot.tipLink()].translation();
}

}  // namespace

TEST(RobotModel, TwoLinkKnownPoses) {
  const RobotModel robot = test::twoLink();
  ASSERT_EQ(robot.dof(), 2u);
  EXPECT_EQ(robot.links()[robot.tipLink()].name, "tool");
  EXPECT_NEAR(robot.lowerLimits()[0], -M_PI, 1e-12);
  EXPECT_NEAR(robot.upperLimits()[1], M_PI, 1e-12);
  EXPECT_TRUE(toolPosition(robot, Eigen::Vector2d(0, 0)).isApprox(Eigen::Vector3d(4, 0, 0), 1e-12));
  EXPECT_LT((toolPosition(robot, Eigen::Vector2d(M_PI / 2, 0)) - Eigen::Vector3d(0, 4, 0)).norm(),
            1e-12);
  // Elbow at (2, 0), forearm pointing up.
  EXPECT_LT((toolPosition(robot, Eigen::Vector2d(0, M_PI / 2)) - Eigen::Vector3d(2, 2, 0)).norm(),
            1e-12);
}

TEST(RobotModel, PandaChainAndLimits) {
  const RobotModel robot = test::panda();
  ASSERT_EQ(robot.dof(), 7u);
  EXPECT_EQ(robot.activeJointNames().front(), "panda_joint1");
  EXPECT_EQ(robot.activeJointNames().back(), "panda_joint7");
  EXPECT_DOUBLE_EQ(robot.lowerLimits()[3], -3.1416);
  EXPECT_DOUBLE_EQ(robot.upperLimits()[5], 3.8223);
  // Link k moves with joints 1..k only.
  const int link4 = robot.findLink("panda_link4");
  EXPECT_EQ(robot.lastMovingJoint(link4), 3);
  EXPECT_FALSE(robot.jointMovesLink(4, link4));
  EXPECT_EQ(robot.lastMovingJoint(robot.findLink("panda_link0")), -1);
}

TEST(RobotModel, PandaForwardKinematicsMatchesReference) {
  testing::internal::CaptureStderr();  // the reference's missing visual meshes
  std::mt19937 rng(7);
  double worst = 0.0;
  for (const double opening : {0.0, 0.013, 0.04}) {
    const RobotModel ours = test::panda(opening);
    const RobotModel reference = test::referencePanda(opening);
    ASSERT_EQ(ours.dof(), 7u);
    ASSERT_EQ(reference.dof(), 7u);
    for (int trial = 0; trial < 100; ++trial) {
      const Eigen::VectorXd q = test::randomConfiguration(ours, rng);
      const auto a = ours.forwardKinematics(q);
      const auto b = reference.forwardKinematics(q);
      int compared = 0;
      for (std::size_t i = 0; i < ours.links().size(); ++i) {
        const std::string& name = ours.links()[i].name;
        const int j = reference.findLink(name == "panda_link0" ? "base_link" : name);
        if (j < 0) continue;
        worst = std::max(worst, (a[i].matrix() - b[j].matrix()).cwiseAbs().maxCoeff());
        ++compared;
      }
      ASSERT_GE(compared, 12);  // link0..8, hand and both fingers
    }
  }
  testing::internal::GetCapturedStderr();
  EXPECT_LT(worst, 1e-9);
}

TEST(RobotModel, PandaFingersAreHeldOpenUnlessTold) {
  const RobotModel open = test::panda();
  ASSERT_EQ(open.dof(), 7u);  // the finger joints are held, not planned
  const Joint& finger = open.joints()[open.findJoint("panda_finger_joint1")];
  EXPECT_EQ(finger.type, Joint::Type::Prismatic);
  EXPECT_DOUBLE_EQ(finger.heldValue, 0.04);
  // The fingers' frames are 2 x opening apart, along the hand's y axis.
  const auto gap = [](const RobotModel& robot) {
    const auto poses = robot.forwardKinematics(Eigen::VectorXd::Zero(7));
    return (poses[robot.findLink("panda_leftfinger")].translation() -
            poses[robot.findLink("panda_rightfinger")].translation())
        .norm();
  };
  EXPECT_NEAR(gap(open), 0.08, 1e-12);
  EXPECT_NEAR(gap(test::panda(0.01)), 0.02, 1e-12);
  EXPECT_NE(open.hash(), test::panda(0.01).hash());  // a cached field is per opening
}

TEST(RobotModel, HeldJointsAreCheckedAndNamed) {
  const auto refusal = [](const std::string& joint, double value) {
    RobotModel::LoadOptions options;
    options.heldJointValues[joint] = value;
    try {
      RobotModel::loadUrdf(dataPath("robots/panda/panda.urdf"), options);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string wide = refusal("panda_finger_joint1", 0.05);
  EXPECT_NE(wide.find("panda.urdf"), std::string::npos) << wide;
  EXPECT_NE(wide.find("'panda_finger_joint1': value 0.05 is outside its limits [0, 0.04]"),
            std::string::npos)
      << wide;
  EXPECT_NE(refusal("panda_finger_joint2", 0.01).find("mimics 'panda_finger_joint1'"),
            std::string::npos);
  EXPECT_NE(refusal("no_such_joint", 0.0).find("'no_such_joint' is not a joint"),
            std::string::npos);
  EXPECT_NE(refusal("panda_joint8", 0.0).find("'panda_joint8' is fixed"), std::string::npos);
  // A held joint of the chain leaves it: six joints planned, the fourth held.
  RobotModel::LoadOptions options;
  options.heldJointValues["panda_joint4"] = -1.5;
  const RobotModel six = RobotModel::loadUrdf(dataPath("robots/panda/panda.urdf"), options);
  ASSERT_EQ(six.dof(), 6u);
  EXPECT_EQ(six.activeJointNames()[3], "panda_joint5");
}

TEST(RobotModel, OpenOrEmptyCollisionMeshesAreRefusedNamingTheFile) {
  const std::string dir = testing::TempDir();
  // A tetrahedron with one face missing, and a file with no triangle at all.
  std::ofstream(dir + "/open.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n"
                                      "f 1 3 2\nf 1 2 4\nf 2 3 4\n";
  std::ofstream(dir + "/points.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
  for (const std::string file : {"open.obj", "points.obj"}) {
    const std::string xml = R"(<robot name="m"><link name="base"/>
      <joint name="j" type="revolute"><parent link="base"/><child link="arm"/>
        <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
      <link name="arm"><collision><geometry><mesh filename=")" +
                            file + R"("/></geometry></collision></link></robot>)";
    try {
      RobotModel::parseUrdf(xml, "m.urdf", dir);
      ADD_FAILURE() << file << ": no error";
    } catch (const Error& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("m.urdf: link 'arm'"), std::string::npos) << what;
      EXPECT_NE(what.find(file), std::string::npos) << what;
      const bool reason = file == "open.obj" ? what.find("is not closed") != std::string::npos
                                             : what.find("no faces") != std::string::npos;
      EXPECT_TRUE(reason) << what;
    }
  }
}

TEST(RobotModel, JacobianMatchesFiniteDifferences) {
  std::mt19937 rng(3);
  for (const RobotModel& robot : {test::twoLink(), test::panda()}) {
    for (int trial = 0; trial < 50; ++trial) {
      const Eigen::VectorXd q = test::randomConfiguration(robot, rng);
      const auto poses = robot.forwardKinematics(q);
      const int link = static_cast<int>(rng() % robot.links().size());
      const Eigen::Vector3d local(0.05, -0.02, 0.1);
      const Eigen::Matrix3Xd jacobian = robot.pointJacobian(poses, link, poses[link] * local);
      const double h = 1e-6;
      for (std::size_t j = 0; j < robot.dof(); ++j) {
        Eigen::VectorXd qp = q, qm = q;
        qp[j] += h;
        qm[j] -= h;
        const Eigen::Vector3d fd = (robot.forwardKinematics(qp)[link] * local -
                                    robot.forwardKinematics(qm)[link] * local) /
                                   (2 * h);
        EXPECT_LT((fd - jacobian.col(j)).norm(), 1e-7) << robot.name() << " joint " << j;
      }
    }
  }
}

TEST(RobotModel, ReferencePandaLoadsRealMeshesAndWarnsAboutVisuals) {
  testing::internal::CaptureStderr();
  const RobotModel reference = test::referencePanda();
  const std::string log = testing::internal::GetCapturedStderr();
  EXPECT_NE(log.find("visual mesh 'package://meshes/visual/link1.obj' not found"),
            std::string::npos)
      << log;
  const Link& link3 = reference.links()[reference.findLink("panda_link3")];
  ASSERT_EQ(link3.collision.size(), 1u);
  ASSERT_EQ(link3.collision[0].shape.type, Shape::Type::Mesh);
  EXPECT_GT(link3.collision[0].shape.mesh->triangles.size(), 100u);
}

TEST(RobotModel, DefaultTipIsTheLongestChain) {
  // Without a tip or held joints, the reference Panda's longest chain ends in
  // a finger (its prismatic joint is the eighth movable joint).
  testing::internal::CaptureStderr();
  RobotModel::LoadOptions options;
  options.requireClosedMeshes = false;
  const RobotModel reference =
      RobotModel::loadUrdf(std::string(CDF_MPPI_REFERENCE_DIR) + "/panda/panda.urdf", options);
  testing::internal::GetCapturedStderr();
  EXPECT_EQ(reference.dof(), 8u);
  EXPECT_EQ(reference.links()[reference.tipLink()].name, "panda_leftfinger");
}

TEST(RobotModel, MalformedUrdfNamesTheFile) {
  try {
    RobotModel::parseUrdf("<robot name='x'><link name='a'/><joint name='j' type='revolute'>",
                          "broken.urdf", ".");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("broken.urdf: malformed URDF"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(RobotModel::loadUrdf("/nonexistent/robot.urdf"), Error);
}

TEST(RobotModel, MissingCollisionMeshIsAnErrorNamingIt) {
  const std::string xml = R"(<robot name="m">
    <link name="base"/>
    <joint name="j" type="revolute"><parent link="base"/><child link="arm"/>
      <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
    <link name="arm"><collision><geometry><mesh filename="package://nothing/here.stl"/></geometry>
    </collision></link></robot>)";
  try {
    RobotModel::parseUrdf(xml, "mesh.urdf", "/tmp");
    FAIL() << "no error";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("mesh.urdf"), std::string::npos) << what;
    EXPECT_NE(what.find("link 'arm'"), std::string::npos) << what;
    EXPECT_NE(what.find("package://nothing/here.stl"), std::string::npos) << what;
  }
}

TEST(RobotModel, CorruptMeshFileIsAnError) {
  const std::string dir = testing::TempDir();
  std::ofstream(dir + "/garbage.stl") << "this is not a mesh";
  const std::string xml = R"(<robot name="m"><link name="base"/>
    <joint name="j" type="revolute"><parent link="base"/><child link="arm"/>
      <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
    <link name="arm"><collision><geometry><mesh filename="garbage.stl"/></geometry>
    </collision></link></robot>)";
  try {
    RobotModel::parseUrdf(xml, "corrupt.urdf", dir);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("garbage.stl"), std::string::npos) << e.what();
  }
}

TEST(RobotModel, NegativeCollisionRadiusIsAnError) {
  const std::string xml = R"(<robot name="m"><link name="base"/>
    <joint name="j" type="revolute"><parent link="base"/><child link="arm"/>
      <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
    <link name="arm"><collision><geometry><sphere radius="-0.1"/></geometry></collision></link>
    </robot>)";
  EXPECT_THROW(RobotModel::parseUrdf(xml, "radius.urdf", "."), Error);
}

TEST(RobotModel, BadConfigurationsAreRejectedWithTheirJoint) {
  const RobotModel robot = test::panda();
  Eigen::VectorXd q = Eigen::VectorXd::Zero(7);
  q[3] = -1.0;
  EXPECT_NO_THROW(robot.validateConfiguration(q, "start"));
  Eigen::VectorXd nan = q;
  nan[2] = std::nan("");
  try {
    robot.validateConfiguration(nan, "start");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("panda_joint3"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("not finite"), std::string::npos) << e.what();
  }
  Eigen::VectorXd outside = q;
  outside[1] = 2.0;
  try {
    robot.validateConfiguration(outside, "goal");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("goal: joint 'panda_joint2' value 2"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(robot.validateConfiguration(Eigen::VectorXd::Zero(6), "q"), Error);
  EXPECT_FALSE(robot.withinLimits(outside));
  EXPECT_TRUE(robot.withinLimits(robot.clampToLimits(outside)));
}

TEST(RobotModel, HashTellsRobotsApart) {
  EXPECT_EQ(test::panda().hash(), test::panda().hash());
  EXPECT_NE(test::panda().hash(), test::twoLink().hash());
}

TEST(KinematicChain, MatchesRobotModelAndItsJacobians) {
  std::mt19937 rng(13);
  for (const RobotModel& robot : {test::twoLink(), test::panda()}) {
    const KinematicChain chain(robot);
    ASSERT_EQ(chain.dof(), static_cast<int>(robot.dof()));
    KinematicChain::Frame frames[KinematicChain::kMaxJoints];
    for (int trial = 0; trial < 50; ++trial) {
      const Eigen::VectorXd q = test::randomConfiguration(robot, rng);
      const auto poses = robot.forwardKinematics(q);
      chain.forward(q.data(), chain.dof() - 1, frames);
      for (std::size_t l = 0; l < robot.links().size(); ++l) {
        const int j = robot.lastMovingJoint(static_cast<int>(l));
        if (j < 0) continue;
        Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
        pose.linear() = frames[j].rotation;
        pose.translation() = frames[j].origin;
        pose = pose * chain.linkOffset(static_cast<int>(l));
        ASSERT_LT((pose.matrix() - poses[l].matrix()).cwiseAbs().maxCoeff(), 1e-12) << robot.name();
      }
      const int last = chain.dof() - 1;
      const Eigen::Vector3d point = frames[last] * Eigen::Vector3d(0.03, 0.02, -0.05);
      double jacobian[3 * KinematicChain::kMaxJoints];
      chain.pointJacobian(frames, last, point, jacobian);
      const Eigen::Matrix3Xd reference = robot.pointJacobian(poses, robot.tipLink(), point);
      for (int k = 0; k <= last; ++k)
        ASSERT_LT((Eigen::Vector3d(jacobian + 3 * k) - reference.col(k)).norm(), 1e-12);
    }
  }
}

// The robot as the field sees it, for the exact checker: each capsule a
// cylinder capped by two balls, at the capsule's ends and of its radius.
TEST(RobotModel, FieldBodiesBecomeCollisionGeometryOnRequest) {
  const RobotModel robot = test::panda();
  const RobotModel bodies = robot.withFieldBodiesAsCollision();
  EXPECT_NE(robot.hash(), bodies.hash());
  for (std::size_t l = 0; l < robot.links().size(); ++l) {
    const auto& capsules = robot.links()[l].fieldBodies;
    const auto& shapes = bodies.links()[l].collision;
    if (capsules.empty()) {
      EXPECT_EQ(shapes.size(), robot.links()[l].collision.size());
      continue;
    }
    ASSERT_EQ(shapes.size(), 3 * capsules.size()) << robot.links()[l].name;
    for (std::size_t k = 0; k < capsules.size(); ++k) {
      const Capsule& c = capsules[k];
      EXPECT_LT((shapes[3 * k].pose.translation() - c.a).norm(), 1e-12);
      EXPECT_LT((shapes[3 * k + 1].pose.translation() - c.b).norm(), 1e-12);
      const PlacedShape& cylinder = shapes[3 * k + 2];
      EXPECT_NEAR(cylinder.shape.length, (c.b - c.a).norm(), 1e-12);
      EXPECT_NEAR(cylinder.shape.radius, c.radius, 1e-12);
      EXPECT_LT((cylinder.pose * Eigen::Vector3d(0, 0, cylinder.shape.length / 2) - c.b).norm(),
                1e-9);
    }
  }
}

// A rounded cylinder's distance at random points: its core point lies in
// the core, the distance is the core point's less the radius, the normal is
// the finite-difference gradient and leads to the surface. Its volume is
// what random points find; its enclosing polytope holds it and stands no
// more than 0.6 % of its width out; support and farthestFrom bound what
// its surface reaches.
TEST(Capsule, RoundedCylinderDistanceVolumeAndPolytope) {
  const Eigen::Vector3d a(0.1, -0.2, 0.05);
  const Capsule c{a, a + Eigen::Vector3d(0.3, 0.1, -0.2), 0.02, -1, 0.05};
  const double width = c.outerRadius();
  const ConvexSolid polytope =
      ConvexSolid::mesh(c.enclosingPolytope(), Eigen::Isometry3d::Identity());
  ASSERT_FALSE(polytope.normals.empty());
  for (const Eigen::Vector3d& v : polytope.vertices) {
    EXPECT_GE(c.signedDistance(v), -1e-12);
    EXPECT_LE(c.signedDistance(v), 0.006 * width);
  }
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> x(-0.1, 0.5), y(-0.4, 0.1), z(-0.25, 0.2);
  const Eigen::Vector3d e[3] = {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(),
                                Eigen::Vector3d::UnitZ()};
  int inside = 0, insideCore = 0;
  const int count = 200000;
  const Eigen::Vector3d axis = (c.b - c.a).normalized();
  for (int k = 0; k < count; ++k) {
    const Eigen::Vector3d p(x(rng), y(rng), z(rng));
    Eigen::Vector3d core, n;
    const double d = c.signedDistance(p, &core, &n);
    inside += d < 0;
    if (k % 20 != 0) continue;
    insideCore += d < -c.radius;
    EXPECT_NEAR(n.norm(), 1.0, 1e-12);
    const double t = (core - c.a).dot(axis);
    EXPECT_GE(t, -1e-12);
    EXPECT_LE(t, (c.b - c.a).norm() + 1e-12);
    EXPECT_LE((core - c.a - t * axis).norm(), c.disc + 1e-12);
    if (d > -c.radius) {
      EXPECT_NEAR((p - core).norm() - c.radius, d, 1e-12);
    }
    const Eigen::Vector3d surface = p - d * n;
    EXPECT_NEAR(c.signedDistance(surface), 0.0, 1e-9);
    EXPECT_LE(polytope.planeDistance(surface), 1e-9);
    EXPECT_LE(surface.dot(e[k % 3]), c.support(e[k % 3]) + 1e-12);
    EXPECT_LE(surface.norm(), c.farthestFrom(Eigen::Vector3d::Zero()) + 1e-12);
    const double h = 1e-7;
    Eigen::Vector3d fd;
    for (int i = 0; i < 3; ++i)
      fd[i] = (c.signedDistance(p + h * e[i]) - c.signedDistance(p - h * e[i])) / (2 * h);
    // Away from the medial set, where the nearest face changes.
    if ((fd - n).norm() > 1e-4) {
      EXPECT_LT(d, -c.radius) << "at " << p.transpose();
    }
  }
  EXPECT_GT(insideCore, 0);
  const double box = 0.6 * 0.5 * 0.45;
  EXPECT_NEAR(box * inside / count, c.volume(), 0.02 * c.volume());
  double farthest = 0.0;
  for (const Eigen::Vector3d& v : polytope.vertices)
    farthest = std::max(farthest, v.norm());
  EXPECT_LE(c.farthestFrom(Eigen::Vector3d::Zero()), farthest + 1e-12);
  EXPECT_GE(c.farthestFrom(Eigen::Vector3d::Zero()), farthest - 0.006 * width);
}

// A bodies file whose rounded cylinder has a negative disc, or a disc
// without an axis, is refused naming the link and the body.
TEST(RobotModel, BadRoundedCylindersAreRefusedNamingTheLink) {
  const std::string file = ::testing::TempDir() + "bad_bodies.yaml";
  for (const std::string& body : {std::string("[0, 0, 0, 0, 0, 0.1, 0.1, -0.01]"),
                                  std::string("[0, 0, 0, 0, 0, 0, 0.1, 0.02]")}) {
    std::ofstream(file) << "shoulder_link:\n  - " << body << "\n";
    RobotModel::LoadOptions options;
    options.fieldBodies = file;
    const std::string message =
        test::messageOf([&] { RobotModel::loadUrdf(dataPath("robots/ur5/ur5.urdf"), options); });
    EXPECT_NE(message.find("shoulder_link' capsule 0"), std::string::npos) << message;
    EXPECT_TRUE(message.find("disc >= 0") != std::string::npos ||
                message.find("needs an axis") != std::string::npos)
        << message;
  }
}
