#include "cdf_mppi/cdf/ContactLibraryCdf.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <numeric>

#include "cdf_mppi/Error.h"
#include "cdf_mppi/cdf/Recycled.h"

namespace cdf_mppi {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kMaxStarts = 64;
// Curvature models a workspace keeps (2 KB each): a Panda step in scenario 2
// projects some 170 terms, the same ones from step to step.
constexpr int kModelSlots = 512;

double wrapAngle(double a) {
  constexpr double turn = 2.0 * M_PI;
  return a - turn * std::nearbyint(a / turn);
}

}  // namespace

ContactLibraryCdf::ContactLibraryCdf(std::shared_ptr<const RobotModel> robot,
                                     std::shared_ptr<const ContactLibrary> library,
                                     std::vector<Sphere> obstacles, std::vector<FieldSolid> solids,
                                     const Options& options)
    : DistanceField(std::move(obstacles)),
      robot_(std::move(robot)),
      library_(std::move(library)),
      contacts_(*robot_, options.selfPairs),
      options_(options),
      solids_(std::move(solids)) {
  if (library_->robotHash() != robot_->hash() || library_->bodyCount() != contacts_.bodyCount())
    throw Error("ContactLibraryCdf: the contact library was built for another robot than '" +
                robot_->name() + "'");
  if (options_.libraryStarts < 0 || options_.iterations < 1 || !(options_.tolerance > 0) ||
      options_.refreshSteps < 0 || !(options_.cellSize > 0) || !(options_.giveUpMargin >= 0))
    throw Error(
        "ContactLibraryCdf: libraryStarts >= 0, iterations >= 1, tolerance > 0, "
        "refreshSteps >= 0, cellSize > 0 and giveUpMargin >= 0 needed");
  for (const Sphere& s : this->obstacles())
    if (!s.centre.allFinite() || !(s.radius >= 0))
      throw Error("ContactLibraryCdf: an obstacle ball has a non-finite centre or negative radius");
  for (const FieldSolid& b : solids_)
    if (!b.pose.matrix().allFinite() || !b.half.allFinite() || !(b.half.minCoeff() >= 0))
      throw Error(
          "ContactLibraryCdf: a solid has a non-finite pose or a negative or non-finite size");
  for (int b = 0; b < contacts_.bodyCount(); ++b) {
    Eigen::AlignedBox3d box;
    for (const Capsule& c : contacts_.body(b).capsules)
      box.extend(c.a), box.extend(c.b);
    BoundingSphere sphere{box.center(), 0.0};
    for (const Capsule& c : contacts_.body(b).capsules)
      sphere.radius = std::max(sphere.radius, c.farthestFrom(sphere.centre));
    bounds_.push_back(sphere);
  }
  staticBound_ = {Eigen::Vector3d::Zero(), 0.0};
  Eigen::AlignedBox3d box;
  for (const Capsule& c : contacts_.staticCapsules())
    box.extend(c.a), box.extend(c.b);
  for (const ConvexSolid& solid : contacts_.staticSolids())
    for (const Eigen::Vector3d& v : solid.vertices)
      box.extend(v);
  if (!box.isEmpty()) {
    staticBound_.centre = box.center();
    for (const Capsule& c : contacts_.staticCapsules())
      staticBound_.radius = std::max(staticBound_.radius, c.farthestFrom(box.center()));
    for (const ConvexSolid& solid : contacts_.staticSolids())
      for (const Eigen::Vector3d& v : solid.vertices)
        staticBound_.radius = std::max(staticBound_.radius, (v - box.center()).norm());
  }
  makeCells();
}

void ContactLibraryCdf::makeCells() {
  const std::vector<Sphere>& balls = obstacles();
  // Cube coordinates, clamped so that a far-flung (finite) ball cannot
  // overflow them; clamped balls share an outer cube, which stays sound.
  const double size = options_.cellSize;
  const auto cube = [size](double x) {
    return static_cast<long long>(std::clamp(std::floor(x / size), -1e15, 1e15));
  };
  std::vector<std::array<long long, 3>> keys;
  for (const Sphere& s : balls)
    keys.push_back({cube(s.centre.x()), cube(s.centre.y()), cube(s.centre.z())});
  cellBalls_.resize(balls.size());
  std::iota(cellBalls_.begin(), cellBalls_.end(), 0);
  std::stable_sort(cellBalls_.begin(), cellBalls_.end(),
                   [&](int a, int b) { return keys[a] < keys[b]; });
  for (std::size_t k = 0; k < cellBalls_.size();) {
    std::size_t end = k;
    Eigen::AlignedBox3d box;
    while (end < cellBalls_.size() && keys[cellBalls_[end]] == keys[cellBalls_[k]])
      box.extend(balls[cellBalls_[end++]].centre);
    Cell cell{box.center(), 0.0, static_cast<int>(k), static_cast<int>(end - k)};
    for (std::size_t m = k; m < end; ++m) {
      const Sphere& s = balls[cellBalls_[m]];
      cell.radius = std::max(cell.radius, (s.centre - cell.centre).norm() + s.radius);
      ballX_.push_back(s.centre.x());
      ballY_.push_back(s.centre.y());
      ballZ_.push_back(s.centre.z());
      ballR_.push_back(s.radius);
    }
    cells_.push_back(cell);
    k = end;
  }
}

