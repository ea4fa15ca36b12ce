#include "ConvexHull.h"

#include <libqhullcpp/Qhull.h>
#include <libqhullcpp/QhullError.h>
#include <libqhullcpp/QhullFacetList.h>
#include <libqhullcpp/QhullVertexSet.h>

#include <map>

#include "cdf_mppi/Error.h"

namespace cdf_mppi::bench {

/// The convex hull of the points, triangles wound counter-clockwise seen from
/// outside (the OBJ convention for outward normals).
Mesh convexHull(const std::vector<Eigen::Vector3d>& points, const std::string& name) {
  std::vector<double> coordinates;
  for (const Eigen::Vector3d& p : points)
    coordinates.insert(coordinates.end(), {p.x(), p.y(), p.z()});
  orgQhull::Qhull qhull;
  try {
    qhull.runQhull(name.c_str(), 3, static_cast<int>(points.size()), coordinates.data(), "Qt");
  } catch (const orgQhull::QhullError& e) {
    throw Error(name + ": no convex hull: " + e.what());
  }
  Mesh hull;
  hull.source = name;
  std::map<int, int> index;  // qhull's point id -> hull vertex
  for (const orgQhull::QhullFacet& facet : qhull.facetList()) {
    if (!facet.isGood()) continue;
    const std::vector<orgQhull::QhullVertex> corners = facet.vertices().toStdVector();
    if (corners.size() != 3) throw Error(name + ": qhull gave a facet that is not a triangle");
    Eigen::Vector3i triangle;
    for (int k = 0; k < 3; ++k) {
      const int id = corners[k].point().id();
      const auto [it, added] = index.try_emplace(id, static_cast<int>(hull.vertices.size()));
      if (added) hull.vertices.push_back(points[id]);
      triangle[k] = it->second;
    }
    const orgQhull::QhullHyperplane plane = facet.hyperplane();
    const Eigen::Vector3d outward(plane.coordinates()[0], plane.coordinates()[1],
                                  plane.coordinates()[2]);
    const Eigen::Vector3d& a = hull.vertices[triangle[0]];
    const Eigen::Vector3d normal =
        (hull.vertices[triangle[1]] - a).cross(hull.vertices[triangle[2]] - a);
    if (normal.dot(outward) < 0) std::swap(triangle[1], triangle[2]);
    hull.triangles.push_back(triangle);
  }
  return hull;
}

}  // namespace cdf_mppi::bench
