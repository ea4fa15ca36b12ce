#pragma once

#include <memory>
#include <shared_mutex>
#include <thread>
#include <unordered_map>
#include <vector>

#include "cdf_mppi/cdf/DistanceField.h"

namespace cdf_mppi {

/// One workspace per field for each calling thread: how an object that
/// threads share (OMPL's validity checker and motion validator) queries its
/// fields. A thread's first call makes its workspaces; later calls only look
/// them up (a shared lock). A thread id reused after its thread ended reuses
/// that thread's workspaces, which nobody else holds.
class WorkspacesPerThread {
 public:
  explicit WorkspacesPerThread(DistanceFields fields);

  const DistanceFields& fields() const { return fields_; }
  /// The calling thread's workspaces, in the order of fields().
  std::vector<FieldWorkspace>& local() const;

 private:
  DistanceFields fields_;
  mutable std::shared_mutex mutex_;
  mutable std::unordered_map<std::thread::id, std::unique_ptr<std::vector<FieldWorkspace>>>
      workspaces_;
};

}  // namespace cdf_mppi