ContactLibraryCdf::~ContactLibraryCdf() = default;

void ContactLibraryCdf::prepare(FieldWorkspace& ws) const {
  const std::size_t terms = obstacleTerms(), pairs = contacts_.selfPairs().size();
  ws.clearances.resize(terms * contacts_.bodyCount() + pairs);
  ws.order.reserve(terms + pairs);
  ws.cells.reserve(cells_.size());
  ws.colliding.reserve(terms);
  ws.remembered.resize(terms + pairs);
  ws.models.resize(kModelSlots);
  // Both rounds' starts: q and up to 4 libraryStarts + 4 stored ones.
  ws.starts.reserve(std::min(4 * options_.libraryStarts + 4, kMaxStarts) + 1);
}

void ContactLibraryCdf::starts(const Eigen::VectorXd& q, const Sphere& ball, int body,
                               FieldWorkspace& ws, std::vector<ContactSet::Vector>& out) const {
  starts(q, ball, body, options_.libraryStarts, ws, out);
}

void ContactLibraryCdf::starts(const Eigen::VectorXd& q, const Sphere& ball, int body, int wanted,
                               FieldWorkspace& ws, std::vector<ContactSet::Vector>& out) const {
  conditionStarts(q, ContactSet::Condition{&ball, body}, wanted, ws, out);
}

ContactSet::Condition ContactLibraryCdf::condition(std::size_t term, int body, int link) const {
  const std::size_t balls = obstacles().size();
  return term < balls ? ContactSet::Condition{&obstacles()[term], body, nullptr, link}
                      : ContactSet::Condition{nullptr, body, &solids_[term - balls], link};
}

void ContactLibraryCdf::conditionStarts(const Eigen::VectorXd& q, const ContactSet::Condition& c,
                                        int wanted, FieldWorkspace& ws,
                                        std::vector<ContactSet::Vector>& out) const {
  const int body = c.body;
  const int n = contacts_.dimension(body);
  out.clear();
  out.emplace_back(q.head(n));
  if (wanted == 0) return;
  // The library holds contacts with points: a ball or solid is touched first
  // at its surface point facing the body, so that point's cell is the one
  // to read.
  Eigen::Vector3d target;
  if (c.solid) {
    contacts_.place(q.data(), ws.robot);
    contacts_.bodyClearance(*c.solid, body, ws.robot, nullptr, nullptr, &target);
  } else {
    target = c.ball->centre;
    if (c.ball->radius > 0) {
      contacts_.place(q.data(), ws.robot);
      Eigen::Vector3d nearest;
      contacts_.bodyClearance(*c.ball, body, ws.robot, nullptr, nullptr, &nearest);
      const Eigen::Vector3d towards = nearest - c.ball->centre;
      if (towards.norm() > 1e-9) target += c.ball->radius * towards.normalized();
    }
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
    out.emplace_back(n);
    ContactSet::Vector& s = out.back();
    for (int j = 0; j < n; ++j)
      s[j] = c[j];
    s[0] = wrapAngle(c[0] + azimuth);
  }
}

void ContactLibraryCdf::considerStart(const Eigen::VectorXd& q, std::size_t i, int b,
                                      const ContactSet::Vector& start, int iterations,
                                      const ContactSet::Matrix* model, double giveUpBeyond,
                                      FieldWorkspace& ws, Found& best, Found* own) const {
  const ContactSet::Projection p =
      contacts_.project(q.head(contacts_.dimension(b)), start, condition(i, b), ws.robot,
                        iterations, options_.tolerance, ContactSet::kMaxStep, model, giveUpBeyond);
  if (!p.converged) return;
  if (own && p.distance < own->distance) *own = {p.distance, b, p.q};
  if (p.distance < best.distance) {
    best = {p.distance, b, p.q};
    ws.foundModel = p.model;
  }
}

