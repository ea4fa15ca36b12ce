// fit_capsules: fits the bodies the distance field sees a robot as: per link,
// a few capsules whose union covers the link's collision meshes, written as
// the YAML file a URDF names in <cdf_mppi field_bodies="...">
// (RobotModel.h), and a table of how far they stand outside the meshes.
//
// This is how robots/panda/panda_capsules.yaml was made:
//
//   fit_capsules --urdf robots/panda/panda.urdf --out robots/panda/panda_capsules.yaml
//     --fingers panda_leftfinger=2 panda_rightfinger=2
//
// Each link's meshes are taken as their convex hull (the Panda's meshes are
// hulls). That solid is cut by planes into convex parts, each covered by the
// smallest capsule around its corners found; a capsule is convex, so it holds
// the whole part, and the capsules together hold the solid. A part is cut in
// two while that saves enough volume, up to --max-capsules per link.
//
// A link no joint moves whose shapes are all boxes and convex meshes (a
// base) gets no capsules: the fields see it as those solids
// (staticLinkSolids), which reach nowhere the meshes do not. Its row in the
// table still says what capsules would cost there.
//
// --rounded fits rounded cylinders (Capsule::disc: a capsule whose segment is
// thickened to a solid cylinder), each on the axis line whose body, its ends
// pulled in as far as the points allow, is smallest; one wins where it is
// smaller than the part's capsule. --per-mesh fits each collision mesh of a
// link on its own, for links made of several convex parts (the UR5-like
// arm's tubes and housings), whose hull would fill the corners between
// them. With both, the UR5-like arm's bodies agree with its meshes on
// 98.4 % of balls (capsules 90.8 %), but the field's projections find their
// contacts worse (README, "Rounded cylinders, measured and not shipped").
//
// A finger (--fingers LINK=N) is fitted for the least reach past its pad,
// the side it closes toward, before the least volume: the field's bodies
// must leave room between the pads for what a grasp holds. The Panda's
// fingers fitted for volume alone stand 9.2 / 7.7 mm past the pads, fitted
// so 1.6 / 1.8 mm with the same two capsules each (README, "The fingers'
// pads").
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <boost/program_options.hpp>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <numeric>
#include <random>

#include "ConvexHull.h"
#include "ProgramSupport.h"
#include "cdf_mppi/Error.h"
#include "cdf_mppi/cdf/CapsuleModel.h"
#include "cdf_mppi/robot/RobotModel.h"

using namespace cdf_mppi;
namespace po = boost::program_options;

namespace {

Capsule enclose(const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& a,
                const Eigen::Vector3d& b) {
  Capsule c{a, b, 0.0};
  for (const auto& p : points)
    c.radius = std::max(c.radius, (c.closestPoint(p) - p).norm());
  return c;
}

/// Parameters of a body's core for the searches: its ends, and its disc's
/// radius when `rounded` (its absolute value: the search may cross zero).
constexpr int parameters(bool rounded) {
  return rounded ? 7 : 6;
}

Eigen::VectorXd coreOf(const Capsule& c, bool rounded) {
  Eigen::VectorXd x(parameters(rounded));
  x.head<6>() << c.a, c.b;
  if (rounded) x[6] = c.disc;
  return x;
}

double discOf(const Eigen::VectorXd& x, bool rounded) {
  return rounded ? std::abs(x[6]) : 0.0;
}

/// Nelder-Mead's simplex search for a minimum of `cost`, from a simplex of
/// `start` and `start` moved by `steps[i]` along coordinate i.
Eigen::VectorXd minimize(const std::function<double(const Eigen::VectorXd&)>& cost,
                         const Eigen::VectorXd& start, const Eigen::VectorXd& steps,
                         int iterations) {
  const int n = static_cast<int>(start.size());
  std::vector<Eigen::VectorXd> simplex(n + 1, start);
  for (int i = 0; i < n; ++i)
    simplex[i + 1][i] += steps[i];
  std::vector<double> f(n + 1);
  for (int i = 0; i <= n; ++i)
    f[i] = cost(simplex[i]);
  std::vector<int> order(n + 1);
  for (int iter = 0; iter < iterations; ++iter) {
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](int i, int j) { return f[i] < f[j]; });
    const int best = order[0], worst = order[n], second = order[n - 1];
    if (f[worst] - f[best] < 1e-12) break;
    Eigen::VectorXd centroid = Eigen::VectorXd::Zero(n);
    for (int k = 0; k < n; ++k)
      centroid += simplex[order[k]] / n;
    const Eigen::VectorXd reflected = centroid + (centroid - simplex[worst]);
    const double fr = cost(reflected);
    if (fr < f[best]) {
      const Eigen::VectorXd expanded = centroid + 2 * (centroid - simplex[worst]);
      const double fe = cost(expanded);
      simplex[worst] = fe < fr ? expanded : reflected;
      f[worst] = std::min(fe, fr);
    } else if (fr < f[second]) {
      simplex[worst] = reflected;
      f[worst] = fr;
    } else {
      const Eigen::VectorXd contracted = centroid + 0.5 * (simplex[worst] - centroid);
      const double fc = cost(contracted);
      if (fc < f[worst]) {
        simplex[worst] = contracted;
        f[worst] = fc;
      } else {
        for (int i = 0; i <= n; ++i) {
          if (i == best) continue;
          simplex[i] = simplex[best] + 0.5 * (simplex[i] - simplex[best]);
          f[i] = cost(simplex[i]);
        }
      }
    }
  }
  return simplex[std::min_element(f.begin(), f.end()) - f.begin()];
}

