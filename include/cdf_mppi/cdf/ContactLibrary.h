#pragma once

#include <cstdint>
#include <functional>
#include <iosfwd>
#include <string>
#include <vector>

#include "cdf_mppi/cdf/ContactSet.h"
#include "cdf_mppi/robot/RobotModel.h"

namespace cdf_mppi {

/// Contact configurations of every body of a serial arm, precomputed for a
/// grid of workspace points and cached on disk: the starting points from
/// which ContactLibraryCdf projects a query onto the contact set.
///
/// Rotating a point about joint 0's axis by an angle shifts its contact
/// configurations in q0 by the same angle, so points are stored on a 2-D grid
/// of (radius, height) in joint 0's frame, at azimuth 0. Contact with body b
/// depends on joints 0..joint(b) only, so its configurations have that many
/// coordinates. Each cell holds, per body, up to `perCell` configurations in
/// contact with the cell's centre, spread by farthest-point selection among
/// random configurations projected onto the contact set.
class ContactLibrary {
 public:
  struct Options {
    double cellSize = 0.04;  ///< grid spacing in radius and height (m)
    int perCell = 128;       ///< configurations kept per cell and body
    int candidates = 4;      ///< projected random configurations per kept one
    std::uint64_t seed = 1;
    int threads = 2;
    /// Called with the fraction done, from the building thread.
    std::function<void(double)> progress;

    /// For tests: coarse and quick (seconds).
    static Options small();
    /// For planning: what the accuracy targets are measured with.
    static Options full();
  };

  /// Builds from the robot model alone. Throws Error if joint 0 is not revolute.
  static ContactLibrary build(const RobotModel& robot, const Options& options);
  /// The largest library file load() reads by default: 1 GiB, some hundred
  /// times the full Panda library (7 MB).
  static constexpr std::uintmax_t kMaxFileBytes = std::uintmax_t{1} << 30;

  /// Reads a cached library. Throws Error naming the file when it is over
  /// `maxBytes` (before reading it), is not a library, is truncated or
  /// corrupt, has another format version, was built for another robot (its
  /// hash differs), or its tables do not fit the robot's bodies.
  static ContactLibrary load(const std::string& path, const RobotModel& robot,
                             std::uintmax_t maxBytes = kMaxFileBytes);
  void save(const std::string& path) const;
  /// The cached library at `path` if valid, else a new one built and saved
  /// there; `log` hears which and why.
  static ContactLibrary loadOrBuild(const std::string& path, const RobotModel& robot,
                                    const Options& options, std::ostream& log);

  static constexpr std::uint32_t kVersion = 3;

  std::uint64_t robotHash() const { return robotHash_; }
  /// Whether it was built with these options (progress and threads aside).
  bool builtWith(const Options& options) const;
  double cellSize() const { return cellSize_; }
  int bodyCount() const { return static_cast<int>(dimensions_.size()); }
  int dimension(int body) const { return dimensions_[body]; }
  /// Stored configurations in total.
  std::size_t size() const;

  /// Configurations of `body` stored for the cell nearest to (radius, height)
  /// in joint 0's frame, at azimuth 0: `count` of them, dimension(body)
  /// floats each. Null when the point is off the grid.
  const float* cell(int body, double radius, double height, int* count) const;

 private:
  int cellIndex(double radius, double height) const;

  std::uint64_t robotHash_ = 0, seed_ = 0;
  double cellSize_ = 0.0, heightMin_ = 0.0;
  int perCell_ = 0, candidates_ = 0;
  int radii_ = 0, heights_ = 0;
  std::vector<int> dimensions_;
  std::vector<std::uint64_t> offsets_;  // per (body, cell) + 1: start in data_, in floats
  std::vector<float> data_;
};

}  // namespace cdf_mppi
