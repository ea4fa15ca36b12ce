#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <random>

#include "TestRobots.h"
#include "cdf_mppi/Error.h"
#include "cdf_mppi/cdf/GridCdf.h"
#include "cdf_mppi/control/AngleCost.h"
#include "cdf_mppi/control/ControlBarrier.h"
#include "cdf_mppi/control/Episode.h"
#include "cdf_mppi/control/GaussianPolicy.h"
#include "cdf_mppi/control/NormalSampler.h"
#include "cdf_mppi/control/OneStepMppi.h"
#include "cdf_mppi/control/PolyhedronProjection.h"
#include "cdf_mppi/control/ProgressWindow.h"
#include "cdf_mppi/experiments/CdfQp.h"
#include "cdf_mppi/experiments/HorizonMppi.h"
#include "cdf_mppi/experiments/RandomSampling.h"
#include "cdf_mppi/experiments/Scenarios.h"

using namespace cdf_mppi;

namespace {

struct TwoLinkWorld {
  std::shared_ptr<const RobotModel> robot = std::make_shared<const RobotModel>(test::twoLink());
  Scene scene = twoLinkScene();
  std::shared_ptr<const GridCdf> field = std::make_shared<GridCdf>(robot, scene.spheres(), 256);
  std::unique_ptr<CollisionChecker> judge = [this] {
    auto c = std::make_unique<CollisionChecker>(robot);
    c->setObstacles(scene.collisionShapes());
    return c;
  }();
};

const TwoLinkWorld& world() {
  static const TwoLinkWorld w;
  return w;
}

OneStepMppi::Parameters tableParameters() {
  OneStepMppi::Parameters p;
  p.update.temperature = 0.03;
  return p;
}

FieldValue fieldAt(double distance, const Eigen::Vector2d& gradient) {
  FieldValue v;
  v.distance = distance;
  v.gradient = gradient;
  v.obstacle = 0;
  return v;
}

/// A disc of configurations around `centre`: the field of a joint-space ball,
/// exact and 1-Lipschitz, with which a deadlock can be set up by hand.
class DiscField : public DistanceField {
 public:
  DiscField(Eigen::Vector2d centre, double radius)
      : DistanceField({Sphere{Eigen::Vector3d::Zero(), 0.0}}), centre_(centre), radius_(radius) {}
  std::size_t dof() const override { return 2; }
  void evaluate(const Eigen::VectorXd& q, std::size_t, FieldWorkspace&,
                FieldValue& out) const override {
    const Eigen::Vector2d away = q - centre_;
    out.distance = away.norm() - radius_;
    out.gradient = away.normalized();
    out.obstacle = 0;
  }

 private:
  Eigen::Vector2d centre_;
  double radius_;
};

/// A field's exact values, whatever the cap a caller gives: DistanceField's
/// default trackBelow() over the field's nearest(), in a workspace of its own.
class Uncapped : public DistanceField {
 public:
  explicit Uncapped(std::shared_ptr<const DistanceField> field)
      : DistanceField(field->obstacles()), field_(field), inner_(field->makeWorkspace()) {}
  std::size_t dof() const override { return field_->dof(); }
  void evaluate(const Eigen::VectorXd& q, std::size_t obstacle, FieldWorkspace&,
                FieldValue& out) const override {
    field_->evaluate(q, obstacle, inner_, out);
  }
  void nearest(const Eigen::VectorXd& q, FieldWorkspace&, FieldValue& out) const override {
    field_->nearest(q, inner_, out);
  }

 private:
  std::shared_ptr<const DistanceField> field_;
  mutable FieldWorkspace inner_;
};

}  // namespace

