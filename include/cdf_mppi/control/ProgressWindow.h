#pragma once

namespace cdf_mppi {

/// Tells when a controller has stopped approaching its target: the distance
/// to it has fallen by less than `progress` over `window` steps. Where the
/// goal lies straight behind an obstacle a reactive law balances at a local
/// minimum; this is how the extensions beyond the paper notice it.
class ProgressWindow {
 public:
  /// `window` 0 never reports a stall.
  explicit ProgressWindow(int window = 0, double progress = 0.0)
      : window_(window), progress_(progress) {}

  /// Feeds this step's distance to the target. True when a window closed
  /// without progress; the next window then opens on the next call. A window
  /// with progress reopens at once.
  bool stalled(double distance);
  /// Forgets the open window (a new target, a new episode).
  void restart() { steps_ = 0; }

 private:
  int window_, steps_ = 0;
  double progress_, start_ = 0.0;  // start_: the distance when the window opened
};

}  // namespace cdf_mppi
