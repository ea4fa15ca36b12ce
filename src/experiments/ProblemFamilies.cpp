#include "cdf_mppi/experiments/ProblemFamilies.h"

#include <Eigen/Cholesky>
#include <cmath>
#include <functional>
#include <limits>
#include <optional>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "cdf_mppi/Error.h"

namespace cdf_mppi {

namespace {

using Rng = std::mt19937_64;

constexpr double kLineResolution = 0.01;    // rad, the straight line's collision check
constexpr double kOpening = 0.04;           // m, each finger: an 8 cm gap
constexpr double kFingerJoint = 0.0584;     // m along the hand's z, both finger joints
constexpr double kPadMiddle = 0.0450;       // m along the finger's z, its flat face's middle
constexpr double kFingerLength = 0.0538;    // m along the finger's z, finger.obj's tip
constexpr double kPastPads = 0.003;         // m, a held can's centre beyond the pad midpoint
constexpr double kCanRadius = 0.03;         // m, the grasp target: 6 cm across
constexpr double kStartPerturbation = 0.1;  // rad a joint about the ready pose
// m: what starts and goals clear, so that no goal grazes a table for the
// field's bodies (without it a few came within 0.01 mm); the held can
// clears the field's finger capsules by 1.0 mm.
constexpr double kClearance = 5e-4;
constexpr int kIkStarts = 8;
constexpr int kStartDraws = 20;
constexpr std::size_t kMaxCandidates = 10000;

double uniform(Rng& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}

int uniformInt(Rng& rng, int lo, int hi) {
  return std::uniform_int_distribution<int>(lo, hi)(rng);
}

bool coin(Rng& rng) {
  return uniformInt(rng, 0, 1) == 1;
}

Eigen::Isometry3d placed(const Eigen::Vector3d& at, double yaw) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = at;
  pose.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return pose;
}

Obstacle boxObstacle(std::string id, const Eigen::Vector3d& size, const Eigen::Isometry3d& pose) {
  Obstacle o;
  o.id = std::move(id);
  o.type = Obstacle::Type::Box;
  o.size = size;
  o.pose = pose;
  return o;
}

/// A cylinder standing upright, its centre at `centre`.
Obstacle uprightCylinder(std::string id, double radius, double length,
                         const Eigen::Vector3d& centre) {
  Obstacle o;
  o.id = std::move(id);
  o.type = Obstacle::Type::Cylinder;
  o.radius = radius;
  o.length = length;
  o.pose = placed(centre, 0.0);
  return o;
}

/// The hand's orientation whose z is `approach` and whose y (the fingers'
/// closing direction) is `closing`, both unit and orthogonal.
Eigen::Matrix3d handOrientation(const Eigen::Vector3d& approach, const Eigen::Vector3d& closing) {
  Eigen::Matrix3d r;
  r.col(2) = approach.normalized();
  r.col(1) = closing.normalized();
  r.col(0) = r.col(1).cross(r.col(2));
  return r;
}

/// A table top of the sizes the families use, centred 0.3-0.6 m in front,
/// its top at `top` (m, base frame).
struct TableTop {
  Eigen::Isometry3d frame;  ///< centre of its top face, z up
  double depth = 0, width = 0;

  static TableTop draw(Rng& rng, double top) {
    TableTop t;
    t.depth = uniform(rng, 0.6, 1.0);
    t.width = uniform(rng, 0.8, 1.2);
    const double x = uniform(rng, 0.3, 0.6), y = uniform(rng, -0.15, 0.15);
    t.frame = placed(Eigen::Vector3d(x, y, top), uniform(rng, -0.15, 0.15));
    return t;
  }
  static constexpr double kThickness = 0.04;
  Obstacle obstacle() const {
    return boxObstacle("table", Eigen::Vector3d(depth, width, kThickness),
                       frame * Eigen::Translation3d(0, 0, -kThickness / 2));
  }
  /// Whether the base-frame point's footprint lies on the top, `margin` in.
  bool holds(const Eigen::Vector3d& p, double margin) const {
    const Eigen::Vector3d local = frame.inverse() * p;
    return std::abs(local.x()) <= depth / 2 - margin && std::abs(local.y()) <= width / 2 - margin;
  }
};

/// What a family draws before the goal: the obstacles that do not depend on
/// it, and where the hand should be.
struct Draw {
  Scene scene;
  Eigen::Isometry3d target = Eigen::Isometry3d::Identity();  ///< the tool frame, base frame
  Eigen::Vector3d tool = Eigen::Vector3d::Zero();            ///< in the hand frame
  /// Height of the surface a held can stands on; absent: no can.
  std::optional<double> canSupport;
};

/// Draws problems of one family with the judge and the field's bodies: the
/// loop every family shares (candidate, goal, objects, start, straight line).
class FamilyDrawer {
 public:
  using DrawCandidate = std::function<std::optional<Draw>(Rng&)>;
  /// Adds obstacles that may not touch the goal (the table's clutter);
  /// false when they found no room.
  using AddObjects = std::function<bool(Rng&, Scene&, const Eigen::VectorXd& goal)>;