/// Smallest-volume capsule around the points: Nelder-Mead over the two ends,
/// started from the principal axis, the radius being whatever encloses all.
Capsule fitCapsule(const std::vector<Eigen::Vector3d>& points, std::mt19937& rng, int restarts = 6,
                   int iterations = 3000) {
  const Capsule initial = boundingCapsule(points);
  const Eigen::Vector3d mid = (initial.a + initial.b) / 2, half = (initial.b - initial.a) / 2;
  const auto cost = [&](const Eigen::VectorXd& x) {
    return enclose(points, x.head<3>(), x.tail<3>()).volume();
  };
  Capsule best = initial;
  std::normal_distribution<double> noise(0.0, 0.02);
  for (int restart = 0; restart < restarts; ++restart) {
    const double keep = 1.0 - 0.15 * restart;
    Eigen::VectorXd start(6), steps(6);
    start << mid - keep * half, mid + keep * half;
    for (int i = 0; i < 6; ++i)
      steps[i] = 0.02 + std::abs(noise(rng));
    const Eigen::VectorXd x = minimize(cost, start, steps, iterations);
    const Capsule c = enclose(points, x.head<3>(), x.tail<3>());
    if (c.volume() < best.volume()) best = c;
  }
  return best;
}

/// Smallest rounded cylinder around the points whose axis is the line
/// through `origin` along the unit vector `u`. For a disc of radius R and a
/// rounding r (at least the points' largest distance s from the line, less
/// R), each end goes as far in as the points beyond it allow: a point at x
/// along the line holds the low end at or below x + sqrt(r^2 - (s - R)_+^2).
/// Nelder-Mead over R and r.
Capsule onAxisLine(const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& origin,
                   const Eigen::Vector3d& u, int iterations) {
  std::vector<Eigen::Vector2d> local;  // (along, from the line)
  double widest = 0.0;
  for (const Eigen::Vector3d& p : points) {
    const double x = (p - origin).dot(u);
    local.emplace_back(x, (p - origin - x * u).norm());
    widest = std::max(widest, local.back().y());
  }
  const auto body = [&](const Eigen::VectorXd& y) {
    const double disc = std::clamp(y[0], 0.0, widest), r = widest - disc + std::abs(y[1]);
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const Eigen::Vector2d& xs : local) {
      const double out = std::max(0.0, xs.y() - disc);
      const double reach = std::sqrt(std::max(0.0, r * r - out * out));
      lo = std::min(lo, xs.x() + reach), hi = std::max(hi, xs.x() - reach);
    }
    if (hi < lo) lo = hi = (lo + hi) / 2;  // any length between holds them
    return Capsule{origin + lo * u, origin + hi * u, r, -1, disc};
  };
  Capsule best;
  double least = std::numeric_limits<double>::infinity();
  for (const double share : {0.3, 0.7, 0.95}) {
    const Eigen::VectorXd y = minimize([&](const Eigen::VectorXd& z) { return body(z).volume(); },
                                       Eigen::Vector2d(share * widest, 0.0),
                                       Eigen::Vector2d::Constant(0.1 * widest), iterations);
    const Capsule c = body(y);
    if (c.volume() < least) least = c.volume(), best = c;
  }
  return best;
}

