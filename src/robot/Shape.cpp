#include "cdf_mppi/robot/Shape.h"

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "cdf_mppi/Error.h"

namespace cdf_mppi {

Shape Shape::sphere(double radius) {
  Shape s;
  s.type = Type::Sphere;
  s.radius = radius;
  return s;
}

Shape Shape::box(const Eigen::Vector3d& size) {
  Shape s;
  s.type = Type::Box;
  s.size = size;
  return s;
}

Shape Shape::cylinder(double radius, double length) {
  Shape s;
  s.type = Type::Cylinder;
  s.radius = radius;
  s.length = length;
  return s;
}

Shape Shape::fromMesh(std::shared_ptr<const cdf_mppi::Mesh> mesh) {
  Shape s;
  s.type = Type::Mesh;
  s.mesh = std::move(mesh);
  return s;
}

namespace {
void requirePositive(double value, const char* field, const std::string& what) {
  if (!(std::isfinite(value) && value > 0.0)) {
    std::ostringstream msg;
    msg << what << ": " << field << " must be a positive finite number, got " << value;
    throw Error(msg.str());
  }
}
}  // namespace

void Shape::validate(const std::string& what) const {
  switch (type) {
    case Type::Sphere:
      requirePositive(radius, "radius", what);
      break;
    case Type::Cylinder:
      requirePositive(radius, "radius", what);
      requirePositive(length, "length", what);
      break;
    case Type::Box:
      for (int i = 0; i < 3; ++i)
        requirePositive(size[i], "size", what);
      break;
    case Type::Mesh:
      if (!mesh || mesh->triangles.empty())
        throw Error(what + ": mesh has no triangles" + (mesh ? " (" + mesh->source + ")" : ""));
      break;
  }
}

double Capsule::volume() const {
  // Steiner's formula for the cylinder of radius `disc` and length l grown by `radius`.
  const double l = (b - a).norm(), r = radius, R = disc;
  return M_PI * R * R * l + 2 * M_PI * R * (R + l) * r + M_PI * (l + M_PI * R) * r * r +
         4.0 / 3.0 * M_PI * r * r * r;
}

Eigen::Vector3d Capsule::closestPoint(const Eigen::Vector3d& p) const {
  Eigen::Vector3d core;
  signedDistance(p, &core);
  return core;
}

double Capsule::roundedSignedDistance(const Eigen::Vector3d& p, Eigen::Vector3d* core,
                                      Eigen::Vector3d* normal) const {
  const Eigen::Vector3d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0.0 ? (p - a).dot(ab) / len2 : 0.0;
  Eigen::Vector3d nearest = a + std::clamp(t, 0.0, 1.0) * ab;
  const Eigen::Vector3d radial = p - (a + t * ab);
  const double s = radial.norm();
  if (len2 > 0.0 && t >= 0.0 && t <= 1.0 && s <= disc) {
    // Inside the core: the nearest of its three faces, its side and its two ends.
    const double l = std::sqrt(len2), u = t * l;
    const Eigen::Vector3d axis = ab / l;
    Eigen::Vector3d n = s > 0.0 ? Eigen::Vector3d(radial / s) : axis.unitOrthogonal();
    double depth = disc - s;
    nearest = p + depth * n;
    if (u < depth) depth = u, n = -axis, nearest = p - u * axis;
    if (l - u < depth) depth = l - u, n = axis, nearest = p + (l - u) * axis;
    if (core) *core = nearest;
    if (normal) *normal = n;
    return -depth - radius;
  }
  if (s > 0.0) nearest += std::min(s, disc) / s * radial;
  return distanceFrom(p, nearest, core, normal);
}

double Capsule::support(const Eigen::Vector3d& direction) const {
  const Eigen::Vector3d ab = b - a;
  const double len2 = ab.squaredNorm();
  const Eigen::Vector3d across =
      len2 > 0.0 ? Eigen::Vector3d(direction - direction.dot(ab) / len2 * ab) : direction;
  return std::max(direction.dot(a), direction.dot(b)) + disc * across.norm() + radius;
}

double Capsule::farthestFrom(const Eigen::Vector3d& origin) const {
  if (disc == 0.0) return std::max((a - origin).norm(), (b - origin).norm()) + radius;
  const Eigen::Vector3d ab = b - a;
  const double len2 = ab.squaredNorm();
  double farthest = 0.0;
  for (const Eigen::Vector3d& end : {a, b}) {
    const Eigen::Vector3d v = end - origin;
    const double along = len2 > 0.0 ? v.dot(ab) / std::sqrt(len2) : 0.0;
    const double across = std::sqrt(std::max(0.0, v.squaredNorm() - along * along)) + disc;
    farthest = std::max(farthest, std::hypot(along, across));
  }
  return farthest + radius;
}

Mesh Capsule::enclosingPolytope(int sides, int arcSteps) const {
  // The profile in (along the axis, from it): the tangents to each end's
  // quarter arc at arcSteps + 1 angles from the end's face to the side meet
  // at the middle angles, ring / cos(half a step) from the arc's centre.
  const Eigen::Vector3d ab = b - a;
  const double l = ab.norm(), step = M_PI / 2 / arcSteps, out = radius / std::cos(step / 2);
  std::vector<Eigen::Vector2d> profile{{-radius, 0.0}};
  for (int i = 0; i < arcSteps; ++i) {
    const double phi = (i + 0.5) * step;
    profile.emplace_back(-out * std::cos(phi), disc + out * std::sin(phi));
  }
  for (int i = arcSteps - 1; i >= 0; --i) {
    const double phi = (i + 0.5) * step;
    profile.emplace_back(l + out * std::cos(phi), disc + out * std::sin(phi));
  }
  profile.emplace_back(l + radius, 0.0);
  const Eigen::Vector3d u = l > 0.0 ? Eigen::Vector3d(ab / l) : Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d e1 = u.unitOrthogonal(), e2 = u.cross(e1);
  const double grow = 1.0 / std::cos(M_PI / sides);  // a circle inside its polygon
  Mesh mesh;
  mesh.source = "enclosing polytope";
  mesh.vertices.push_back(a + profile.front().x() * u);
  for (std::size_t k = 1; k + 1 < profile.size(); ++k)
    for (int j = 0; j < sides; ++j) {
      const double theta = 2 * M_PI * j / sides;
      mesh.vertices.push_back(a + profile[k].x() * u +
                              grow * profile[k].y() *
                                  (std::cos(theta) * e1 + std::sin(theta) * e2));
    }
  mesh.vertices.push_back(a + profile.back().x() * u);
  const int rings = static_cast<int>(profile.size()) - 2, last = rings * sides + 1;
  const auto at = [&](int ring, int j) { return 1 + ring * sides + (j % sides); };
  for (int j = 0; j < sides; ++j) {
    mesh.triangles.emplace_back(0, at(0, j + 1), at(0, j));
    mesh.triangles.emplace_back(last, at(rings - 1, j), at(rings - 1, j + 1));
    for (int ring = 0; ring + 1 < rings; ++ring) {
      mesh.triangles.emplace_back(at(ring, j), at(ring, j + 1), at(ring + 1, j + 1));
      mesh.triangles.emplace_back(at(ring, j), at(ring + 1, j + 1), at(ring + 1, j));
    }
  }
  return mesh;
}

namespace {

/// Sets the solid's `centre` and `reach` from its vertices.
void bound(ConvexSolid& solid) {
  solid.centre = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& v : solid.vertices)
    solid.centre += v / static_cast<double>(solid.vertices.size());
  solid.reach = 0.0;
  for (const Eigen::Vector3d& v : solid.vertices)
    solid.reach = std::max(solid.reach, (v - solid.centre).norm());
}

}  // namespace

