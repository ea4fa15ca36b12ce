#pragma once

#include <Eigen/Core>
#include <limits>
#include <utility>
#include <vector>

#include "cdf_mppi/cdf/ContactSet.h"

namespace cdf_mppi {

class DistanceField;

/// A configuration space distance field evaluated at one configuration.
struct FieldValue {
  /// Joint-space distance (rad) to the nearest configuration in contact;
  /// negative when q itself is in collision (then: distance to leave it).
  double distance = std::numeric_limits<double>::infinity();
  /// Unit vector (almost everywhere) pointing away from the contact set.
  Eigen::VectorXd gradient;
  int obstacle = -1;  ///< index of the ball in contact, into obstacles(), or -1
  int solid = -1;     ///< solid in contact instead (ContactLibraryCdf::solids()), or -1
  int selfPair = -1;  ///< self-collision pair in contact instead, or -1
  int link = -1;      ///< robot link in contact

  /// Whether the gradient is a direction in R^n (not empty, not zero).
  bool hasDirection(Eigen::Index n) const {
    return gradient.size() == n && gradient.squaredNorm() > 1e-12;
  }
};

/// What one caller writes while it queries a DistanceField: the field is
/// Pinocchio's Model (immutable, shared by threads), this is its Data.
///
/// A caller (a controller, one thread of a validator) asks the field for a
/// workspace once, DistanceField::makeWorkspace(), and passes it to every
/// query; one thread uses it at a time. It holds the scratch of one query
/// (the robot placed at q, the projections' buffers, every term's clearances
/// and bounds) and what DistanceField::track() remembers between the
/// caller's successive queries (warm starts, Lipschitz bounds). The field
/// sizes it when it makes it, so that queries allocate nothing.
///
/// The members are the fields' to read and write, as Pinocchio's Data is its
/// algorithms'; a caller only makes, passes and forget()s it.
class FieldWorkspace {
 public:
  /// The nearest contact a search found for one term (a ball or a self pair).
  struct Contact {
    double distance = std::numeric_limits<double>::infinity();  ///< signed; the
                                                                ///< lower bound when body < 0
    int body = -1;  ///< body (ball) or 0 (pair); -1 when no contact was reached
    ContactSet::Vector contact;
    /// Every body was searched (no caller's bound cut the search short), so
    /// the distance may be remembered as the term's value.
    bool complete = true;
    /// A warm-only projection's contact: it stopped at a local nearest point,
    /// not at the iteration cap while still sliding along the set.
    bool settled = false;
    /// The only link of the body the contact is with (-1: any of them).
    int link = -1;
  };
  /// What track() remembers of one term: where its contact was at the last
  /// query that searched it, to warm-start from and to bound the field there
  /// by the Lipschitz property.
  struct Remembered {
    /// found bounds the term until its next full search is due: a complete
    /// search's value, or a settled warm-only projection's after it
    bool valid = false;
    bool contact = false;  ///< found holds a contact to warm-start from
    ContactSet::Vector q;  ///< where it was found
    Contact found;
    long searchedAt = 0;  ///< the query (count) of its last full search
    int model = -1;       ///< its slot in models, if it still holds this term's
  };

  /// The curvature models (ContactSet::Projection::model) of the terms
  /// projected last, where their next warm projections start: a fixed
  /// number of slots, the oldest reused first, so that a workspace does not
  /// grow by a matrix for each of a scene's tens of thousands of terms.
  class ModelSlots {
   public:
    void resize(int slots) { slots_.assign(static_cast<std::size_t>(slots), {-1, {}}); }
    void clear();
    /// The term's model if `slot` still holds it, else null.
    const ContactSet::Matrix* find(int term, int slot) const;
    /// Stores the term's model in `slot` if it still holds the term's, else
    /// in the oldest slot; returns where.
    int store(int term, int slot, const ContactSet::Matrix& model);

   private:
    std::vector<std::pair<int, ContactSet::Matrix>> slots_;  // (term, model)
    std::size_t next_ = 0;
  };

  /// Forgets what track() remembered: the next query searches afresh, as at
  /// the start of an episode.
  void forget();
  /// Whether `field` made this workspace (or the one it was copied from).
  bool madeBy(const DistanceField& field) const { return field_ == &field; }

  ContactSet::Workspace robot;                ///< projections' buffers
  ContactSet::Workspace placed;               ///< the robot placed at the query, for its clearances
  std::vector<ContactSet::Vector> starts;     ///< a search's starting configurations
  std::vector<double> clearances;             ///< per term and body (m)
  std::vector<std::pair<double, int>> order;  ///< (lower bound, term) queue of a query
  std::vector<std::pair<double, int>> cells;  ///< (lower bound, cell) not yet opened
  Eigen::Vector3d bodyCentres[ContactSet::kMax];  ///< bodies' bounding spheres, placed
  double bodySpeeds[ContactSet::kMax] = {};       ///< bodies' speed bounds at the query (m/rad)
  std::vector<int> colliding;                     ///< terms q is inside
  FieldValue value, candidate;                    ///< a query's own values
  std::vector<Remembered> remembered;             ///< per term, for track()
  ModelSlots models;                              ///< for track()'s warm projections
  ContactSet::Matrix foundModel;  ///< the model of the projection a search's contact came from
  /// The last obstacle search's first round, per body: whether it searched
  /// the body, and the body's own nearest contact (for trackWithin).
  bool bodySearched[ContactSet::kMax] = {};
  Contact bodyFound[ContactSet::kMax];
  std::vector<FieldValue> spareValues;  ///< within()'s earlier values, recycled (Recycled.h)
  long queries = 0;                     ///< track() calls since forget()

 private:
  friend class DistanceField;
  explicit FieldWorkspace(const DistanceField& field) : field_(&field) {}
  const DistanceField* field_;
};

}  // namespace cdf_mppi