void ContactLibraryCdf::searchBody(const Eigen::VectorXd& q, std::size_t i, int b, int stored,
                                   int iterations, double relevant, FieldWorkspace& ws, Found& best,
                                   Found* own) const {
  conditionStarts(q, condition(i, b), stored, ws, ws.starts);
  // The first start is q itself, whose iterates move outwards to the set:
  // one still off it past what the caller needs is not worth following
  // (Options::giveUpMargin; traced on Panda scenario 2, 10 trials of
  // cdf_mppi and of _safe_spheres: 0.1 rad gives up 267 000 of 335 000
  // such projections, none of which would have ended within the distance
  // needed; 0 rad, 1 041 that would). The stored starts lie on or near the
  // set and come towards q: they run in full.
  for (std::size_t k = 0; k < ws.starts.size(); ++k)
    considerStart(q, i, b, ws.starts[k], iterations, nullptr,
                  k == 0 ? relevant + options_.giveUpMargin : kInf, ws, best, own);
}

ContactLibraryCdf::Found ContactLibraryCdf::searchObstacle(const Eigen::VectorXd& q, std::size_t i,
                                                           const double* clearances, double bound,
                                                           double relevant, const Found* warm,
                                                           const ContactSet::Matrix* model,
                                                           FieldWorkspace& ws) const {
  const int bodies = contacts_.bodyCount();
  Found best;
  if (warm && warm->body >= 0)
    considerStart(q, i, warm->body, warm->contact, options_.iterations, model, kInf, ws, best);
  // Bodies in order of their lower bound; stop once it exceeds the best found.
  std::pair<double, int> order[ContactSet::kMax];
  for (int b = 0; b < bodies; ++b)
    order[b] = {bodyBound(clearances[b], b, ws), b};
  std::sort(order, order + bodies);
  std::fill(ws.bodySearched, ws.bodySearched + bodies, false);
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
      Found* own = nullptr;
      if (round == 0) {
        ws.bodySearched[b] = true;
        own = &(ws.bodyFound[b] = Found());
      }
      searchBody(q, i, b, stored, iterations, relevant, ws, best, own);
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
                                                         const double* clearances,
                                                         FieldWorkspace& ws) const {
  // Leaving the collision means leaving every body q is inside: the distance
  // to the contact set of the deepest is the honest bound.
  Found deepest;
  deepest.distance = 1.0;  // replaced by the first body inside
  for (int b = 0; b < contacts_.bodyCount(); ++b) {
    if (clearances[b] > 0) continue;
    const Found depth = insideBody(q, i, b, ws);
    if (depth.distance < deepest.distance) deepest = depth;
  }
  return deepest;
}

ContactLibraryCdf::Found ContactLibraryCdf::insideBody(const Eigen::VectorXd& q, std::size_t i,
                                                       int b, FieldWorkspace& ws) const {
  const ContactSet::Vector query = q.head(contacts_.dimension(b));
  const ContactSet::Condition c = condition(i, b);
  const ContactSet::Projection p =
      contacts_.project(query, query, c, ws.robot, options_.iterations, options_.tolerance);
  // Unconverged: the linearised depth |g| / |grad g| stands in.
  double depth = p.distance;
  if (!p.converged) {
    double gradient[ContactSet::kMax];
    const double g = contacts_.clearance(c, query.data(), ws.robot, gradient);
    const double norm = Eigen::Map<const Eigen::VectorXd>(gradient, query.size()).norm();
    depth = norm > 1e-12 ? std::abs(g) / norm : 0.0;
  }
  return {-depth, b, p.converged ? p.q : query};
}

ContactLibraryCdf::Found ContactLibraryCdf::searchPair(const Eigen::VectorXd& q, std::size_t k,
                                                       double clearance, double relevant,
                                                       const Found* warm,
                                                       const ContactSet::Matrix* model,
                                                       FieldWorkspace& ws) const {
  const ContactSet::Condition condition{nullptr, static_cast<int>(k)};
  const ContactSet::Vector query = q.head(contacts_.dimension(condition));
  Found best;
  const auto consider = [&](const ContactSet::Vector& start, const ContactSet::Matrix* startModel,
                            double giveUpBeyond) {
    const ContactSet::Projection p =
        contacts_.project(query, start, condition, ws.robot, options_.iterations,
                          options_.tolerance, ContactSet::kMaxStep, startModel, giveUpBeyond);
    if (p.converged && p.distance < std::abs(best.distance)) {
      best = {clearance > 0 ? p.distance : -p.distance, 0, p.q};
      ws.foundModel = p.model;
    }
  };
  if (warm && warm->body >= 0) consider(warm->contact, model, kInf);
  // From q, as searchBody's first start; a q in collision leaves inwards.
  consider(query, nullptr, clearance > 0 ? relevant + options_.giveUpMargin : kInf);
  if (best.body < 0)  // no contact found from q: what is certain is the speed bound
    best.distance = clearance / contacts_.body(contacts_.selfPairs()[k].distal).speedBound;
  return best;
}

