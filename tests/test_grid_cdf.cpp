#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <random>

#include "TestRobots.h"
#include "cdf_mppi/Error.h"
#include "cdf_mppi/cdf/GridCdf.h"
#include "cdf_mppi/collision/CollisionChecker.h"

using namespace cdf_mppi;

namespace {

std::shared_ptr<const RobotModel> twoLinkRobot() {
  static const auto robot = std::make_shared<const RobotModel>(test::twoLink());
  return robot;
}

/// The paper's two circles, as balls in the arm's plane.
std::vector<Sphere> paperCircles() {
  return {{Eigen::Vector3d(2.3, -2.3, 0), 0.3, 0}, {Eigen::Vector3d(0.0, 2.45, 0), 0.3, 1}};
}

/// The exact checker of the arm against paperCircles().
std::unique_ptr<CollisionChecker> paperCirclesChecker(
    const std::shared_ptr<const RobotModel>& robot) {
  auto checker = std::make_unique<CollisionChecker>(robot);
  checker->setObstacles(
      {{Shape::sphere(0.3), Eigen::Isometry3d(Eigen::Translation3d(2.3, -2.3, 0)), "a"},
       {Shape::sphere(0.3), Eigen::Isometry3d(Eigen::Translation3d(0, 2.45, 0)), "b"}});
  return checker;
}

/// `count` balls of radius 0.1 to 0.4 m within the arm's reach (links of 2 m).
std::vector<Sphere> randomBalls(std::mt19937& rng, int count) {
  std::uniform_real_distribution<double> angle(-M_PI, M_PI), reach(1.2, 3.2), size(0.1, 0.4);
  std::vector<Sphere> balls;
  for (int k = 0; k < count; ++k) {
    const double a = angle(rng), r = reach(rng);
    balls.push_back({Eigen::Vector3d(r * std::cos(a), r * std::sin(a), 0), size(rng), k});
  }
  return balls;
}

/// Brute-force contact set: along every line q1 = const and q2 = const of an
/// m x m grid, each sign change of the clearance, located by bisection.
std::vector<Eigen::Vector2d> denseContacts(const GridCdf& field, const Sphere& ball, int m) {
  const double lo = -M_PI, h = 2 * M_PI / (m - 1);
  std::vector<Eigen::Vector2d> points;
  for (int axis = 0; axis < 2; ++axis) {
    for (int line = 0; line < m; ++line) {
      Eigen::VectorXd a(2), b(2);
      double ga = 0.0;
      for (int k = 0; k < m; ++k) {
        b[axis] = lo + k * h;
        b[1 - axis] = lo + line * h;
        const double gb = field.clearance(b, ball);
        if (k > 0 && (ga > 0) != (gb > 0)) {
          Eigen::VectorXd x = a, y = b;
          for (int it = 0; it < 50; ++it) {
            const Eigen::VectorXd mid = (x + y) / 2;
            ((field.clearance(mid, ball) > 0) == (ga > 0) ? x : y) = mid;
          }
          points.emplace_back((x + y) / 2);
        }
        a = b;
        ga = gb;
      }
    }
  }
  return points;
}

}  // namespace

TEST(GridCdf, AgreesWithBruteForce) {
  const GridCdf field(twoLinkRobot(), paperCircles(), 512);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI);
  double worstAbove = 0.0, worstBelow = 0.0;
  int inside = 0;
  for (std::size_t o = 0; o < field.obstacles().size(); ++o) {
    const auto contacts = denseContacts(field, field.obstacles()[o], 1500);
    ASSERT_GT(contacts.size(), 1000u);
    for (int trial = 0; trial < 300; ++trial) {
      const Eigen::VectorXd q = Eigen::Vector2d(angle(rng), angle(rng));
      double brute = std::numeric_limits<double>::infinity();
      for (const auto& p : contacts)
        brute = std::min(brute, (q - p).norm());
      if (field.clearance(q, field.obstacles()[o]) < 0) brute = -brute, ++inside;
      const double value = field.evaluate(q, o).distance;
      // The dense set samples the curve, so it can only overestimate |f|.
      worstAbove = std::max(worstAbove, std::abs(value) - std::abs(brute));
      worstBelow = std::max(worstBelow, std::abs(brute) - std::abs(value));
      EXPECT_EQ(value > 0, brute > 0) << q.transpose();
    }
  }
  std::printf(
      "grid CDF (512 nodes/joint) vs dense brute force on 600 draws (%d inside): "
      "field above by at most %.2e rad, below by at most %.2e rad\n",
      inside, worstAbove, worstBelow);
  // Where the nearest contact is a corner of the collision region (two
  // links' contact curves meeting), the projection onto one curve is refused
  // and the value is that of the nearest grid crossing.
  EXPECT_LT(worstAbove, 1e-3);
  EXPECT_LT(worstBelow, 5e-3);  // what the brute force's own sampling allows
  EXPECT_GT(inside, 5);
}

