#include "cdf_mppi/ompl/CdfMotionValidator.h"

#include <ompl/base/SpaceInformation.h>
#include <algorithm>
#include <cmath>
#include <limits>

#include "cdf_mppi/Error.h"

namespace cdf_mppi::planning {

namespace {
constexpr const char* kWho = "CdfMotionValidator";
constexpr double kInf = std::numeric_limits<double>::infinity();
}  // namespace

CdfMotionValidator::CdfMotionValidator(const ::ompl::base::SpaceInformationPtr& si,
                                       std::unique_ptr<CollisionChecker> checker,
                                       DistanceFields fields, double resolution)
    : ::ompl::base::MotionValidator(si),
      checkers_(std::move(checker)),
      fields_(std::move(fields)),
      resolution_(resolution),
      joints_(si->getStateSpace(), kWho) {
  if (!(resolution_ > 0) || !std::isfinite(resolution_))
    throw Error(std::string(kWho) + ": the resolution must be positive, not " +
                std::to_string(resolution_));
  const unsigned int dimension = joints_.dimension();
  if (dimension != checkers_.robot().dof())
    throw Error(std::string(kWho) + ": the state space has " + std::to_string(dimension) +
                " dimensions, the robot " + std::to_string(checkers_.robot().dof()) + " joints");
  if (fields_.fields().empty()) throw Error(std::string(kWho) + ": no distance field given");
  for (const auto& field : fields_.fields())
    if (!field || field->dof() != dimension)
      throw Error(std::string(kWho) + ": every field must exist and have " +
                  std::to_string(dimension) + " joints");
}

CdfMotionValidator::~CdfMotionValidator() = default;

double CdfMotionValidator::certifiedRadius(const Eigen::VectorXd& q) const {
  // The same tolerance as RealVectorStateSpace::satisfiesBounds; NaN fails it.
  const double eps = std::numeric_limits<double>::epsilon();
  if (!((q.array() >= joints_.lower().array() - eps).all() &&
        (q.array() <= joints_.upper().array() + eps).all()))
    return -kInf;
  double radius = kInf;
  std::vector<FieldWorkspace>& workspaces = fields_.local();
  for (std::size_t k = 0; k < workspaces.size(); ++k) {
    ++certificates_;
    radius = std::min(radius, fields_.fields()[k]->certifiedDistance(q, workspaces[k]));
    if (!(radius > 0)) break;  // nothing certified: the exact checker decides
  }
  return radius;
}

bool CdfMotionValidator::exactlyFree(const CollisionChecker& checker,
                                     const Eigen::VectorXd& q) const {
  ++exactChecks_;
  try {
    return !checker.inCollision(q);
  } catch (const Error&) {
    return false;  // beyond the robot's limits
  }
}

bool CdfMotionValidator::walk(const CollisionChecker& checker, const Eigen::VectorXd& a,
                              const Eigen::VectorXd& b, double& lastValid) const {
  const double length = (b - a).norm();
  lastValid = 0.0;
  if (!std::isfinite(length)) return false;
  double t = 0.0;
  Eigen::VectorXd q = a;
  while (true) {
    const double radius = certifiedRadius(q);
    if (radius == -kInf) return false;  // out of bounds
    // s1 (t = 0) is assumed valid, as OMPL's validators do. A point with a
    // positive certificate is free itself; only the others need FCL.
    if (t > 0 && !(radius > 0) && !exactlyFree(checker, q)) return false;
    lastValid = t;
    if (t >= 1.0) return true;
    // Everything closer than `radius` is free, so the next point to look at
    // is `radius` further on; where that is less than the resolution, the
    // points in between are left unchecked as in a discrete check.
    const double step = std::max(radius, resolution_);
    t = length > step ? std::min(1.0, t + step / length) : 1.0;
    if (t < 1.0)
      q = a + t * (b - a);
    else
      q = b;
  }
}

bool CdfMotionValidator::check(const ::ompl::base::State* s1, const ::ompl::base::State* s2,
                               double& lastValid) const {
  const bool valid =
      walk(checkers_.local(), joints_.configuration(s1), joints_.configuration(s2), lastValid);
  std::lock_guard<std::mutex> lock(countsMutex_);
  if (valid)
    ++valid_;
  else
    ++invalid_;
  return valid;
}

bool CdfMotionValidator::checkMotion(const ::ompl::base::State* s1,
                                     const ::ompl::base::State* s2) const {
  double lastValid = 0.0;
  return check(s1, s2, lastValid);
}

bool CdfMotionValidator::checkMotion(const ::ompl::base::State* s1, const ::ompl::base::State* s2,
                                     std::pair<::ompl::base::State*, double>& lastValid) const {
  double fraction = 0.0;
  if (check(s1, s2, fraction)) return true;
  lastValid.second = fraction;
  if (lastValid.first != nullptr)
    si_->getStateSpace()->interpolate(s1, s2, fraction, lastValid.first);
  return false;
}

}  // namespace cdf_mppi::planning
