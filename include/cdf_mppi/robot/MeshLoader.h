#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "cdf_mppi/robot/Shape.h"

namespace cdf_mppi {

/// Loads every triangle of a mesh file (STL, OBJ, DAE, anything assimp reads),
/// with node transforms applied and then `scale`. Throws Error naming the file.
std::shared_ptr<Mesh> loadMesh(const std::string& path,
                               const Eigen::Vector3d& scale = Eigen::Vector3d::Ones());

/// Turns a URDF mesh reference (`package://NAME/...`, `file://...`, absolute or
/// relative to `baseDir`) into an existing file path. Returns the empty string
/// when no candidate exists; `tried` receives every path looked at.
std::string resolveResourcePath(const std::string& uri, const std::string& baseDir,
                                const std::vector<std::string>& packagePaths,
                                std::vector<std::string>* tried = nullptr);

}  // namespace cdf_mppi
