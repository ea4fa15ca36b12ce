#pragma once

#include <Eigen/Core>
#include <limits>
#include <memory>

#include "cdf_mppi/cdf/CapsuleModel.h"
#include "cdf_mppi/robot/KinematicChain.h"
#include "cdf_mppi/robot/RobotModel.h"
#include "cdf_mppi/scene/Scene.h"

namespace cdf_mppi {

/// The configurations at which a body of the robot touches a ball: the zero
/// set of the workspace clearance g(q) between the body's capsules and the
/// ball, inside the joint limits.
///
/// Contact with body b depends only on joints 0..joint(b), so its
/// configurations are vectors of joint(b) + 1 coordinates. The distance
/// fields measure how far q is from this set; this class gives them g, its
/// gradient, and the projection of q onto the set: sequential quadratic
/// programming on min |q - x|^2 / 2 subject to g(x) = 0 and the limits, with a
/// BFGS model of the Lagrangian's curvature and a trust radius. Its first step
/// from x is the nearest point of the linearised set,
///     x <- q - (g(x) + grad g(x) . (q - x)) grad g(x) / |grad g(x)|^2,
/// and it stops at configurations x on the set with q - x normal to it (or to
/// the limits that hold it): the local minima of |q - x|. Which one it finds
/// depends on the start, so callers try several. A projection returns its
/// model of the curvature, so that the projection of a nearby query (a
/// controller's next state) can start from it instead of the identity.
class ContactSet {
 public:
  static constexpr int kMax = KinematicChain::kMaxJoints;
  /// project()'s default trust radius (rad): the longest step it tries.
  static constexpr double kMaxStep = 0.5;
  using Vector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMax, 1>;
  using Matrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMax, kMax>;

  /// Buffers of one query, one per caller (FieldWorkspace::robot). Fixed
  /// capacity: no allocation.
  struct Workspace {
    KinematicChain::Frame frames[kMax];
    double jacobian[3 * kMax];
    Vector x, gradient, residual, w, v, step, direction, trial, trialGradient, change;
    Matrix inverseHessian;
  };

  struct Projection {
    Vector q;                ///< contact configuration reached
    double distance = 0.0;   ///< |query - q| (rad)
    bool converged = false;  ///< on the set (|g| below tolerance) at the end
    int iterations = 0;      ///< SQP iterations taken
    /// The BFGS model of the inverse Hessian of the Lagrangian at the end:
    /// near the contact, the curvature a nearby query's projection meets.
    Matrix model;
  };

  /// Two parts of the robot that must not touch: body `distal` and body
  /// `proximal` (-1: the links no joint moves, such as the base), restricted
  /// to the capsule pairs of link pairs that the exact checker tests.
  struct SelfPair {
    int proximal = -1, distal = -1;
    std::vector<std::pair<int, int>> capsules;  // (index in proximal, index in distal)
    std::vector<std::pair<int, int>> solids;    // (static solid, index in distal)
  };

  /// What a contact set is defined by: a ball or a solid touching a body,
  /// or a self pair touching.
  struct Condition {
    const Sphere* ball = nullptr;       ///< the ball, or null
    int body = -1;                      ///< body for a ball or solid, self pair index otherwise
    const FieldSolid* solid = nullptr;  ///< the solid, or null (then a self pair when ball is)
    /// For a ball or solid: only this link's capsules of the body (-1: all).
    /// A body's clearance is the least over its links, which has a kink where
    /// two tie; a barrier needs each link's own contact there.
    int link = -1;
    bool obstacle() const { return ball || solid; }
  };

  /// `selfPairs`: link pairs whose contact counts as self-collision (the
  /// exact checker's non-allowed pairs); none by default.
  explicit ContactSet(const RobotModel& robot,
                      const std::vector<std::pair<int, int>>& selfPairs = {});

  const RobotModel& robot() const { return robot_; }
  const KinematicChain& chain() const { return chain_; }
  int bodyCount() const { return static_cast<int>(capsules_.bodies().size()); }
  const CapsuleBody& body(int b) const { return capsules_.bodies()[b]; }
  /// Number of coordinates of body b's configurations: joint(b) + 1.
  int dimension(int b) const { return body(b).joint + 1; }
  const Eigen::VectorXd& lower() const { return lower_; }
  const Eigen::VectorXd& upper() const { return upper_; }

