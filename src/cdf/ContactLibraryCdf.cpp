#include "cdf_mppi/cdf/ContactLibraryCdf.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "cdf_mppi/Error.h"

namespace cdf_mppi {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kMaxStarts = 64;

double wrapAngle(double a) {
  constexpr double turn = 2.0 * M_PI;
  return a - turn * std::nearbyint(a / turn);
}

}  // namespace

/// The nearest contact found for one term (a ball or a self pair).
struct ContactLibraryCdf::Found {
  double distance = kInf;  ///< signed; the lower bound when body < 0
  int body = -1;           ///< body (ball) or -1 when no contact was reached
  ContactSet::Vector contact;
  /// Every body was searched (the caller's bound cut nothing short), so the
  /// distance may be remembered as the term's value.
  bool complete = true;
};

/// Per term: where its contact was at the last query, to warm-start from and
/// to bound the field by the Lipschitz property.
struct ContactLibraryCdf::Memory : FieldMemory {
  struct Term {
    bool valid = false;    // found is a complete search's value: it bounds others
    bool contact = false;  // found holds a contact to warm-start from
    Eigen::VectorXd q;
    Found found;
    int age = 0;      // warm-only searches since the last full one
    long stored = 0;  // query at which it was stored
  };
  std::vector<Term> terms;
  long queries = 0;
};

namespace {

/// Per-thread buffers of a query.
struct QueryBuffers {
  ContactSet::Workspace ws;
  std::vector<ContactSet::Vector> starts;
  std::vector<double> clearances;  // balls x bodies, then one per self pair
  std::vector<std::pair<double, int>> order;
  std::vector<int> colliding;
};

QueryBuffers& buffers() {
  thread_local QueryBuffers b;
  return b;
}

}  // namespace

ContactLibraryCdf::ContactLibraryCdf(std::shared_ptr<const RobotModel> robot,
                                     std::shared_ptr<const ContactLibrary> library,
                                     std::vector<Sphere> obstacles, const Options& options)
    : DistanceField(std::move(obstacles)),
      robot_(std::move(robot)),
      library_(std::move(library)),
      contacts_(*robot_, options.selfPairs),
      options_(options) {
  if (library_->robotHash() != robot_->hash() || library_->bodyCount() != contacts_.bodyCount())
    throw Error("ContactLibraryCdf: the contact library was built for another robot than '" +
                robot_->name() + "'");
  if (options_.libraryStarts < 0 || options_.iterations < 1 || !(options_.tolerance > 0) ||
      options_.refreshSteps < 0)
    throw Error(
        "ContactLibraryCdf: libraryStarts >= 0, iterations >= 1, tolerance > 0 and "
        "refreshSteps >= 0 needed");
  for (const Sphere& s : this->obstacles())
    if (!s.centre.allFinite() || !(s.radius >= 0))
      throw Error("ContactLibraryCdf: an obstacle ball has a non-finite centre or negative radius");
  for (int b = 0; b < contacts_.bodyCount(); ++b) {
    Eigen::AlignedBox3d box;
    for (const Capsule& c : contacts_.body(b).capsules)
      box.extend(c.a), box.extend(c.b);
    BoundingSphere sphere{box.center(), 0.0};
    for (const Capsule& c : contacts_.body(b).capsules)
      sphere.radius = std::max({sphere.radius, (c.a - sphere.centre).norm() + c.radius,
                                (c.b - sphere.centre).norm() + c.radius});
    bounds_.push_back(sphere);
  }
  staticBound_ = {Eigen::Vector3d::Zero(), 0.0};
  if (!contacts_.staticCapsules().empty()) {
    Eigen::AlignedBox3d box;
    for (const Capsule& c : contacts_.staticCapsules())
      box.extend(c.a), box.extend(c.b);
    staticBound_.centre = box.center();
    for (const Capsule& c : contacts_.staticCapsules())
      staticBound_.radius = std::max({staticBound_.radius, (c.a - box.center()).norm() + c.radius,
                                      (c.b - box.center()).norm() + c.radius});
  }
  for (const Sphere& s : this->obstacles()) {
    ballX_.push_back(s.centre.x());
    ballY_.push_back(s.centre.y());
    ballZ_.push_back(s.centre.z());
    ballR_.push_back(s.radius);
  }
}

