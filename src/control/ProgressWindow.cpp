#include "cdf_mppi/control/ProgressWindow.h"

namespace cdf_mppi {

bool ProgressWindow::stalled(double distance) {
  if (window_ == 0) return false;
  if (steps_ == 0) start_ = distance;
  if (steps_ < window_) {
    ++steps_;
    return false;
  }
  if (start_ - distance >= progress_) {
    start_ = distance;
    steps_ = 1;
    return false;
  }
  steps_ = 0;
  return true;
}

}  // namespace cdf_mppi
