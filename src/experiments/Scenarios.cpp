#include "cdf_mppi/experiments/Scenarios.h"

#include <cmath>
#include <random>
#include <string>

#include "cdf_mppi/Error.h"

namespace cdf_mppi {

namespace {

constexpr double kBallRadius = 0.05;
constexpr double kLineResolution = 0.01;  // rad, for the linear input's collision check

bool lineCollides(CollisionChecker& checker, const ScenarioTrial& t) {
  checker.setObstacles(t.scene.collisionShapes());
  return checker.segmentInCollision(t.start, t.goal, kLineResolution);
}

/// The judge's robot as the field sees it (its capsules), judged alike.
/// Starts and goals are drawn free for both: one the field calls in
/// collision, free for the judge's tighter meshes, no controller led by the
/// field can reach.
class FreeForBoth {
 public:
  explicit FreeForBoth(CollisionChecker& judge)
      : judge_(judge), bodies_(fieldBodiesChecker(judge)) {}
  void setScene(const Scene& scene) {
    judge_.setObstacles(scene.collisionShapes());
    bodies_->setObstacles(scene.collisionShapes());
  }
  bool operator()(const Eigen::VectorXd& q) const {
    return !judge_.inCollision(q) && !bodies_->inCollision(q);
  }

 private:
  CollisionChecker& judge_;
  std::unique_ptr<CollisionChecker> bodies_;
};

}  // namespace

std::uint64_t trialSeed(std::uint64_t seed, std::size_t index) {
  std::uint64_t z = seed * 0x9E3779B97F4A7C15ull + index + 0x632BE59BD9B4E019ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

std::unique_ptr<CollisionChecker> fieldBodiesChecker(const CollisionChecker& judge) {
  return std::make_unique<CollisionChecker>(
      std::make_shared<const RobotModel>(judge.robot().withFieldBodiesAsCollision()),
      judge.options());
}

Scene twoLinkScene() {
  return Scene({Obstacle::sphere("circle_1", Eigen::Vector3d(2.3, -2.3, 0.0), 0.3),
                Obstacle::sphere("circle_2", Eigen::Vector3d(0.0, 2.45, 0.0), 0.3)});
}

Eigen::Vector2d twoLinkPaperStart() {
  return {2.1, 1.2};
}

Eigen::Vector2d twoLinkPaperGoal(int which) {
  if (which == 0) return {-2.1, -0.9};
  if (which == 1) return {-0.5, 0.0};
  throw Error("the paper's two-link experiment has goals 0 and 1");
}

Eigen::VectorXd pandaScenario1Start() {
  Eigen::VectorXd q(7);
  q << -1.57, 0.40, 0.0, -1.2708, 0.0, 1.8675, 0.0;
  return q;
}

Eigen::VectorXd pandaScenario1Goal() {
  Eigen::VectorXd q = pandaScenario1Start();
  q[0] = 1.57;
  return q;
}

Scene pandaCross(const Eigen::Vector3d& offset) {
  Scene scene;
  const Eigen::Vector3d centre = Eigen::Vector3d(0.53, 0.0, 0.9) + offset;
  const int perBar = 30;
  const double step = 0.02;
  for (int i = 0; i < perBar; ++i) {
    const double along = (i - (perBar - 1) / 2.0) * step;
    scene.add(Obstacle::sphere("cross_h" + std::to_string(i), centre + Eigen::Vector3d(0, along, 0),
                               kBallRadius));
    scene.add(Obstacle::sphere("cross_v" + std::to_string(i), centre + Eigen::Vector3d(0, 0, along),
                               kBallRadius));
  }
  return scene;
}

ScenarioTrial pandaScenario1Trial(CollisionChecker& checker, std::uint64_t seed,
                                  std::size_t index) {
  std::mt19937_64 rng(trialSeed(seed, index));
  std::uniform_real_distribution<double> dx(0.0, 0.06), dz(-0.45, 0.0);
  ScenarioTrial t;
  t.seed = trialSeed(seed, index);
  t.start = pandaScenario1Start();
  t.goal = pandaScenario1Goal();
  FreeForBoth free(checker);
  for (int attempt = 0; attempt < 10000; ++attempt) {
    t.scene = pandaCross(Eigen::Vector3d(dx(rng), 0.0, dz(rng)));
    free.setScene(t.scene);
    if (!free(t.start) || !free(t.goal)) continue;
    if (lineCollides(checker, t)) return t;
  }
  throw Error("scenario 1: no cross position blocks the linear input");
}

Scene pandaWallsAndRing() {
  Scene scene;
  for (double side : {1.0, -1.0}) {
    for (int i = 0; i < 6; ++i) {
      for (int k = 0; k < 8; ++k) {
        const Eigen::Vector3d centre(0.25 + 0.09 * i, 0.5 * side, 0.1 + 0.1 * k);
        scene.add(Obstacle::sphere(
            std::string(side > 0 ? "wall_left_" : "wall_right_") + std::to_string(i * 8 + k),
            centre, kBallRadius));
      }
    }
  }
  const int ring = 27;
  for (int i = 0; i < ring; ++i) {
    const double a = 2 * M_PI * i / ring;
    scene.add(Obstacle::sphere("ring_" + std::to_string(i),
                               Eigen::Vector3d(0.55, 0.2 * std::cos(a), 0.5 + 0.2 * std::sin(a)),
                               kBallRadius));
  }
  return scene;
}

ScenarioTrial pandaScenario2Trial(CollisionChecker& checker, std::uint64_t seed,
                                  std::size_t index) {
  std::mt19937_64 rng(trialSeed(seed, index));
  ScenarioTrial t;
  t.seed = trialSeed(seed, index);
  t.scene = pandaWallsAndRing();
  FreeForBoth free(checker);
  free.setScene(t.scene);
  const auto draw = [&] {
    Eigen::VectorXd q;
    do
      q = sampleFreeConfiguration(checker, rng);
    while (!free(q));
    return q;
  };
  for (int attempt = 0; attempt < 10000; ++attempt) {
    t.start = draw();
    t.goal = draw();
    if (lineCollides(checker, t)) return t;
  }
  throw Error("scenario 2: no start and goal whose linear input collides");
}

}  // namespace cdf_mppi