ContactLibraryCdf::~ContactLibraryCdf() = default;

std::unique_ptr<FieldMemory> ContactLibraryCdf::newMemory() const {
  auto memory = std::make_unique<Memory>();
  memory->terms.resize(obstacles().size() + contacts_.selfPairs().size());
  return memory;
}

void ContactLibraryCdf::starts(const Eigen::VectorXd& q, const Sphere& ball, int body,
                               std::vector<ContactSet::Vector>& out) const {
  starts(q, ball, body, options_.libraryStarts, out);
}

void ContactLibraryCdf::starts(const Eigen::VectorXd& q, const Sphere& ball, int body, int wanted,
                               std::vector<ContactSet::Vector>& out) const {
  const int n = contacts_.dimension(body);
  out.clear();
  out.emplace_back(q.head(n));
  if (wanted == 0) return;
  // The library holds contacts with points: a ball is touched first at its
  // surface point facing the body, so that point's cell is the one to read.
  Eigen::Vector3d target = ball.centre;
  if (ball.radius > 0) {
    ContactSet::Workspace& ws = buffers().ws;
    contacts_.place(q.data(), ws);
    Eigen::Vector3d nearest;
    contacts_.bodyClearance(ball, body, ws, nullptr, nullptr, &nearest);
    const Eigen::Vector3d towards = nearest - ball.centre;
    if (towards.norm() > 1e-9) target += ball.radius * towards.normalized();
  }
  // The library stores the cell at azimuth 0: compare q turned back by the
  // point's azimuth about joint 0, then turn the chosen ones forward.
  const Eigen::Vector3d local = contacts_.chain().firstJointFrame().inverse() * target;
  const double azimuth = std::atan2(local.y(), local.x());
  int count = 0;
  const float* stored = library_->cell(body, std::hypot(local.x(), local.y()), local.z(), &count);
  const int keep = std::min(std::min(wanted, count), kMaxStarts);
  double bestDistance[kMaxStarts];
  int best[kMaxStarts];
  int found = 0;
  for (int k = 0; k < count; ++k) {
    const float* c = stored + static_cast<std::size_t>(k) * n;
    double d = std::pow(wrapAngle(q[0] - azimuth - c[0]), 2);
    for (int j = 1; j < n; ++j)
      d += (q[j] - c[j]) * (q[j] - c[j]);
    if (found == keep && d >= bestDistance[keep - 1]) continue;
    int at = found < keep ? found++ : keep - 1;
    while (at > 0 && bestDistance[at - 1] > d) {
      bestDistance[at] = bestDistance[at - 1];
      best[at] = best[at - 1];
      --at;
    }
    bestDistance[at] = d;
    best[at] = k;
  }
  for (int i = 0; i < found; ++i) {
    const float* c = stored + static_cast<std::size_t>(best[i]) * n;
    ContactSet::Vector s(n);
    for (int j = 0; j < n; ++j)
      s[j] = c[j];
    s[0] = wrapAngle(c[0] + azimuth);
    out.push_back(s);
  }
}