// Too slow to make progress, the controller deadlocks by construction: after
// each window of no progress its cost steers tangent to the disc for a window,
// then toward the goal again; with the escape off it always steers to the goal.
TEST(Control, EscapeSteersAlongTheLevelSetAfterAWindowWithoutProgress) {
  const auto disc = std::make_shared<DiscField>(Eigen::Vector2d::Zero(), 0.5);
  const Eigen::Vector2d start(-1.5, 0.2), goal(1.5, 0.0);
  OneStepMppi::Parameters p = tableParameters();
  p.maxVelocity = 0.05;  // 0.005 rad in a window of 10 steps
  p.escapeProgress = 0.05;
  for (const bool escape : {false, true}) {
    p.escapeWindow = escape ? 10 : 0;
    OneStepMppi mppi(disc, Eigen::Vector2d(-3, -3), Eigen::Vector2d(3, 3), p);
    mppi.reset(start, goal, 1);
    Eigen::VectorXd q = start, next;
    double spread = 0.0;  // trace of the covariance after the previous step
    for (int t = 0; t < 40; ++t) {
      mppi.step(q, next);
      // An escape starts from Sigma_0: the covariance, shrunk by the
      // deadlock, widens again on its first step.
      const double trace = mppi.policy().covariance().trace();
      if (t % 20 == 10) {
        EXPECT_EQ(trace > 4 * spread, escape) << "step " << t << ": " << spread << " -> " << trace;
      }
      spread = trace;
      const Eigen::VectorXd toGoal = goal - q;
      const bool escaping = escape && (t / 10) % 2 == 1;  // steps 10-19, 30-39
      const Eigen::VectorXd& steered = mppi.goalDirection();
      EXPECT_NEAR(steered.norm(), toGoal.norm(), 1e-12) << "step " << t;
      if (escaping)
        EXPECT_NEAR(steered.dot(disc->nearest(q).gradient), 0.0, 1e-9) << "step " << t;
      else
        EXPECT_LT((steered - toGoal).norm(), 1e-12) << "step " << t;
      q = next;
    }
  }
}

// The angle cost sets only the direction: without the gain the arm arrives at
// the sampled speed; with it each step is at most goalGain dt |q_f - q_t| long,
// so the distance to the goal shrinks geometrically once the direction holds.
TEST(Control, GoalGainSlowsTheArrival) {
  const auto far = std::make_shared<DiscField>(Eigen::Vector2d(10, 10), 0.5);
  const Eigen::Vector2d start(0.3, -0.2), goal(0.0, 0.0);
  OneStepMppi::Parameters p = tableParameters();
  for (const double gain : {0.0, 5.0}) {
    p.goalGain = gain;
    OneStepMppi mppi(far, Eigen::Vector2d(-3, -3), Eigen::Vector2d(3, 3), p);
    mppi.reset(start, goal, 1);
    Eigen::VectorXd q = start, next;
    double longest = 0.0;  // the longest step relative to dt |q_f - q_t|
    for (int t = 0; t < 300; ++t) {
      mppi.step(q, next);
      longest = std::max(longest, (next - q).norm() / (p.timeStep * (goal - q).norm()));
      q = next;
    }
    if (gain > 0) {
      EXPECT_LE(longest, gain + 1e-9);
      EXPECT_LT((goal - q).norm(), 1e-3);
    } else {
      EXPECT_GT(longest, 20.0);  // steps near the goal as long as far from it
    }
  }
}

// The barrier holds the field above its distance delta = 0.02 rad; a goal
// 0.01 rad from the disc would lie outside that safe set, so for it delta is
// half the goal's clearance: the arm arrives, and never comes nearer the disc.
TEST(Control, BarrierLetsTheArmReachAGoalCloseToAnObstacle) {
  const auto disc = std::make_shared<DiscField>(Eigen::Vector2d::Zero(), 0.5);
  const Eigen::Vector2d start(1.5, 0.3), goal(0.51, 0.0);
  OneStepMppi::Parameters p = tableParameters();
  p.safetyRate = 5.0;
  p.goalGain = 3.0;
  OneStepMppi mppi(disc, Eigen::Vector2d(-3, -3), Eigen::Vector2d(3, 3), p);
  mppi.reset(start, goal, 1);
  Eigen::VectorXd q = start, next;
  double closest = disc->nearest(q).distance;
  for (int t = 0; t < 600; ++t) {
    mppi.step(q, next);
    q = next;
    closest = std::min(closest, disc->nearest(q).distance);
  }
  EXPECT_LT((goal - q).norm(), 2e-3);
  EXPECT_GT(closest, 0.005 - 1e-4);  // delta, up to one step's linearisation
}

