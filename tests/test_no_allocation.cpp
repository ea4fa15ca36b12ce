// OneStepMppi::step allocates nothing, from the first step of an episode on.
//
// This program links a build of the library with EIGEN_RUNTIME_NO_MALLOC
// (tests/CMakeLists.txt), so that any Eigen allocation while
// set_is_malloc_allowed(false) holds fails Eigen's assertion, and it replaces
// operator new so that the standard containers' allocations are counted too.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <limits>
#include <memory>
#include <new>

#include "cdf_mppi/DataPath.h"
#include "cdf_mppi/cdf/ContactLibrary.h"
#include "cdf_mppi/cdf/ContactLibraryCdf.h"
#include "cdf_mppi/cdf/GridCdf.h"
#include "cdf_mppi/collision/CollisionChecker.h"
#include "cdf_mppi/control/OneStepMppi.h"

namespace {
std::atomic<bool> counting{false};
std::atomic<long> allocations{0};

void* allocate(std::size_t size) {
  if (counting) ++allocations;
  if (void* p = std::malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}
}  // namespace

void* operator new(std::size_t size) {
  return allocate(size);
}
void* operator new[](std::size_t size) {
  return allocate(size);
}
// The nothrow forms too (std::stable_sort's buffer): left to the runtime,
// they would pair its operator new with the free below (AddressSanitizer
// reports the mismatch).
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  if (counting) ++allocations;
  return std::malloc(size ? size : 1);
}
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept {
  if (counting) ++allocations;
  return std::malloc(size ? size : 1);
}
void operator delete(void* p, const std::nothrow_t&) noexcept {
  std::free(p);
}
void operator delete[](void* p, const std::nothrow_t&) noexcept {
  std::free(p);
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete[](void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  std::free(p);
}

using namespace cdf_mppi;

namespace {

constexpr double kFar = std::numeric_limits<double>::infinity();

/// Allocations in each of `steps` control steps of an episode from `start`;
/// `nearest` receives the least value the first field took.
std::vector<long> allocationsPerStep(OneStepMppi& controller, const Eigen::VectorXd& start,
                                     const Eigen::VectorXd& goal, int steps, double& nearest) {
  controller.reset(start, goal, 1);
  Eigen::VectorXd q = start, next = start;
  std::vector<long> counts;
  counts.reserve(steps);
  for (int t = 0; t < steps; ++t) {
    allocations = 0;
    counting = true;
    Eigen::internal::set_is_malloc_allowed(false);
    controller.step(q, next);
    Eigen::internal::set_is_malloc_allowed(true);
    counting = false;
    counts.push_back(allocations);
    nearest = std::min(nearest, controller.lastField().distance);
    q.swap(next);
  }
  return counts;
}

void expectNone(const std::vector<long>& counts) {
  for (std::size_t t = 0; t < counts.size(); ++t)
    EXPECT_EQ(counts[t], 0) << "step " << t;
}

std::shared_ptr<const RobotModel> load(const std::string& urdf) {
  return std::make_shared<const RobotModel>(RobotModel::loadUrdf(dataPath(urdf)));
}

}  // namespace

// The paper's two-link experiment on the exact grid field (a coarse grid: the
// allocations do not depend on its resolution).
TEST(NoAllocation, TwoLinkStep) {
  const auto robot = load("robots/two_link/two_link.urdf");
  const std::vector<Sphere> circles = {{Eigen::Vector3d(2.3, -2.3, 0), 0.3, 0},
                                       {Eigen::Vector3d(0, 2.45, 0), 0.3, 0}};
  OneStepMppi::Parameters p;
  p.update.temperature = 0.03;
  OneStepMppi controller(std::make_shared<GridCdf>(robot, circles, 128), robot->lowerLimits(),
                         robot->upperLimits(), p);
  double nearest = kFar;
  expectNone(allocationsPerStep(controller, Eigen::Vector2d(2.1, 1.2), Eigen::Vector2d(-2.1, -0.9),
                                200, nearest));
  EXPECT_LT(nearest, p.cost.activationDistance);  // the obstacle term was on
}

/// The Panda among a bar of points, with its own field (self pairs), the
/// escape and the arrival cap on; the least value of the bar's field goes to
/// `nearest`, and the allocations of each of 150 steps are returned.
std::vector<long> pandaAmongABar(double safetyRate, double& nearest) {
  const auto robot = load("robots/panda/panda.urdf");
  const auto library = std::make_shared<const ContactLibrary>(
      ContactLibrary::build(*robot, ContactLibrary::Options::small()));
  CollisionChecker::Options judged;
  judged.srdfPath = dataPath("robots/panda/panda.srdf");
  ContactLibraryCdf::Options self;
  self.selfPairs = CollisionChecker(robot, judged).selfCollisionPairs();
  std::vector<Sphere> bar;
  for (int k = 0; k < 12; ++k)
    bar.push_back({Eigen::Vector3d(0.45, -0.3 + 0.05 * k, 0.55), 0.0, 0});
  OneStepMppi::Parameters p;
  p.update.temperature = 0.03;
  p.maxVelocity = 2.7;
  p.cost.activationDistance = 1.0;
  p.escapeWindow = 20;
  p.goalGain = 3.0;
  p.safetyRate = safetyRate;
  OneStepMppi controller(DistanceFields{std::make_shared<ContactLibraryCdf>(robot, library, bar),
                                        std::make_shared<ContactLibraryCdf>(
                                            robot, library, std::vector<Sphere>{}, self)},
                         robot->lowerLimits(), robot->upperLimits(), p);
  Eigen::VectorXd start(7), goal(7);
  start << -0.8, 0.3, 0.0, -1.8, 0.0, 2.0, 0.78;
  goal << 0.8, 0.3, 0.0, -1.8, 0.0, 2.0, 0.78;
  return allocationsPerStep(controller, start, goal, 150, nearest);
}

// Every path of step() but the barrier.
TEST(NoAllocation, PandaStepWithItsOwnField) {
  double nearest = kFar;
  expectNone(pandaAmongABar(0.0, nearest));
  EXPECT_LT(nearest, 1.0);  // the obstacle term was on (its activation distance)
}

// With the barrier on (the safe variants): the terms within its margin and
// their half-spaces reuse the buffers of earlier steps (Recycled.h), made
// with the workspaces and the controller (DistanceField::kValuesWithin).
TEST(NoAllocation, PandaStepWithTheBarrier) {
  double nearest = kFar;
  expectNone(pandaAmongABar(5.0, nearest));
  EXPECT_LT(nearest, 0.2);  // the bar came within the barrier's margin
}