  FamilyDrawer(CollisionChecker& judge, CollisionChecker& bodies)
      : judge_(judge), bodies_(bodies), robot_(judge.robot()) {
    hand_ = robot_.findLink("panda_hand");
    if (hand_ < 0 || robot_.findJoint("panda_finger_joint1") < 0)
      throw Error("problem families: robot '" + robot_.name() +
                  "' is not a Panda (no panda_hand link or panda_finger_joint1)");
    if (robot_.dof() != 7)
      throw Error("problem families: the Panda plans 7 joints, robot '" + robot_.name() + "' " +
                  std::to_string(robot_.dof()));
  }

  /// Whether q clears `shapes` and itself by kClearance for both checkers.
  bool freeForBoth(const std::vector<PlacedShape>& shapes, const Eigen::VectorXd& q) {
    judge_.setObstacles(shapes);
    bodies_.setObstacles(shapes);
    return !judge_.inCollision(q) && !bodies_.inCollision(q) &&
           judge_.signedDistance(q) >= kClearance && bodies_.signedDistance(q) >= kClearance;
  }

  FamilyProblem run(std::uint64_t seed, std::size_t index, const DrawCandidate& drawCandidate,
                    const AddObjects& addObjects) {
    FamilyProblem problem;
    problem.trial.seed = trialSeed(seed, index);
    Rng rng(problem.trial.seed);
    FamilyDraws& draws = problem.draws;
    while (draws.candidates < kMaxCandidates) {
      ++draws.candidates;
      std::optional<Draw> draw = drawCandidate(rng);
      if (!draw) {
        ++draws.misplaced;
        continue;
      }
      Scene scene;
      std::string held;
      const std::optional<Eigen::VectorXd> goal = reach(rng, *draw, scene, held, draws);
      if (!goal) continue;
      if (addObjects && !addObjects(rng, scene, *goal)) {
        ++draws.misplaced;
        continue;
      }
      const std::vector<PlacedShape> shapes = scene.collisionShapes();
      std::optional<Eigen::VectorXd> start;
      for (int k = 0; k < kStartDraws && !start; ++k) {
        Eigen::VectorXd q = pandaReadyPose();
        for (Eigen::Index j = 0; j < q.size(); ++j)
          q[j] += uniform(rng, -kStartPerturbation, kStartPerturbation);
        q = robot_.clampToLimits(q);
        if (freeForBoth(shapes, q)) start = q;
      }
      if (!start) {
        ++draws.startInCollision;
        continue;
      }
      // Objects were placed free of the goal one by one: check it once more whole.
      if (!freeForBoth(shapes, *goal)) {
        ++draws.goalInCollision;
        continue;
      }
      if (!judge_.segmentInCollision(*start, *goal, kLineResolution)) {
        ++draws.lineFree;
        continue;
      }
      scene.setJointValue("panda_finger_joint1", kOpening);
      problem.trial.scene = std::move(scene);
      problem.trial.start = *start;
      problem.trial.goal = *goal;
      problem.heldObject = held;
      return problem;
    }
    throw Error("problem family: " + std::to_string(kMaxCandidates) +
                " candidates gave no problem (seed " + std::to_string(seed) + ", index " +
                std::to_string(index) + ")");
  }