  /// g(q) (m) of body b, reading q[0..joint(b)]; `gradient` (if given)
  /// receives dg/dq in dimension(b) entries, `link` the link in contact.
  double clearance(const double* q, const Sphere& ball, int b, Workspace& ws,
                   double* gradient = nullptr, int* link = nullptr) const;
  /// Smallest g over all bodies; `bestBody` receives which.
  double clearance(const double* q, const Sphere& ball, Workspace& ws,
                   int* bestBody = nullptr) const;
  /// Places every body at q (forward kinematics into ws), for bodyClearance.
  void place(const double* q, Workspace& ws) const;
  /// g of body b at the configuration last placed in ws; `nearest`
  /// receives the point of the body's core nearest to the ball (world frame).
  /// `onlyLink` (if not -1, one of the body's links) restricts g to its capsules.
  double bodyClearance(const Sphere& ball, int b, const Workspace& ws, double* gradient = nullptr,
                       int* link = nullptr, Eigen::Vector3d* nearest = nullptr,
                       int onlyLink = -1) const;

  /// g of body b against a solid, as bodyClearance of a ball: the least
  /// over the body's capsules of the solid's signed distance along the
  /// capsule's axis (a convex function of the axis parameter: its ends
  /// settled by convexity, else minimised by Brent's search) less its
  /// radius; `nearest` receives the solid's surface
  /// point nearest the body (world frame).
  double bodyClearance(const FieldSolid& solid, int b, const Workspace& ws,
                       double* gradient = nullptr, int* link = nullptr,
                       Eigen::Vector3d* nearest = nullptr, int onlyLink = -1) const;

  /// g of an obstacle condition (a ball or solid, with its link if any) at
  /// the configuration last placed in ws.
  double bodyClearance(const Condition& c, const Workspace& ws, double* gradient = nullptr,
                       int* link = nullptr) const {
    return c.ball ? bodyClearance(*c.ball, c.body, ws, gradient, link, nullptr, c.link)
                  : bodyClearance(*c.solid, c.body, ws, gradient, link, nullptr, c.link);
  }

  const std::vector<SelfPair>& selfPairs() const { return selfPairs_; }
  /// Capsules of the links no joint moves that staticLinkSolids() cannot
  /// take as they are, in the base frame.
  const std::vector<Capsule>& staticCapsules() const { return static_; }
  /// The other links no joint moves, as they are (staticLinkSolids), in the
  /// base frame: the base of an arm needs no capsule reaching below its
  /// mounting plane. The self pairs see them through
  /// ConvexSolid::segmentClearance.
  const std::vector<ConvexSolid>& staticSolids() const { return staticSolids_; }
  /// Clearance (m) of self pair k at the configuration placed in ws;
  /// `gradient` receives dimension(distal) entries, `links` the two links.
  double pairClearance(int k, const Workspace& ws, double* gradient = nullptr,
                       std::pair<int, int>* links = nullptr) const;
  /// Coordinates a condition's configurations have.
  int dimension(const Condition& c) const {
    return dimension(c.obstacle() ? c.body : selfPairs_[c.body].distal);
  }
  /// g of a condition at x (dimension(c) coordinates, places ws); `link`
  /// receives the link in contact for a ball or solid.
  double clearance(const Condition& c, const double* x, Workspace& ws, double* gradient = nullptr,
                   int* link = nullptr) const;

  /// Projects `query` (dimension(c) coordinates) onto the condition's contact
  /// set, starting from `start` with the identity as the model of the
  /// curvature, or with `model` (an earlier Projection's, of as many
  /// coordinates) where given. Any converged result lies on the set, so its
  /// distance bounds the field from above. It gives up, unconverged, at an
  /// iterate off the set `giveUpBeyond` or more from the query: a caller
  /// that needs no contact so far away, projecting from the query itself,
  /// whose iterates move outwards to the set.
  Projection project(const Vector& query, const Vector& start, const Condition& c, Workspace& ws,
                     int iterations = 30, double tolerance = 1e-9, double maxStep = kMaxStep,
                     const Matrix* model = nullptr,
                     double giveUpBeyond = std::numeric_limits<double>::infinity()) const;
  Projection project(const Vector& query, const Vector& start, const Sphere& ball, int b,
                     Workspace& ws, int iterations = 30, double tolerance = 1e-9,
                     double maxStep = kMaxStep) const {
    return project(query, start, Condition{&ball, b}, ws, iterations, tolerance, maxStep);
  }

 private:
  void sqpStep(const Vector& query, double g, int n, const Vector& lower, const Vector& upper,
               Workspace& ws) const;
  /// The self pair of the two bodies, made when new.
  SelfPair& pairWith(int proximal, int distal);

  const RobotModel& robot_;
  KinematicChain chain_;
  CapsuleModel capsules_;
  Eigen::VectorXd lower_, upper_;
  std::vector<Capsule> static_;
  std::vector<ConvexSolid> staticSolids_;
  std::vector<SelfPair> selfPairs_;
};

}  // namespace cdf_mppi
