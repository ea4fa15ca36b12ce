#pragma once

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "cdf_mppi/cdf/ContactSet.h"
#include "cdf_mppi/cdf/DistanceField.h"
#include "cdf_mppi/robot/RobotModel.h"

namespace cdf_mppi {

/// Exact CDF of a 2-DoF robot, one grid per obstacle ball over the joint-limit box.
///
/// The contact curve (workspace clearance = 0) is located to sub-cell
/// accuracy on every grid edge where the clearance changes sign; a Euclidean
/// distance transform (Felzenszwalb and Huttenlocher) gives each node its
/// nearest curve node. A query takes the nearest of the curve points near the
/// nodes around q and projects q onto the curve from there (ContactSet), so
/// the value is exact up to the projection's tolerance wherever the nearest
/// curve point is found; its sign comes from the exact clearance at q.
/// Contact configurations are those inside the joint limits. A contact
/// region that holds no grid node is not seen at all, so the grid must be
/// fine against the smallest region: at 32 nodes per joint, balls of 0.1 m
/// around a 2 m link give regions between the nodes, and certificates
/// above the true distance (GridCdf tests use 64 nodes and up).
class GridCdf : public DistanceField {
 public:
  /// `resolution`: grid nodes per joint (at least 16). Throws Error unless the
  /// robot has 2 joints.
  GridCdf(std::shared_ptr<const RobotModel> robot, std::vector<Sphere> obstacles,
          int resolution = 1024);

  std::size_t dof() const override { return 2; }
  void evaluate(const Eigen::VectorXd& q, std::size_t obstacle, FieldWorkspace& ws,
                FieldValue& out) const override;
  using DistanceField::evaluate;
  /// The least of evaluate() over the balls, as DistanceField::nearest()
  /// gives it, but a ball whose grid bound (its nearest node's value less
  /// that node's distance from q and the crossings' error) is not below the
  /// least value found is not evaluated: the balls are taken in the order
  /// of their bounds.
  void nearest(const Eigen::VectorXd& q, FieldWorkspace& ws, FieldValue& out) const override;
  using DistanceField::nearest;
  /// nearest() that evaluates no ball whose bound is `cap` or more: the
  /// least such bound when every ball's is (a step far from the obstacles
  /// evaluates none). The grid keeps no memory, so a value below `cap` is
  /// nearest()'s.
  void trackBelow(const Eigen::VectorXd& q, double cap, FieldWorkspace& ws,
                  FieldValue& out) const override;
  /// The certified radius from the nearest node's values where they prove q
  /// free, from the value where they do not: no query far from contact.
  double collisionDepth(const Eigen::VectorXd& q, FieldWorkspace& ws,
                        double* certified = nullptr) const override;
  /// The value less a cell's diagonal, far above the value's own error.
  double certifiedDistance(const Eigen::VectorXd& q, FieldWorkspace& ws) const override;

  int resolution() const { return n_; }
  /// Workspace signed distance (m) between the robot's moving capsules and
  /// the ball: the function whose zero set is the contact set.
  double clearance(const Eigen::VectorXd& q, const Sphere& ball, ContactSet::Workspace& ws,
                   int* body = nullptr) const;
  /// The same with a workspace of its own, for one-off calls.
  double clearance(const Eigen::VectorXd& q, const Sphere& ball, int* body = nullptr) const;

 private:
  struct Crossing {
    Eigen::Vector2d q;  // contact configuration on a grid edge
    int node;           // grid node it belongs to
    int body;           // ContactSet body in contact there
    int link;           // and its link
  };
  struct Layer {
    std::vector<Crossing> crossings;  // sorted by node
    std::vector<int> firstCrossing;   // per node, index into crossings or -1
    std::vector<int> nearestNode;     // per node, nearest node that owns crossings
    std::vector<float> nodeDistance;  // per node, signed distance to that node's crossings
  };

  void prepare(FieldWorkspace& ws) const override;
  Layer buildLayer(const Sphere& ball) const;
  Eigen::Vector2d nodePosition(int i, int j) const;
  int nearestNodeIndex(const Eigen::VectorXd& q) const;
  /// How far a ball's field at q may lie below its value at `node` (the
  /// node nearest q): the grid bounds of nearest() and collisionDepth().
  double boundSlack(const Eigen::VectorXd& q, int node) const;

  std::shared_ptr<const RobotModel> robot_;
  ContactSet contacts_;
  int n_;
  Eigen::Vector2d lower_, spacing_;
  std::vector<Layer> layers_;
};

}  // namespace cdf_mppi