 private:
  /// A goal for the draw: solveHandPose from kIkStarts starts, half near the
  /// ready pose (0.5 rad a joint at most), half uniform in the limits, and
  /// every other one with the hand turned half a turn about its axis (which
  /// a parallel gripper allows); of the goals free with the held can placed
  /// on the reached pose, the nearest to the ready pose, as an IK seeded
  /// with the robot's state would give. `scene` receives the draw's
  /// obstacles and the can.
  std::optional<Eigen::VectorXd> reach(Rng& rng, const Draw& draw, Scene& scene, std::string& held,
                                       FamilyDraws& draws) {
    const Eigen::Isometry3d tool(Eigen::Translation3d(draw.tool));
    const Eigen::Isometry3d halfTurn(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ()));
    const Eigen::VectorXd ready = pandaReadyPose();
    bool converged = false;
    std::optional<Eigen::VectorXd> best;
    for (int k = 0; k < kIkStarts; ++k) {
      Eigen::VectorXd q = ready;
      for (Eigen::Index j = 0; j < q.size(); ++j)
        q[j] = 2 * k < kIkStarts ? q[j] + uniform(rng, -0.5, 0.5)
                                 : uniform(rng, robot_.lowerLimits()[j], robot_.upperLimits()[j]);
      q = robot_.clampToLimits(q);
      const Eigen::Isometry3d target = k % 2 ? draw.target * halfTurn : draw.target;
      if (!solveHandPose(robot_, hand_, tool, target, q)) continue;
      converged = true;
      if (best && (q - ready).norm() >= (*best - ready).norm()) continue;
      Scene candidate = draw.scene;
      std::string id;
      if (draw.canSupport) {
        // The can's centre where the grasp centre came to be, its foot on the support.
        const Eigen::Vector3d centre = robot_.forwardKinematics(q)[hand_] * pandaGraspCentre();
        const double height = 2 * (centre.z() - *draw.canSupport);
        id = "target_can";
        candidate.add(uprightCylinder(id, kCanRadius, height, centre));
      }
      if (freeForBoth(candidate.collisionShapes(), q)) {
        best = q;
        scene = std::move(candidate);
        held = id;
      }
    }
    if (!best) ++(converged ? draws.goalInCollision : draws.unreachable);
    return best;
  }

  CollisionChecker& judge_;
  CollisionChecker& bodies_;
  const RobotModel& robot_;
  int hand_ = -1;
};

/// The side grasp of an upright can at `centre`: the hand horizontal along
/// `yaw`, closing across it, the can's axis along the hand's x.
Eigen::Isometry3d sideGrasp(const Eigen::Vector3d& centre, double yaw, bool flip) {
  const Eigen::Vector3d approach(std::cos(yaw), std::sin(yaw), 0.0);
  const Eigen::Vector3d closing =
      (flip ? -1.0 : 1.0) * Eigen::Vector3d::UnitZ().cross(approach).normalized();
  Eigen::Isometry3d target = Eigen::Isometry3d::Identity();
  target.linear() = handOrientation(approach, closing);
  target.translation() = centre;
  return target;
}

std::optional<Draw> drawTable(Rng& rng) {
  const TableTop table = TableTop::draw(rng, uniform(rng, -0.20, -0.03));
  const double canHeight = uniform(rng, 0.10, 0.14);
  Draw draw;
  draw.scene.add(table.obstacle());
  draw.tool = pandaGraspCentre();
  draw.canSupport = table.frame.translation().z();
  const double reach = uniform(rng, 0.40, 0.70), azimuth = uniform(rng, -1.0, 1.0);
  const Eigen::Vector3d centre(reach * std::cos(azimuth), reach * std::sin(azimuth),
                               table.frame.translation().z() + canHeight / 2);
  if (!table.holds(centre, 0.06)) return std::nullopt;
  draw.target = sideGrasp(centre, azimuth + uniform(rng, -0.5, 0.5), coin(rng));
  return draw;
}

