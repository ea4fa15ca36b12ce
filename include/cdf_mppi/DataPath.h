#pragma once

#include <string>

namespace cdf_mppi {

/// Absolute path of a file the project ships (`robots/panda/panda.urdf`),
/// looked up in $CDF_MPPI_DATA_DIR, the source tree, then the install prefix.
/// Throws Error listing the places tried when none has it.
std::string dataPath(const std::string& relative);

}  // namespace cdf_mppi
