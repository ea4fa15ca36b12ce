#pragma once

#include <Eigen/Geometry>
#include <algorithm>
#include <memory>
#include <string>
#include <vector>

namespace cdf_mppi {

/// A triangle mesh in its own frame, already scaled.
struct Mesh {
  std::string source;  ///< file it was loaded from, for messages
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector3i> triangles;
};

/// A solid primitive in its own frame. Cylinders run along their local z axis
/// and are centred on the origin, as in URDF.
struct Shape {
  enum class Type { Sphere, Box, Cylinder, Mesh };

  Type type = Type::Sphere;
  double radius = 0.0;                             ///< sphere, cylinder (m)
  double length = 0.0;                             ///< cylinder (m)
  Eigen::Vector3d size = Eigen::Vector3d::Zero();  ///< box full extents (m)
  std::shared_ptr<const cdf_mppi::Mesh> mesh;

  static Shape sphere(double radius);
  static Shape box(const Eigen::Vector3d& size);
  static Shape cylinder(double radius, double length);
  static Shape fromMesh(std::shared_ptr<const cdf_mppi::Mesh> mesh);

  /// Throws Error naming `what` when a dimension is negative, zero or not finite.
  void validate(const std::string& what) const;
};

/// A shape placed in some frame; `name` identifies it in messages and reports.
struct PlacedShape {
  Shape shape;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  std::string name;
};

/// The bodies the distance fields see the robot as: the points within
/// `radius` of a core. The core is the segment [a, b] (a capsule) or, with
/// `disc` > 0, the solid cylinder of that radius around the segment (a
/// rounded cylinder): a link's housings are flat-ended cylinders, past whose
/// ends a capsule's caps stand out by its whole radius, a rounded cylinder's
/// by its rounding alone.
struct Capsule {
  Eigen::Vector3d a = Eigen::Vector3d::Zero(), b = Eigen::Vector3d::Zero();
  double radius = 0.0;
  int link = -1;      ///< robot link it covers
  double disc = 0.0;  ///< the core cylinder's radius (m); 0 for a capsule

  double volume() const;
  /// Point of the core nearest to p; for p inside the core (a rounded
  /// cylinder's), the nearest point of the core's surface.
  Eigen::Vector3d closestPoint(const Eigen::Vector3d& p) const;
  /// Signed distance from p to the surface (negative inside). `core`
  /// receives closestPoint(p); `normal` the distance's gradient, the unit
  /// outward direction (zero on a capsule's segment, where it has none).
  double signedDistance(const Eigen::Vector3d& p, Eigen::Vector3d* core = nullptr,
                        Eigen::Vector3d* normal = nullptr) const {
    if (disc > 0.0) return roundedSignedDistance(p, core, normal);
    // Inline for a capsule: the fields' projections call it for every body.
    const Eigen::Vector3d ab = b - a;
    const double len2 = ab.squaredNorm();
    const double t = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
    return distanceFrom(p, a + t * ab, core, normal);
  }
  /// Radius of the capsule on the same segment that holds this body: for
  /// pairs of bodies and for solids, which the fields see by their segments.
  double outerRadius() const { return radius + disc; }
  /// The body's farthest extent along the unit vector `direction`.
  double support(const Eigen::Vector3d& direction) const;
  /// Largest distance from `origin` of a point of the body.
  double farthestFrom(const Eigen::Vector3d& origin) const;
  /// A convex polytope that holds the body: its profile's arcs circumscribed
  /// by `arcSteps` tangents a quarter, turned about the axis as a polygon of
  /// `sides` circumscribed sides (for FCL, which has no rounded cylinder).
  Mesh enclosingPolytope(int sides = 64, int arcSteps = 8) const;
  /// The body moved by `pose`.
  Capsule placed(const Eigen::Isometry3d& pose) const {
    return {pose * a, pose * b, radius, link, disc};
  }

 private:
  double roundedSignedDistance(const Eigen::Vector3d& p, Eigen::Vector3d* core,
                               Eigen::Vector3d* normal) const;
  /// signedDistance() of a p outside the core, given the core's point
  /// `nearest` to it.
  double distanceFrom(const Eigen::Vector3d& p, const Eigen::Vector3d& nearest,
                      Eigen::Vector3d* core, Eigen::Vector3d* normal) const {
    const Eigen::Vector3d away = p - nearest;
    const double d = away.norm();
    if (core) *core = nearest;
    if (normal) *normal = d > 0.0 ? Eigen::Vector3d(away / d) : Eigen::Vector3d::Zero();
    return d - radius;
  }
};

/// A convex solid as the planes of its faces, x inside when n . x <= d for
/// every face (n its unit outward normal): how the field sees a link no
/// joint moves, whose convex meshes and boxes need no capsules around them.
struct ConvexSolid {
  std::vector<Eigen::Vector3d> normals;
  std::vector<double> offsets;
  std::vector<Eigen::Vector3d> vertices;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  ///< of a ball holding every vertex
  double reach = 0.0;                                ///< that ball's radius
  int link = -1;                                     ///< robot link it is

  /// A box's six faces, in the frame `pose` places it in.
  static ConvexSolid box(const Eigen::Vector3d& size, const Eigen::Isometry3d& pose);
  /// The mesh's face planes, in the frame `pose` places it in, when it bounds
  /// a convex solid (convexOutwardTriangles); no faces otherwise.
  static ConvexSolid mesh(const Mesh& mesh, const Eigen::Isometry3d& pose);

  /// The greatest n . x - d over the faces: the signed distance inside and
  /// on the surface; outside it is a lower bound, exact where the nearest
  /// surface point lies inside a face. `face` receives the face.
  double planeDistance(const Eigen::Vector3d& x, int* face = nullptr) const;
  /// The least planeDistance over the segment [a, b], found exactly (the
  /// greatest of linear functions of the segment's parameter is convex:
  /// its upper envelope is walked from a until its slope turns positive);
  /// `t` receives the parameter there, `face` the face.
  double segmentDistance(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double& t,
                         int& face) const;
  /// Signed distance between the segment [a, b] and the solid: Euclidean
  /// while apart (GJK on the vertices: smooth, as a projection onto the
  /// contact set needs), segmentDistance() once they meet. `onSegment`
  /// receives the segment's point nearest the solid (deepest inside it),
  /// `normal` the unit direction from the solid to that point.
  double segmentClearance(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                          Eigen::Vector3d& onSegment, Eigen::Vector3d& normal) const;
  /// No more than segmentClearance(a, b): the segment's distance from the
  /// ball of `centre` and `reach`. A few operations where GJK takes a
  /// hundred times more: a pair farther than this from the best so far is
  /// skipped.
  double clearanceBound(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const;
};

/// The mesh's triangles wound outward when it bounds a convex solid (every
/// vertex on the inner side of every triangle's plane, to 1e-5 of its size:
/// the rounding of a mesh file; at least four with area); empty otherwise.
std::vector<Eigen::Vector3i> convexOutwardTriangles(const Mesh& mesh);

/// The eight corners of a box of full extents `size` centred on the origin.
std::vector<Eigen::Vector3d> boxCorners(const Eigen::Vector3d& size);

/// "sphere", "box", "cylinder" or "mesh".
const char* toString(Shape::Type type);

}  // namespace cdf_mppi