void ContactLibraryCdf::report(const Eigen::VectorXd& q, std::size_t term, const Found& found,
                               FieldWorkspace& ws, FieldValue& out) const {
  const std::size_t balls = obstacles().size(), terms = obstacleTerms();
  out.obstacle = term < balls ? static_cast<int>(term) : -1;
  out.solid = term >= balls && term < terms ? static_cast<int>(term - balls) : -1;
  out.selfPair = term < terms ? -1 : static_cast<int>(term - terms);
  out.distance = found.distance;
  out.gradient.setZero(q.size());
  out.link = -1;
  if (found.body < 0) return;
  const int n = static_cast<int>(found.contact.size());
  const double length = (q.head(n) - found.contact).norm();
  if (length > 1e-12)
    out.gradient.head(n) = (found.distance > 0 ? 1.0 : -1.0) * (q.head(n) - found.contact) / length;
  // The link in contact, at the contact configuration.
  if (term < terms) {
    contacts_.clearance(condition(term, found.body, found.link), found.contact.data(), ws.robot,
                        nullptr, &out.link);
  } else {
    std::pair<int, int> links;
    contacts_.chain().forward(found.contact.data(), n - 1, ws.robot.frames);
    contacts_.pairClearance(static_cast<int>(term - terms), ws.robot, nullptr, &links);
    out.link = links.second;
  }
}

ContactLibraryCdf::Found ContactLibraryCdf::searchWarm(const Eigen::VectorXd& q, std::size_t term,
                                                       const Found& warm,
                                                       const ContactSet::Matrix* model,
                                                       FieldWorkspace& ws) const {
  const std::size_t terms = obstacleTerms();
  const ContactSet::Condition c =
      term < terms ? condition(term, warm.body)
                   : ContactSet::Condition{nullptr, static_cast<int>(term - terms)};
  const ContactSet::Projection p =
      contacts_.project(q.head(warm.contact.size()), warm.contact, c, ws.robot, options_.iterations,
                        options_.tolerance, ContactSet::kMaxStep, model);
  Found found;
  if (p.converged) {
    found = {p.distance, warm.body, p.q, false, p.iterations < options_.iterations};
    ws.foundModel = p.model;
  }
  return found;
}

double ContactLibraryCdf::obstacleBound(std::size_t term, FieldWorkspace& ws) const {
  const int bodies = contacts_.bodyCount();
  double lowerBound = kInf;
  for (int b = 0; b < bodies; ++b) {
    const double g = contacts_.bodyClearance(condition(term, b), ws.placed);
    ws.clearances[term * bodies + b] = g;
    lowerBound = std::min(lowerBound, bodyBound(g, b, ws));
  }
  return lowerBound;
}

double ContactLibraryCdf::pairBound(std::size_t k, FieldWorkspace& ws) const {
  const double g = contacts_.pairClearance(static_cast<int>(k), ws.placed);
  ws.clearances[obstacleTerms() * contacts_.bodyCount() + k] = g;
  return g / contacts_.body(contacts_.selfPairs()[k].distal).speedBound;
}

const ContactLibraryCdf::Cell& ContactLibraryCdf::takeCell(FieldWorkspace& ws) const {
  std::pop_heap(ws.cells.begin(), ws.cells.end(), std::greater<>());
  const Cell& cell = cells_[ws.cells.back().second];
  ws.cells.pop_back();
  return cell;
}

double ContactLibraryCdf::cellBound(const Cell& cell, const FieldWorkspace& ws) const {
  double lowerBound = kInf;
  for (int b = 0; b < contacts_.bodyCount(); ++b) {
    const double gap = (cell.centre - ws.bodyCentres[b]).norm() - cell.radius - bounds_[b].radius;
    lowerBound = std::min(lowerBound, bodyBound(gap, b, ws));
  }
  return lowerBound;
}

void ContactLibraryCdf::placeBodies(const Eigen::VectorXd& q, FieldWorkspace& ws) const {
  contacts_.place(q.data(), ws.placed);
  for (int b = 0; b < contacts_.bodyCount(); ++b) {
    const CapsuleBody& body = contacts_.body(b);
    ws.bodyCentres[b] = ws.placed.frames[body.joint] * bounds_[b].centre;
    ws.bodySpeeds[b] = speedAt(body, contacts_.chain(), ws.placed.frames);
  }
}

double ContactLibraryCdf::bodyBound(double g, int b, const FieldWorkspace& ws) const {
  return radiansToMove(contacts_.body(b), ws.bodySpeeds[b], g);
}

