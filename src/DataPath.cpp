#include "cdf_mppi/DataPath.h"

#include <cstdlib>
#include <filesystem>
#include <vector>

#include "cdf_mppi/Error.h"

namespace cdf_mppi {

std::string dataPath(const std::string& relative) {
  std::vector<std::string> roots;
  if (const char* env = std::getenv("CDF_MPPI_DATA_DIR")) roots.emplace_back(env);
  roots.emplace_back(CDF_MPPI_SOURCE_DIR);
  roots.emplace_back(CDF_MPPI_INSTALL_DATADIR);
  std::string tried;
  for (const std::string& root : roots) {
    const std::filesystem::path p = std::filesystem::path(root) / relative;
    if (std::filesystem::exists(p)) return p.string();
    tried += " " + p.string();
  }
  throw Error("data file '" + relative + "' not found; tried:" + tried);
}

}  // namespace cdf_mppi
