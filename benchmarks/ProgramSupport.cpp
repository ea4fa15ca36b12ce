#include "ProgramSupport.h"

#include <unistd.h>
#include <cstdio>
#include <iostream>

#include "cdf_mppi/DataPath.h"
#include "cdf_mppi/Error.h"

namespace cdf_mppi::bench {

std::optional<boost::program_options::variables_map> parseCommandLine(
    int argc, char** argv, const boost::program_options::options_description& desc) {
  namespace po = boost::program_options;
  po::variables_map vm;
  po::store(po::parse_command_line(argc, argv, desc), vm);
  if (vm.count("help")) {
    std::cout << desc << "\n";
    return std::nullopt;
  }
  po::notify(vm);
  return vm;
}

std::vector<std::string> splitList(const std::string& list) {
  std::vector<std::string> out;
  std::size_t begin = 0;
  while (begin <= list.size()) {
    const std::size_t end = std::min(list.find(',', begin), list.size());
    if (end > begin) out.push_back(list.substr(begin, end - begin));
    begin = end + 1;
  }
  return out;
}

RobotModel loadRobot(const std::string& nameOrPath) {
  if (nameOrPath == "panda") return RobotModel::loadUrdf(dataPath("robots/panda/panda.urdf"));
  if (nameOrPath == "two_link")
    return RobotModel::loadUrdf(dataPath("robots/two_link/two_link.urdf"));
  return RobotModel::loadUrdf(nameOrPath);
}

ContactLibrary::Options libraryPreset(const std::string& preset) {
  if (preset == "small") return ContactLibrary::Options::small();
  if (preset == "full") return ContactLibrary::Options::full();
  throw Error("unknown library preset '" + preset + "' (small or full)");
}

std::string defaultLibraryPath(const RobotModel& robot, const std::string& preset) {
  return "cache/" + robot.name() + "_" + preset + ".cdflib";
}

std::shared_ptr<const ContactLibrary> cachedLibrary(const RobotModel& robot,
                                                    const std::string& path,
                                                    const std::string& preset, int threads) {
  ContactLibrary::Options options = libraryPreset(preset);
  options.threads = threads;
  ProgressBar bar("building contact library");
  options.progress = [&](double f) { bar.update(f); };
  return std::make_shared<const ContactLibrary>(
      ContactLibrary::loadOrBuild(path, robot, options, std::cerr));
}

ProgressBar::ProgressBar(std::string label)
    : label_(std::move(label)), interactive_(isatty(fileno(stderr))) {}

void ProgressBar::update(double fraction) {
  const int percent = static_cast<int>(fraction * 100.0);
  if (percent == shown_ || (!interactive_ && percent / 10 == shown_ / 10 && percent < 100)) return;
  shown_ = percent;
  const int filled = percent / 5;
  std::fprintf(stderr, interactive_ ? "\r  %s [%s%s] %3d%%" : "  %s [%s%s] %3d%%\n", label_.c_str(),
               std::string(filled, '#').c_str(), std::string(20 - filled, '.').c_str(), percent);
  if (interactive_ && percent >= 100) std::fprintf(stderr, "\n");
}

}  // namespace cdf_mppi::bench
