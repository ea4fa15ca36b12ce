#pragma once

#include <memory>
#include <vector>

#include "cdf_mppi/cdf/ContactLibrary.h"
#include "cdf_mppi/cdf/ContactSet.h"
#include "cdf_mppi/cdf/DistanceField.h"

namespace cdf_mppi {

/// CDF of any serial arm with a revolute first joint, built from its robot
/// model alone: no pretrained weights.
///
/// For a ball and a configuration q, every body of the robot (ContactSet) is
/// a candidate; a body whose workspace clearance s gives a lower bound
/// (radiansToMove: s over the body's speed at q, growing as it moves, at
/// most speedBound) above the best distance found so far is skipped. For the
/// others, q itself and the `libraryStarts` stored contact configurations
/// (ContactLibrary) nearest to q are projected onto the body's contact set;
/// the nearest converged projection gives the value and, through the
/// direction from it to q, the gradient (a wider second round runs when no
/// projection converges). The projection from q gives up once it is well
/// past any distance the query needs (Options::giveUpMargin): so far off,
/// it would not have come back (none of 267 000 traced on the Panda did),
/// and it leaves no contact to start from next time. Every value is the
/// distance to a configuration that really is in contact, so the field can
/// only err upwards, by missing the nearest basin. A ball or pair whose contact set no
/// projection reaches has only its lower bound, with no direction: nearest()
/// answers with it only when nothing with a contact is nearer. A q in
/// collision gets minus the distance to leave the deepest body it is in. Balls of radius r are
/// handled exactly (the paper uses points; its future work asks for balls).
/// Boxes and cylinders (FieldSolid) are terms as balls are, by their exact
/// distance to the bodies: a table top is one term, where balls on it would
/// be thousands.
///
/// A query's cost does not grow with the balls far from the robot: the balls
/// are grouped into cubes (Options::cellSize), and a cube's balls get their
/// clearances only when the bound from the spheres around the cube and each
/// body comes up in the order of bounds; the terms are taken in the same
/// order as a sort of every term would give, so the answers are those of
/// visiting every ball.
class ContactLibraryCdf : public DistanceField {
 public:
  struct Options {
    int libraryStarts = 1;    ///< stored configurations refined per body
    int iterations = 25;      ///< SQP iterations per projection
    double tolerance = 1e-7;  ///< |clearance| (m) that counts as contact
    /// A projection from q itself gives up once an iterate still off the
    /// contact set is this much (rad) farther from q than any distance the
    /// query needs (the best value so far, trackBelow's cap, within's
    /// radius): such a projection moves outwards from q and comes back
    /// seldom if ever (ContactLibraryCdf.cpp, considerStart).
    double giveUpMargin = 0.1;
    /// Link pairs whose contact is a self-collision
    /// (CollisionChecker::selfCollisionPairs): the robot as its own
    /// obstacle, as the paper asks. Each is projected from q itself.
    std::vector<std::pair<int, int>> selfPairs;
    /// In track(), a ball or pair whose contact the workspace remembers is
    /// first projected from that contact alone, and searched afresh from
    /// every start once its last such search is more than refreshSteps
    /// queries old (0: always). Remembered distances also bound the others
    /// by the Lipschitz property.
    int refreshSteps = 10;
    /// Edge (m) of the cubes the balls are grouped in: some 25 balls of a
    /// surface at the default 2 cm spacing. Infinite: one cube, every
    /// ball's clearance at every query (the plain path the tests compare with).
    double cellSize = 0.1;
  };

  ContactLibraryCdf(std::shared_ptr<const RobotModel> robot,
                    std::shared_ptr<const ContactLibrary> library, std::vector<Sphere> obstacles,
                    std::vector<FieldSolid> solids, const Options& options);
  ContactLibraryCdf(std::shared_ptr<const RobotModel> robot,
                    std::shared_ptr<const ContactLibrary> library, std::vector<Sphere> obstacles,
                    const Options& options)
      : ContactLibraryCdf(std::move(robot), std::move(library), std::move(obstacles), {}, options) {
  }
  ContactLibraryCdf(std::shared_ptr<const RobotModel> robot,
                    std::shared_ptr<const ContactLibrary> library, std::vector<Sphere> obstacles)
      : ContactLibraryCdf(std::move(robot), std::move(library), std::move(obstacles), Options()) {}
  ~ContactLibraryCdf() override;