TEST(AngleCost, AnglesOfHandMadeVectors) {
  EXPECT_NEAR(angleFromDot(Eigen::Vector2d(1, 0).dot(Eigen::Vector2d(0, 2)), 1, 2), M_PI / 2,
              1e-12);
  EXPECT_NEAR(angleFromDot(-3.0, std::sqrt(3.0), std::sqrt(3.0)), M_PI, 1e-12);
  EXPECT_NEAR(angleFromDot(1.0, 1.0, std::sqrt(2.0)), M_PI / 4, 1e-12);
  EXPECT_DOUBLE_EQ(angleFromDot(0.0, 0.0, 1.0), M_PI / 2);  // a zero motion has no direction

  AngleCost cost;  // alpha_1 = 20, alpha_2 = 10, d_act = 0.5
  const Eigen::Vector2d toGoal(1, 0);
  Eigen::MatrixXd motions(2, 3);
  motions.col(0) << 1, -0.1;  // near the goal direction, slightly away from the obstacle
  motions.col(1) << 0, 1;     // 90 degrees off the goal, straight at the obstacle
  motions.col(2) << -1, 1;    // 135 degrees off the goal, 45 degrees into the obstacle
  Eigen::VectorXd costs;
  // The obstacle lies in +y: the field grows towards -y.
  cost.score(motions, toGoal, fieldAt(0.2, Eigen::Vector2d(0, -1)), costs);
  EXPECT_NEAR(costs[0], 10 * std::atan(0.1), 1e-12);        // theta_1* < 90 degrees: theta_1 = 0
  EXPECT_NEAR(costs[1], 20 * M_PI + 10 * M_PI / 2, 1e-12);  // theta_1 = 180
  EXPECT_NEAR(costs[2], 20 * 3 * M_PI / 4 + 10 * 3 * M_PI / 4, 1e-12);
  cost.hingeObstacleAngle = true;
  cost.score(motions, toGoal, fieldAt(0.2, Eigen::Vector2d(0, -1)), costs);
  EXPECT_NEAR(costs[1], 20 * M_PI / 2 + 10 * M_PI / 2, 1e-12);
  cost.degrees = true;
  cost.score(motions, toGoal, fieldAt(0.2, Eigen::Vector2d(0, -1)), costs);
  EXPECT_NEAR(costs[1], 20 * 90.0 + 10 * 90.0, 1e-9);
}

TEST(AngleCost, ThreeRulesSwitchTheObstacleTermOff) {
  const AngleCost cost;
  const Eigen::Vector2d into(0, 1), gradient(0, -1);
  // Angle rule: a motion leaving the obstacle (theta_1* < 90 degrees) costs nothing.
  EXPECT_EQ(cost.obstacleAngle(Eigen::Vector2d(1, -1).normalized().dot(gradient)), 0.0);
  EXPECT_NEAR(cost.obstacleAngle(into.dot(gradient)), M_PI, 1e-12);
  Eigen::MatrixXd motion = into;
  Eigen::VectorXd costs;
  const Eigen::Vector2d farGoal(3, 0), nearGoal(0.1, 0);
  cost.score(motion, farGoal, fieldAt(0.3, gradient), costs);
  EXPECT_NEAR(costs[0], 20 * M_PI + 10 * M_PI / 2, 1e-12);  // active
  // Distance rule: f >= d_act.
  cost.score(motion, farGoal, fieldAt(0.5, gradient), costs);
  EXPECT_NEAR(costs[0], 10 * M_PI / 2, 1e-12);
  // Goal proximity rule: f >= |e|.
  cost.score(motion, nearGoal, fieldAt(0.3, gradient), costs);
  EXPECT_NEAR(costs[0], 10 * M_PI / 2, 1e-12);
  EXPECT_TRUE(cost.obstacleTermInactive(0.3, 0.2));
  EXPECT_FALSE(cost.obstacleTermInactive(0.3, 0.4));
}

