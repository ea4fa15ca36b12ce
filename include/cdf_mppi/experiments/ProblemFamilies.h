#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "cdf_mppi/collision/CollisionChecker.h"
#include "cdf_mppi/experiments/Scenarios.h"
#include "cdf_mppi/robot/RobotModel.h"

namespace cdf_mppi {

/// The Panda problems users benchmark planners with, as MoveIt users set
/// them up (boxes and cylinders), each reproducible from its seed and index:
///
/// - Table: a table top (0.6-1.0 m deep, 0.8-1.2 m wide, 4 cm thick, centred
///   0.3-0.6 m in front of the base, its top 3-20 cm below the robot's base
///   plane), 3-8 objects on it (cans of radius 3-5 cm, boxes of 4-15 cm) and
///   the grasp target: a can of radius 3 cm and height 10-14 cm standing on
///   the top, held in a side grasp (the hand horizontal, the can's axis along
///   the hand's x, across the fingers' closing direction) with its centre at
///   pandaGraspCentre().
/// - Shelf: a bookshelf (two side panels, a back, 3-5 boards 0.27-0.33 m
///   apart, 0.3-0.4 m deep, 0.6-0.9 m wide, its foot 10-45 cm below the
///   base plane) centred 0.55-0.8 m from the base and turned up to 0.3 rad
///   away from facing it; the goal puts the hand into a compartment,
///   pointing horizontally into it (up to 0.25 rad off the shelf's axis),
///   the grasp centre 5-10 cm above a board; half the problems hold a can
///   (as the table's) standing on that board.
/// - Box: an open box (a bottom and four walls, 0.3-0.5 m a side, walls
///   0.15-0.3 m high and 1-2 cm thick) on a table top as the table family's,
///   0.35-0.7 m from the base's axis; the goal points the hand down with the
///   fingertips (pandaFingertips()) 3-15 cm below the rim, inside the walls.
///
/// Every problem starts at the ready pose perturbed by up to 0.1 rad a joint
/// and ends at a goal found by solveHandPose (of 8 starts, the free goal
/// nearest to the ready pose); start and goal are within the limits and
/// clear every obstacle and the robot itself by 0.5 mm or more for the
/// exact checker (the judge) and for the field's bodies
/// (RobotModel::withFieldBodiesAsCollision), and the straight joint-space
/// line between them collides for the judge (checked every 0.01 rad); a
/// draw that misses any of this is redrawn. No floor, and table tops 3 cm or
/// more below the base plane: they were drawn so while the field's capsules
/// of panda_link0 reached 8.3 cm below it. The base is now its hull to the
/// field, so a top at z = 0 would be free; no family draws one yet. The
/// scene holds the fingers' opening,
/// panda_finger_joint1 = 0.04 (Scene::jointValues).
enum class ProblemFamily { Table, Shelf, Box };

/// "table", "shelf", "box".
const char* toString(ProblemFamily family);
/// The family of that name; throws Error naming it otherwise.
ProblemFamily parseProblemFamily(const std::string& name);

/// The Panda's ready pose [0, -0.785, 0, -2.356, 0, 1.571, 0.785].
Eigen::VectorXd pandaReadyPose();

/// The point midway between the Panda's finger pads, in the panda_hand frame:
/// (0, 0, 0.1034). The fingers' joints sit 0.0584 m along the hand's z; the
/// flat inner face of finger.obj (its y = 0 plane, 0.04 m from the hand's
/// axis when open) runs from z = 0.0362 to 0.0538 in the finger's frame, its
/// middle 0.0450 (Franka's own TCP is 0.1034 m past the flange too).
Eigen::Vector3d pandaPadMidpoint();
/// Where a held can's centre goes: 3 mm past the pad midpoint, (0, 0,
/// 0.1064). At the midpoint a can of radius 3 cm would touch the field's
/// capsule over the palm (whose top is 0.0734 m along the hand's z); 3 mm
/// out it clears that capsule by 3 mm and the left finger's by 1.0 mm.
Eigen::Vector3d pandaGraspCentre();
/// The fingertips' midpoint, (0, 0, 0.1122): finger.obj reaches 0.0538 m.
Eigen::Vector3d pandaFingertips();

/// What drawing one problem took; every count includes the accepted draw's.
struct FamilyDraws {
  std::size_t candidates = 0;  ///< scenes and goal targets drawn
  std::size_t misplaced =
      0;  ///< the target or the box fell off its support, or the objects found no room
  std::size_t unreachable = 0;       ///< no solveHandPose start converged in the limits
  std::size_t goalInCollision = 0;   ///< every goal reached collided (judge or bodies)
  std::size_t startInCollision = 0;  ///< no perturbed ready pose was free
  std::size_t lineFree = 0;          ///< the straight line from start to goal was free

  FamilyDraws& operator+=(const FamilyDraws& other);
};

/// A problem of a family with what made it.
struct FamilyProblem {
  ScenarioTrial trial;     ///< scene, start, goal, and the seed that regenerates it
  std::string heldObject;  ///< id of the obstacle between the fingers at the goal; "" for none
  FamilyDraws draws;
};

/// Problem `index` of the family drawn with `seed` (std::mt19937_64 seeded
/// from both): the same arguments give the same problem. `judge` is a Panda
/// (links panda_hand, joints panda_finger_joint1) and `bodies` its
/// fieldBodiesChecker (Scenarios.h); their obstacles are replaced. Throws Error when
/// 10000 candidates give no problem.
FamilyProblem tableProblem(CollisionChecker& judge, CollisionChecker& bodies, std::uint64_t seed,
                           std::size_t index);
FamilyProblem shelfProblem(CollisionChecker& judge, CollisionChecker& bodies, std::uint64_t seed,
                           std::size_t index);
FamilyProblem boxProblem(CollisionChecker& judge, CollisionChecker& bodies, std::uint64_t seed,
                         std::size_t index);
FamilyProblem familyProblem(ProblemFamily family, CollisionChecker& judge, CollisionChecker& bodies,
                            std::uint64_t seed, std::size_t index);

/// Inverse kinematics by damped least squares: moves q (in: where to start;
/// out: where it ended) until the frame `tool`, fixed to `link` (in the
/// link's frame), lies on `target` (base frame), position and orientation.
/// Each step is dq = J^T (J J^T + 1e-4 I)^-1 e on the 6-D error (metres and
/// radians), at most 0.2 rad a joint, and q is clamped into the limits after
/// it. Returns whether it came within 1e-7 m and 1e-7 rad in
/// `maxIterations` steps. Revolute and prismatic joints; mimic joints are
/// not followed.
bool solveHandPose(const RobotModel& robot, int link, const Eigen::Isometry3d& tool,
                   const Eigen::Isometry3d& target, Eigen::VectorXd& q, int maxIterations = 300);

}  // namespace cdf_mppi
