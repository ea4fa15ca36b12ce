// cdf_build: precomputes a robot's contact library (the offline part of its
// configuration space distance field) and caches it on disk.
//
//   cdf_build --robot robots/panda/panda.urdf --out cache/panda_full.cdflib --preset full
#include <boost/program_options.hpp>
#include <chrono>
#include <iostream>

#include "ProgramSupport.h"
#include "cdf_mppi/cdf/ContactLibrary.h"

using namespace cdf_mppi;
namespace po = boost::program_options;

int main(int argc, char** argv) {
  std::string robotName, out, preset;
  int threads = 2;
  po::options_description desc("cdf_build options");
  desc.add_options()("help", "show this help")(
      "robot", po::value(&robotName)->default_value("panda"), "panda, two_link or a URDF path")(
      "out", po::value(&out), "library file (default cache/<robot>_<preset>.cdflib)")(
      "preset", po::value(&preset)->default_value("full"), "small (tests) or full")(
      "threads", po::value(&threads)->default_value(2), "build threads");
  try {
    const std::optional<po::variables_map> vm = bench::parseCommandLine(argc, argv, desc);
    if (!vm) return 0;  // --help
    const RobotModel robot = bench::loadRobot(robotName);
    if (out.empty()) out = bench::defaultLibraryPath(robot, preset);
    ContactLibrary::Options options = bench::libraryPreset(preset);
    options.threads = threads;
    bench::ProgressBar bar("building " + out);
    options.progress = [&](double f) { bar.update(f); };
    const auto begin = std::chrono::steady_clock::now();
    const ContactLibrary library = ContactLibrary::build(robot, options);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
    library.save(out);
    std::cout << "wrote " << out << ": " << library.size() << " contact configurations of "
              << library.bodyCount() << " bodies, cell " << options.cellSize << " m, built in "
              << seconds << " s on " << threads << " threads\n";
  } catch (const std::exception& e) {
    std::cerr << "cdf_build: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