TEST(Control, ProjectionKeepsTheStepInsideTheLimits) {
  const Eigen::Vector2d lower(-1, -2), upper(1, 2);
  const Eigen::Vector2d q(0.99, -1.995);
  Eigen::VectorXd u = Eigen::Vector2d(3.0, -3.0);
  projectIntoLimits(q, lower, upper, 0.01, u);
  const Eigen::Vector2d next = q + 0.01 * u;
  EXPECT_NEAR(next[0], 1.0, 1e-12);
  EXPECT_NEAR(next[1], -2.0, 1e-12);
  Eigen::VectorXd inside = Eigen::Vector2d(-0.5, 0.5);
  projectIntoLimits(q, lower, upper, 0.01, inside);
  EXPECT_EQ(inside, Eigen::VectorXd(Eigen::Vector2d(-0.5, 0.5)));  // untouched when feasible
}

TEST(Control, NormalSamplerIsStandardAndReproducible) {
  NormalSampler a(42), b(42), c(43);
  double sum = 0, sum2 = 0, tail = 0;
  const int n = 400000;
  for (int i = 0; i < n; ++i) {
    const double x = a();
    sum += x, sum2 += x * x, tail += std::abs(x) > 3.0;
    ASSERT_EQ(x, b());
  }
  EXPECT_NEAR(sum / n, 0.0, 0.01);
  EXPECT_NEAR(sum2 / n, 1.0, 0.01);
  EXPECT_NEAR(tail / n, 0.0027, 0.0006);  // P(|X| > 3)
  EXPECT_NE(NormalSampler(42)(), c());
}

// sample() and score() loop over each sample's coordinates, unrolled for
// 2, 6 and 7 joints (FixedSize.h): they must give what the plain Eigen
// expressions give, for those sizes and for any other (the dynamic path).
// Eigen's sums run in an order that depends on the SIMD width it was built
// for, so the comparison allows the last bits.
TEST(Control, SampleAndScoreKernelsMatchThePlainExpressions) {
  for (const int n : {2, 3, 6, 7, 9}) {
    Eigen::MatrixXd a = Eigen::MatrixXd::Random(n, n);
    const Eigen::MatrixXd covariance =
        0.1 * a * a.transpose() + 0.01 * Eigen::MatrixXd::Identity(n, n);
    const Eigen::VectorXd mean = 0.5 * Eigen::VectorXd::Random(n);
    GaussianPolicy policy(mean, covariance);
    NormalSampler rng(9), replay(9);
    Eigen::MatrixXd samples(n, 300);
    const double bound = 0.8;  // some coordinates clip
    policy.sample(rng, bound, samples);
    Eigen::MatrixXd draws(n, samples.cols());
    for (Eigen::Index i = 0; i < draws.cols(); ++i)
      for (int k = 0; k < n; ++k)
        draws(k, i) = replay();
    const Eigen::MatrixXd plain =
        ((covariance.llt().matrixL() * draws).colwise() + mean).cwiseMax(-bound).cwiseMin(bound);
    ASSERT_LT((samples - plain).cwiseAbs().maxCoeff(), 1e-14) << n << " joints";

    AngleCost cost;
    FieldValue field;
    field.distance = 0.1;
    field.gradient = Eigen::VectorXd::Random(n);
    const Eigen::VectorXd toGoal = Eigen::VectorXd::Random(n);
    Eigen::VectorXd costs;
    cost.score(samples, toGoal, field, costs);
    for (Eigen::Index i = 0; i < samples.cols(); ++i) {
      const auto u = samples.col(i);
      const double expected =
          cost.goalAngleWeight * angleFromDot(u.dot(toGoal), u.norm(), toGoal.norm()) +
          cost.obstacleAngleWeight *
              cost.obstacleAngle(u.dot(field.gradient) / (u.norm() * field.gradient.norm()));
      ASSERT_NEAR(costs[i], expected, 1e-12) << n << " joints, sample " << i;
    }
  }
}