/// Smallest rounded cylinder around the points found, or `capsule` (which
/// holds them) where none is smaller: Nelder-Mead over the axis line, tilted
/// and moved from the capsule's, each line's body from onAxisLine.
Capsule roundedAround(const std::vector<Eigen::Vector3d>& points, const Capsule& capsule,
                      int iterations) {
  // Axis lines through the points' mean, along the capsule's axis and along
  // their principal axes (a flat disc's capsule lies across the disc's axis).
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : points)
    mean += p / static_cast<double>(points.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3d& p : points)
    cov += (p - mean) * (p - mean).transpose();
  const Eigen::Matrix3d axes = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov).eigenvectors();
  std::vector<Eigen::Vector3d> starts{axes.col(0), axes.col(1), axes.col(2)};
  if ((capsule.b - capsule.a).norm() > 1e-9) starts.push_back((capsule.b - capsule.a).normalized());
  Capsule best = capsule;
  for (const Eigen::Vector3d& u0 : starts) {
    const Eigen::Vector3d e1 = u0.unitOrthogonal(), e2 = u0.cross(e1);
    const auto body = [&](const Eigen::VectorXd& x) {
      const Eigen::Vector3d u = (u0 + x[0] * e1 + x[1] * e2).normalized();
      return onAxisLine(points, mean + x[2] * e1 + x[3] * e2, u, iterations / 10);
    };
    const Eigen::VectorXd x =
        minimize([&](const Eigen::VectorXd& y) { return body(y).volume(); },
                 Eigen::Vector4d::Zero(), Eigen::Vector4d(0.1, 0.1, 0.01, 0.01), iterations);
    const Capsule c = body(x);
    if (c.volume() < best.volume()) best = c;
  }
  return best;
}

/// A convex part of a link's solid and the capsule that covers it.
struct Part {
  Mesh hull;
  Capsule capsule;
};

/// The corners of the convex solid `hull` cut by the plane n.x = c, on the
/// side n.x <= c: its corners there and where its edges cross the plane.
std::vector<Eigen::Vector3d> clip(const Mesh& hull, const Eigen::Vector3d& n, double c) {
  std::vector<Eigen::Vector3d> out;
  for (const Eigen::Vector3d& v : hull.vertices)
    if (n.dot(v) <= c) out.push_back(v);
  for (const Eigen::Vector3i& t : hull.triangles)
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d &p = hull.vertices[t[k]], &q = hull.vertices[t[(k + 1) % 3]];
      const double dp = n.dot(p) - c, dq = n.dot(q) - c;
      if ((dp < 0) != (dq < 0)) out.push_back(p + dp / (dp - dq) * (q - p));
    }
  return out;
}

/// The part of solid `hull` and its body (`quick`: one restart, fewer iterations).
Part partOf(Mesh hull, bool rounded, std::mt19937& rng, bool quick) {
  Part part;
  part.hull = std::move(hull);
  const int iterations = quick ? 600 : 3000;
  part.capsule = fitCapsule(part.hull.vertices, rng, quick ? 1 : 6, iterations);
  if (rounded) part.capsule = roundedAround(part.hull.vertices, part.capsule, iterations / 3);
  return part;
}

Part makePart(const std::vector<Eigen::Vector3d>& corners, bool rounded, std::mt19937& rng,
              bool quick) {
  return partOf(bench::convexHull(corners, "part"), rounded, rng, quick);
}

/// Points spread uniformly over a box around the link: the share of them
/// inside a set of capsules measures the set's volume (all the sets compared
/// cover the link, so the least volume is the least excess).
class VolumeProbe {
 public:
  VolumeProbe(const std::vector<Eigen::Vector3d>& points, std::mt19937& rng) {
    Eigen::Vector3d lo = points[0], hi = points[0];
    for (const auto& p : points)
      lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    const Eigen::Vector3d pad = Eigen::Vector3d::Constant(0.25 * (hi - lo).maxCoeff());
    lo -= pad;
    hi += pad;
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    const int count = 20000;
    cell_ = (hi - lo).prod() / count;
    for (int k = 0; k < count; ++k)
      probes_.push_back(lo +
                        Eigen::Vector3d(unit(rng), unit(rng), unit(rng)).cwiseProduct(hi - lo));
  }
  /// Volume of the union of `set` (m^3), to the probes' resolution.
  double volume(const std::vector<Capsule>& set) const { return inside(set) * cell_; }