ConvexSolid ConvexSolid::box(const Eigen::Vector3d& size, const Eigen::Isometry3d& pose) {
  ConvexSolid solid;
  for (int axis = 0; axis < 3; ++axis) {
    for (const double side : {-1.0, 1.0}) {
      const Eigen::Vector3d n = side * pose.linear().col(axis);
      solid.normals.push_back(n);
      solid.offsets.push_back(n.dot(pose.translation()) + size[axis] / 2);
    }
  }
  for (const Eigen::Vector3d& corner : boxCorners(size))
    solid.vertices.push_back(pose * corner);
  bound(solid);
  return solid;
}

double ConvexSolid::clearanceBound(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const {
  return (Capsule{a, b, 0.0}.closestPoint(centre) - centre).norm() - reach;
}

std::vector<Eigen::Vector3d> boxCorners(const Eigen::Vector3d& size) {
  std::vector<Eigen::Vector3d> corners;
  for (int k = 0; k < 8; ++k)
    corners.push_back(
        0.5 * size.cwiseProduct(Eigen::Vector3d(k & 1 ? 1 : -1, k & 2 ? 1 : -1, k & 4 ? 1 : -1)));
  return corners;
}

ConvexSolid ConvexSolid::mesh(const Mesh& mesh, const Eigen::Isometry3d& pose) {
  ConvexSolid solid;
  const std::vector<Eigen::Vector3i> triangles = convexOutwardTriangles(mesh);
  if (triangles.empty()) return solid;
  for (const Eigen::Vector3d& v : mesh.vertices)
    solid.vertices.push_back(pose * v);
  for (const Eigen::Vector3i& t : triangles) {
    const Eigen::Vector3d& a = solid.vertices[t[0]];
    const Eigen::Vector3d n =
        (solid.vertices[t[1]] - a).cross(solid.vertices[t[2]] - a).normalized();
    // A face of many triangles is one plane: kept once, at its outermost.
    const double d = n.dot(a);
    bool known = false;
    for (std::size_t k = 0; k < solid.normals.size() && !known; ++k) {
      if ((solid.normals[k] - n).norm() < 1e-9 && std::abs(solid.offsets[k] - d) < 1e-9) {
        solid.offsets[k] = std::max(solid.offsets[k], d);
        known = true;
      }
    }
    if (!known) solid.normals.push_back(n), solid.offsets.push_back(d);
  }
  bound(solid);
  return solid;
}

double ConvexSolid::planeDistance(const Eigen::Vector3d& x, int* face) const {
  double best = -std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < normals.size(); ++k) {
    const double d = normals[k].dot(x) - offsets[k];
    if (d > best) {
      best = d;
      if (face) *face = static_cast<int>(k);
    }
  }
  return best;
}

