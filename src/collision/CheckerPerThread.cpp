#include "cdf_mppi/collision/CheckerPerThread.h"

#include <mutex>

#include "cdf_mppi/Error.h"

namespace cdf_mppi {

CheckerPerThread::CheckerPerThread(std::unique_ptr<CollisionChecker> prototype)
    : prototype_(std::move(prototype)) {
  if (!prototype_) throw Error("CheckerPerThread: no collision checker given");
}

const CollisionChecker& CheckerPerThread::local() const {
  const std::thread::id self = std::this_thread::get_id();
  {
    std::shared_lock<std::shared_mutex> lock(mutex_);
    const auto found = checkers_.find(self);
    if (found != checkers_.end()) return *found->second;
  }
  std::unique_ptr<CollisionChecker> mine =
      prototype_->clone();  // outside the lock: it builds FCL objects
  std::unique_lock<std::shared_mutex> lock(mutex_);
  return *checkers_.emplace(self, std::move(mine)).first->second;
}

}  // namespace cdf_mppi
