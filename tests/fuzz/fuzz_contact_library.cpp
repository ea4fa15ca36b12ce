// libFuzzer target: the input as a contact library cache file for the
// shipped Panda (the fuzz build ignores its checksum, cmake/Fuzz.cmake), then
// a field query that reads the library's cells.
#include <Eigen/Core>
#include <cstdint>
#include <memory>

#include "FuzzInput.h"
#include "cdf_mppi/DataPath.h"
#include "cdf_mppi/Error.h"
#include "cdf_mppi/cdf/ContactLibrary.h"
#include "cdf_mppi/cdf/ContactLibraryCdf.h"
#include "cdf_mppi/robot/RobotModel.h"

using namespace cdf_mppi;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const auto robot =
      std::make_shared<const RobotModel>(RobotModel::loadUrdf(dataPath("robots/panda/panda.urdf")));
  static const fuzz::InputFile file(".cdflib");
  std::shared_ptr<const ContactLibrary> library;
  try {
    library = std::make_shared<const ContactLibrary>(
        ContactLibrary::load(file.write(data, size), *robot));
  } catch (const Error&) {
    return 0;  // the library's report of bad input: what a fuzzed input should get
  }
  // From here on an Error is a finding too: the library was accepted. The
  // ball stands in front of the arm, as the scenarios place them.
  static_cast<void>(library->size());
  const ContactLibraryCdf field(robot, library, {Sphere{Eigen::Vector3d(0.5, 0.0, 0.4), 0.05, 0}});
  static_cast<void>(field.nearest(robot->clampToLimits(Eigen::VectorXd::Zero(robot->dof()))));
  return 0;
}
