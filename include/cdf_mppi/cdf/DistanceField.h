#pragma once

#include <Eigen/Core>
#include <limits>
#include <memory>
#include <vector>

#include "cdf_mppi/scene/Scene.h"

namespace cdf_mppi {

/// A configuration space distance field evaluated at one configuration.
struct FieldValue {
  /// Joint-space distance (rad) to the nearest configuration in contact;
  /// negative when q itself is in collision (then: distance to leave it).
  double distance = std::numeric_limits<double>::infinity();
  /// Unit vector (almost everywhere) pointing away from the contact set.
  Eigen::VectorXd gradient;
  int obstacle = -1;  ///< index of the ball in contact, into obstacles(), or -1
  int selfPair = -1;  ///< self-collision pair in contact instead, or -1
  int link = -1;      ///< robot link in contact
};

/// What a field may keep between queries at nearby configurations (warm
/// starts, Lipschitz bounds): one per caller, such as a controller's episode.
class FieldMemory {
 public:
  virtual ~FieldMemory() = default;
};

/// Configuration space distance field (CDF) of one robot against a fixed set
/// of obstacle balls (points when the radius is 0).
///
/// The field is 1-Lipschitz in q: a ball of radius |distance| around q is
/// free (or, inside, in collision). Implementations are immutable after
/// construction; queries are const and safe to call from several threads.
class DistanceField {
 public:
  virtual ~DistanceField() = default;

  virtual std::size_t dof() const = 0;
  const std::vector<Sphere>& obstacles() const { return obstacles_; }

  /// The field of one obstacle ball alone.
  virtual void evaluate(const Eigen::VectorXd& q, std::size_t obstacle, FieldValue& out) const = 0;
  /// The field of the whole obstacle set: the minimum over the balls. The
  /// default evaluates every ball; implementations may prune.
  virtual void nearest(const Eigen::VectorXd& q, FieldValue& out) const;

  /// min(0, field) over all balls: how deep q is in collision (rad), 0 when
  /// free. What a collision penalty needs; implementations answer it without
  /// a full query where q is free.
  virtual double collisionDepth(const Eigen::VectorXd& q) const;
  /// collisionDepth(q), and into `certified` a radius within which every
  /// configuration is free (0 when q collides): a caller stepping by less
  /// needs no query there. The default asks certifiedDistance.
  virtual double collisionDepth(const Eigen::VectorXd& q, double* certified) const;

  /// A value the field is certain does not exceed the true distance (rad):
  /// the robot is free within a joint-space ball of this radius around q (when
  /// positive). Motion validators step by it. Cheaper and more conservative
  /// than nearest(); the default is 0 (certifies nothing).
  virtual double certifiedDistance(const Eigen::VectorXd& q) const {
    (void)q;
    return 0.0;
  }

  /// Every ball (and self pair) whose own field is below `radius` at q, each
  /// with its value and gradient: what a barrier on several obstacles at once
  /// needs. The default evaluates every ball.
  virtual void within(const Eigen::VectorXd& q, double radius, std::vector<FieldValue>& out) const;

  /// A memory for nearest(q, memory, out), or null when the field keeps none.
  virtual std::unique_ptr<FieldMemory> newMemory() const { return nullptr; }
  /// nearest() for a caller whose successive q are close: implementations
  /// may use what `memory` holds from earlier queries (it may be null).
  virtual void nearest(const Eigen::VectorXd& q, FieldMemory* memory, FieldValue& out) const {
    (void)memory;
    nearest(q, out);
  }

  FieldValue evaluate(const Eigen::VectorXd& q, std::size_t obstacle) const;
  FieldValue nearest(const Eigen::VectorXd& q) const;

 protected:
  explicit DistanceField(std::vector<Sphere> obstacles) : obstacles_(std::move(obstacles)) {}

 private:
  std::vector<Sphere> obstacles_;
};

/// The fields a controller consults together: obstacles, the robot itself.
using DistanceFields = std::vector<std::shared_ptr<const DistanceField>>;

}  // namespace cdf_mppi