// GaussianPolicy::update's one-pass kernel against the plain expressions of
// Eqs. mean_update and cov_update, for the shipped robots' joint counts and
// others (the kernel's fixed and dynamic sizes).
TEST(Control, PolicyUpdateKernelMatchesThePlainExpressions) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (const int n : {2, 3, 6, 7, 9}) {
    const Eigen::MatrixXd a = Eigen::MatrixXd::Random(n, n);
    const Eigen::MatrixXd covariance = a * a.transpose() + 0.1 * Eigen::MatrixXd::Identity(n, n);
    const Eigen::VectorXd mean = Eigen::VectorXd::Random(n);
    const Eigen::MatrixXd samples = 2.0 * Eigen::MatrixXd::Random(n, 200);
    Eigen::VectorXd weights(samples.cols());
    for (double& w : weights)
      w = std::pow(unit(rng), 8);  // a few heavy samples, as after a cost's exponential
    weights /= weights.sum();
    PolicyUpdate p;
    p.meanFilter = 0.3, p.covarianceFilter = 0.6, p.covarianceFloor = 1e-3;
    GaussianPolicy policy(mean, covariance);
    policy.reserve();
    const Eigen::VectorXd weighted = policy.update(samples, weights, p);
    const Eigen::MatrixXd deviations = samples.colwise() - mean;
    const Eigen::MatrixXd spread = deviations * weights.asDiagonal() * deviations.transpose();
    ASSERT_LT((weighted - samples * weights).cwiseAbs().maxCoeff(), 1e-14) << n << " joints";
    ASSERT_LT((policy.mean() - ((1 - p.meanFilter) * mean + p.meanFilter * samples * weights))
                  .cwiseAbs()
                  .maxCoeff(),
              1e-14)
        << n << " joints";
    const Eigen::MatrixXd expected = (1 - p.covarianceFilter) * covariance +
                                     p.covarianceFilter * spread +
                                     p.covarianceFloor * Eigen::MatrixXd::Identity(n, n);
    ASSERT_LT((policy.covariance() - expected).cwiseAbs().maxCoeff(), 1e-13) << n << " joints";
    ASSERT_EQ(policy.covariance(), policy.covariance().transpose()) << n << " joints";
  }
}

TEST(Control, CovarianceStaysSymmetricPositiveDefinite) {
  const auto& w = world();
  OneStepMppi mppi(w.field, w.robot->lowerLimits(), w.robot->upperLimits(), tableParameters());
  const Eigen::Vector2d start(2.1, 1.2), goal(-2.1, -0.9);
  mppi.reset(start, goal, 7);
  Eigen::VectorXd q = start, next;
  for (int t = 0; t < 300; ++t) {
    mppi.step(q, next);
    const Eigen::MatrixXd& cov = mppi.policy().covariance();
    ASSERT_LT((cov - cov.transpose()).norm(), 1e-12);
    ASSERT_GT(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(cov).eigenvalues().minCoeff(), 0.0);
    ASSERT_TRUE(w.robot->withinLimits(next));
    q = next;
  }
}

TEST(Control, OneStepMppiReachesThePaperGoalsAndRepeatsItself) {
  const auto& w = world();
  OneStepMppi mppi(w.field, w.robot->lowerLimits(), w.robot->upperLimits(), tableParameters());
  EpisodeOptions options;
  options.recordTrajectory = true;
  for (int goal = 0; goal < 2; ++goal) {
    const EpisodeResult a =
        runEpisode(mppi, *w.judge, twoLinkPaperStart(), twoLinkPaperGoal(goal), 3, options);
    const EpisodeResult b =
        runEpisode(mppi, *w.judge, twoLinkPaperStart(), twoLinkPaperGoal(goal), 3, options);
    EXPECT_TRUE(a.success()) << toString(a.outcome);
    ASSERT_EQ(a.trajectory.size(), b.trajectory.size());
    for (std::size_t t = 0; t < a.trajectory.size(); ++t)
      ASSERT_EQ(a.trajectory[t], b.trajectory[t]);
    const EpisodeResult c =
        runEpisode(mppi, *w.judge, twoLinkPaperStart(), twoLinkPaperGoal(goal), 4, options);
    EXPECT_NE(c.trajectory[5], a.trajectory[5]);  // another seed, another sample stream
  }
}

