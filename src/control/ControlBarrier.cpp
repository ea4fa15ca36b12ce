#include "cdf_mppi/control/ControlBarrier.h"

#include <cmath>

#include "cdf_mppi/cdf/Recycled.h"

namespace cdf_mppi {

ControlBarrier::ControlBarrier(Eigen::Index dof, std::size_t fields)
    : within_(fields),
      spareNormals_(fields * DistanceField::kValuesWithin, Eigen::VectorXd::Zero(dof)) {
  const std::size_t halfSpaces = spareNormals_.size();
  for (auto& values : within_)
    values.reserve(DistanceField::kValuesWithin);
  polyhedron_.normals.reserve(halfSpaces);
  polyhedron_.bounds.reserve(halfSpaces);
  polyhedron_.lower.resize(dof);
  polyhedron_.upper.resize(dof);
  multipliers_.reserve(halfSpaces + 2 * static_cast<std::size_t>(dof));
}

void ControlBarrier::constrain(const DistanceFields& fields,
                               std::vector<FieldWorkspace>& workspaces, const Eigen::VectorXd& q,
                               double rate, double margin, const std::vector<double>& deltas) {
  recycle(polyhedron_.normals, spareNormals_);
  polyhedron_.bounds.clear();
  within_.resize(fields.size());
  for (std::size_t k = 0; k < fields.size(); ++k) {
    fields[k]->trackWithin(q, margin, workspaces[k], within_[k]);
    for (const FieldValue& v : within_[k])
      if (std::isfinite(v.distance) && v.hasDirection(q.size())) {
        appendRecycled(polyhedron_.normals, spareNormals_) = v.gradient;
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