double ConvexSolid::segmentDistance(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double& t,
                                    int& face) const {
  const Eigen::Vector3d ab = b - a;
  // Face k's distance along the segment is value(k) + slope(k) t.
  const auto value = [&](std::size_t k) { return normals[k].dot(a) - offsets[k]; };
  const auto slope = [&](std::size_t k) { return normals[k].dot(ab); };
  std::size_t current = 0;
  for (std::size_t k = 1; k < normals.size(); ++k) {
    const double v = value(k), w = value(current);
    if (v > w || (v == w && slope(k) > slope(current))) current = k;
  }
  t = 0.0;
  while (slope(current) < 0.0) {
    // The face whose line overtakes the current one first, beyond t.
    double next = 1.0;
    std::size_t overtaking = current;
    for (std::size_t k = 0; k < normals.size(); ++k) {
      const double rise = slope(k) - slope(current);
      if (!(rise > 0.0)) continue;
      const double at = std::max(t, (value(current) - value(k)) / rise);
      if (at < next || (at == next && overtaking != current && slope(k) > slope(overtaking)))
        next = at, overtaking = k;
    }
    t = next;
    if (overtaking == current) break;  // the envelope falls to the segment's end
    current = overtaking;
  }
  face = static_cast<int>(current);
  return value(current) + slope(current) * t;
}

namespace {

/// A point of the Minkowski difference segment - solid, with the two points
/// it is the difference of.
struct Support {
  Eigen::Vector3d w, onSegment, onSolid;
};

/// GJK's simplex: at most four points, with their weights in its point
/// nearest the origin. Fixed size: a control step allocates nothing.
struct Simplex {
  Support points[4];
  double weights[4] = {1, 0, 0, 0};
  int size = 0;

  Eigen::Vector3d nearest() const {
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    for (int i = 0; i < size; ++i)
      p += weights[i] * points[i].w;
    return p;
  }
  Eigen::Vector3d nearestOnSegment() const {
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    for (int i = 0; i < size; ++i)
      p += weights[i] * points[i].onSegment;
    return p;
  }
  /// Cuts the simplex to the face whose affine minimiser is the point of
  /// its hull nearest the origin, and weighs its points so: the nearest
  /// point lies inside some face, and is that face's affine minimiser.
  void reduce() {
    double best = std::numeric_limits<double>::infinity();
    int bestMask = 0;
    double bestWeights[4] = {0, 0, 0, 0};
    for (int mask = 1; mask < (1 << size); ++mask) {
      int index[4], k = 0;
      for (int i = 0; i < size; ++i)
        if (mask & (1 << i)) index[k++] = i;
      double lambda[4] = {1, 0, 0, 0};
      if (k > 1 && !affineWeights(index, k, lambda)) continue;
      Eigen::Vector3d point = Eigen::Vector3d::Zero();
      bool inside = true;
      for (int i = 0; i < k; ++i) {
        inside = inside && lambda[i] > 0.0;
        point += lambda[i] * points[index[i]].w;
      }
      if (!inside || !(point.squaredNorm() < best)) continue;
      best = point.squaredNorm(), bestMask = mask;
      std::copy(lambda, lambda + 4, bestWeights);
    }
    int kept = 0;
    for (int i = 0, k = 0; i < size; ++i) {
      if (!(bestMask & (1 << i))) continue;
      points[kept] = points[i];
      weights[kept++] = bestWeights[k++];
    }
    size = kept;
  }
  /// The weights (summing to one) of the face's affine minimiser; false for
  /// a flat face, whose points are no face of the hull.
  bool affineWeights(const int* index, int k, double* lambda) const {
    using Small = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 3, 3>;
    Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, 3> edges(3, k - 1);
    for (int i = 1; i < k; ++i)
      edges.col(i - 1) = points[index[i]].w - points[index[0]].w;
    const Small gram = edges.transpose() * edges;
    const Eigen::LDLT<Small> ldlt(gram);
    if (ldlt.info() != Eigen::Success ||
        !(ldlt.vectorD().cwiseAbs().minCoeff() > 1e-14 * gram.diagonal().maxCoeff()))
      return false;
    const Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 3, 1> mu =
        ldlt.solve(-edges.transpose() * points[index[0]].w);
    lambda[0] = 1.0 - mu.sum();
    for (int i = 1; i < k; ++i)
      lambda[i] = mu[i - 1];
    return true;
  }
};

}  // namespace