 private:
  int inside(const std::vector<Capsule>& set) const {
    int count = 0;
    for (const Eigen::Vector3d& p : probes_)
      count += std::any_of(set.begin(), set.end(),
                           [&](const Capsule& c) { return c.signedDistance(p) < 0.0; });
    return count;
  }

  std::vector<Eigen::Vector3d> probes_;
  double cell_ = 0.0;  // volume per probe
};

/// What a link's fit makes small, of a set of capsules that covers it.
using Size = std::function<double(const std::vector<Capsule>&)>;

std::vector<Capsule> capsulesOf(const std::vector<Part>& parts) {
  std::vector<Capsule> out;
  for (const Part& p : parts)
    out.push_back(p.capsule);
  return out;
}

/// The cut of parts[i] into two that leaves the least `size`, among planes
/// across its principal axes and random directions, and that size.
std::pair<std::vector<Part>, double> bestSplit(const std::vector<Part>& parts, std::size_t i,
                                               const Size& size, bool rounded, std::mt19937& rng) {
  const Part& part = parts[i];
  const std::vector<Eigen::Vector3d>& v = part.hull.vertices;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : v)
    mean += p / static_cast<double>(v.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : v)
    cov += (p - mean) * (p - mean).transpose();
  const Eigen::Matrix3d axes = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov).eigenvectors();
  std::vector<Capsule> set = capsulesOf(parts);
  set.push_back(Capsule{});
  std::normal_distribution<double> normal;
  double bestSize = std::numeric_limits<double>::infinity();
  Eigen::Vector3d bestN = Eigen::Vector3d::Zero();
  double bestC = 0.0;
  for (int d = 0; d < 15; ++d) {
    const Eigen::Vector3d n =
        d < 3 ? Eigen::Vector3d(axes.col(2 - d))
              : Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const auto& p : v)
      lo = std::min(lo, n.dot(p)), hi = std::max(hi, n.dot(p));
    for (const double f : {0.2, 0.35, 0.5, 0.65, 0.8}) {
      const double c = lo + f * (hi - lo);
      set[i] = makePart(clip(part.hull, n, c), rounded, rng, true).capsule;
      set.back() = makePart(clip(part.hull, -n, -c), rounded, rng, true).capsule;
      const double after = size(set);
      if (after < bestSize) bestSize = after, bestN = n, bestC = c;
    }
  }
  std::vector<Part> split{makePart(clip(part.hull, bestN, bestC), rounded, rng, false),
                          makePart(clip(part.hull, -bestN, -bestC), rounded, rng, false)};
  set[i] = split[0].capsule;
  set.back() = split[1].capsule;
  return {std::move(split), size(set)};
}

/// Points that stand for the solid `hull`: its surface, triangles cut into
/// pieces of edges at most `spacing`, so that every surface point is within
/// spacing / sqrt(3) of one; and a grid of the same spacing inside.
std::vector<Eigen::Vector3d> samples(const Mesh& hull, double spacing) {
  std::vector<Eigen::Vector3d> out;
  for (const Eigen::Vector3i& t : hull.triangles) {
    const Eigen::Vector3d &a = hull.vertices[t[0]], &b = hull.vertices[t[1]],
                          &c = hull.vertices[t[2]];
    const double longest = std::max({(b - a).norm(), (c - b).norm(), (a - c).norm()});
    const int n = std::max(1, static_cast<int>(std::ceil(longest / spacing)));
    for (int i = 0; i <= n; ++i)
      for (int j = 0; i + j <= n; ++j)
        out.push_back(a + (b - a) * i / n + (c - a) * j / n);
  }
  Eigen::Vector3d lo = hull.vertices[0], hi = lo;
  for (const auto& v : hull.vertices)
    lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
  for (double x = lo.x(); x <= hi.x(); x += spacing)
    for (double y = lo.y(); y <= hi.y(); y += spacing)
      for (double z = lo.z(); z <= hi.z(); z += spacing) {
        const Eigen::Vector3d p(x, y, z);
        bool inside = true;
        for (std::size_t k = 0; k < hull.triangles.size() && inside; ++k) {
          const Eigen::Vector3i& t = hull.triangles[k];
          const Eigen::Vector3d& a = hull.vertices[t[0]];
          inside = (hull.vertices[t[1]] - a).cross(hull.vertices[t[2]] - a).dot(p - a) <= 0;
        }
        if (inside) out.push_back(p);
      }
  return out;
}