  std::size_t dof() const override { return robot_->dof(); }
  void evaluate(const Eigen::VectorXd& q, std::size_t obstacle, FieldWorkspace& ws,
                FieldValue& out) const override;
  using DistanceField::evaluate;
  void nearest(const Eigen::VectorXd& q, FieldWorkspace& ws, FieldValue& out) const override;
  void track(const Eigen::VectorXd& q, FieldWorkspace& ws, FieldValue& out) const override;
  /// track() that searches no term whose bound is `cap` or more, answering
  /// with the first such bound (track()'s bounds: remembered distances less
  /// the way moved among them). The terms it skips are not remembered anew,
  /// so later queries may warm-start where track() would have searched.
  void trackBelow(const Eigen::VectorXd& q, double cap, FieldWorkspace& ws,
                  FieldValue& out) const override;
  using DistanceField::nearest;
  /// Searches only the balls and pairs whose lower bound is below `radius`.
  void within(const Eigen::VectorXd& q, double radius, FieldWorkspace& ws,
              std::vector<FieldValue>& out) const override;
  /// within() after track() at the same q, for a barrier: a term track()
  /// searched in full there gives the contact it found, the others are
  /// searched as by within() (a remembered distance, or a warm-only
  /// projection's, may stand in a basin a nearer one has overtaken, and a
  /// barrier without that term's constraint lets the arm in). Every body of
  /// a ball or solid within `radius` gives its own contact, not only the
  /// nearest, and so does every link of a body: a term's field is the least
  /// over its bodies and theirs over their links, so a barrier on the
  /// nearest alone lets the arm move another into the obstacle where two
  /// nearly tie. Reads what track() remembers, writes nothing of it.
  void trackWithin(const Eigen::VectorXd& q, double radius, FieldWorkspace& ws,
                   std::vector<FieldValue>& out) const override;
  /// The certified radius comes from the same bounding-sphere tests.
  double collisionDepth(const Eigen::VectorXd& q, FieldWorkspace& ws,
                        double* certified = nullptr) const override;
  /// The workspace bound: least bound of a clearance (radiansToMove; a self
  /// pair's over its distal body's speedBound) over every ball, body and
  /// self pair (negative when q is in collision).
  double certifiedDistance(const Eigen::VectorXd& q, FieldWorkspace& ws) const override;

  const ContactSet& contacts() const { return contacts_; }
  /// The solids, besides the balls of obstacles() (FieldValue::solid indexes them).
  const std::vector<FieldSolid>& solids() const { return solids_; }
  /// The field of solid k alone.
  void evaluateSolid(const Eigen::VectorXd& q, std::size_t k, FieldWorkspace& ws,
                     FieldValue& out) const;
  /// The field of self pair k alone (FieldValue::selfPair = k).
  void evaluateSelfPair(const Eigen::VectorXd& q, std::size_t k, FieldWorkspace& ws,
                        FieldValue& out) const;
  /// The starts the field projects from first for (q, ball, body): q itself,
  /// then the nearest stored configurations. When none reaches the contact
  /// set (for any body), a second round uses 4 libraryStarts + 4 of them and
  /// three times the iterations. A reference must include them.
  void starts(const Eigen::VectorXd& q, const Sphere& ball, int body, FieldWorkspace& ws,
              std::vector<ContactSet::Vector>& out) const;
  /// q itself and the `stored` nearest stored configurations (at most 64).
  void starts(const Eigen::VectorXd& q, const Sphere& ball, int body, int stored,
              FieldWorkspace& ws, std::vector<ContactSet::Vector>& out) const;

 protected:
  void prepare(FieldWorkspace& ws) const override;