void ContactLibraryCdf::placeCells(const Eigen::VectorXd& q, FieldWorkspace& ws) const {
  placeBodies(q, ws);
  ws.cells.clear();
  for (std::size_t c = 0; c < cells_.size(); ++c)
    ws.cells.emplace_back(cellBound(cells_[c], ws), static_cast<int>(c));
  std::make_heap(ws.cells.begin(), ws.cells.end(), std::greater<>());
}

void ContactLibraryCdf::queueTerms(const Eigen::VectorXd& q, FieldWorkspace& ws) const {
  const std::size_t balls = obstacles().size(), terms = obstacleTerms();
  placeCells(q, ws);
  ws.order.clear();
  for (std::size_t term = balls; term < terms; ++term)
    ws.order.emplace_back(obstacleBound(term, ws), static_cast<int>(term));
  for (std::size_t k = 0; k < contacts_.selfPairs().size(); ++k)
    ws.order.emplace_back(pairBound(k, ws), static_cast<int>(terms + k));
  std::make_heap(ws.order.begin(), ws.order.end(), std::greater<>());
}

double ContactLibraryCdf::leastBound(FieldWorkspace& ws) const {
  // A cell whose bound is not above the least queued term may hold a term
  // that comes first (or ties): open it before answering.
  while (!ws.cells.empty() &&
         (ws.order.empty() || ws.cells.front().first <= ws.order.front().first)) {
    const Cell& cell = takeCell(ws);
    for (int k = cell.first; k < cell.first + cell.count; ++k) {
      ws.order.emplace_back(obstacleBound(cellBalls_[k], ws), cellBalls_[k]);
      std::push_heap(ws.order.begin(), ws.order.end(), std::greater<>());
    }
  }
  return ws.order.empty() ? kInf : ws.order.front().first;
}

bool ContactLibraryCdf::takeTerm(FieldWorkspace& ws, std::pair<double, int>& term) const {
  leastBound(ws);
  if (ws.order.empty()) return false;
  std::pop_heap(ws.order.begin(), ws.order.end(), std::greater<>());
  term = ws.order.back();
  ws.order.pop_back();
  return true;
}

ContactLibraryCdf::Found ContactLibraryCdf::searchTerm(const Eigen::VectorXd& q, std::size_t term,
                                                       bool inside, double bound, double relevant,
                                                       const Found* warm,
                                                       const ContactSet::Matrix* model,
                                                       FieldWorkspace& ws) const {
  const int bodies = contacts_.bodyCount();
  const std::size_t terms = obstacleTerms();
  if (term >= terms)
    return searchPair(q, term - terms, ws.clearances[terms * bodies + (term - terms)], relevant,
                      warm, model, ws);
  const double* clearances = ws.clearances.data() + term * bodies;
  return inside ? searchInside(q, term, clearances, ws)
                : searchObstacle(q, term, clearances, bound, relevant, warm, model, ws);
}

void ContactLibraryCdf::evaluateTerm(const Eigen::VectorXd& q, std::size_t term, FieldWorkspace& ws,
                                     FieldValue& out) const {
  checkWorkspace(ws);
  placeBodies(q, ws);
  bool inside = false;
  if (term < obstacleTerms()) {
    obstacleBound(term, ws);
    const int bodies = contacts_.bodyCount();
    const double* clearances = ws.clearances.data() + term * bodies;
    inside = std::any_of(clearances, clearances + bodies, [](double g) { return g <= 0; });
  } else {
    pairBound(term - obstacleTerms(), ws);
  }
  report(q, term, searchTerm(q, term, inside, kInf, kInf, nullptr, nullptr, ws), ws, out);
}

void ContactLibraryCdf::evaluate(const Eigen::VectorXd& q, std::size_t obstacle, FieldWorkspace& ws,
                                 FieldValue& out) const {
  evaluateTerm(q, obstacle, ws, out);
}

void ContactLibraryCdf::evaluateSolid(const Eigen::VectorXd& q, std::size_t k, FieldWorkspace& ws,
                                      FieldValue& out) const {
  evaluateTerm(q, obstacles().size() + k, ws, out);
}

void ContactLibraryCdf::evaluateSelfPair(const Eigen::VectorXd& q, std::size_t k,
                                         FieldWorkspace& ws, FieldValue& out) const {
  evaluateTerm(q, obstacleTerms() + k, ws, out);
}

void ContactLibraryCdf::nearest(const Eigen::VectorXd& q, FieldWorkspace& ws,
                                FieldValue& out) const {
  search(q, ws, false, kInf, out);
}

void ContactLibraryCdf::track(const Eigen::VectorXd& q, FieldWorkspace& ws, FieldValue& out) const {
  search(q, ws, true, kInf, out);
}

void ContactLibraryCdf::trackBelow(const Eigen::VectorXd& q, double cap, FieldWorkspace& ws,
                                   FieldValue& out) const {
  search(q, ws, true, cap, out);
}