ContactLibraryCdf::Found ContactLibraryCdf::searchBall(const Eigen::VectorXd& q, std::size_t i,
                                                       const double* clearances, double bound,
                                                       const Found* warm) const {
  QueryBuffers& buf = buffers();
  const Sphere& ball = obstacles()[i];
  const int bodies = contacts_.bodyCount();
  Found best;
  const auto consider = [&](int b, const ContactSet::Vector& start, int iterations) {
    const ContactSet::Projection p = contacts_.project(q.head(contacts_.dimension(b)), start, ball,
                                                       b, buf.ws, iterations, options_.tolerance);
    if (p.converged && p.distance < best.distance) best = {p.distance, b, p.q};
  };
  if (warm && warm->body >= 0) consider(warm->body, warm->contact, options_.iterations);
  // Bodies in order of their lower bound; stop once it exceeds the best found.
  std::pair<double, int> order[ContactSet::kMax];
  for (int b = 0; b < bodies; ++b)
    order[b] = {clearances[b] / contacts_.body(b).speedBound, b};
  std::sort(order, order + bodies);
  bool pruned = false;
  // A second, wider round (more stored starts, more iterations) only when the
  // first found no contact at all (the warm start aside).
  for (int round = 0; round < 2; ++round) {
    if (round == 1 && best.body >= 0) break;
    const int stored = round == 0 ? options_.libraryStarts : 4 * options_.libraryStarts + 4;
    const int iterations = round == 0 ? options_.iterations : 3 * options_.iterations;
    for (int k = 0; k < bodies; ++k) {
      const auto [lowerBound, b] = order[k];
      if (lowerBound >= std::min(best.distance, bound)) {
        pruned = lowerBound >= bound;
        break;
      }
      starts(q, ball, b, stored, buf.starts);
      for (const ContactSet::Vector& start : buf.starts)
        consider(b, start, iterations);
    }
    if (pruned) break;
  }
  best.complete = !pruned;
  if (best.body < 0) {
    // No contact found: what is certain is the lower bound (not below the
    // caller's bound when that is what stopped the search).
    const double lowerBound = bodies > 0 ? order[0].first : kInf;
    best.distance = pruned ? std::max(lowerBound, bound) : lowerBound;
  }
  return best;
}

ContactLibraryCdf::Found ContactLibraryCdf::searchInside(const Eigen::VectorXd& q, std::size_t i,
                                                         const double* clearances) const {
  QueryBuffers& buf = buffers();
  const Sphere& ball = obstacles()[i];
  // Leaving the collision means leaving every body q is inside: the distance
  // to the contact set of the deepest is the honest bound.
  Found deepest;
  deepest.distance = 1.0;  // replaced by the first body inside
  for (int b = 0; b < contacts_.bodyCount(); ++b) {
    if (clearances[b] > 0) continue;
    const ContactSet::Vector query = q.head(contacts_.dimension(b));
    const ContactSet::Projection p =
        contacts_.project(query, query, ball, b, buf.ws, options_.iterations, options_.tolerance);
    // Unconverged: the linearised depth |g| / |grad g| stands in.
    double depth = p.distance;
    if (!p.converged) {
      double gradient[ContactSet::kMax];
      const double g = contacts_.clearance(query.data(), ball, b, buf.ws, gradient);
      const double norm = Eigen::Map<const Eigen::VectorXd>(gradient, query.size()).norm();
      depth = norm > 1e-12 ? std::abs(g) / norm : 0.0;
    }
    if (-depth < deepest.distance) deepest = {-depth, b, p.converged ? p.q : query};
  }
  return deepest;
}

ContactLibraryCdf::Found ContactLibraryCdf::searchPair(const Eigen::VectorXd& q, std::size_t k,
                                                       double clearance, const Found* warm) const {
  QueryBuffers& buf = buffers();
  const ContactSet::Condition condition{nullptr, static_cast<int>(k)};
  const ContactSet::Vector query = q.head(contacts_.dimension(condition));
  Found best;
  const auto consider = [&](const ContactSet::Vector& start) {
    const ContactSet::Projection p =
        contacts_.project(query, start, condition, buf.ws, options_.iterations, options_.tolerance);
    if (p.converged && p.distance < std::abs(best.distance))
      best = {clearance > 0 ? p.distance : -p.distance, 0, p.q};
  };
  if (warm && warm->body >= 0) consider(warm->contact);
  consider(query);
  if (best.body < 0)  // no contact found from q: what is certain is the speed bound
    best.distance = clearance / contacts_.body(contacts_.selfPairs()[k].distal).speedBound;
  return best;
}

