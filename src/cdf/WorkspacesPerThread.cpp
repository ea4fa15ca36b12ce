#include "cdf_mppi/cdf/WorkspacesPerThread.h"

#include <mutex>

namespace cdf_mppi {

WorkspacesPerThread::WorkspacesPerThread(DistanceFields fields) : fields_(std::move(fields)) {}

std::vector<FieldWorkspace>& WorkspacesPerThread::local() const {
  const std::thread::id self = std::this_thread::get_id();
  {
    std::shared_lock<std::shared_mutex> lock(mutex_);
    const auto found = workspaces_.find(self);
    if (found != workspaces_.end()) return *found->second;
  }
  auto mine = std::make_unique<std::vector<FieldWorkspace>>(makeWorkspaces(fields_));
  std::unique_lock<std::shared_mutex> lock(mutex_);
  return *workspaces_.emplace(self, std::move(mine)).first->second;
}

}  // namespace cdf_mppi