double ContactLibraryCdf::rememberedBound(const Eigen::VectorXd& q, std::size_t term,
                                          const FieldWorkspace& ws) const {
  // A remembered distance d at q' bounds the field at q by d - |q - q'|
  // until the term's next full search is due (a distance that missed a
  // nearer basin would otherwise keep its ball from ever being searched
  // again; a warm-only value holds no longer than the search it follows).
  const FieldWorkspace::Remembered& m = ws.remembered[term];
  if (!m.valid || ws.queries - m.searchedAt > options_.refreshSteps) return -kInf;
  return m.found.distance - (q - m.q).norm();
}

ContactLibraryCdf::Found ContactLibraryCdf::searchRemembered(const Eigen::VectorXd& q,
                                                             std::size_t term, bool inside,
                                                             double bound, double relevant,
                                                             FieldWorkspace& ws) const {
  FieldWorkspace::Remembered& m = ws.remembered[term];
  // Counted in queries, not in the term's own searches: a term the queries
  // skipped for a while (its bound above the best value, or the cap) is
  // searched afresh, not projected from a contact far behind.
  const bool warmOnly = m.contact && !inside && ws.queries - m.searchedAt <= options_.refreshSteps;
  const Found* warm = m.contact ? &m.found : nullptr;
  const ContactSet::Matrix* model =
      warm ? ws.models.find(static_cast<int>(term), m.model) : nullptr;
  Found found;
  if (warmOnly) found = searchWarm(q, term, m.found, model, ws);
  const bool fromWarm = warmOnly && found.body >= 0;
  // A warm-only projection that failed would fail again as the full
  // search's warm start (the same start, model and iterations): leave it out.
  if (!fromWarm)
    found = searchTerm(q, term, inside, bound, relevant, warmOnly ? nullptr : warm, model, ws);
  // A settled warm-only value bounds the term until the next full search as
  // a full search's does: it is what track() answers for the term
  // meanwhile, and moving by d lowers it by d at most, so a term whose value
  // less the way moved is not below the best would not be the answer if
  // projected again. One stopped at the iteration cap was still sliding
  // down: projected again, it goes on.
  m.valid = !inside && found.body >= 0 && (found.complete || found.settled);
  m.contact = !inside && found.body >= 0;
  if (m.contact) m.model = ws.models.store(static_cast<int>(term), m.model, ws.foundModel);
  if (!fromWarm) m.searchedAt = ws.queries;
  m.q = q;
  m.found = found;
  return found;
}

void ContactLibraryCdf::search(const Eigen::VectorXd& q, FieldWorkspace& ws, bool remember,
                               double cap, FieldValue& out) const {
  checkWorkspace(ws);
  queueTerms(q, ws);
  const bool inside = leastBound(ws) <= 0;
  if (remember) ++ws.queries;
  // The terms in order of their bound, until the bound passes the best value.
  // A term whose contact set no projection reached has only its lower bound
  // and no direction: it is the answer only if no term with a contact is.
  Found best, boundOnly;
  std::size_t bestTerm = 0, boundTerm = 0;
  std::pair<double, int> next;
  while (takeTerm(ws, next)) {
    const auto [lowerBound, term] = next;
    // A term the remembered bound raises goes back in the queue at that bound.
    if (remember && !inside) {
      const double raised = rememberedBound(q, term, ws);
      if (raised > lowerBound) {
        ws.order.emplace_back(raised, term);
        std::push_heap(ws.order.begin(), ws.order.end(), std::greater<>());
        continue;
      }
    }
    if (inside ? lowerBound > 0 : lowerBound >= best.distance) break;
    if (!inside && lowerBound >= cap) {
      // Every term left is at least the cap away, and every one searched
      // farther than this bound: the bound answers, with no direction.
      out.distance = lowerBound;
      out.gradient.setZero(q.size());
      out.obstacle = out.solid = out.selfPair = out.link = -1;
      return;
    }
    const double relevant = std::min(best.distance, cap);
    const Found found =
        remember ? searchRemembered(q, term, inside, best.distance, relevant, ws)
                 : searchTerm(q, term, inside, best.distance, relevant, nullptr, nullptr, ws);
    if (found.body < 0) {
      if (found.distance < boundOnly.distance) boundOnly = found, boundTerm = term;
    } else if (found.distance < best.distance) {
      best = found, bestTerm = term;
    }
  }
  if (best.body < 0 && boundOnly.distance < kInf) best = boundOnly, bestTerm = boundTerm;
  report(q, bestTerm, best, ws, out);
  if (best.distance == kInf) out.obstacle = out.solid = out.selfPair = -1;
}

