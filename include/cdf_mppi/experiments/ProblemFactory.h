#pragma once

#include <ompl/base/MotionValidator.h>
#include <ompl/base/Planner.h>
#include <ompl/geometric/SimpleSetup.h>
#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "cdf_mppi/cdf/ContactLibrary.h"
#include "cdf_mppi/cdf/DistanceField.h"
#include "cdf_mppi/collision/CollisionChecker.h"
#include "cdf_mppi/control/OneStepMppi.h"
#include "cdf_mppi/robot/RobotModel.h"
#include "cdf_mppi/scene/Scene.h"

namespace cdf_mppi::planning {

/// One planning problem, set up the same way for every planner: OMPL's
/// SimpleSetup (a RealVectorStateSpace bounded by the joint limits, a
/// CdfStateValidityChecker that judges with the exact checker, the start,
/// and a GoalState whose threshold is the goal tolerance) together with what
/// made it and what CdfMppiPlanner needs.
struct Problem {
  std::string name;  ///< "two_link", "panda_s1 trial 3", ...
  std::shared_ptr<const RobotModel> robot;
  Scene scene;
  /// Options of the exact checker (SRDF, self-collision) the problem is judged with.
  CollisionChecker::Options checkerOptions;
  /// The fields: obstacles (the scene's balls with their radii) and, for a
  /// robot with self-collision, the robot itself. Together they cover what
  /// the checker judges, so CdfMotionValidator and the validity checker's
  /// shortcut are sound with them.
  DistanceFields fields;
  OneStepMppi::Parameters parameters;  ///< CdfMppiPlanner's defaults for this robot
  double goalTolerance = 0.1;          ///< rad, also the GoalState's threshold
  int maxSteps = 1000;                 ///< CdfMppiPlanner's step limit per attempt
  /// Joint-space resolution (rad) of OMPL's motion checks, set on the space
  /// information, and of the CDF motion validator's fallback.
  double checkResolution = 0.01;
  Eigen::VectorXd start, goal;
  std::shared_ptr<::ompl::geometric::SimpleSetup> setup;

