#pragma once

#include <memory>
#include <shared_mutex>
#include <thread>
#include <unordered_map>

#include "cdf_mppi/collision/CollisionChecker.h"

namespace cdf_mppi {

/// One exact checker per calling thread, so that threads check in parallel.
///
/// A CollisionChecker moves its FCL objects for every query and so can serve
/// one thread at a time. Rather than serialise every query behind one lock,
/// each thread gets its own clone of the prototype on its first call; later
/// calls only look it up (a shared lock, taken exclusively once per thread).
/// A thread id reused after its thread ended reuses that thread's checker,
/// which nobody else holds.
class CheckerPerThread {
 public:
  /// Throws Error when `prototype` is null.
  explicit CheckerPerThread(std::unique_ptr<CollisionChecker> prototype);

  /// The calling thread's checker.
  const CollisionChecker& local() const;
  const RobotModel& robot() const { return prototype_->robot(); }

 private:
  std::shared_ptr<const CollisionChecker> prototype_;
  mutable std::shared_mutex mutex_;
  mutable std::unordered_map<std::thread::id, std::unique_ptr<CollisionChecker>> checkers_;
};

}  // namespace cdf_mppi