TEST(GridCdf, GradientIsUnitAndMatchesFiniteDifferences) {
  const GridCdf field(twoLinkRobot(), paperCircles(), 512);
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> angle(-3.0, 3.0);
  int tested = 0, agreeing = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const Eigen::VectorXd q = Eigen::Vector2d(angle(rng), angle(rng));
    const FieldValue v = field.nearest(q);
    ASSERT_NEAR(v.gradient.norm(), 1.0, 1e-9);
    if (std::abs(v.distance) < 0.05) continue;
    const double h = 1e-5;
    Eigen::Vector2d fd;
    for (int k = 0; k < 2; ++k) {
      Eigen::VectorXd e = Eigen::Vector2d::Zero();
      e[k] = h;
      fd[k] = (field.nearest(q + e).distance - field.nearest(q - e).distance) / (2 * h);
    }
    ++tested;
    // Away from the medial set (where two contacts tie) the two agree.
    agreeing += std::abs(fd.norm() - 1.0) < 1e-3 && fd.dot(v.gradient) / fd.norm() > 0.999;
  }
  EXPECT_GT(tested, 200);
  EXPECT_GT(agreeing, 0.97 * tested) << agreeing << " of " << tested;
}

TEST(GridCdf, SignMatchesTheExactChecker) {
  const auto robot = twoLinkRobot();
  const GridCdf field(robot, paperCircles(), 256);
  const auto checker = paperCirclesChecker(robot);
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI);
  for (int trial = 0; trial < 2000; ++trial) {
    const Eigen::VectorXd q = Eigen::Vector2d(angle(rng), angle(rng));
    const double d = field.nearest(q).distance;
    if (std::abs(d) < 1e-6) continue;
    EXPECT_EQ(d < 0, checker->inCollision(q)) << q.transpose() << " field " << d;
  }
}

// collisionDepth's certified radius, read from the grid without a query far
// from contact, never reaches a configuration the exact checker calls in
// collision; the depth is the field's where q collides.
TEST(GridCdf, CertifiedRadiusOfCollisionDepthIsFree) {
  const auto robot = twoLinkRobot();
  const GridCdf field(robot, paperCircles(), 256);
  const auto checker = paperCirclesChecker(robot);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI), unit(-1.0, 1.0);
  int certifiedSome = 0;
  for (int trial = 0; trial < 500; ++trial) {
    const Eigen::VectorXd q = Eigen::Vector2d(angle(rng), angle(rng));
    double radius = -1.0;
    FieldWorkspace ws = field.makeWorkspace();
    const double depth = field.collisionDepth(q, ws, &radius);
    EXPECT_NEAR(depth, std::min(0.0, field.nearest(q).distance), 1e-9) << q.transpose();
    ASSERT_GE(radius, 0.0);
    if (radius > 0) ++certifiedSome;
    for (int k = 0; k < 20 && radius > 0; ++k) {
      Eigen::Vector2d step(unit(rng), unit(rng));
      // Clamped into the limits: still within the radius of q (the box is convex).
      const Eigen::VectorXd p =
          (q + radius * unit(rng) * step.normalized()).cwiseMax(-M_PI).cwiseMin(M_PI);
      EXPECT_FALSE(checker->inCollision(p)) << q.transpose() << " radius " << radius;
    }
  }
  EXPECT_GT(certifiedSome, 250);  // the test certifies something
}