double ConvexSolid::segmentClearance(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                     Eigen::Vector3d& onSegment, Eigen::Vector3d& normal) const {
  const auto support = [&](const Eigen::Vector3d& d) {  // of the difference, along d
    Support s;
    s.onSegment = d.dot(b) > d.dot(a) ? b : a;
    s.onSolid = vertices.front();
    double least = s.onSolid.dot(d);
    for (const Eigen::Vector3d& v : vertices) {
      const double along = v.dot(d);
      if (along < least) s.onSolid = v, least = along;
    }
    s.w = s.onSegment - s.onSolid;
    return s;
  };
  const double size = (vertices.front() - a).norm() + (b - a).norm();
  Simplex simplex;
  simplex.points[0] = support(vertices.front() - a);
  simplex.size = 1;
  Eigen::Vector3d v = simplex.points[0].w;
  bool meet = false;
  for (int iteration = 0; iteration < 64 && !meet; ++iteration) {
    meet = v.norm() < 1e-12 * size;  // a point of both
    if (meet) break;
    const Support next = support(-v);
    // Done when no support point comes nearer along v.
    if (v.squaredNorm() - v.dot(next.w) <= 1e-12 * v.squaredNorm()) break;
    simplex.points[simplex.size++] = next;
    simplex.reduce();
    const Eigen::Vector3d nearer = simplex.nearest();
    // The origin inside the tetrahedron, or no nearer than before (rounding).
    meet = simplex.size == 4;
    const bool nearerThanBefore = nearer.squaredNorm() < v.squaredNorm();
    v = nearer;
    if (!nearerThanBefore) break;
  }
  if (!meet) {
    onSegment = simplex.nearestOnSegment();
    normal = v.normalized();
    return v.norm();
  }
  double t = 0.0;
  int face = 0;
  const double depth = segmentDistance(a, b, t, face);
  onSegment = a + t * (b - a);
  normal = normals[face];
  return depth;
}

std::vector<Eigen::Vector3i> convexOutwardTriangles(const Mesh& mesh) {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& v : mesh.vertices)
    centre += v;
  centre /= static_cast<double>(mesh.vertices.size());
  double size = 0.0;
  for (const Eigen::Vector3d& v : mesh.vertices)
    size = std::max(size, (v - centre).norm());
  std::vector<Eigen::Vector3i> outward;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Eigen::Vector3d& a = mesh.vertices[t[0]];
    Eigen::Vector3d n = (mesh.vertices[t[1]] - a).cross(mesh.vertices[t[2]] - a);
    if (!(n.norm() > 1e-12 * size * size)) continue;  // no area: no plane
    n.normalize();
    const bool out = n.dot(a - centre) >= 0;
    if (!out) n = -n;
    for (const Eigen::Vector3d& v : mesh.vertices)
      if (n.dot(v - a) > 1e-5 * size) return {};
    outward.push_back(out ? t : Eigen::Vector3i(t[0], t[2], t[1]));
  }
  if (outward.size() < 4) return {};
  return outward;
}

const char* toString(Shape::Type type) {
  switch (type) {
    case Shape::Type::Sphere:
      return "sphere";
    case Shape::Type::Box:
      return "box";
    case Shape::Type::Cylinder:
      return "cylinder";
    case Shape::Type::Mesh:
      return "mesh";
  }
  return "?";
}

}  // namespace cdf_mppi