/// 3-8 cans and boxes on the table top, 0.25-0.85 m from the base's axis,
/// none touching another, the target can or the goal (for either checker);
/// false when 40 tries an object did not place them all.
FamilyDrawer::AddObjects tableObjects(FamilyDrawer& drawer) {
  return [&drawer](Rng& rng, Scene& scene, const Eigen::VectorXd& goal) -> bool {
    const Obstacle top = scene.obstacles()[0];  // a copy: add() below moves the list
    const Eigen::Isometry3d frame = top.pose * Eigen::Translation3d(0, 0, top.size.z() / 2);
    struct Footprint {
      Eigen::Vector2d centre;
      double radius;
    };
    std::vector<Footprint> taken;
    for (const Obstacle& o : scene.obstacles())
      if (o.type == Obstacle::Type::Cylinder)
        taken.push_back({o.pose.translation().head<2>(), o.radius});
    const int count = uniformInt(rng, 3, 8);
    int added = 0;
    for (int tries = 0; added < count && tries < 40 * count; ++tries) {
      Obstacle o;
      double footprint = 0.0;
      const Eigen::Vector3d local(uniform(rng, -top.size.x() / 2, top.size.x() / 2),
                                  uniform(rng, -top.size.y() / 2, top.size.y() / 2), 0.0);
      const Eigen::Vector3d foot = frame * local;
      if (coin(rng)) {
        const double r = uniform(rng, 0.03, 0.05), h = uniform(rng, 0.06, 0.20);
        o = uprightCylinder("object_" + std::to_string(added), r, h,
                            foot + Eigen::Vector3d(0, 0, h / 2));
        footprint = r;
      } else {
        const Eigen::Vector3d size(uniform(rng, 0.04, 0.15), uniform(rng, 0.04, 0.15),
                                   uniform(rng, 0.04, 0.15));
        o = boxObstacle(
            "object_" + std::to_string(added), size,
            placed(foot + Eigen::Vector3d(0, 0, size.z() / 2), uniform(rng, -M_PI, M_PI)));
        footprint = size.head<2>().norm() / 2;
      }
      const double reach = foot.head<2>().norm();
      if (reach < 0.25 || reach > 0.85) continue;
      if (std::abs(local.x()) > top.size.x() / 2 - footprint ||
          std::abs(local.y()) > top.size.y() / 2 - footprint)
        continue;
      bool apart = true;
      for (const Footprint& f : taken)
        apart = apart && (f.centre - foot.head<2>()).norm() > f.radius + footprint + 0.01;
      if (!apart) continue;
      if (!drawer.freeForBoth(Scene({o}).collisionShapes(), goal)) continue;
      taken.push_back({foot.head<2>(), footprint});
      scene.add(std::move(o));
      ++added;
    }
    return added == count;
  };
}

std::optional<Draw> drawShelf(Rng& rng) {
  constexpr double kPanel = 0.02, kBoard = 0.02, kBack = 0.01;
  const double width = uniform(rng, 0.6, 0.9), depth = uniform(rng, 0.3, 0.4);
  const int boards = uniformInt(rng, 3, 5);
  const double spacing = uniform(rng, 0.27, 0.33), lift = uniform(rng, 0.04, 0.10);
  const double height = lift + (boards - 1) * spacing;
  const double base = uniform(rng, -0.45, -0.10);
  const double reach = uniform(rng, 0.55, 0.80), azimuth = uniform(rng, -0.6, 0.6);
  const double yaw = azimuth + uniform(rng, -0.3, 0.3);
  // The shelf's frame: the middle of its footprint, x from the open front to
  // the back, z up.
  const Eigen::Isometry3d shelf =
      placed(Eigen::Vector3d(reach * std::cos(azimuth), reach * std::sin(azimuth), base), yaw);
  Draw draw;
  const auto part = [&](const std::string& id, const Eigen::Vector3d& size,
                        const Eigen::Vector3d& centre) {
    draw.scene.add(boxObstacle(id, size, shelf * Eigen::Translation3d(centre)));
  };
  for (const double side : {1.0, -1.0})
    part(side > 0 ? "shelf_side_left" : "shelf_side_right", Eigen::Vector3d(depth, kPanel, height),
         Eigen::Vector3d(0, side * (width - kPanel) / 2, height / 2));
  part("shelf_back", Eigen::Vector3d(kBack, width - 2 * kPanel, height),
       Eigen::Vector3d((depth - kBack) / 2, 0, height / 2));
  for (int k = 0; k < boards; ++k)
    part("shelf_board_" + std::to_string(k),
         Eigen::Vector3d(depth - kBack, width - 2 * kPanel, kBoard),
         Eigen::Vector3d(-kBack / 2, 0, lift + k * spacing - kBoard / 2));
  // A compartment whose board is in the arm's reach.
  std::vector<int> reachable;
  for (int k = 0; k + 1 < boards; ++k) {
    const double top = base + lift + k * spacing;
    if (top > -0.25 && top < 0.75) reachable.push_back(k);
  }
  if (reachable.empty()) return std::nullopt;
  const int board = reachable[uniformInt(rng, 0, static_cast<int>(reachable.size()) - 1)];
  const double boardTop = lift + board * spacing;
  const bool holdsCan = coin(rng);
  const double above = holdsCan ? uniform(rng, 0.10, 0.14) / 2 : uniform(rng, 0.05, 0.10);
  const double inside = uniform(rng, 0.06, std::min(0.20, depth - 0.05));
  const double across = width / 2 - kPanel - 0.13;
  const Eigen::Vector3d centre =
      shelf * Eigen::Vector3d(-depth / 2 + inside, uniform(rng, -across, across), boardTop + above);
  draw.tool = pandaGraspCentre();
  if (holdsCan) draw.canSupport = base + boardTop;
  draw.target = sideGrasp(centre, yaw + uniform(rng, -0.25, 0.25), coin(rng));
  return draw;
}