/// The bodies on these cores (parameters(rounded) per body in x) that cover
/// the samples: each sample goes to its nearest core, whose radius reaches it.
std::vector<Capsule> onSegments(const Eigen::VectorXd& x, bool rounded,
                                const std::vector<Eigen::Vector3d>& cloud) {
  const int n = parameters(rounded);
  std::vector<Capsule> capsules(x.size() / n);
  for (std::size_t k = 0; k < capsules.size(); ++k) {
    const Eigen::VectorXd core = x.segment(n * k, n);
    capsules[k] = Capsule{core.head<3>(), core.segment<3>(3), 0.0, -1, discOf(core, rounded)};
  }
  for (const Eigen::Vector3d& p : cloud) {
    std::size_t nearest = 0;
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < capsules.size(); ++k) {
      const double d = capsules[k].signedDistance(p) + capsules[k].radius;  // to the core
      if (d < best) best = d, nearest = k;
    }
    capsules[nearest].radius = std::max(capsules[nearest].radius, best);
  }
  return capsules;
}

/// The cores moved together, by Nelder-Mead, to shrink the size of the
/// bodies that cover the samples on them (onSegments).
std::vector<Capsule> refine(const std::vector<Capsule>& capsules, bool rounded,
                            const std::vector<Eigen::Vector3d>& cloud, const Size& size) {
  const int n = parameters(rounded);
  Eigen::VectorXd x(n * capsules.size());
  for (std::size_t k = 0; k < capsules.size(); ++k)
    x.segment(n * k, n) = coreOf(capsules[k], rounded);
  const auto cost = [&](const Eigen::VectorXd& y) { return size(onSegments(y, rounded, cloud)); };
  const Eigen::VectorXd steps = Eigen::VectorXd::Constant(x.size(), 0.01);
  const Eigen::VectorXd best = minimize(cost, x, steps, 300 * static_cast<int>(x.size()));
  return cost(best) < size(capsules) ? onSegments(best, rounded, cloud) : capsules;
}

/// How far the capsules reach past the solid `hull` toward `side` (a unit
/// vector): a finger's pad, facing what it grips.
double padExcess(const std::vector<Capsule>& capsules, const Mesh& hull,
                 const Eigen::Vector3d& side) {
  double pad = -std::numeric_limits<double>::infinity(), reach = pad;
  for (const Eigen::Vector3d& v : hull.vertices)
    pad = std::max(pad, side.dot(v));
  for (const Capsule& c : capsules)
    reach = std::max(reach, c.support(side));
  return reach - pad;
}

/// Volume of a closed mesh with outward triangles (m^3).
double volumeOf(const Mesh& mesh) {
  double volume = 0.0;
  for (const Eigen::Vector3i& t : mesh.triangles)
    volume += mesh.vertices[t[0]].dot(mesh.vertices[t[1]].cross(mesh.vertices[t[2]])) / 6;
  return volume;
}

