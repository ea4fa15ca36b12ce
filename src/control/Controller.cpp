#include "cdf_mppi/control/Controller.h"

namespace cdf_mppi {

void projectIntoLimits(const Eigen::VectorXd& q, const Eigen::VectorXd& lower,
                       const Eigen::VectorXd& upper, double dt, Eigen::VectorXd& u) {
  u = u.cwiseMax((lower - q) / dt).cwiseMin((upper - q) / dt);
}

}  // namespace cdf_mppi
