#include "cdf_mppi/ompl/CdfStateValidityChecker.h"

#include <ompl/base/SpaceInformation.h>
#include <algorithm>
#include <limits>

#include "cdf_mppi/Error.h"

namespace cdf_mppi::planning {

namespace {
constexpr const char* kWho = "CdfStateValidityChecker";
}

CdfStateValidityChecker::CdfStateValidityChecker(const ::ompl::base::SpaceInformationPtr& si,
                                                 std::unique_ptr<CollisionChecker> checker,
                                                 DistanceFields fields, const Options& options)
    : ::ompl::base::StateValidityChecker(si),
      checkers_(std::move(checker)),
      fields_(std::move(fields)),
      options_(options),
      joints_(si->getStateSpace(), kWho) {
  const unsigned int dimension = joints_.dimension();
  const RobotModel& robot = checkers_.robot();
  if (dimension != robot.dof())
    throw Error(std::string(kWho) + ": the state space has " + std::to_string(dimension) +
                " dimensions, robot '" + robot.name() + "' " + std::to_string(robot.dof()) +
                " joints");
  if (fields_.fields().empty()) throw Error(std::string(kWho) + ": no distance field given");
  for (const auto& field : fields_.fields()) {
    if (!field) throw Error(std::string(kWho) + ": a distance field is null");
    if (field->dof() != dimension)
      throw Error(std::string(kWho) + ": a distance field has " + std::to_string(field->dof()) +
                  " joints, the state space " + std::to_string(dimension));
  }
  specs_.clearanceComputationType = ::ompl::base::StateValidityCheckerSpecs::APPROXIMATE;
}

CdfStateValidityChecker::~CdfStateValidityChecker() = default;

bool CdfStateValidityChecker::finiteAndInBounds(const ::ompl::base::State* state,
                                                Eigen::VectorXd& q) const {
  joints_.toConfiguration(state, q);
  // satisfiesBounds alone lets NaN through: every comparison with NaN is false.
  return q.allFinite() && si_->satisfiesBounds(state);
}

bool CdfStateValidityChecker::isValid(const ::ompl::base::State* state) const {
  Eigen::VectorXd q;
  if (!finiteAndInBounds(state, q)) return false;
  if (options_.certifiedShortcut) {
    std::vector<FieldWorkspace>& workspaces = fields_.local();
    bool certified = true;
    for (std::size_t k = 0; k < workspaces.size() && certified; ++k)
      certified = fields()[k]->certifiedDistance(q, workspaces[k]) > 0;
    if (certified) return true;
  }
  ++exactChecks_;
  try {
    return !checkers_.local().inCollision(q);
  } catch (const Error&) {
    // Within OMPL's bounds but beyond the robot's limits (a space wider than
    // the robot): such a state is not a configuration the robot can take.
    return false;
  }
}

double CdfStateValidityChecker::clearance(const ::ompl::base::State* state) const {
  Eigen::VectorXd q;
  if (!finiteAndInBounds(state, q)) return 0.0;
  double least = std::numeric_limits<double>::infinity();
  std::vector<FieldWorkspace>& workspaces = fields_.local();
  FieldValue value;
  for (std::size_t k = 0; k < workspaces.size(); ++k) {
    fields()[k]->nearest(q, workspaces[k], value);
    least = std::min(least, value.distance);
  }
  return least;
}

}  // namespace cdf_mppi::planning