void ContactLibraryCdf::within(const Eigen::VectorXd& q, double radius, FieldWorkspace& ws,
                               std::vector<FieldValue>& out) const {
  searchWithin(q, radius, ws, false, out);
}

void ContactLibraryCdf::trackWithin(const Eigen::VectorXd& q, double radius, FieldWorkspace& ws,
                                    std::vector<FieldValue>& out) const {
  searchWithin(q, radius, ws, true, out);
}

void ContactLibraryCdf::searchWithin(const Eigen::VectorXd& q, double radius, FieldWorkspace& ws,
                                     bool remember, std::vector<FieldValue>& out) const {
  checkWorkspace(ws);
  recycle(out, ws.spareValues);
  queueTerms(q, ws);
  const bool inside = leastBound(ws) <= 0;
  std::pair<double, int> next;
  while (takeTerm(ws, next)) {
    const auto [lowerBound, term] = next;
    if (lowerBound >= radius) break;
    const bool termInside = inside && lowerBound <= 0;
    Found found;
    bool searched = false;
    const FieldWorkspace::Remembered& m = ws.remembered[term];
    // Only a complete full search's contact stands for this term: a
    // remembered distance, or a warm-only projection's, can hold a farther
    // basin than a new one (scenario 2, trial 11: the barrier let a finger
    // into a wall), and track()'s search stops at bodies whose bound passes
    // its best value so far, which may lie well inside the radius (a term
    // 0.23 rad away on such a body was left out).
    if (remember && !termInside && m.valid && m.q == q && m.searchedAt == ws.queries) {
      found = m.found;  // track() searched every body at this q
    } else {
      found = searchTerm(q, term, termInside, radius, radius, nullptr, nullptr, ws);
      searched = !termInside;
    }
    if (found.body < 0 || !(found.distance < radius)) continue;
    if (!remember || static_cast<std::size_t>(term) >= obstacleTerms()) {
      report(q, term, found, ws, appendRecycled(out, ws.spareValues));
      continue;
    }
    reportLinksWithin(q, term, radius, found, ws, out);
    otherBodiesWithin(q, term, radius, found.body, searched, ws, out);
  }
}

void ContactLibraryCdf::otherBodiesWithin(const Eigen::VectorXd& q, std::size_t term, double radius,
                                          int nearest, bool searched, FieldWorkspace& ws,
                                          std::vector<FieldValue>& out) const {
  const int bodies = contacts_.bodyCount();
  const double* clearances = ws.clearances.data() + term * bodies;
  for (int b = 0; b < bodies; ++b) {
    if (b == nearest || bodyBound(clearances[b], b, ws) >= radius) continue;
    Found found;
    if (clearances[b] <= 0)
      found = insideBody(q, term, b, ws);
    else if (searched && ws.bodySearched[b])
      found = ws.bodyFound[b];
    else
      searchBody(q, term, b, options_.libraryStarts, options_.iterations, radius, ws, found);
    if (found.body < 0 || !(found.distance < radius)) continue;
    reportLinksWithin(q, term, radius, found, ws, out);
  }
}

void ContactLibraryCdf::reportLinksWithin(const Eigen::VectorXd& q, std::size_t term, double radius,
                                          const Found& found, FieldWorkspace& ws,
                                          std::vector<FieldValue>& out) const {
  report(q, term, found, ws, appendRecycled(out, ws.spareValues));
  const int touching = out.back().link;
  const CapsuleBody& body = contacts_.body(found.body);
  const ContactSet::Vector query = q.head(contacts_.dimension(found.body));
  for (std::size_t k = 0; k < body.capsules.size(); ++k) {
    const int link = body.capsules[k].link;
    const auto sameLink = [link](const Capsule& c) { return c.link == link; };
    if (link == touching || std::any_of(body.capsules.begin(), body.capsules.begin() + k, sameLink))
      continue;
    // A link inside the term makes the body inside it: q's own depth stands.
    const ContactSet::Condition c = condition(term, found.body, link);
    const double g = contacts_.bodyClearance(c, ws.placed);
    if (g <= 0 || bodyBound(g, found.body, ws) >= radius) continue;
    // From the body's contact, near where this link's is when the two tie,
    // then, if that finds none within the radius, from q. Either gives up
    // past the radius (Options::giveUpMargin): most links are far from tying.
    Found own;
    for (const ContactSet::Vector* start : {&found.contact, &query}) {
      const ContactSet::Projection p =
          contacts_.project(query, *start, c, ws.robot, options_.iterations, options_.tolerance,
                            ContactSet::kMaxStep, nullptr, radius + options_.giveUpMargin);
      if (p.converged && p.distance < own.distance) own = {p.distance, found.body, p.q};
      if (own.distance < radius) break;
    }
    if (!(own.distance < radius)) continue;
    own.link = link;
    report(q, term, own, ws, appendRecycled(out, ws.spareValues));
  }
}