// The controller asks the field only below the obstacle term's switch: the
// same steps as with every value exact, bit for bit, on the paper's two goals,
// with the escape off and on; without it, the field skips evaluations on some
// steps.
TEST(Control, TheFieldCapChangesNoStep) {
  const auto& w = world();
  OneStepMppi::Parameters p = tableParameters();
  for (const int window : {0, 50}) {
    p.escapeWindow = window;
    OneStepMppi capped(w.field, w.robot->lowerLimits(), w.robot->upperLimits(), p);
    OneStepMppi exact(std::make_shared<Uncapped>(w.field), w.robot->lowerLimits(),
                      w.robot->upperLimits(), p);
    int skipped = 0;
    for (int goal = 0; goal < 2; ++goal) {
      capped.reset(twoLinkPaperStart(), twoLinkPaperGoal(goal), 3);
      exact.reset(twoLinkPaperStart(), twoLinkPaperGoal(goal), 3);
      Eigen::VectorXd a = twoLinkPaperStart(), b = a, next;
      for (int t = 0; t < 300; ++t) {
        capped.step(a, next);
        a = next;
        exact.step(b, next);
        b = next;
        ASSERT_EQ(a, b) << "escape window " << window << ", goal " << goal << ", step " << t;
        skipped += capped.lastField().obstacle < 0;
      }
    }
    // Arrived and stalled, the escape's windows ask for every value exact.
    if (window == 0) {
      EXPECT_GT(skipped, 20);
    }
  }
}

TEST(Control, BaselinesRunAndStayInsideTheLimits) {
  const auto& w = world();
  const Eigen::VectorXd lo = w.robot->lowerLimits(), hi = w.robot->upperLimits();
  CdfQp::Parameters qp;
  qp.trackingWeights = Eigen::Vector2d(100, 35);
  qp.effortWeights = Eigen::Vector2d(0.01, 0.01);
  HorizonMppi::Parameters horizon;
  horizon.samples = 50;
  horizon.horizon = 10;
  std::vector<std::unique_ptr<Controller>> controllers;
  controllers.push_back(std::make_unique<RandomSampling>(DistanceFields{w.field}, lo, hi,
                                                         RandomSampling::Parameters()));
  controllers.push_back(std::make_unique<HorizonMppi>(DistanceFields{w.field}, lo, hi, horizon));
  controllers.push_back(std::make_unique<CdfQp>(w.field, lo, hi, qp));
  EpisodeOptions options;
  options.maxSteps = 150;
  options.recordTrajectory = true;
  for (auto& c : controllers) {
    const EpisodeResult r =
        runEpisode(*c, *w.judge, Eigen::Vector2d(2.5, 0.5), Eigen::Vector2d(-2.0, 0.3), 1, options);
    EXPECT_GT(r.steps, 0) << c->name();
    for (const auto& q : r.trajectory)
      ASSERT_TRUE(w.robot->withinLimits(q)) << c->name();
    EXPECT_GT(r.pathLength, 0.1) << c->name();  // it moves
  }
}

// The paper's QP 1 case (start (2.5, 0.5), goal (-2.0, 0.3)) reaches the goal.
TEST(Control, QpReachesThePaperQp1Goal) {
  const auto& w = world();
  CdfQp::Parameters p;
  p.trackingWeights = Eigen::Vector2d(100, 35);
  p.effortWeights = Eigen::Vector2d(0.01, 0.01);
  CdfQp qp(w.field, w.robot->lowerLimits(), w.robot->upperLimits(), p);
  const EpisodeResult r = runEpisode(qp, *w.judge, Eigen::Vector2d(2.5, 0.5),
                                     Eigen::Vector2d(-2.0, 0.3), 1, EpisodeOptions());
  EXPECT_TRUE(r.success()) << toString(r.outcome) << " after " << r.steps;
  EXPECT_EQ(qp.failedSolves(), 0);
}