void ContactLibraryCdf::report(const Eigen::VectorXd& q, std::size_t term, const Found& found,
                               FieldValue& out) const {
  const std::size_t balls = obstacles().size();
  out.obstacle = term < balls ? static_cast<int>(term) : -1;
  out.selfPair = term < balls ? -1 : static_cast<int>(term - balls);
  out.distance = found.distance;
  out.gradient.setZero(q.size());
  out.link = -1;
  if (found.body < 0) return;
  const int n = static_cast<int>(found.contact.size());
  const double length = (q.head(n) - found.contact).norm();
  if (length > 1e-12)
    out.gradient.head(n) = (found.distance > 0 ? 1.0 : -1.0) * (q.head(n) - found.contact) / length;
  // The link in contact, at the contact configuration.
  ContactSet::Workspace& ws = buffers().ws;
  if (term < balls) {
    contacts_.clearance(found.contact.data(), obstacles()[term], found.body, ws, nullptr,
                        &out.link);
  } else {
    std::pair<int, int> links;
    contacts_.chain().forward(found.contact.data(), n - 1, ws.frames);
    contacts_.pairClearance(static_cast<int>(term - balls), ws, nullptr, &links);
    out.link = links.second;
  }
}

ContactLibraryCdf::Found ContactLibraryCdf::searchWarm(const Eigen::VectorXd& q, std::size_t term,
                                                       const Found& warm) const {
  QueryBuffers& buf = buffers();
  const std::size_t balls = obstacles().size();
  const ContactSet::Condition condition =
      term < balls ? ContactSet::Condition{&obstacles()[term], warm.body}
                   : ContactSet::Condition{nullptr, static_cast<int>(term - balls)};
  const ContactSet::Projection p =
      contacts_.project(q.head(warm.contact.size()), warm.contact, condition, buf.ws,
                        options_.iterations, options_.tolerance);
  Found found;
  if (p.converged) found = {p.distance, warm.body, p.q, false};
  return found;
}

double ContactLibraryCdf::placeAndBound(const Eigen::VectorXd& q) const {
  QueryBuffers& buf = buffers();
  const int bodies = contacts_.bodyCount();
  const std::size_t balls = obstacles().size(), pairs = contacts_.selfPairs().size();
  buf.clearances.resize(balls * bodies + pairs);
  buf.order.clear();
  contacts_.place(q.data(), buf.ws);
  double least = kInf;
  for (std::size_t i = 0; i < balls; ++i) {
    double lowerBound = kInf;
    for (int b = 0; b < bodies; ++b) {
      const double g = contacts_.bodyClearance(obstacles()[i], b, buf.ws);
      buf.clearances[i * bodies + b] = g;
      lowerBound = std::min(lowerBound, g / contacts_.body(b).speedBound);
    }
    buf.order.emplace_back(lowerBound, static_cast<int>(i));
    least = std::min(least, lowerBound);
  }
  for (std::size_t k = 0; k < pairs; ++k) {
    const double g = contacts_.pairClearance(static_cast<int>(k), buf.ws);
    buf.clearances[balls * bodies + k] = g;
    const double lowerBound = g / contacts_.body(contacts_.selfPairs()[k].distal).speedBound;
    buf.order.emplace_back(lowerBound, static_cast<int>(balls + k));
    least = std::min(least, lowerBound);
  }
  return least;
}

ContactLibraryCdf::Found ContactLibraryCdf::searchTerm(const Eigen::VectorXd& q, std::size_t term,
                                                       bool inside, double bound,
                                                       const Found* warm) const {
  const QueryBuffers& buf = buffers();
  const int bodies = contacts_.bodyCount();
  const std::size_t balls = obstacles().size();
  if (term >= balls)
    return searchPair(q, term - balls, buf.clearances[balls * bodies + (term - balls)], warm);
  const double* clearances = buf.clearances.data() + term * bodies;
  return inside ? searchInside(q, term, clearances) : searchBall(q, term, clearances, bound, warm);
}

