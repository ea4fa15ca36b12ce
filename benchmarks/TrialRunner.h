#pragma once
// What the paper-table benchmark programs share: running a method over a list
// of trials on worker threads, the statistics of docs/design.md, the table and the
// JSON report.

#include <Eigen/Core>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cdf_mppi/collision/CollisionChecker.h"
#include "cdf_mppi/control/Controller.h"
#include "cdf_mppi/control/Episode.h"

namespace cdf_mppi::bench {

struct Trial {
  Eigen::VectorXd start, goal;
  std::uint64_t seed = 0;  ///< the controller's sample stream for this trial
};

/// Joint-space resolution (rad) at which every successful trajectory is
/// checked again, ten times finer than the episode's judge.
constexpr double kDenseResolution = 0.001;

struct TrialOutcome {
  EpisodeResult result;
  std::string contact;  ///< what collided, in words
  /// The episode reached the goal, but the exact checker at kDenseResolution
  /// found a collision its 0.01 rad check missed: counted as a collision.
  bool denseRecheckFailed = false;
};

/// Runs trial `index` and reports it. Each worker thread or process makes
/// its own (FCL objects and IPOPT are not shared).
using TrialFunction = std::function<TrialOutcome(std::size_t index)>;

/// One episode of `controller` on `trial`, judged by `judge`; a success is
/// checked again at kDenseResolution.
TrialOutcome runTrial(Controller& controller, CollisionChecker& judge, const Trial& trial,
                      const EpisodeOptions& options);

struct MethodReport {
  std::string name;
  std::vector<TrialOutcome> outcomes;               ///< one per trial, in trial order
  nlohmann::json extra = nlohmann::json::object();  ///< method-specific keys

  double successPct() const;
  double meanPathLength() const;  ///< over successful trials
  double meanSteps() const;       ///< over successful trials
  double hzMean() const;          ///< over all trials
  double hzStd() const;
  int denseRecheckFailures() const;
  /// `seeds[i]` regenerates trial i; listed with each failure.
  nlohmann::json toJson(const std::vector<std::uint64_t>& seeds) const;
};

/// How trials are spread: over threads sharing memory, or over forked
/// processes for methods whose solvers are not thread-safe (IPOPT's MUMPS).
struct Parallelism {
  int workers = 2;
  bool processes = false;
};

/// Runs trials 0..count-1 with workers made by `makeWorker` (one per thread
/// or process), printing progress to stderr.
MethodReport runMethod(const std::string& name, const std::function<TrialFunction()>& makeWorker,
                       std::size_t count, Parallelism parallelism);

void printTable(const std::vector<MethodReport>& reports);
void writeJson(const std::string& path, nlohmann::json report);

/// Seed of trial `index` of a run started with `seed`, so that one trial can
/// be replayed alone.
std::uint64_t trialSeed(std::uint64_t seed, std::size_t index);

}  // namespace cdf_mppi::bench