std::optional<Draw> drawBox(Rng& rng) {
  const TableTop table = TableTop::draw(rng, uniform(rng, -0.20, -0.03));
  const double lx = uniform(rng, 0.3, 0.5), ly = uniform(rng, 0.3, 0.5);
  const double wall = uniform(rng, 0.15, 0.30), thick = uniform(rng, 0.01, 0.02);
  // Anywhere on the top (turned any way, it stays on it), if in the arm's reach.
  const double slack = std::hypot(lx, ly) / 2 + 0.01;
  if (slack > table.depth / 2 || slack > table.width / 2) return std::nullopt;
  const Eigen::Vector3d centre =
      table.frame * Eigen::Vector3d(uniform(rng, slack - table.depth / 2, table.depth / 2 - slack),
                                    uniform(rng, slack - table.width / 2, table.width / 2 - slack),
                                    0.0);
  const double reach = centre.head<2>().norm(), azimuth = std::atan2(centre.y(), centre.x());
  if (reach < 0.35 || reach > 0.70 || std::abs(azimuth) > 0.8) return std::nullopt;
  const Eigen::Isometry3d box = placed(centre, azimuth + uniform(rng, -M_PI / 4, M_PI / 4));
  for (const double sx : {-1.0, 1.0})
    for (const double sy : {-1.0, 1.0})
      if (!table.holds(box * Eigen::Vector3d(sx * lx / 2, sy * ly / 2, 0), 0.01))
        return std::nullopt;
  Draw draw;
  draw.scene.add(table.obstacle());
  const auto part = [&](const std::string& id, const Eigen::Vector3d& size,
                        const Eigen::Vector3d& centre) {
    draw.scene.add(boxObstacle(id, size, box * Eigen::Translation3d(centre)));
  };
  part("box_bottom", Eigen::Vector3d(lx, ly, thick), Eigen::Vector3d(0, 0, thick / 2));
  const double side = wall - thick, mid = thick + side / 2;
  part("box_wall_0", Eigen::Vector3d(lx, thick, side), Eigen::Vector3d(0, (ly - thick) / 2, mid));
  part("box_wall_1", Eigen::Vector3d(lx, thick, side), Eigen::Vector3d(0, -(ly - thick) / 2, mid));
  part("box_wall_2", Eigen::Vector3d(thick, ly - 2 * thick, side),
       Eigen::Vector3d((lx - thick) / 2, 0, mid));
  part("box_wall_3", Eigen::Vector3d(thick, ly - 2 * thick, side),
       Eigen::Vector3d(-(lx - thick) / 2, 0, mid));
  // The hand points down, closing along one of the box's sides (give or take
  // 0.15 rad); its footprint (the field's capsules: 4 cm along its x, 12 cm
  // along its y from its axis) stays inside the walls.
  const double turn = (coin(rng) ? 0.0 : M_PI / 2) + uniform(rng, -0.15, 0.15);
  const double c = std::abs(std::cos(turn)), s = std::abs(std::sin(turn));
  const double hx = 0.04, hy = 0.12;
  const double roomX = lx / 2 - thick - (hx * s + hy * c);
  const double roomY = ly / 2 - thick - (hx * c + hy * s);
  if (roomX < 0 || roomY < 0) return std::nullopt;
  const double below = uniform(rng, 0.03, std::min(0.15, side - 0.02));
  const Eigen::Vector3d tips =
      box * Eigen::Vector3d(uniform(rng, -roomX, roomX), uniform(rng, -roomY, roomY), wall - below);
  const Eigen::Vector3d closing =
      box.linear() * Eigen::Vector3d(std::cos(turn), std::sin(turn), 0.0);
  draw.tool = pandaFingertips();
  draw.target.linear() = handOrientation(-Eigen::Vector3d::UnitZ(), closing);
  draw.target.translation() = tips;
  return draw;
}

}  // namespace

FamilyDraws& FamilyDraws::operator+=(const FamilyDraws& other) {
  candidates += other.candidates;
  misplaced += other.misplaced;
  unreachable += other.unreachable;
  goalInCollision += other.goalInCollision;
  startInCollision += other.startInCollision;
  lineFree += other.lineFree;
  return *this;
}

