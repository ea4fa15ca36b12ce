#pragma once

#include <Eigen/Core>
#include <vector>

#include "cdf_mppi/cdf/DistanceField.h"
#include "cdf_mppi/control/PolyhedronProjection.h"

namespace cdf_mppi {

/// The safe variants' control barrier (README, "The barrier holds every body
/// near a ball"): the controls u with
///   grad f_i . u >= -rate (f_i - delta_k)
/// for every term i of each field k within `margin` of q (as
/// DistanceField::trackWithin finds them, so after that field's track() at
/// q), and the joint limits lower <= q + dt u <= upper.
class ControlBarrier {
 public:
  /// Buffers for `fields` fields of `dof` joints, each with up to
  /// DistanceField::kValuesWithin terms within the margin, made now: steps
  /// with no more allocate nothing (beyond, they grow as needed).
  explicit ControlBarrier(Eigen::Index dof = 0, std::size_t fields = 0);
  /// Sets the half-spaces at q; deltas[k] is field k's delta. A term whose
  /// value is not finite or whose gradient has no direction is left out.
  void constrain(const DistanceFields& fields, std::vector<FieldWorkspace>& workspaces,
                 const Eigen::VectorXd& q, double rate, double margin,
                 const std::vector<double>& deltas);
  /// Sets the box: the joint limits over one step of dt from q.
  void limit(const Eigen::VectorXd& q, const Eigen::VectorXd& lower, const Eigen::VectorXd& upper,
             double dt);
  /// Replaces u by the nearest allowed control; whether the projection
  /// converged (projectOntoPolyhedron).
  bool project(Eigen::VectorXd& u);
  /// The half-spaces constrain() set.
  std::size_t halfSpaces() const { return polyhedron_.normals.size(); }

 private:
  std::vector<std::vector<FieldValue>> within_;  // per field: its values return to its workspace
  Polyhedron polyhedron_;
  std::vector<Eigen::VectorXd> spareNormals_;  // recycled (Recycled.h)
  std::vector<double> multipliers_;
};

}  // namespace cdf_mppi
