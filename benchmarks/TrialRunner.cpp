#include "TrialRunner.h"

#include <sys/wait.h>
#include <unistd.h>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <mutex>
#include <thread>

#include "cdf_mppi/Error.h"

namespace cdf_mppi::bench {

namespace {

template <class F>
double meanOver(const std::vector<TrialOutcome>& outcomes, bool successOnly, F value) {
  double sum = 0.0;
  int count = 0;
  for (const TrialOutcome& o : outcomes) {
    if (successOnly && !o.result.success()) continue;
    sum += value(o.result);
    ++count;
  }
  return count ? sum / count : std::nan("");
}

}  // namespace

double MethodReport::successPct() const {
  return 100.0 *
         meanOver(outcomes, false, [](const EpisodeResult& r) { return r.success() ? 1.0 : 0.0; });
}
double MethodReport::meanPathLength() const {
  return meanOver(outcomes, true, [](const EpisodeResult& r) { return r.pathLength; });
}
double MethodReport::meanSteps() const {
  return meanOver(outcomes, true, [](const EpisodeResult& r) { return double(r.steps); });
}
double MethodReport::hzMean() const {
  return meanOver(outcomes, false, [](const EpisodeResult& r) { return r.hz(); });
}
double MethodReport::hzStd() const {
  const double mean = hzMean();
  return std::sqrt(meanOver(outcomes, false,
                            [&](const EpisodeResult& r) { return std::pow(r.hz() - mean, 2); }));
}

int MethodReport::denseRecheckFailures() const {
  return static_cast<int>(
      std::count_if(outcomes.begin(), outcomes.end(),
                    [](const TrialOutcome& o) { return o.denseRecheckFailed; }));
}

nlohmann::json MethodReport::toJson(const std::vector<std::uint64_t>& seeds) const {
  nlohmann::json causes = nlohmann::json::object();
  nlohmann::json failures = nlohmann::json::array();
  for (std::size_t i = 0; i < outcomes.size(); ++i) {
    const EpisodeResult& r = outcomes[i].result;
    causes[toString(r.outcome)] = causes.value(toString(r.outcome), 0) + 1;
    if (r.success()) continue;
    nlohmann::json f = {
        {"trial", i}, {"seed", seeds[i]}, {"cause", toString(r.outcome)}, {"steps", r.steps}};
    if (!outcomes[i].contact.empty()) f["contact"] = outcomes[i].contact;
    if (outcomes[i].denseRecheckFailed) f["dense_recheck"] = true;
    failures.push_back(f);
  }
  const auto number = [](double v) {
    return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json();
  };
  nlohmann::json j = {{"name", name},
                      {"success_pct", number(successPct())},
                      {"path_length", number(meanPathLength())},
                      {"avg_steps", number(meanSteps())},
                      {"hz_mean", number(hzMean())},
                      {"hz_std", number(hzStd())},
                      {"outcomes", causes},
                      {"dense_recheck_failures", denseRecheckFailures()},
                      {"failures", failures}};
  for (const auto& item : extra.items())
    j[item.key()] = item.value();
  return j;
}

namespace {

/// Prints "method  k / n trials": redrawn on a terminal, a line a tenth in a log.
class Progress {
 public:
  Progress(const std::string& name, std::size_t total)
      : name_(name), total_(total), interactive_(isatty(fileno(stderr))) {}
  void advance() {
    std::lock_guard<std::mutex> lock(mutex_);
    const std::size_t finished = ++done_;
    const std::size_t every = interactive_ ? 1 : std::max<std::size_t>(1, total_ / 10);
    if (finished % every != 0 && finished != total_) return;
    std::fprintf(stderr,
                 interactive_ ? "\r  %-30s %5zu / %zu trials" : "  %-30s %5zu / %zu trials\n",
                 name_.c_str(), finished, total_);
    if (interactive_ && finished == total_) std::fprintf(stderr, "\n");
  }