const char* toString(ProblemFamily family) {
  switch (family) {
    case ProblemFamily::Table:
      return "table";
    case ProblemFamily::Shelf:
      return "shelf";
    case ProblemFamily::Box:
      return "box";
  }
  return "?";
}

ProblemFamily parseProblemFamily(const std::string& name) {
  for (const ProblemFamily f : {ProblemFamily::Table, ProblemFamily::Shelf, ProblemFamily::Box})
    if (name == toString(f)) return f;
  throw Error("unknown problem family '" + name + "' (table, shelf or box)");
}

Eigen::VectorXd pandaReadyPose() {
  Eigen::VectorXd q(7);
  q << 0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785;
  return q;
}

Eigen::Vector3d pandaPadMidpoint() {
  return {0.0, 0.0, kFingerJoint + kPadMiddle};
}

Eigen::Vector3d pandaGraspCentre() {
  return {0.0, 0.0, kFingerJoint + kPadMiddle + kPastPads};
}

Eigen::Vector3d pandaFingertips() {
  return {0.0, 0.0, kFingerJoint + kFingerLength};
}

FamilyProblem tableProblem(CollisionChecker& judge, CollisionChecker& bodies, std::uint64_t seed,
                           std::size_t index) {
  FamilyDrawer drawer(judge, bodies);
  return drawer.run(seed, index, drawTable, tableObjects(drawer));
}

FamilyProblem shelfProblem(CollisionChecker& judge, CollisionChecker& bodies, std::uint64_t seed,
                           std::size_t index) {
  FamilyDrawer drawer(judge, bodies);
  return drawer.run(seed, index, drawShelf, nullptr);
}

FamilyProblem boxProblem(CollisionChecker& judge, CollisionChecker& bodies, std::uint64_t seed,
                         std::size_t index) {
  FamilyDrawer drawer(judge, bodies);
  return drawer.run(seed, index, drawBox, nullptr);
}

FamilyProblem familyProblem(ProblemFamily family, CollisionChecker& judge, CollisionChecker& bodies,
                            std::uint64_t seed, std::size_t index) {
  switch (family) {
    case ProblemFamily::Table:
      return tableProblem(judge, bodies, seed, index);
    case ProblemFamily::Shelf:
      return shelfProblem(judge, bodies, seed, index);
    case ProblemFamily::Box:
      return boxProblem(judge, bodies, seed, index);
  }
  throw Error("unknown problem family");
}

bool solveHandPose(const RobotModel& robot, int link, const Eigen::Isometry3d& tool,
                   const Eigen::Isometry3d& target, Eigen::VectorXd& q, int maxIterations) {
  constexpr double kTolerance = 1e-7, kDamping = 1e-4, kMaxStep = 0.2;
  const std::size_t n = robot.dof();
  std::vector<Eigen::Isometry3d> poses;
  Eigen::Matrix<double, 6, Eigen::Dynamic> jacobian(6, n);
  for (int iteration = 0; iteration <= maxIterations; ++iteration) {
    robot.forwardKinematics(q, poses);
    const Eigen::Isometry3d at = poses[link] * tool;
    Eigen::Matrix<double, 6, 1> error;
    error.head<3>() = target.translation() - at.translation();
    const Eigen::AngleAxisd turn(target.linear() * at.linear().transpose());
    error.tail<3>() = turn.angle() * turn.axis();
    if (error.head<3>().norm() < kTolerance && error.tail<3>().norm() < kTolerance) return true;
    if (iteration == maxIterations) break;
    jacobian.topRows<3>() = robot.pointJacobian(poses, link, at.translation());
    jacobian.bottomRows<3>().setZero();
    for (int l = link; l > 0; l = robot.links()[l].parent) {
      const Joint& joint = robot.joints()[robot.links()[l].parentJoint];
      if (joint.activeIndex < 0 || joint.type == Joint::Type::Prismatic) continue;
      jacobian.bottomRows<3>().col(joint.activeIndex) += poses[l].linear() * joint.axis;
    }
    const Eigen::Matrix<double, 6, 6> damped =
        jacobian * jacobian.transpose() + kDamping * Eigen::Matrix<double, 6, 6>::Identity();
    Eigen::VectorXd step = jacobian.transpose() * damped.ldlt().solve(error);
    const double largest = step.cwiseAbs().maxCoeff();
    if (largest > kMaxStep) step *= kMaxStep / largest;
    q = robot.clampToLimits(q + step);
  }
  return false;
}

}  // namespace cdf_mppi