void ContactLibraryCdf::evaluate(const Eigen::VectorXd& q, std::size_t obstacle,
                                 FieldValue& out) const {
  placeAndBound(q);
  const int bodies = contacts_.bodyCount();
  const double* clearances = buffers().clearances.data() + obstacle * bodies;
  const bool inside = std::any_of(clearances, clearances + bodies, [](double g) { return g <= 0; });
  report(q, obstacle, searchTerm(q, obstacle, inside, kInf, nullptr), out);
}

void ContactLibraryCdf::evaluateSelfPair(const Eigen::VectorXd& q, std::size_t k,
                                         FieldValue& out) const {
  placeAndBound(q);
  const std::size_t term = obstacles().size() + k;
  report(q, term, searchTerm(q, term, false, kInf, nullptr), out);
}

void ContactLibraryCdf::nearest(const Eigen::VectorXd& q, FieldValue& out) const {
  nearest(q, nullptr, out);
}

void ContactLibraryCdf::nearest(const Eigen::VectorXd& q, FieldMemory* memoryBase,
                                FieldValue& out) const {
  QueryBuffers& buf = buffers();
  Memory* memory = static_cast<Memory*>(memoryBase);
  const bool inside = placeAndBound(q) <= 0;
  // A remembered distance d at q' bounds the field at q by d - |q - q'|, for
  // refreshSteps queries: a distance that missed a nearer basin would
  // otherwise keep its ball from ever being searched again.
  if (memory) ++memory->queries;
  if (memory && !inside)
    for (auto& [lowerBound, term] : buf.order) {
      const Memory::Term& m = memory->terms[term];
      if (m.valid && memory->queries - m.stored <= options_.refreshSteps)
        lowerBound = std::max(lowerBound, m.found.distance - (q - m.q).norm());
    }
  std::sort(buf.order.begin(), buf.order.end());
  // The terms in order of their bound, until the bound passes the best value.
  // A term whose contact set no projection reached has only its lower bound
  // and no direction: it is the answer only if no term with a contact is.
  Found best, boundOnly;
  std::size_t bestTerm = 0, boundTerm = 0;
  for (const auto& [lowerBound, term] : buf.order) {
    if (inside ? lowerBound > 0 : lowerBound >= best.distance) break;
    Memory::Term* m = memory ? &memory->terms[term] : nullptr;
    const bool warmOnly = m && m->contact && !inside && m->age < options_.refreshSteps;
    Found found;
    if (warmOnly) found = searchWarm(q, term, m->found);
    if (!warmOnly || found.body < 0)
      found = searchTerm(q, term, inside, best.distance, m && m->contact ? &m->found : nullptr);
    if (m) {
      m->valid = !inside && found.body >= 0 && found.complete;
      m->contact = !inside && found.body >= 0;
      m->age = warmOnly && found.body >= 0 ? m->age + 1 : 0;
      m->q = q;
      m->found = found;
      m->stored = memory->queries;
    }
    if (found.body < 0) {
      if (found.distance < boundOnly.distance) boundOnly = found, boundTerm = term;
    } else if (found.distance < best.distance) {
      best = found, bestTerm = term;
    }
  }
  if (best.body < 0 && boundOnly.distance < kInf) best = boundOnly, bestTerm = boundTerm;
  report(q, bestTerm, best, out);
  if (best.distance == kInf) out.obstacle = out.selfPair = -1;
}

