#include "cdf_mppi/experiments/ProblemFactory.h"

#include <ompl/base/ScopedState.h>
#include <ompl/base/spaces/RealVectorStateProjections.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/tools/config/MagicConstants.h>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "cdf_mppi/DataPath.h"
#include "cdf_mppi/Error.h"
#include "cdf_mppi/cdf/CapsuleModel.h"
#include "cdf_mppi/cdf/ContactLibraryCdf.h"
#include "cdf_mppi/cdf/GridCdf.h"
#include "cdf_mppi/experiments/Scenarios.h"
#include "cdf_mppi/ompl/CdfMotionValidator.h"
#include "cdf_mppi/ompl/CdfMppiPlanner.h"
#include "cdf_mppi/ompl/CdfStateValidityChecker.h"
#include "cdf_mppi/ompl/JointStateMap.h"
#include "cdf_mppi/ompl/PlannerRegistry.h"
#include "cdf_mppi/scene/MoveItScene.h"

namespace cdf_mppi::planning {

namespace ob = ::ompl::base;
namespace og = ::ompl::geometric;

std::unique_ptr<CollisionChecker> Problem::makeChecker() const {
  auto checker = std::make_unique<CollisionChecker>(robot, checkerOptions);
  checker->setObstacles(scene.collisionShapes());
  return checker;
}

OneStepMppi::Parameters twoLinkParameters() {
  OneStepMppi::Parameters p;
  p.samples = 200;
  p.timeStep = 0.01;
  p.maxVelocity = 3.0;
  p.cost.obstacleAngleWeight = 20.0;
  p.cost.goalAngleWeight = 10.0;
  p.cost.activationDistance = 0.5;
  p.update.temperature = 0.03;
  p.update.meanFilter = 0.5;
  p.update.covarianceFilter = 0.5;
  p.update.covarianceFloor = 1e-3;
  return p;
}

OneStepMppi::Parameters pandaParameters() {
  OneStepMppi::Parameters p = twoLinkParameters();
  p.maxVelocity = 2.7;
  p.cost.activationDistance = 1.0;
  return p;
}

OneStepMppi::Parameters defaultParameters(const RobotModel& robot) {
  if (robot.dof() == 2) return twoLinkParameters();
  OneStepMppi::Parameters p = pandaParameters();
  if (robot.name() == "panda") return p;
  double slowest = std::numeric_limits<double>::infinity();
  for (const int j : robot.activeJoints())
    slowest = std::min(slowest, robot.joints()[j].velocityLimit);
  if (std::isfinite(slowest)) p.maxVelocity = slowest;
  return p;
}

OneStepMppi::Parameters withExtensions(OneStepMppi::Parameters p) {
  p.safetyRate = 5.0;
  p.escapeWindow = 50;
  p.goalGain = 3.0;
  return p;
}

namespace {

/// Whether fieldsFor needs a contact library: for any robot but a 2-joint
/// one (the grid field) without self pairs to judge.
bool needsLibrary(const RobotModel& robot, const std::vector<std::pair<int, int>>& selfPairs) {
  return robot.dof() != 2 || !selfPairs.empty();
}

/// The obstacle field (the scene's balls with their radii: a field of the
/// centres alone would certify configurations that touch a ball) and, when
/// the checker judges self-collision, the robot's own field.
DistanceFields fieldsFor(const Problem& p, const ProblemOptions& options) {
  const std::vector<std::pair<int, int>> selfPairs = p.makeChecker()->selfCollisionPairs();
  if (needsLibrary(*p.robot, selfPairs) && !options.library)
    throw Error("problem '" + p.name + "': robot '" + p.robot->name() + "' (" +
                std::to_string(p.robot->dof()) +
                " joints) needs a contact library (ProblemOptions::library)");
  // Only surfaces within the robot's reach get balls: a floor of any size
  // costs the field the disc the arm can touch. The contact-library field
  // takes boxes and cylinders whole (one term each); the grid field, balls
  // only.
  const Reach reach = fieldReach(*p.robot);
  DistanceFields fields;
  if (p.robot->dof() == 2) {
    fields.push_back(std::make_shared<GridCdf>(
        p.robot, p.scene.spheres(Scene::kSpacing, Scene::kMaxSpheres, reach),
        options.gridResolution));
  } else {
    FieldObstacles obstacles = p.scene.fieldObstacles(Scene::kSpacing, Scene::kMaxSpheres, reach);
    fields.push_back(std::make_shared<ContactLibraryCdf>(
        p.robot, options.library, std::move(obstacles.balls), std::move(obstacles.solids),
        ContactLibraryCdf::Options()));
  }
  if (!selfPairs.empty()) {
    ContactLibraryCdf::Options self;
    self.selfPairs = selfPairs;
    fields.push_back(
        std::make_shared<ContactLibraryCdf>(p.robot, options.library, std::vector<Sphere>{}, self));
  }
  return fields;
}

/// OMPL 1.5.2's default projection of a space of up to 2 dimensions,
/// RealVectorIdentityProjectionEvaluator, copies getDimension() *
/// sizeof(double) values into a vector of getDimension() (a byte count used
/// as an element count): KPIECE1 and the other projection-based planners
/// abort on Eigen's assertion in Debian's build and overrun the vector
/// without it (ompl/ompl#915). The same identity map as a linear projection,
/// with the same cell sizes; given cell sizes make OMPL keep it on setup().
void registerWorkingProjection(ob::RealVectorStateSpace& space) {
  const unsigned int n = space.getDimension();
  std::vector<double> cellSizes(n);
  for (unsigned int i = 0; i < n; ++i)
    cellSizes[i] = (space.getBounds().high[i] - space.getBounds().low[i]) /
                   ::ompl::magic::PROJECTION_DIMENSION_SPLITS;
  space.registerDefaultProjection(std::make_shared<ob::RealVectorLinearProjectionEvaluator>(
      &space, cellSizes, Eigen::MatrixXd::Identity(n, n)));
}

/// The start and goal fit the robot (joint count, limits) and are free.
void checkEnds(const Problem& p) {
  p.robot->validateConfiguration(p.start, "problem '" + p.name + "' start");
  p.robot->validateConfiguration(p.goal, "problem '" + p.name + "' goal");
  const std::unique_ptr<CollisionChecker> checker = p.makeChecker();
  for (const auto& [what, q] : {std::pair{"start", &p.start}, {"goal", &p.goal}}) {
    Contact contact;
    if (checker->inCollision(*q, &contact))
      throw Error("problem '" + p.name + "' " + what +
                  " is in collision: " + checker->describe(contact));
  }
}

/// The SimpleSetup every planner of the problem shares (its ends checked).
void makeSetup(Problem& p) {
  const RobotModel& robot = *p.robot;
  const unsigned int n = static_cast<unsigned int>(robot.dof());
  const auto space = jointSpace(robot.lowerLimits(), robot.upperLimits());
  const std::vector<std::string> names = robot.activeJointNames();
  for (unsigned int i = 0; i < n; ++i)
    space->setDimensionName(i, names[i]);
  if (n <= 2) registerWorkingProjection(*space);
  p.setup = std::make_shared<og::SimpleSetup>(space);
  const ob::SpaceInformationPtr& si = p.setup->getSpaceInformation();
  si->setStateValidityChecker(
      std::make_shared<CdfStateValidityChecker>(si, p.makeChecker(), p.fields));
  si->setStateValidityCheckingResolution(p.checkResolution / space->getMaximumExtent());
  ob::ScopedState<> start(space), goal(space);
  for (unsigned int i = 0; i < n; ++i)
    start[i] = p.start[i], goal[i] = p.goal[i];
  p.setup->setStartAndGoalStates(start, goal, p.goalTolerance);
}

std::shared_ptr<const RobotModel> loadShippedRobot(const std::string& relative) {
  return std::make_shared<const RobotModel>(RobotModel::loadUrdf(dataPath(relative)));
}

}  // namespace

Problem twoLinkProblem(int trial, const ProblemOptions& options) {
  Problem p;
  p.name = trial < 0 ? "two_link" : "two_link trial " + std::to_string(trial);
  p.robot = loadShippedRobot("robots/two_link/two_link.urdf");
  p.scene = twoLinkScene();
  p.parameters = twoLinkParameters();
  p.goalTolerance = 0.1;
  if (trial < 0) {
    p.start = twoLinkPaperStart();
    p.goal = twoLinkPaperGoal(0);
  } else {
    // bench_two_link's draws: free pairs farther apart than the tolerance.
    const std::unique_ptr<CollisionChecker> checker = p.makeChecker();
    std::mt19937_64 rng(options.seed);
    for (int drawn = -1; drawn < trial;) {
      p.start = sampleFreeConfiguration(*checker, rng);
      p.goal = sampleFreeConfiguration(*checker, rng);
      if ((p.goal - p.start).norm() > p.goalTolerance) ++drawn;
    }
  }
  checkEnds(p);
  p.fields = fieldsFor(p, options);
  makeSetup(p);
  return p;
}

Problem pandaProblem(int scenario, std::size_t trial, const ProblemOptions& options) {
  if (scenario != 1 && scenario != 2)
    throw Error("Panda scenario " + std::to_string(scenario) + " does not exist (1 or 2)");
  Problem p;
  p.name = "panda_s" + std::to_string(scenario) + " trial " + std::to_string(trial);
  p.robot = loadShippedRobot("robots/panda/panda.urdf");
  p.checkerOptions.srdfPath = dataPath("robots/panda/panda.srdf");
  {
    CollisionChecker checker(p.robot, p.checkerOptions);
    const ScenarioTrial t = scenario == 1 ? pandaScenario1Trial(checker, options.seed, trial)
                                          : pandaScenario2Trial(checker, options.seed, trial);
    p.scene = t.scene;
    p.start = t.start;
    p.goal = t.goal;
  }
  p.parameters = pandaParameters();
  p.goalTolerance = 0.03;
  checkEnds(p);
  p.fields = fieldsFor(p, options);
  makeSetup(p);
  return p;
}

RobotModel sceneRobot(const std::string& urdfPath, const Scene& scene,
                      const std::map<std::string, double>& heldJoints) {
  RobotModel::LoadOptions options;
  options.heldJointValues = heldJoints;
  RobotModel robot = RobotModel::loadUrdf(urdfPath, options);
  bool more = false;
  for (const auto& [name, value] : scene.jointValues()) {
    if (heldJoints.count(name)) continue;
    const int index = robot.findJoint(name);
    if (index < 0)
      throw Error("the scene gives joint '" + name + "' a position, but " + urdfPath +
                  " has no such joint");
    const Joint& joint = robot.joints()[index];
    if (joint.activeIndex >= 0 || joint.mimicOf >= 0 || !joint.movable()) continue;
    options.heldJointValues[name] = value;
    more = true;
  }
  return more ? RobotModel::loadUrdf(urdfPath, options) : robot;
}

namespace {

/// sceneProblem as far as it goes without a field: robot, scene, the
/// judge's options, and the ends checked.
Problem checkedSceneProblem(const std::string& urdfPath, const std::string& srdfPath,
                            const std::string& scenePath, const Eigen::VectorXd& start,
                            const Eigen::VectorXd& goal, const ProblemOptions& options) {
  Problem p;
  p.scene = loadSceneFile(scenePath);
  p.robot = std::make_shared<const RobotModel>(sceneRobot(urdfPath, p.scene, options.heldJoints));
  p.name = options.name.empty() ? p.robot->name() + " in " + scenePath : options.name;
  p.checkerOptions.srdfPath = srdfPath;
  p.start = start;
  p.goal = goal;
  checkEnds(p);
  return p;
}

}  // namespace

RobotModel checkSceneProblem(const std::string& urdfPath, const std::string& srdfPath,
                             const std::string& scenePath, const Eigen::VectorXd& start,
                             const Eigen::VectorXd& goal, const ProblemOptions& options) {
  return *checkedSceneProblem(urdfPath, srdfPath, scenePath, start, goal, options).robot;
}

bool needsContactLibrary(const std::shared_ptr<const RobotModel>& robot,
                         const CollisionChecker::Options& checkerOptions) {
  return needsLibrary(*robot, CollisionChecker(robot, checkerOptions).selfCollisionPairs());
}

Problem sceneProblem(const std::string& urdfPath, const std::string& srdfPath,
                     const std::string& scenePath, const Eigen::VectorXd& start,
                     const Eigen::VectorXd& goal, const ProblemOptions& options) {
  Problem p = checkedSceneProblem(urdfPath, srdfPath, scenePath, start, goal, options);
  p.parameters = defaultParameters(*p.robot);
  p.goalTolerance = p.robot->dof() == 2 ? 0.1 : 0.03;
  p.fields = fieldsFor(p, options);
  makeSetup(p);
  return p;
}

Problem namedProblem(const std::string& name, int trial, const ProblemOptions& options) {
  if (name == "two_link") return twoLinkProblem(trial, options);
  const std::size_t index = static_cast<std::size_t>(std::max(trial, 0));
  if (name == "panda_s1") return pandaProblem(1, index, options);
  if (name == "panda_s2") return pandaProblem(2, index, options);
  throw Error("unknown problem '" + name + "' (two_link, panda_s1, panda_s2)");
}

bool judgedFree(const og::PathGeometric& path, const CollisionChecker& judge, double resolution) {
  const JointStateMap joints(path.getSpaceInformation()->getStateSpace(), "judgedFree");
  for (std::size_t i = 0; i < path.getStateCount(); ++i) {
    const Eigen::VectorXd b = joints.configuration(path.getState(i));
    if (!judge.robot().withinLimits(b)) return false;
    if (i == 0
            ? judge.inCollision(b)
            : judge.segmentInCollision(joints.configuration(path.getState(i - 1)), b, resolution))
      return false;
  }
  return true;
}

std::shared_ptr<ob::MotionValidator> makeCdfMotionValidator(const Problem& problem,
                                                            double resolution) {
  return std::make_shared<CdfMotionValidator>(problem.setup->getSpaceInformation(),
                                              problem.makeChecker(), problem.fields, resolution);
}

// ------------------------------------------------------------------ planners

const std::vector<std::string>& cdfMppiVariants() {
  static const std::vector<std::string> names = {"CDF-MPPI", "CDF-MPPI+restarts", "CDF-MPPI+safe",
                                                 "CDF-MPPI+guided"};
  return names;
}

const std::vector<std::string>& benchmarkPlannerNames() {
  static const std::vector<std::string> names = {"CDF-MPPI", "RRT",     "RRTConnect", "PRM",
                                                 "RRTstar",  "BITstar", "KPIECE1"};
  return names;
}

namespace {

/// What CDF-MPPI takes from a problem, copied so that an allocator outlives it.
struct CdfMppiSettings {
  OneStepMppi::Parameters parameters;
  CdfMppiPlanner::Settings settings;
};

bool known(const std::vector<std::string>& names, const std::string& name) {
  return std::find(names.begin(), names.end(), name) != names.end();
}

ob::PlannerPtr allocateFor(const std::string& name, const ob::SpaceInformationPtr& si,
                           const CdfMppiSettings& cdf) {
  if (!known(benchmarkPlannerNames(), name) && !known(cdfMppiVariants(), name)) {
    std::string names;
    for (const auto* list : {&benchmarkPlannerNames(), &cdfMppiVariants()})
      for (const std::string& n : *list)
        if (names.find(n + ",") == std::string::npos) names += n + ", ";
    throw Error("unknown planner '" + name + "' (" + names.substr(0, names.size() - 2) + ")");
  }
  if (!known(cdfMppiVariants(), name)) return allocatePlanner("geometric::" + name, si);
  // By name, as any OMPL application would: the fields come from the
  // problem's CdfStateValidityChecker.
  auto planner =
      std::dynamic_pointer_cast<CdfMppiPlanner>(allocatePlanner(kCdfMppiPlannerName, si));
  OneStepMppi::Parameters parameters = cdf.parameters;
  CdfMppiPlanner::Settings settings = cdf.settings;
  settings.restarts = name != "CDF-MPPI";
  if (name == "CDF-MPPI+safe" || name == "CDF-MPPI+guided") parameters = withExtensions(parameters);
  if (name == "CDF-MPPI+guided") {  // the guide replaces the escape
    parameters.escapeWindow = 0;
    settings.guided = true;
  }
  planner->setParameters(parameters);
  planner->setSettings(settings);
  planner->setName(name);
  return planner;
}

CdfMppiSettings settingsOf(const Problem& problem) {
  CdfMppiSettings cdf{problem.parameters, {}};
  cdf.settings.goalTolerance = problem.goalTolerance;
  cdf.settings.maxSteps = problem.maxSteps;
  return cdf;
}

}  // namespace

ob::PlannerPtr makePlanner(const std::string& name, const Problem& problem) {
  return allocateFor(name, problem.setup->getSpaceInformation(), settingsOf(problem));
}

ob::PlannerAllocator plannerAllocator(const std::string& name, const Problem& problem) {
  const CdfMppiSettings settings = settingsOf(problem);
  allocateFor(name, problem.setup->getSpaceInformation(), settings);  // unknown names fail now
  return [name, settings](const ob::SpaceInformationPtr& si) {
    return allocateFor(name, si, settings);
  };
}

}  // namespace cdf_mppi::planning
