#pragma once
// Convex hulls for the tools that generate robot geometry (qhull).

#include <Eigen/Core>
#include <string>
#include <vector>

#include "cdf_mppi/robot/Shape.h"

namespace cdf_mppi::bench {

/// The convex hull of the points, triangles wound counter-clockwise seen from
/// outside (the OBJ convention for outward normals); `name` names the points
/// in qhull's messages. Throws Error when they span no volume.
Mesh convexHull(const std::vector<Eigen::Vector3d>& points, const std::string& name);

}  // namespace cdf_mppi::bench