/// Capsules covering `hull`, the convex hull of `points`, made small in the
/// union's volume or, for a finger (`pad` not zero), in its reach past the
/// pad toward `pad` too: a millimetre of reach weighs as much as the solid's
/// own volume of excess. First a part is cut in two while that shrinks the
/// size by at least `gain` of it; then, as k-means does, each sample of the
/// solid goes to the capsule that holds it deepest and each capsule is
/// refitted around its samples, while the size shrinks; last the segments
/// are moved together (refine). Every sample ends inside a capsule.
std::vector<Capsule> fitLink(const std::vector<Eigen::Vector3d>& points, const Mesh& hull,
                             int maxCapsules, double gain, double spacing,
                             const Eigen::Vector3d& pad, bool rounded, std::mt19937& rng) {
  const VolumeProbe probe(points, rng);
  const double solid = volumeOf(hull);
  const Size size = [&](const std::vector<Capsule>& set) {
    if (pad.isZero()) return probe.volume(set);
    return probe.volume(set) / solid + std::max(0.0, padExcess(set, hull, pad)) / 1e-3;
  };
  std::vector<Part> parts{partOf(hull, rounded, rng, false)};
  while (static_cast<int>(parts.size()) < maxCapsules) {
    const double before = size(capsulesOf(parts));
    double best = before;
    std::size_t chosen = parts.size();
    std::vector<Part> chosenSplit;
    for (std::size_t i = 0; i < parts.size(); ++i) {
      auto [split, after] = bestSplit(parts, i, size, rounded, rng);
      if (after < best) best = after, chosen = i, chosenSplit = std::move(split);
    }
    if (chosen == parts.size() || best > (1.0 - gain) * before) break;
    parts[chosen] = std::move(chosenSplit[0]);
    parts.push_back(std::move(chosenSplit[1]));
  }
  std::vector<Capsule> capsules = capsulesOf(parts);
  const std::vector<Eigen::Vector3d> cloud = samples(hull, spacing);
  double current = size(capsules);
  for (int round = 0; round < 12; ++round) {
    std::vector<std::vector<Eigen::Vector3d>> mine(capsules.size());
    for (const Eigen::Vector3d& p : cloud) {
      std::size_t deepest = 0;
      for (std::size_t k = 1; k < capsules.size(); ++k)
        if (capsules[k].signedDistance(p) < capsules[deepest].signedDistance(p)) deepest = k;
      mine[deepest].push_back(p);
    }
    std::vector<Capsule> next;
    for (const auto& own : mine)
      if (own.size() >= 4) next.push_back(makePart(own, rounded, rng, false).capsule);
    if (next.size() != capsules.size()) break;
    const double after = size(next);
    if (after >= current) break;
    capsules = next;
    current = after;
  }
  return refine(capsules, rounded, cloud, size);
}

/// The direction a link on a prismatic joint (a finger) closes in, against
/// the joint's axis, in the link frame; zero for other links.
Eigen::Vector3d closingSide(const RobotModel& robot, const Link& link) {
  if (link.parentJoint < 0) return Eigen::Vector3d::Zero();
  const Joint& joint = robot.joints()[link.parentJoint];
  return joint.type == Joint::Type::Prismatic ? Eigen::Vector3d(-joint.axis)
                                              : Eigen::Vector3d::Zero();
}

/// Distance from p to the triangle abc.
double pointTriangleDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                             const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d n = (b - a).cross(c - a);
  const Eigen::Vector3d e[3] = {b - a, c - b, a - c}, o[3] = {a, b, c};
  bool inside = n.squaredNorm() > 0;
  for (int k = 0; k < 3 && inside; ++k)
    inside = e[k].cross(p - o[k]).dot(n) >= 0;
  if (inside) return std::abs((p - a).dot(n)) / n.norm();
  double best = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 3; ++k) {
    const double t =
        std::clamp((p - o[k]).dot(e[k]) / std::max(e[k].squaredNorm(), 1e-300), 0.0, 1.0);
    best = std::min(best, (o[k] + t * e[k] - p).norm());
  }
  return best;
}

/// How far the union of the capsules stands outside the solid `hull`: over
/// points of the union's surface (on one capsule, inside no other), the
/// largest and the mean distance to the hull's surface.
std::pair<double, double> excess(const std::vector<Capsule>& capsules, const Mesh& hull) {
  double worst = 0.0, sum = 0.0;
  int count = 0;
  const int n = 400;  // points per capsule: a Fibonacci sphere, stretched along the segment
  for (std::size_t i = 0; i < capsules.size(); ++i) {
    const Capsule& c = capsules[i];
    const Eigen::Vector3d axis = c.b - c.a;
    for (int k = 0; k < n; ++k) {
      const double z = 1.0 - 2.0 * (k + 0.5) / n, ring = std::sqrt(1.0 - z * z);
      const double phi = k * M_PI * (3.0 - std::sqrt(5.0));
      Eigen::Vector3d dir(ring * std::cos(phi), ring * std::sin(phi), z);
      // Half the points on the hemisphere cap at a, half at b, the cylinder between.
      // A rounded cylinder's points are those of its segment's capsule
      // brought in to its surface.
      const Eigen::Vector3d base = dir.dot(axis) >= 0 ? c.b : c.a;
      Eigen::Vector3d p = base + c.outerRadius() * dir;
      if (axis.norm() > 1e-9 && k % 2 == 0) {
        const Eigen::Vector3d u = axis.normalized();
        const Eigen::Vector3d radial = (dir - dir.dot(u) * u).normalized();
        p = c.a + (k % 7) / 6.0 * axis + c.outerRadius() * radial;
      }
      const Eigen::Vector3d core = c.closestPoint(p);
      p = core + c.radius * (p - core).normalized();
      bool covered = false;
      for (std::size_t j = 0; j < capsules.size() && !covered; ++j)
        covered = j != i && capsules[j].signedDistance(p) < -1e-9;
      if (covered) continue;
      double d = std::numeric_limits<double>::infinity();
      for (const Eigen::Vector3i& t : hull.triangles)
        d = std::min(d, pointTriangleDistance(p, hull.vertices[t[0]], hull.vertices[t[1]],
                                              hull.vertices[t[2]]));
      worst = std::max(worst, d);
      sum += d;
      ++count;
    }
  }
  return {worst, count ? sum / count : 0.0};
}

}  // namespace