// nearest() skips the balls whose grid bound is not below the least value
// found: it must give what evaluating every ball gives (DistanceField's own
// loop), in collision too, on a coarse grid where the bound's slack is widest.
TEST(GridCdf, NearestSkipsNoBallTheFullLoopWouldPick) {
  const auto robot = twoLinkRobot();
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI);
  const GridCdf field(robot, randomBalls(rng, 6), 96);
  FieldWorkspace fast = field.makeWorkspace(), plain = field.makeWorkspace();
  FieldValue a, b;
  int inside = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    const Eigen::VectorXd q = Eigen::Vector2d(angle(rng), angle(rng));
    field.nearest(q, fast, a);
    field.DistanceField::nearest(q, plain, b);
    ASSERT_EQ(a.distance, b.distance) << q.transpose();
    ASSERT_EQ(a.obstacle, b.obstacle) << q.transpose();
    ASSERT_EQ(a.link, b.link) << q.transpose();
    ASSERT_EQ(a.gradient, b.gradient) << q.transpose();
    if (a.distance < 0) ++inside;
  }
  EXPECT_GT(inside, 30);  // configurations in collision were compared too
}

// trackBelow gives nearest()'s value wherever that is below the cap, and
// otherwise a bound between the cap and nearest()'s value, with no direction.
TEST(GridCdf, TrackBelowIsNearestBelowTheCapAndABoundAtOrAboveIt) {
  const auto robot = twoLinkRobot();
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI);
  const GridCdf field(robot, randomBalls(rng, 6), 96);
  FieldWorkspace ws = field.makeWorkspace();
  FieldValue capped, exact;
  int below = 0, bounded = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    const Eigen::VectorXd q = Eigen::Vector2d(angle(rng), angle(rng));
    const double cap = std::array<double, 3>{0.1, 0.5, 1.0}[trial % 3];
    field.trackBelow(q, cap, ws, capped);
    field.nearest(q, ws, exact);
    if (exact.distance < cap) {
      ++below;
      ASSERT_EQ(capped.distance, exact.distance) << q.transpose();
      ASSERT_EQ(capped.obstacle, exact.obstacle) << q.transpose();
      ASSERT_EQ(capped.gradient, exact.gradient) << q.transpose();
      continue;
    }
    ASSERT_GE(capped.distance, cap) << q.transpose();
    ASSERT_LE(capped.distance, exact.distance) << q.transpose();
    if (capped.obstacle < 0) {
      ++bounded;
      ASSERT_FALSE(capped.hasDirection(2)) << q.transpose();
    }
  }
  EXPECT_GT(below, 500);
  EXPECT_GT(bounded, 500);  // the cap skipped evaluations
}

// collisionDepth's certified radius, where the coarse grid's node values
// give it without a query, is a lower bound of the distance to contact: never
// above what a fine grid's exact query finds (a distance to a configuration in
// contact, so no lower than the true one). Certificates near their bound's
// edge are what the coarse grid (slack of a third of a radian) makes many of.
TEST(GridCdf, CertifiedRadiusOfCollisionDepthIsBelowTheDistance) {
  const auto robot = twoLinkRobot();
  std::mt19937 rng(17);
  const std::vector<Sphere> balls = randomBalls(rng, 6);
  const GridCdf coarse(robot, balls, 64), fine(robot, balls, 512);
  FieldWorkspace ws = coarse.makeWorkspace(), reference = fine.makeWorkspace();
  std::uniform_real_distribution<double> angle(-M_PI, M_PI);
  int certified = 0, nearEdge = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    const Eigen::VectorXd q = Eigen::Vector2d(angle(rng), angle(rng));
    double radius = -1.0;
    coarse.collisionDepth(q, ws, &radius);
    FieldValue value;
    fine.nearest(q, reference, value);
    const double distance = value.distance;
    ASSERT_LE(radius, std::max(0.0, distance) + 1e-9) << q.transpose();
    certified += radius > 0;
    nearEdge += radius > 0.8 * distance;
  }
  EXPECT_GT(certified, 1000);
  EXPECT_GT(nearEdge, 10);
}

TEST(GridCdf, RejectsRobotsThatAreNotPlanar2Dof) {
  const auto panda = std::make_shared<const RobotModel>(test::panda());
  EXPECT_THROW(GridCdf(panda, paperCircles(), 64), Error);
  EXPECT_THROW(GridCdf(twoLinkRobot(), paperCircles(), 4), Error);
}
