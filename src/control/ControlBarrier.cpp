#include "cdf_mppi/control/ControlBarrier.h"

#include <cmath>

namespace cdf_mppi {

void ControlBarrier::constrain(const DistanceFields& fields,
                               std::vector<FieldWorkspace>& workspaces, const Eigen::VectorXd& q,
                               double rate, double margin, const std::vector<double>& deltas) {
  polyhedron_.normals.clear();
  polyhedron_.bounds.clear();
  for (std::size_t k = 0; k < fields.size(); ++k) {
    fields[k]->trackWithin(q, margin, workspaces[k], within_);
    for (const FieldValue& v : within_)
      if (std::isfinite(v.distance) && v.hasDirection(q.size())) {
        polyhedron_.normals.push_back(v.gradient);
        polyhedron_.bounds.push_back(-rate * (v.distance - deltas[k]));
      }
  }
}

void ControlBarrier::limit(const Eigen::VectorXd& q, const Eigen::VectorXd& lower,
                           const Eigen::VectorXd& upper, double dt) {
  polyhedron_.lower = (lower - q) / dt;
  polyhedron_.upper = (upper - q) / dt;
}

bool ControlBarrier::project(Eigen::VectorXd& u) {
  return projectOntoPolyhedron(polyhedron_, u, multipliers_);
}

}  // namespace cdf_mppi