int main(int argc, char** argv) {
  po::options_description desc("fit_capsules options");
  std::string urdf, out;
  double margin = 1e-4, gain = 0.02, spacing = 0.003, fingerSpacing = 0.001;
  int maxCapsules = 2;
  bool rounded = false, perMesh = false;
  std::vector<std::string> fingerItems;
  desc.add_options()("help", "show this help")("urdf", po::value(&urdf)->required(), "URDF file")(
      "out", po::value(&out)->required(), "YAML file of the field bodies to write")(
      "margin", po::value(&margin)->default_value(1e-4),
      "added to every radius (m): room for the file's rounding")(
      "max-capsules", po::value(&maxCapsules)->default_value(2), "capsules per link at most")(
      "per-mesh", po::bool_switch(&perMesh),
      "fit each collision mesh of a link on its own, not their hull: for links made of "
      "several convex parts, whose hull would fill the space between them")(
      "rounded", po::bool_switch(&rounded),
      "fit rounded cylinders (a capsule whose segment is thickened to a disc) to the links "
      "but the fingers: their flat ends fit a housing's ends")(
      "spacing", po::value(&spacing)->default_value(0.003),
      "distance between the samples of a link's solid (m)")(
      "gain", po::value(&gain)->default_value(0.02),
      "a cut must save this fraction of the link's capsule volume")(
      "finger-spacing", po::value(&fingerSpacing)->default_value(0.001),
      "--spacing of the fingers' solids (m)")(
      "fingers", po::value(&fingerItems)->multitoken(),
      "LINK=N ...: a gripper's fingers (links on a prismatic joint), fitted with up to N "
      "capsules to reach past the pad, the side they close toward, as little as they can");
  try {
    const std::optional<po::variables_map> vm = bench::parseCommandLine(argc, argv, desc);
    if (!vm) return 0;  // --help
    RobotModel::LoadOptions options;
    options.fieldBodies = "none";  // fit to the meshes, not to earlier bodies
    const RobotModel robot = RobotModel::loadUrdf(urdf, options);
    std::map<std::string, int> fingers;
    for (const std::string& item : fingerItems) {
      const std::size_t eq = item.find('=');
      int n = 0;  // refused below unless the whole of what follows '=' is a count
      if (eq != std::string::npos) {
        const char* last = item.data() + item.size();
        const auto [end, error] = std::from_chars(item.data() + eq + 1, last, n);
        if (error != std::errc() || end != last) n = 0;
      }
      const int link = robot.findLink(item.substr(0, eq));
      if (n < 1 || link < 0 || closingSide(robot, robot.links()[link]).isZero())
        throw Error("--fingers: '" + item +
                    "' is not LINK=N with a link on a prismatic joint and N >= 1");
      fingers[item.substr(0, eq)] = n;
    }
    std::ofstream yaml(out);
    if (!yaml) throw Error("cannot write '" + out + "'");
    yaml << "# Field bodies of " << std::filesystem::path(urdf).filename().string()
         << ": per link, capsules [ax, ay, az, bx, by, bz, radius] and rounded\n"
         << "# cylinders [ax, ay, az, bx, by, bz, radius, disc] in the link\n"
         << "# frame (m), covering its collision meshes. Generated by build/bin/fit_capsules\n"
         << "# --max-capsules " << maxCapsules << " --gain " << gain << " --spacing " << spacing
         << " --margin " << margin << (rounded ? " --rounded" : "")
         << (perMesh ? " --per-mesh" : "");
    if (!fingerItems.empty()) yaml << " --finger-spacing " << fingerSpacing;
    for (const std::string& item : fingerItems)
      yaml << " --fingers " << item;
    yaml << "\n# (benchmarks/fit_capsules.cpp).\n";
    std::printf(
        "| link | capsules | mesh volume (l) | capsules volume (l) | largest excess (mm) | mean "
        "excess (mm) | pad reach (mm) |\n|---|---|---|---|---|---|---|\n");
    std::mt19937 rng(1);
    for (const Link& link : robot.links()) {
      const int index = static_cast<int>(&link - robot.links().data());
      const bool seenAsItIs =
          !staticLinkSolids(robot, index, Eigen::Isometry3d::Identity()).empty();
      // The solids fitted: the hull of the link's meshes, or each mesh's (--per-mesh).
      std::vector<std::vector<Eigen::Vector3d>> pieces;
      for (const PlacedShape& s : link.collision) {
        if (s.shape.type != Shape::Type::Mesh) continue;
        if (pieces.empty() || perMesh) pieces.emplace_back();
        for (const Eigen::Vector3d& v : s.shape.mesh->vertices)
          pieces.back().push_back(s.pose * v);
      }
      if (pieces.empty()) continue;
      const Eigen::Vector3d closing = closingSide(robot, link);
      const auto finger = fingers.find(link.name);
      const bool isFinger = finger != fingers.end();
      const double step = isFinger ? fingerSpacing : spacing;
      std::vector<Capsule> capsules;
      double hullVolume = 0.0, capsuleVolume = 0.0, worst = 0.0, mean = 0.0, pad = -1e9;
      for (const std::vector<Eigen::Vector3d>& points : pieces) {
        const Mesh hull = bench::convexHull(points, link.name);
        std::vector<Capsule> fitted =
            fitLink(points, hull, isFinger ? finger->second : maxCapsules, gain, step,
                    isFinger ? closing : Eigen::Vector3d::Zero(), rounded && !isFinger, rng);
        // Samples lie within spacing / sqrt(3) of every surface point (samples())
        // and each is inside its capsule: that much more radius covers the surface.
        for (Capsule& c : fitted) {
          c.radius += step / std::sqrt(3.0) + margin;
          capsuleVolume += c.volume();
        }
        hullVolume += volumeOf(hull);
        const auto [pieceWorst, pieceMean] = excess(fitted, hull);
        worst = std::max(worst, pieceWorst);
        mean += pieceMean / static_cast<double>(pieces.size());
        if (!closing.isZero()) pad = std::max(pad, padExcess(fitted, hull, closing));
        capsules.insert(capsules.end(), fitted.begin(), fitted.end());
      }
      char reach[16] = "-";
      if (!closing.isZero()) std::snprintf(reach, sizeof reach, "%.1f", pad * 1e3);
      std::printf("| %s | %s | %.3f | %.3f | %.1f | %.1f | %s |\n", link.name.c_str(),
                  seenAsItIs ? "none (its solids)" : std::to_string(capsules.size()).c_str(),
                  hullVolume * 1e3, capsuleVolume * 1e3, worst * 1e3, mean * 1e3, reach);
      if (seenAsItIs) continue;
      yaml << link.name << ":\n";
      char line[256];
      for (const Capsule& c : capsules) {
        std::snprintf(line, sizeof line, "  - [%.6f, %.6f, %.6f, %.6f, %.6f, %.6f, %.6f", c.a.x(),
                      c.a.y(), c.a.z(), c.b.x(), c.b.y(), c.b.z(), c.radius);
        yaml << line;
        // The disc is written rounded down, and the radius has --margin for that.
        if (c.disc > 0) {
          std::snprintf(line, sizeof line, ", %.6f", std::floor(c.disc * 1e6) / 1e6);
          yaml << line;
        }
        yaml << "]\n";
      }
    }
    if (!yaml) throw Error("cannot write '" + out + "'");
  } catch (const std::exception& e) {
    std::cerr << "fit_capsules: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