void ContactLibraryCdf::within(const Eigen::VectorXd& q, double radius,
                               std::vector<FieldValue>& out) const {
  out.clear();
  const bool inside = placeAndBound(q) <= 0;
  QueryBuffers& buf = buffers();
  std::sort(buf.order.begin(), buf.order.end());
  for (const auto& [lowerBound, term] : buf.order) {
    if (lowerBound >= radius) break;
    const bool termInside = inside && lowerBound <= 0;
    const Found found = searchTerm(q, term, termInside, radius, nullptr);
    if (found.body < 0 || !(found.distance < radius)) continue;
    out.emplace_back();
    report(q, term, found, out.back());
  }
}

double ContactLibraryCdf::certifiedDistance(const Eigen::VectorXd& q) const {
  return placeAndBound(q);
}

double ContactLibraryCdf::collisionDepth(const Eigen::VectorXd& q, double* certified) const {
  QueryBuffers& buf = buffers();
  const int bodies = contacts_.bodyCount();
  contacts_.place(q.data(), buf.ws);
  // Broad phase: each body's bounding sphere against every ball (the balls'
  // coordinates in separate arrays, so the test vectorises); the exact
  // clearance only where the spheres meet.
  // The certified radius: least gap (sphere or exact) over the speed bound.
  const std::size_t balls = obstacles().size();
  buf.colliding.clear();
  double radius = kInf;
  Eigen::Vector3d centres[ContactSet::kMax];  // bodies' bounding spheres, world frame
  for (int b = 0; b < bodies; ++b)
    centres[b] = buf.ws.frames[contacts_.body(b).joint] * bounds_[b].centre;
  for (int b = 0; b < bodies; ++b) {
    const Eigen::Vector3d& c = centres[b];
    double gap = kInf;
    for (std::size_t i = 0; i < balls; ++i) {
      const double dx = ballX_[i] - c.x(), dy = ballY_[i] - c.y(), dz = ballZ_[i] - c.z();
      const double reach = bounds_[b].radius + ballR_[i];
      const double d2 = dx * dx + dy * dy + dz * dz;
      if (d2 > reach * reach) {
        gap = std::min(gap, std::sqrt(d2) - reach);
        continue;
      }
      const double g = contacts_.bodyClearance(obstacles()[i], b, buf.ws);
      gap = std::min(gap, g);
      if (g <= 0) buf.colliding.push_back(static_cast<int>(i));
    }
    radius = std::min(radius, gap / contacts_.body(b).speedBound);
  }
  std::sort(buf.colliding.begin(), buf.colliding.end());
  buf.colliding.erase(std::unique(buf.colliding.begin(), buf.colliding.end()), buf.colliding.end());
  // Searches move the frames: place the robot again after each.
  double clearances[ContactSet::kMax];
  double depth = 0.0;
  for (int i : buf.colliding) {
    for (int b = 0; b < bodies; ++b)
      clearances[b] = contacts_.bodyClearance(obstacles()[i], b, buf.ws);
    depth = std::min(depth, searchInside(q, i, clearances).distance);
    contacts_.place(q.data(), buf.ws);
  }
  for (std::size_t k = 0; k < contacts_.selfPairs().size(); ++k) {
    const ContactSet::SelfPair& pair = contacts_.selfPairs()[k];
    const double speed = contacts_.body(pair.distal).speedBound;
    const bool fixedPart = pair.proximal < 0;
    const double sphereGap =
        ((fixedPart ? staticBound_.centre : centres[pair.proximal]) - centres[pair.distal]).norm() -
        (fixedPart ? staticBound_.radius : bounds_[pair.proximal].radius) -
        bounds_[pair.distal].radius;
    if (sphereGap > 0) {
      radius = std::min(radius, sphereGap / speed);
      continue;
    }
    const double g = contacts_.pairClearance(static_cast<int>(k), buf.ws);
    radius = std::min(radius, g / speed);
    if (g > 0) continue;
    depth = std::min(depth, searchPair(q, k, g, nullptr).distance);
    contacts_.place(q.data(), buf.ws);
  }
  if (certified) *certified = depth < 0 ? 0.0 : std::max(0.0, radius);
  return depth;
}

}  // namespace cdf_mppi
