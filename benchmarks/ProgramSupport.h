#pragma once
// Small pieces every command-line program here shares.

#include <boost/program_options.hpp>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cdf_mppi/cdf/ContactLibrary.h"
#include "cdf_mppi/robot/RobotModel.h"

namespace cdf_mppi::bench {

/// Parses the command line against `desc`; prints the help and returns
/// nothing for --help. Throws boost's errors for unknown or bad options.
std::optional<boost::program_options::variables_map> parseCommandLine(
    int argc, char** argv, const boost::program_options::options_description& desc);

/// "a,b,,c" -> {"a", "b", "c"}: a comma-separated list, empty items dropped.
std::vector<std::string> splitList(const std::string& list);

/// "panda" and "two_link" name the shipped robots; anything else is a URDF path.
RobotModel loadRobot(const std::string& nameOrPath);

/// "small" or "full"; throws Error otherwise.
ContactLibrary::Options libraryPreset(const std::string& preset);

/// Where a robot's library of a preset is cached unless told otherwise:
/// cache/<robot name>_<preset>.cdflib under the current folder.
std::string defaultLibraryPath(const RobotModel& robot, const std::string& preset);

/// The library at `path`, loaded or (re)built and saved, with a progress bar.
std::shared_ptr<const ContactLibrary> cachedLibrary(const RobotModel& robot,
                                                    const std::string& path,
                                                    const std::string& preset, int threads);

/// Draws "[#####.....]  45%" on stderr (a line per tenth when not a terminal).
class ProgressBar {
 public:
  explicit ProgressBar(std::string label);
  void update(double fraction);

 private:
  std::string label_;
  int shown_ = -1;
  bool interactive_;
};

}  // namespace cdf_mppi::bench