  /// A new exact checker with the scene's obstacles: one per validity
  /// checker, motion validator or thread (FCL objects are not shared).
  std::unique_ptr<CollisionChecker> makeChecker() const;
};

/// What a problem needs beyond its name.
struct ProblemOptions {
  /// Contact library for robots of more than 2 joints (ContactLibraryCdf);
  /// 2-joint robots get the exact GridCdf instead.
  std::shared_ptr<const ContactLibrary> library;
  int gridResolution = 1024;  ///< GridCdf nodes per joint
  std::uint64_t seed = 1;     ///< seed of the trial draws
  /// Joints held at these positions (the command line's --joints); they win
  /// over the scene's joint values and the URDF's defaults.
  std::map<std::string, double> heldJoints;
  /// sceneProblem's Problem::name, in its messages too; "" for "<robot> in <scene file>".
  std::string name;
};

/// Table `tab:hyper2d` ("Ours") with the covariance floor and temperature of
/// README.md: the two-link robot's CDF-MPPI parameters.
OneStepMppi::Parameters twoLinkParameters();
/// Table `tab:hyper7d` ("Ours"), as bench_panda runs it.
OneStepMppi::Parameters pandaParameters();
/// CdfMppiPlanner's defaults for a robot, as sceneProblem gives them:
/// twoLinkParameters() for a robot of 2 joints, pandaParameters() for the
/// Panda (robot name "panda": what its tables were measured with, whatever
/// its URDF says), and for any other robot pandaParameters() with
/// maxVelocity, the clip of the sampled joint velocities, lowered or raised to
/// the smallest URDF velocity limit of its active joints (Joint::velocityLimit;
/// the Panda's 2.7 rad/s where none gives one). The other values are in
/// radians of configuration space and kept: the goal tolerance (0.03 rad), the
/// field's activation distance and the covariances do not scale with the
/// arm's size, and its steps (timeStep * maxVelocity) follow its speed.
OneStepMppi::Parameters defaultParameters(const RobotModel& robot);
/// `p` with what this project adds to the paper switched on, at the values
/// bench_panda measured: the control barrier (safetyRate 5/s), the deadlock
/// escape (escapeWindow 50 steps) and the slowing on arrival (goalGain 3/s).
/// ompl_bench's "CDF-MPPI+safe" and bench_panda's defaults.
OneStepMppi::Parameters withExtensions(OneStepMppi::Parameters p);

/// The paper's 2-DoF experiment: the two circles; the paper's start (2.1, 1.2)
/// and goal (-2.1, -0.9) when `trial` < 0, else trial `trial` of the random
/// free start/goal pairs bench_two_link draws from the same seed.
Problem twoLinkProblem(int trial = -1, const ProblemOptions& options = ProblemOptions());

/// The Panda's Scenario 1 (`scenario` 1, the cross) or 2 (walls and ring),
/// trial `trial` of pandaScenario1Trial / pandaScenario2Trial with
/// options.seed, judged with robots/panda/panda.srdf. Needs options.library.
Problem pandaProblem(int scenario, std::size_t trial, const ProblemOptions& options);

/// The robot of a URDF as a scene holds it: `heldJoints` held, then every
/// joint the scene gives a value that the robot does not plan (a MoveIt
/// robot state lists the arm's joints too: those stay planned; a mimic joint
/// follows its master). A joint the scene names that the robot lacks is an
/// Error naming it.
RobotModel sceneRobot(const std::string& urdfPath, const Scene& scene,
                      const std::map<std::string, double>& heldJoints);

/// A robot from a URDF (with an optional SRDF) among the obstacles of a
/// scene file, from `start` to `goal`, held as sceneRobot says with
/// options.heldJoints. Throws Error naming the file or the configuration at
/// fault.
Problem sceneProblem(const std::string& urdfPath, const std::string& srdfPath,
                     const std::string& scenePath, const Eigen::VectorXd& start,
                     const Eigen::VectorXd& goal, const ProblemOptions& options);

/// What sceneProblem checks before it builds a field (for which a robot of
/// more than 2 joints needs the contact library): the robot and the scene
/// load, the start and goal have the robot's joints, lie within its limits
/// and are free. Throws the Error sceneProblem would; returns the robot as
/// the problem holds it, so that a caller of many problems (ompl_bench
/// --problems) checks them all before it loads a library or runs one.
RobotModel checkSceneProblem(const std::string& urdfPath, const std::string& srdfPath,
                             const std::string& scenePath, const Eigen::VectorXd& start,
                             const Eigen::VectorXd& goal, const ProblemOptions& options);

/// Whether problems of `robot` judged with `checkerOptions` need
/// ProblemOptions::library: all but those of 2-joint robots without
/// self-collision pairs to judge.
bool needsContactLibrary(const std::shared_ptr<const RobotModel>& robot,
                         const CollisionChecker::Options& checkerOptions);

/// "two_link", "panda_s1" or "panda_s2" with trial `trial` (-1: two_link's
/// paper pair, 0 for the Panda). Throws Error on another name.
Problem namedProblem(const std::string& name, int trial, const ProblemOptions& options);

/// Whether the exact checker finds every state of the path inside the joint
/// limits and every segment free, checked at `resolution` (rad): the dense
/// re-check of every path a program reports as a success.
bool judgedFree(const ::ompl::geometric::PathGeometric& path, const CollisionChecker& judge,
                double resolution);

/// A CdfMotionValidator on the problem's space with its own checker and the
/// problem's fields, stepping by `resolution` (rad) where they certify less.
std::shared_ptr<::ompl::base::MotionValidator> makeCdfMotionValidator(const Problem& problem,
                                                                      double resolution);

/// Names makePlanner knows, the benchmark's rows: "CDF-MPPI", "RRT",
/// "RRTConnect", "PRM", "RRTstar", "BITstar", "KPIECE1".
const std::vector<std::string>& benchmarkPlannerNames();

/// CDF-MPPI as the benchmark runs it: "CDF-MPPI" (single attempt, the
/// problem's parameters), "CDF-MPPI+restarts" (restarts from the last valid
/// state while time remains), "CDF-MPPI+safe" (restarts, and withExtensions:
/// barrier, escape, arrival) and "CDF-MPPI+guided" (the same with the guide
/// in place of the escape).
const std::vector<std::string>& cdfMppiVariants();

/// A planner by name (benchmarkPlannerNames() or cdfMppiVariants()) on the
/// problem's space information, allocated through
/// allocatePlanner ("geometric::" + name) as any OMPL application would.
/// CDF-MPPI then gets the problem's parameters, goal tolerance and step
/// limit (its fields from the problem's validity checker); OMPL's planners
/// keep their defaults. Throws Error listing the names otherwise.
::ompl::base::PlannerPtr makePlanner(const std::string& name, const Problem& problem);

/// The same as an allocator for SimpleSetup::setPlannerAllocator or
/// Benchmark::addPlannerAllocator; the name is checked now.
::ompl::base::PlannerAllocator plannerAllocator(const std::string& name, const Problem& problem);

}  // namespace cdf_mppi::planning
