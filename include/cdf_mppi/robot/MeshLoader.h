#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "cdf_mppi/robot/Shape.h"

namespace cdf_mppi {

/// What one mesh file may cost to load. A collision mesh of a real arm has
/// some thousands of triangles in well under a megabyte; these bounds are
/// generous for that and still refuse a scanned scene or a mistaken path
/// before it takes the memory of the machine. The file size is checked before
/// assimp opens the file, the triangles (counted once per node that uses a
/// mesh) before any is copied. A compressed format (3MF is a zip archive) can
/// still make assimp expand a small file; only the copy is bounded then.
struct MeshLimits {
  std::uintmax_t fileBytes = std::uintmax_t{64} << 20;  ///< 64 MiB
  std::size_t triangles = 1000000;
};

/// Loads every triangle of a mesh file (STL, OBJ, DAE, anything assimp reads),
/// with node transforms applied and then `scale`. Throws Error naming the file,
/// also when it passes `limits`. URDF collision meshes are loaded with the
/// default limits.
std::shared_ptr<Mesh> loadMesh(const std::string& path,
                               const Eigen::Vector3d& scale = Eigen::Vector3d::Ones(),
                               const MeshLimits& limits = {});

/// Throws Error naming the mesh's file when it has no triangles or is not the
/// closed surface of a solid: some edge (corners welded where their
/// coordinates are equal) does not lie on exactly two triangles. A robot's
/// collision mesh must be closed, for the field's bodies to cover a solid.
void requireClosed(const Mesh& mesh);

/// Turns a URDF mesh reference (`package://NAME/...`, `file://...`, absolute or
/// relative to `baseDir`) into an existing file path. Returns the empty string
/// when no candidate exists; `tried` receives every path looked at.
std::string resolveResourcePath(const std::string& uri, const std::string& baseDir,
                                const std::vector<std::string>& packagePaths,
                                std::vector<std::string>* tried = nullptr);

/// The largest URDF or SRDF file the library reads (16 MiB; a full humanoid
/// is some hundred kilobytes): RobotModel::loadUrdf and the SRDF of
/// CollisionChecker. A larger URDF can still be read by the caller and handed
/// to RobotModel::parseUrdf.
constexpr std::uintmax_t kMaxRobotFileBytes = std::uintmax_t{16} << 20;

/// The deepest nesting of XML elements in a URDF or SRDF (a URDF nests five
/// deep). Their parsers, tinyxml for urdfdom and rapidxml for the SRDF,
/// recurse once per level: 200000 levels, a 600 kB file, overflow the stack.
constexpr int kMaxXmlDepth = 256;

/// Checks XML text before a recursive parser reads it: throws Error with
/// `what` ("robot.urdf: malformed URDF") and the line where elements nest
/// deeper than kMaxXmlDepth. For the nesting counted to be the parsers', it
/// also refuses what they would delimit differently: a NUL byte, a tag with
/// an unquoted attribute or '<' not followed by a name, a processing
/// instruction with a '>' or unpaired or nested quotes inside, a document
/// type with an internal subset. Text the parsers would refuse at its end (an
/// element left open) passes, for them to report.
void requireXmlNesting(const std::string& xml, const std::string& what);

/// The whole content of the file at `path` when it holds at most `maxBytes`.
/// A regular file's size is checked before anything is read; a pipe is read
/// until it passes the limit. Throws Error naming the path and `what` (the
/// kind of file, "URDF") when it cannot be opened or is too large. The readers
/// of the library's text and cache files share it, so that each states its
/// own limit.
std::string readFileWithin(const std::string& path, std::uintmax_t maxBytes,
                           const std::string& what);

}  // namespace cdf_mppi