TEST(Control, BadInputIsRejected) {
  const auto& w = world();
  const Eigen::VectorXd lo = w.robot->lowerLimits(), hi = w.robot->upperLimits();
  OneStepMppi::Parameters p = tableParameters();
  p.samples = 0;
  EXPECT_THROW(OneStepMppi(w.field, lo, hi, p), Error);
  p = tableParameters();
  p.update.temperature = -1.0;
  try {
    OneStepMppi(w.field, lo, hi, p);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("'temperature' = -1"), std::string::npos) << e.what();
  }
  p.update.temperature = std::nan("");
  EXPECT_THROW(OneStepMppi(w.field, lo, hi, p), Error);
  p = tableParameters();
  p.safetyRate = -1.0;  // would push the robot into the obstacles
  EXPECT_THROW(OneStepMppi(w.field, lo, hi, p), Error);
  p = tableParameters();
  p.escapeWindow = -5;
  EXPECT_THROW(OneStepMppi(w.field, lo, hi, p), Error);
  p = tableParameters();
  p.goalGain = -1.0;
  EXPECT_THROW(OneStepMppi(w.field, lo, hi, p), Error);
  OneStepMppi mppi(w.field, lo, hi, tableParameters());
  const Eigen::Vector2d free(2.1, 1.2);
  EXPECT_THROW(runEpisode(mppi, *w.judge, Eigen::Vector2d(4.0, 0.0), free, 1, {}), Error);
  EXPECT_THROW(runEpisode(mppi, *w.judge, free, Eigen::Vector2d(std::nan(""), 0.0), 1, {}), Error);
  // q = (-pi/4, 0) points the straight arm through the circle at (2.3, -2.3).
  try {
    runEpisode(mppi, *w.judge, free, Eigen::Vector2d(-M_PI / 4, 0.0), 1, {});
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("goal is in collision"), std::string::npos) << e.what();
  }
  EXPECT_THROW(runEpisode(mppi, *w.judge, Eigen::Vector2d(-M_PI / 4, 0.0), free, 1, {}), Error);
}

TEST(Control, ProgressWindowReportsAWindowWithoutProgressOnly) {
  ProgressWindow window(3, 0.1);
  // A window opens at 1.0 and closes three steps later at 0.95: no progress.
  for (double d : {1.0, 0.99, 0.97})
    EXPECT_FALSE(window.stalled(d));
  EXPECT_TRUE(window.stalled(0.95));
  // The next opens at 0.95; 0.8 three steps later is progress: it reopens there.
  for (double d : {0.95, 0.9, 0.85, 0.8, 0.8, 0.8})
    EXPECT_FALSE(window.stalled(d));
  EXPECT_TRUE(window.stalled(0.79));
  window.restart();
  for (double d : {5.0, 5.0, 5.0})
    EXPECT_FALSE(window.stalled(d));
  ProgressWindow off;
  for (int i = 0; i < 10; ++i)
    EXPECT_FALSE(off.stalled(1.0));
}

// A refused step ends the attempt with Collision and leaves the state; resume()
// goes on from it with the controller as it was, where begin() resets it. Only
// a Collision can be resumed.
TEST(Control, AnEpisodeResumesAfterARefusedStepWithoutAReset) {
  struct Counter : Controller {
    int resets = 0, steps = 0;
    std::string name() const override { return "counter"; }
    void reset(const Eigen::VectorXd&, const Eigen::VectorXd&, std::uint64_t) override { ++resets; }
    void step(const Eigen::VectorXd& q, Eigen::VectorXd& next) override {
      ++steps;
      next = q + Eigen::VectorXd::Constant(q.size(), 0.1);
    }
  } counter;
  int refusals = 2;  // the first two motions collide
  EpisodeOptions options;
  options.maxSteps = 5;
  options.stallSteps = 0;
  EpisodeDriver driver(
      counter, Eigen::VectorXd::Constant(2, -10), Eigen::VectorXd::Constant(2, 10),
      [&](const Eigen::VectorXd&, const Eigen::VectorXd&) { return refusals-- <= 0; }, options);
  EXPECT_FALSE(driver.resume());  // nothing to resume before a start
  const Eigen::VectorXd start = Eigen::VectorXd::Zero(2), goal = Eigen::VectorXd::Constant(2, 5);
  driver.begin(start, goal, 1);
  for (int refused = 0; refused < 2; ++refused) {
    EXPECT_EQ(driver.step(), Outcome::Collision);
    EXPECT_EQ(driver.state(), start);
    EXPECT_TRUE(driver.resume());
    EXPECT_EQ(driver.outcome(), Outcome::Running);
  }
  EXPECT_EQ(driver.step(), Outcome::Running);
  EXPECT_LT((driver.state() - Eigen::VectorXd::Constant(2, 0.1)).norm(), 1e-12);
  EXPECT_EQ(counter.resets, 1);
  EXPECT_EQ(counter.steps, 3);
  while (driver.step() == Outcome::Running) {
  }
  EXPECT_EQ(driver.outcome(), Outcome::StepLimit);
  EXPECT_FALSE(driver.resume());
  EXPECT_EQ(driver.outcome(), Outcome::StepLimit);
}