 private:
  std::string name_;
  std::size_t total_, done_ = 0;
  bool interactive_;
  std::mutex mutex_;
};

void runOnThreads(const std::function<TrialFunction()>& makeWorker, std::size_t count, int threads,
                  MethodReport& report, Progress& progress) {
  std::atomic<std::size_t> nextTrial{0};
  const auto work = [&] {
    const TrialFunction run = makeWorker();
    for (std::size_t i = nextTrial++; i < count; i = nextTrial++) {
      report.outcomes[i] = run(i);
      progress.advance();
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t)
    pool.emplace_back(work);
  work();
  for (std::thread& t : pool)
    t.join();
}

/// Each child runs every k-th trial and writes one line per trial to its pipe.
void runInProcesses(const std::function<TrialFunction()>& makeWorker, std::size_t count,
                    int processes, MethodReport& report, Progress& progress) {
  std::vector<FILE*> pipes;
  std::vector<pid_t> children;
  std::fflush(nullptr);
  for (int p = 0; p < processes; ++p) {
    int fds[2];
    if (pipe(fds) != 0) throw Error("cannot create a pipe for a worker process");
    const pid_t pid = fork();
    if (pid < 0) throw Error("cannot fork a worker process");
    if (pid == 0) {
      close(fds[0]);
      FILE* out = fdopen(fds[1], "w");
      const TrialFunction run = makeWorker();
      for (std::size_t i = p; i < count; i += processes) {
        const TrialOutcome o = run(i);
        const EpisodeResult& r = o.result;
        std::fprintf(out, "%zu %d %d %d %.17g %.17g %d %d %d %s\n", i, static_cast<int>(r.outcome),
                     static_cast<int>(o.denseRecheckFailed), r.steps, r.pathLength,
                     r.controlSeconds, r.contact.link, r.contact.otherLink, r.contact.obstacle,
                     o.contact.c_str());
        std::fflush(out);
      }
      std::fclose(out);
      _exit(0);
    }
    close(fds[1]);
    pipes.push_back(fdopen(fds[0], "r"));
    children.push_back(pid);
  }
  std::size_t received = 0;
  for (FILE* in : pipes) {  // children finish at about the same time; read in turn
    char line[4096];
    while (std::fgets(line, sizeof line, in)) {
      std::size_t i;
      int outcome, recheckFailed, consumed = 0;
      TrialOutcome o;
      EpisodeResult& r = o.result;
      if (std::sscanf(line, "%zu %d %d %d %lg %lg %d %d %d %n", &i, &outcome, &recheckFailed,
                      &r.steps, &r.pathLength, &r.controlSeconds, &r.contact.link,
                      &r.contact.otherLink, &r.contact.obstacle, &consumed) < 9 ||
          i >= count)
        throw Error("a worker process sent a malformed result");
      r.outcome = static_cast<Outcome>(outcome);
      o.denseRecheckFailed = recheckFailed != 0;
      o.contact = std::string(line + consumed);
      if (!o.contact.empty() && o.contact.back() == '\n') o.contact.pop_back();
      report.outcomes[i] = o;
      ++received;
      progress.advance();
    }
    std::fclose(in);
  }
  for (pid_t pid : children) {
    int status = 0;
    waitpid(pid, &status, 0);
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) throw Error("a worker process failed");
  }
  if (received != count) throw Error("worker processes returned too few trials");
}

}  // namespace

TrialOutcome runTrial(Controller& controller, CollisionChecker& judge, const Trial& trial,
                      const EpisodeOptions& options) {
  TrialOutcome out;
  EpisodeOptions recorded = options;
  recorded.recordTrajectory = true;  // for the dense re-check
  out.result = runEpisode(controller, judge, trial.start, trial.goal, trial.seed, recorded);
  const std::vector<Eigen::VectorXd>& path = out.result.trajectory;
  for (std::size_t i = 1; out.result.success() && i < path.size(); ++i)
    if (judge.segmentInCollision(path[i - 1], path[i], kDenseResolution, nullptr,
                                 &out.result.contact)) {
      out.result.outcome = Outcome::Collision;
      out.denseRecheckFailed = true;
    }
  if (out.result.outcome == Outcome::Collision) out.contact = judge.describe(out.result.contact);
  if (!options.recordTrajectory) out.result.trajectory.clear();
  return out;
}

MethodReport runMethod(const std::string& name, const std::function<TrialFunction()>& makeWorker,
                       std::size_t count, Parallelism parallelism) {
  MethodReport report;
  report.name = name;
  report.outcomes.resize(count);
  Progress progress(name, count);
  const int workers = std::max(1, std::min<int>(parallelism.workers, count));
  if (parallelism.processes && workers > 1)
    runInProcesses(makeWorker, count, workers, report, progress);
  else
    runOnThreads(makeWorker, count, workers, report, progress);
  return report;
}

void printTable(const std::vector<MethodReport>& reports) {
  int width = 30;
  for (const MethodReport& r : reports)
    width = std::max(width, static_cast<int>(r.name.size()));
  std::printf("%-*s %9s %9s %9s %12s %10s\n", width, "method", "succ (%)", "length", "steps",
              "Hz mean", "Hz std");
  for (const MethodReport& r : reports)
    std::printf("%-*s %9.1f %9.2f %9.0f %12.0f %10.0f\n", width, r.name.c_str(), r.successPct(),
                r.meanPathLength(), r.meanSteps(), r.hzMean(), r.hzStd());
  int failed = 0;
  for (const MethodReport& r : reports)
    failed += r.denseRecheckFailures();
  std::printf(
      "every success re-checked by the exact checker at %g rad: %d failed (counted as "
      "collisions)\n",
      kDenseResolution, failed);
}

void writeJson(const std::string& path, nlohmann::json report) {
  std::ofstream out(path);
  if (!out) throw Error(path + ": cannot write the JSON report");
  out << report.dump(1) << "\n";
}

std::uint64_t trialSeed(std::uint64_t seed, std::size_t index) {
  // SplitMix64 of (seed, index): independent streams, stable across runs.
  std::uint64_t z = seed * 0x9E3779B97F4A7C15ull + index + 1;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

}  // namespace cdf_mppi::bench