double ContactLibraryCdf::certifiedDistance(const Eigen::VectorXd& q, FieldWorkspace& ws) const {
  checkWorkspace(ws);
  queueTerms(q, ws);
  return leastBound(ws);
}

double ContactLibraryCdf::collisionDepth(const Eigen::VectorXd& q, FieldWorkspace& ws,
                                         double* certified) const {
  checkWorkspace(ws);
  const int bodies = contacts_.bodyCount();
  // Broad phase: the cells in order of their bound, each body's bounding
  // sphere against the balls of a cell whose sphere is near enough (the
  // balls' coordinates in separate arrays, so the test vectorises); the
  // exact clearance only where the spheres meet. The certified radius: the
  // least bound of a gap (sphere or exact; bodyBound); a cell whose gap's
  // bound is past it can neither lower it nor hold a collision.
  // Without a certificate to give, only touching pairs matter: a radius of 0
  // prunes every pair and cell whose bounding spheres are apart, and the
  // depth, which only touching pairs set, is the same.
  placeCells(q, ws);
  ws.colliding.clear();
  double radius = certified != nullptr ? kInf : 0.0;
  // The solids first (few, and each may lower the radius that prunes cells).
  const std::size_t balls = obstacles().size();
  for (std::size_t k = 0; k < solids_.size(); ++k) {
    for (int b = 0; b < bodies; ++b) {
      const double sphereGap = solids_[k].signedDistance(ws.bodyCentres[b]) - bounds_[b].radius;
      if (sphereGap > 0 && bodyBound(sphereGap, b, ws) >= radius) continue;
      const double g = contacts_.bodyClearance(solids_[k], b, ws.placed);
      radius = std::min(radius, bodyBound(g, b, ws));
      if (g <= 0) ws.colliding.push_back(static_cast<int>(balls + k));
    }
  }
  while (!ws.cells.empty() && (ws.cells.front().first <= 0 || ws.cells.front().first < radius)) {
    const Cell& cell = takeCell(ws);
    for (int b = 0; b < bodies; ++b) {
      const Eigen::Vector3d& c = ws.bodyCentres[b];
      const double cellGap = (cell.centre - c).norm() - cell.radius - bounds_[b].radius;
      if (cellGap > 0 && bodyBound(cellGap, b, ws) >= radius) continue;
      double gap = kInf;
      for (int k = cell.first; k < cell.first + cell.count; ++k) {
        const double dx = ballX_[k] - c.x(), dy = ballY_[k] - c.y(), dz = ballZ_[k] - c.z();
        const double reach = bounds_[b].radius + ballR_[k];
        const double d2 = dx * dx + dy * dy + dz * dz;
        if (d2 > reach * reach) {
          gap = std::min(gap, std::sqrt(d2) - reach);
          continue;
        }
        const double g = contacts_.bodyClearance(obstacles()[cellBalls_[k]], b, ws.placed);
        gap = std::min(gap, g);
        if (g <= 0) ws.colliding.push_back(cellBalls_[k]);
      }
      radius = std::min(radius, bodyBound(gap, b, ws));
    }
  }
  std::sort(ws.colliding.begin(), ws.colliding.end());
  ws.colliding.erase(std::unique(ws.colliding.begin(), ws.colliding.end()), ws.colliding.end());
  double depth = 0.0;
  for (int i : ws.colliding) {
    obstacleBound(i, ws);
    depth = std::min(
        depth, searchInside(q, i, ws.clearances.data() + std::size_t(i) * bodies, ws).distance);
  }
  for (std::size_t k = 0; k < contacts_.selfPairs().size(); ++k) {
    const ContactSet::SelfPair& pair = contacts_.selfPairs()[k];
    const double speed = contacts_.body(pair.distal).speedBound;
    const bool fixedPart = pair.proximal < 0;
    const double sphereGap = ((fixedPart ? staticBound_.centre : ws.bodyCentres[pair.proximal]) -
                              ws.bodyCentres[pair.distal])
                                 .norm() -
                             (fixedPart ? staticBound_.radius : bounds_[pair.proximal].radius) -
                             bounds_[pair.distal].radius;
    if (sphereGap > 0) {
      radius = std::min(radius, sphereGap / speed);
      continue;
    }
    const double g = contacts_.pairClearance(static_cast<int>(k), ws.placed);
    radius = std::min(radius, g / speed);
    if (g > 0) continue;
    depth = std::min(depth, searchPair(q, k, g, kInf, nullptr, nullptr, ws).distance);
  }
  if (certified) *certified = depth < 0 ? 0.0 : std::max(0.0, radius);
  return depth;
}

}  // namespace cdf_mppi