// Two half-spaces with nearly opposite normals, a . u >= 0.1 for a = (1, e)
// and (-1, e): a wedge whose nearest point to 0 is (0, 0.1 / e) = (0, 2).
// Cyclic projection zig-zags down the wedge; a hundred sweeps, the old cap,
// stop far short of it.
// At 0.1 rad from a disc, heading into it: the barrier lets the control
// approach at rate * (f - delta) and no faster; a margin below the field
// leaves the control alone; the joint limits clip one step's motion.
TEST(Control, ControlBarrierHoldsTheNearTermsAndTheLimits) {
  const DistanceFields fields = {std::make_shared<DiscField>(Eigen::Vector2d::Zero(), 0.5)};
  std::vector<FieldWorkspace> workspaces = makeWorkspaces(fields);
  const Eigen::Vector2d q(0.6, 0.0), lower(-3, -3), upper(3, 3);
  const std::vector<double> deltas = {0.05};
  ControlBarrier barrier;
  barrier.constrain(fields, workspaces, q, 5.0, 0.3, deltas);
  ASSERT_EQ(barrier.halfSpaces(), 1u);
  barrier.limit(q, lower, upper, 0.01);
  Eigen::VectorXd u = Eigen::Vector2d(-10, 1);
  EXPECT_TRUE(barrier.project(u));
  EXPECT_NEAR(u[0], -5.0 * (0.1 - 0.05), 1e-9);
  EXPECT_NEAR(u[1], 1.0, 1e-9);

  barrier.constrain(fields, workspaces, q, 5.0, 0.05, deltas);
  EXPECT_EQ(barrier.halfSpaces(), 0u);
  u = Eigen::Vector2d(-10, 1);
  EXPECT_TRUE(barrier.project(u));
  EXPECT_EQ(u, Eigen::VectorXd(Eigen::Vector2d(-10, 1)));

  barrier.limit(q, lower, Eigen::Vector2d(0.61, 3), 0.01);
  u = Eigen::Vector2d(10, 0);
  EXPECT_TRUE(barrier.project(u));
  EXPECT_NEAR(u[0], 1.0, 1e-9);
}

TEST(Control, PolyhedronProjectionConvergesInAPinch) {
  Polyhedron p;
  p.normals = {Eigen::Vector2d(1, 0.05), Eigen::Vector2d(-1, 0.05)};
  p.bounds = {0.1, 0.1};
  p.lower = Eigen::Vector2d(-100, -100);
  p.upper = Eigen::Vector2d(100, 100);
  std::vector<double> multipliers;
  Eigen::VectorXd u = Eigen::Vector2d::Zero();
  EXPECT_FALSE(projectOntoPolyhedron(p, u, multipliers, 100));
  EXPECT_GT((u - Eigen::Vector2d(0, 2)).norm(), 0.5);
  u.setZero();
  EXPECT_TRUE(projectOntoPolyhedron(p, u, multipliers));
  EXPECT_LT((u - Eigen::Vector2d(0, 2)).norm(), 1e-5);
  // Inside already: unchanged. Only the box: clipped onto it.
  u = Eigen::Vector2d(0, 20);
  EXPECT_TRUE(projectOntoPolyhedron(p, u, multipliers));
  EXPECT_EQ(u, Eigen::VectorXd(Eigen::Vector2d(0, 20)));
  p.normals.clear();
  p.bounds.clear();
  u = Eigen::Vector2d(150, -3);
  EXPECT_TRUE(projectOntoPolyhedron(p, u, multipliers));
  EXPECT_EQ(u, Eigen::VectorXd(Eigen::Vector2d(100, -3)));
}
