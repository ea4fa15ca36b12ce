#pragma once

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "cdf_mppi/cdf/FieldWorkspace.h"
#include "cdf_mppi/scene/Scene.h"

namespace cdf_mppi {

/// Configuration space distance field (CDF) of one robot against a fixed set
/// of obstacle balls (points when the radius is 0).
///
/// The field is 1-Lipschitz in q: a ball of radius |distance| around q is
/// free (or, inside, in collision). Implementations are immutable after
/// construction and shared by threads; each caller queries with a workspace
/// of its own (makeWorkspace()), which every query takes and writes. A
/// workspace made by another field is refused (Error).
class DistanceField {
 public:
  virtual ~DistanceField() = default;

  virtual std::size_t dof() const = 0;
  const std::vector<Sphere>& obstacles() const { return obstacles_; }

  /// A workspace for this field's queries, sized once for it.
  FieldWorkspace makeWorkspace() const;

  /// The field of one obstacle ball alone.
  virtual void evaluate(const Eigen::VectorXd& q, std::size_t obstacle, FieldWorkspace& ws,
                        FieldValue& out) const = 0;
  /// The field of the whole obstacle set: the minimum over the balls. The
  /// default evaluates every ball; implementations may prune.
  virtual void nearest(const Eigen::VectorXd& q, FieldWorkspace& ws, FieldValue& out) const;
  /// nearest() for a caller whose successive q are close, such as a
  /// controller's episode: implementations may use what `ws` remembers from
  /// the earlier track() calls since its forget(), and update it. The
  /// default is nearest().
  virtual void track(const Eigen::VectorXd& q, FieldWorkspace& ws, FieldValue& out) const {
    nearest(q, ws, out);
  }
  /// track() for a caller that needs the field only where it is below `cap`,
  /// such as the angle cost, whose obstacle term is off from its activation
  /// distance on: where every term is at least `cap` from q, `out` may hold
  /// instead a value of at least `cap` and no more than track()'s, with no
  /// direction and no term. A value below `cap` is searched for as track()
  /// searches. The default is track().
  virtual void trackBelow(const Eigen::VectorXd& q, double cap, FieldWorkspace& ws,
                          FieldValue& out) const {
    (void)cap;
    track(q, ws, out);
  }

  /// min(0, field) over all balls: how deep q is in collision (rad), 0 when
  /// free. What a collision penalty needs; implementations answer it without
  /// a full query where q is free. `certified` (if given) receives a radius
  /// within which every configuration is free (0 when q collides): a caller
  /// stepping by less needs no query there. The default asks nearest() and
  /// certifiedDistance().
  virtual double collisionDepth(const Eigen::VectorXd& q, FieldWorkspace& ws,
                                double* certified = nullptr) const;

  /// A value the field is certain does not exceed the true distance (rad):
  /// the robot is free within a joint-space ball of this radius around q (when
  /// positive). Motion validators step by it. Cheaper and more conservative
  /// than nearest(); the default is 0 (certifies nothing).
  virtual double certifiedDistance(const Eigen::VectorXd& q, FieldWorkspace& ws) const {
    (void)q, (void)ws;
    return 0.0;
  }

  /// Every ball (and self pair) whose own field is below `radius` at q, each
  /// with its value and gradient: what a barrier on several obstacles at once
  /// needs. The default evaluates every ball.
  virtual void within(const Eigen::VectorXd& q, double radius, FieldWorkspace& ws,
                      std::vector<FieldValue>& out) const;
  /// Values of within() a new workspace holds buffers for: a caller whose
  /// `out` has this capacity allocates nothing while no more are within.
  static constexpr std::size_t kValuesWithin = 64;
  /// within() for a caller that called track() at q just before (a
  /// controller's step): implementations may use what track() remembers in
  /// `ws`. The default is within().
  virtual void trackWithin(const Eigen::VectorXd& q, double radius, FieldWorkspace& ws,
                           std::vector<FieldValue>& out) const {
    within(q, radius, ws, out);
  }

  /// One-off queries with a workspace of their own (made, and so allocated,
  /// per call): for tests and reports, not for a loop.
  FieldValue evaluate(const Eigen::VectorXd& q, std::size_t obstacle) const;
  FieldValue nearest(const Eigen::VectorXd& q) const;

 protected:
  explicit DistanceField(std::vector<Sphere> obstacles) : obstacles_(std::move(obstacles)) {}

  /// Sizes a new workspace's buffers for this field (makeWorkspace()); the
  /// default leaves them empty.
  virtual void prepare(FieldWorkspace& ws) const { (void)ws; }
  /// Throws Error unless this field made `ws`: each query's first call.
  void checkWorkspace(const FieldWorkspace& ws) const;

 private:
  std::vector<Sphere> obstacles_;
};

/// The fields a controller consults together: obstacles, the robot itself.
using DistanceFields = std::vector<std::shared_ptr<const DistanceField>>;

/// One workspace per field, in the same order: what a caller of several
/// fields holds.
std::vector<FieldWorkspace> makeWorkspaces(const DistanceFields& fields);

}  // namespace cdf_mppi