 private:
  using Found = FieldWorkspace::Contact;
  struct BoundingSphere {
    Eigen::Vector3d centre;  // in the body's frame
    double radius;
  };
  /// nearest(), track() and trackBelow(): the latter two with `remember`,
  /// the last with a finite `cap`.
  void search(const Eigen::VectorXd& q, FieldWorkspace& ws, bool remember, double cap,
              FieldValue& out) const;
  /// Balls of one cube: cellBalls_[first, first + count), in the sphere
  /// (centre, radius) that holds them.
  struct Cell {
    Eigen::Vector3d centre;
    double radius;
    int first, count;
  };
  /// Groups the balls into cells (constructor).
  void makeCells();
  /// Places the robot at q into ws.placed, the bodies' spheres and their
  /// speed bounds at q.
  void placeBodies(const Eigen::VectorXd& q, FieldWorkspace& ws) const;
  /// How far (rad) from the query body b is from closing a gap of g metres
  /// (radiansToMove at the speed placeBodies set); g / speedBound for g <= 0.
  double bodyBound(double g, int b, const FieldWorkspace& ws) const;
  /// placeBodies, and queues every cell by its bound in ws.cells.
  void placeCells(const Eigen::VectorXd& q, FieldWorkspace& ws) const;
  /// Places the robot at q and queues the terms by lower bound: self pairs
  /// at once, balls a cell at a time (ws.cells), opened by leastBound().
  void queueTerms(const Eigen::VectorXd& q, FieldWorkspace& ws) const;
  /// The least lower bound of the terms not yet taken (infinite when none):
  /// opens every cell whose own bound is not above it.
  double leastBound(FieldWorkspace& ws) const;
  /// Takes the term of leastBound() out of the queue; false when none is left.
  bool takeTerm(FieldWorkspace& ws, std::pair<double, int>& term) const;
  /// Terms: the balls, then the solids (obstacle terms), then the self pairs.
  std::size_t obstacleTerms() const { return obstacles().size() + solids_.size(); }
  /// The contact set of obstacle term `term` and body b (link: only its capsules).
  ContactSet::Condition condition(std::size_t term, int body, int link = -1) const;
  /// starts() for any obstacle term's condition.
  void conditionStarts(const Eigen::VectorXd& q, const ContactSet::Condition& c, int stored,
                       FieldWorkspace& ws, std::vector<ContactSet::Vector>& out) const;
  /// Every body's clearance of obstacle term `term` into ws.clearances,
  /// from ws.placed; their least bound.
  double obstacleBound(std::size_t term, FieldWorkspace& ws) const;
  /// Self pair k's clearance into ws.clearances; its bound.
  double pairBound(std::size_t k, FieldWorkspace& ws) const;
  /// Takes the cell of the least bound off ws.cells (not empty).
  const Cell& takeCell(FieldWorkspace& ws) const;
  /// The least over bodies of the gap between the spheres of a cell and a
  /// body, over its speed bound (a lower bound of its balls' bounds).
  double cellBound(const Cell& cell, const FieldWorkspace& ws) const;
  /// The field of one term alone (evaluate, evaluateSolid, evaluateSelfPair).
  void evaluateTerm(const Eigen::VectorXd& q, std::size_t term, FieldWorkspace& ws,
                    FieldValue& out) const;
  /// Any term; reads the clearances obstacleBound or pairBound left in ws.
  /// `warm`: a remembered contact to start from too, with its projection's
  /// model where still kept; the contact's model goes to ws.foundModel.
  /// `bound`: bodies whose lower bound reaches it are not searched (the
  /// result then incomplete); `relevant`: the distance beyond which the
  /// caller needs no contact (Options::giveUpMargin).
  Found searchTerm(const Eigen::VectorXd& q, std::size_t term, bool inside, double bound,
                   double relevant, const Found* warm, const ContactSet::Matrix* model,
                   FieldWorkspace& ws) const;
  Found searchObstacle(const Eigen::VectorXd& q, std::size_t i, const double* clearances,
                       double bound, double relevant, const Found* warm,
                       const ContactSet::Matrix* model, FieldWorkspace& ws) const;
  Found searchInside(const Eigen::VectorXd& q, std::size_t i, const double* clearances,
                     FieldWorkspace& ws) const;
  /// Obstacle term i's contact set of body b (inside it) nearest q: the
  /// projection of q, or the linearised depth where it does not converge.
  Found insideBody(const Eigen::VectorXd& q, std::size_t i, int b, FieldWorkspace& ws) const;
  /// Projects q onto body b's contact set with obstacle term i from `start`,
  /// keeping the result in `best` (and its model in ws.foundModel) if nearer,
  /// and in `own` (the body's own best) if nearer that. `giveUpBeyond`: as
  /// ContactSet::project's.
  void considerStart(const Eigen::VectorXd& q, std::size_t i, int b,
                     const ContactSet::Vector& start, int iterations,
                     const ContactSet::Matrix* model, double giveUpBeyond, FieldWorkspace& ws,
                     Found& best, Found* own = nullptr) const;
  /// considerStart() from q (giving up past `relevant` and the margin) and
  /// from `stored` of the library's starts for body b.
  void searchBody(const Eigen::VectorXd& q, std::size_t i, int b, int stored, int iterations,
                  double relevant, FieldWorkspace& ws, Found& best, Found* own = nullptr) const;
  /// trackWithin()'s contacts of obstacle term `term` with its bodies other
  /// than the nearest (`nearest`), those within `radius`. `searched`: the
  /// term's contact came from searchObstacle() at q, whose per-body results
  /// (ws.bodySearched, ws.bodyFound) are taken rather than searched again.
  void otherBodiesWithin(const Eigen::VectorXd& q, std::size_t term, double radius, int nearest,
                         bool searched, FieldWorkspace& ws, std::vector<FieldValue>& out) const;
  /// Reports trackWithin()'s contact `found` of obstacle term `term`, then
  /// the contacts within `radius` of the body's other links, each of its
  /// own: a body's field is the least over its links, whose gradient jumps
  /// where two tie, so a barrier on the nearest link alone pushes it out
  /// and lets the other in (Panda scenario 2, trial 11: the fingers either
  /// side of a wall's ball, taking turns as the nearest, until one was in).
  void reportLinksWithin(const Eigen::VectorXd& q, std::size_t term, double radius,
                         const Found& found, FieldWorkspace& ws,
                         std::vector<FieldValue>& out) const;
  Found searchPair(const Eigen::VectorXd& q, std::size_t k, double clearance, double relevant,
                   const Found* warm, const ContactSet::Matrix* model, FieldWorkspace& ws) const;
  /// within() and trackWithin().
  void searchWithin(const Eigen::VectorXd& q, double radius, FieldWorkspace& ws, bool remember,
                    std::vector<FieldValue>& out) const;
  /// The bound a term's remembered distance gives at q, while fresh; -inf
  /// otherwise.
  double rememberedBound(const Eigen::VectorXd& q, std::size_t term,
                         const FieldWorkspace& ws) const;
  /// searchTerm() from the term's remembered contact (alone while it is
  /// fresh and q free), remembering what it finds.
  Found searchRemembered(const Eigen::VectorXd& q, std::size_t term, bool inside, double bound,
                         double relevant, FieldWorkspace& ws) const;
  /// The remembered contact alone, projected for q (free terms only).
  Found searchWarm(const Eigen::VectorXd& q, std::size_t term, const Found& warm,
                   const ContactSet::Matrix* model, FieldWorkspace& ws) const;
  void report(const Eigen::VectorXd& q, std::size_t term, const Found& found, FieldWorkspace& ws,
              FieldValue& out) const;

  std::shared_ptr<const RobotModel> robot_;
  std::shared_ptr<const ContactLibrary> library_;
  ContactSet contacts_;
  Options options_;
  std::vector<FieldSolid> solids_;
  std::vector<BoundingSphere> bounds_;  // per body
  BoundingSphere staticBound_;          // of the links no joint moves, base frame
  std::vector<Cell> cells_;
  std::vector<int> cellBalls_;                         // ball indices, cell by cell
  std::vector<double> ballX_, ballY_, ballZ_, ballR_;  // in cellBalls_ order
};

}  // namespace cdf_mppi
