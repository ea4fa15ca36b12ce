// ompl_bench: CDF-MPPI next to OMPL's planners in ompl::tools::Benchmark.
//
// One problem (the two-link paper pair or a random trial, or a Panda
// scenario trial), every planner on the same SimpleSetup: CDF-MPPI as the
// paper has it, with restarts, and with restarts and the project's
// extensions ("+safe", ProblemFactory's withExtensions; "+guided", the same
// with GuidedMppi's guide in place of the escape); RRT, RRTConnect,
// PRM, RRT*, BIT* and KPIECE1 each with OMPL's DiscreteMotionValidator and
// with the CDF motion validator (switched per run by the benchmark's pre-run
// event; "+CDF-MV" in the planner's name). Writes the OMPL log into --out,
// turns every log there into benchmark.db with ompl_benchmark_statistics,
// and prints per planner the success rate and mean solution length. A run
// counts as a success when the planner reports an exact solution *and* the
// exact checker finds its path free at 0.001 rad. Then both motion
// validators check the same random segments at 0.001 rad, and their
// exact-check counts are printed.
//
// With --problems FILE (a ProblemSet; --shard i/n for one slice of it), every
// problem of the set is checked first, then each is benchmarked the same way
// into `<name>.log`, the database made of these logs, and the summary taken
// across them (success, median time, median length per configuration).
#include <ompl/base/DiscreteMotionValidator.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/planners/informedtrees/BITstar.h>
#include <ompl/tools/benchmark/Benchmark.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>
#include <unistd.h>
#include <boost/program_options.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <limits>
#include <map>
#include <optional>

#include "ProgramSupport.h"
#include "TrialRunner.h"
#include "cdf_mppi/Error.h"
#include "cdf_mppi/experiments/ProblemFactory.h"
#include "cdf_mppi/experiments/ProblemSet.h"
#include "cdf_mppi/experiments/ValidatorComparison.h"
#include "cdf_mppi/ompl/CdfMotionValidator.h"
#include "cdf_mppi/ompl/CdfMppiPlanner.h"
#include "cdf_mppi/ompl/JointStateMap.h"

using namespace cdf_mppi;
namespace co = cdf_mppi::planning;
namespace ob = ::ompl::base;
namespace po = boost::program_options;
namespace fs = std::filesystem;

namespace {

constexpr const char* kStatistics = "ompl_benchmark_statistics";
constexpr double kJudgeResolution = 0.001;  // rad: how densely every solved path is re-checked

/// One configuration of a planner in the benchmark.
struct Entry {
  ob::PlannerPtr planner;
  bool cdfMotionValidator = false;
  int runsStarted = 0;
};

/// OMPL 1.5.2's BIT* reports "current free states" and "current graph
/// vertices" by listing its nearest-neighbour structures from the
/// benchmark's progress thread while the planning thread rebuilds them: a
/// data race that crashes a run now and then (seen here in one benchmark of
/// four). This BIT* reports every other progress property.
class BenchmarkBITstar : public ::ompl::geometric::BITstar {
 public:
  explicit BenchmarkBITstar(const ob::SpaceInformationPtr& si) : BITstar(si, "kBITstar") {
    for (const char* racy : {"current free states INTEGER", "current graph vertices INTEGER"})
      plannerProgressProperties_.erase(racy);
  }
};

ob::PlannerPtr makeBenchmarkPlanner(const std::string& name, const co::Problem& problem) {
  if (name == "BITstar")
    return std::make_shared<BenchmarkBITstar>(problem.setup->getSpaceInformation());
  return co::makePlanner(name, problem);
}

/// The planner configurations for the base names asked for.
std::vector<Entry> makeEntries(const std::vector<std::string>& names, const co::Problem& problem) {
  std::vector<Entry> entries;
  for (const std::string& name : names) {
    co::makePlanner(name, problem);  // unknown names fail here, listing the known ones
    if (name == "CDF-MPPI") {        // the paper's configuration and this project's variants
      for (const std::string& variant : co::cdfMppiVariants())
        entries.push_back({co::makePlanner(variant, problem), false});
      continue;
    }
    entries.push_back({makeBenchmarkPlanner(name, problem), false});
    Entry withCdf{makeBenchmarkPlanner(name, problem), true};
    withCdf.planner->setName(withCdf.planner->getName() + "+CDF-MV");
    entries.push_back(withCdf);
  }
  return entries;
}

std::string shellQuote(const std::string& s) {
  std::string out = "'";
  for (char c : s)
    out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

/// One planner configuration's runs, on one problem or summed over a set.
struct PlannerSummary {
  std::string name;
  int solved = 0;
  std::vector<double> times;    ///< every run's solve time (s)
  std::vector<double> lengths;  ///< the successful runs' path lengths (rad)

  int runs() const { return static_cast<int>(times.size()); }
  int judged() const { return static_cast<int>(lengths.size()); }
  double successPct() const { return runs() ? 100.0 * judged() / runs() : 0.0; }
  double solvedPct() const { return runs() ? 100.0 * solved / runs() : 0.0; }
  double meanLength() const { return judged() ? sum(lengths) / judged() : 0.0; }
  double meanTime() const { return runs() ? sum(times) / runs() : 0.0; }
  /// NaN (JSON null) without runs or successes.
  double medianTime() const { return median(times); }
  double medianLength() const { return median(lengths); }

  void add(const PlannerSummary& other) {
    solved += other.solved;
    times.insert(times.end(), other.times.begin(), other.times.end());
    lengths.insert(lengths.end(), other.lengths.begin(), other.lengths.end());
  }

 private:
  static double sum(const std::vector<double>& v) {
    double total = 0.0;
    for (double x : v)
      total += x;
    return total;
  }
  static double median(std::vector<double> v) {
    if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
    const std::size_t half = v.size() / 2;
    std::nth_element(v.begin(), v.begin() + half, v.end());
    const double upper = v[half];
    if (v.size() % 2 == 1) return upper;
    return 0.5 * (*std::max_element(v.begin(), v.begin() + half) + upper);
  }
};

std::vector<PlannerSummary> summarise(const ::ompl::tools::Benchmark::CompleteExperiment& exp) {
  std::vector<PlannerSummary> out;
  for (const auto& planner : exp.planners) {
    PlannerSummary s;
    s.name = planner.name.substr(planner.name.rfind("geometric_", 0) == 0 ? 10 : 0);
    for (const auto& run : planner.runs) {
      const auto value = [&](const std::string& key) {
        const auto it = run.find(key);
        return it == run.end() ? std::string() : it->second;
      };
      s.times.push_back(std::stod(value("time REAL")));
      if (value("solved BOOLEAN") != "1") continue;
      ++s.solved;
      if (value("judged free BOOLEAN") != "1") continue;
      s.lengths.push_back(std::stod(value("solution length REAL")));
    }
    out.push_back(s);
  }
  return out;
}

/// What every benchmarked problem shares: the command line's settings.
struct BenchmarkSettings {
  std::vector<std::string> plannerNames;
  int runs = 10;
  double timeLimit = 5.0;
  std::uint64_t seed = 1;
  bool simplify = false;
  std::string outDir;
};

/// A benchmark parameter of the experiment: name, type, value.
struct ExperimentParameter {
  std::string name, type, value;
};

/// One problem through ompl::tools::Benchmark, every planner configuration
/// asked for: its log `<experiment>.log` written into settings.outDir and
/// its runs summarised per configuration.
std::vector<PlannerSummary> benchmarkProblem(const co::Problem& problem,
                                             const std::string& experiment,
                                             const std::vector<ExperimentParameter>& parameters,
                                             const BenchmarkSettings& settings, fs::path& log) {
  const ob::SpaceInformationPtr& si = problem.setup->getSpaceInformation();
  si->setup();
  std::vector<Entry> entries = makeEntries(settings.plannerNames, problem);  // unknown names fail

  const auto discrete = std::make_shared<ob::DiscreteMotionValidator>(si);
  const auto cdf = std::dynamic_pointer_cast<co::CdfMotionValidator>(
      co::makeCdfMotionValidator(problem, problem.checkResolution));
  const auto judge = problem.makeChecker();

  ::ompl::tools::Benchmark benchmark(*problem.setup, experiment);
  for (const ExperimentParameter& p : parameters)
    benchmark.addExperimentParameter(p.name, p.type, p.value);
  benchmark.addExperimentParameter("goal_tolerance", "REAL", std::to_string(problem.goalTolerance));
  benchmark.addExperimentParameter("check_resolution", "REAL",
                                   std::to_string(problem.checkResolution));
  std::map<const ob::Planner*, Entry*> byPlanner;
  for (Entry& e : entries) {
    benchmark.addPlanner(e.planner);
    byPlanner[e.planner.get()] = &e;
  }

  // Each run: the motion validator of its configuration, CDF-MPPI's
  // sample stream seed + run, a progress line.
  const bool interactive = isatty(fileno(stderr));
  std::size_t planner = 0;
  benchmark.setPreRunEvent([&](const ob::PlannerPtr& p) {
    Entry& e = *byPlanner.at(p.get());
    si->setMotionValidator(e.cdfMotionValidator ? ob::MotionValidatorPtr(cdf) : discrete);
    si->setup();  // setMotionValidator marks the space information not set up
    si->getMotionValidator()->resetMotionCounter();
    if (auto* mppi = dynamic_cast<co::CdfMppiPlanner*>(p.get()))
      mppi->params().setParam("seed", std::to_string(settings.seed + e.runsStarted));
    if (e.runsStarted == 0) ++planner;
    ++e.runsStarted;
    std::fprintf(stderr,
                 interactive ? "\r  [%2zu/%zu] %-22s run %3d/%d   " : "  [%zu/%zu] %s run %d/%d\n",
                 planner, entries.size(), p->getName().c_str(), e.runsStarted, settings.runs);
  });
  // Every solved path, judged by the exact checker at 0.001 rad.
  benchmark.setPostRunEvent(
      [&](const ob::PlannerPtr&, ::ompl::tools::Benchmark::RunProperties& run) {
        const bool solved = problem.setup->haveExactSolutionPath();
        run["judged free BOOLEAN"] = std::to_string(
            solved && co::judgedFree(problem.setup->getSolutionPath(), *judge, kJudgeResolution));
      });

  ::ompl::tools::Benchmark::Request request(settings.timeLimit, 4096.0,
                                            static_cast<unsigned int>(settings.runs));
  request.displayProgress = false;    // ours goes to stderr
  request.saveConsoleOutput = false;  // no stray .console files
  request.simplify = settings.simplify;
  std::fprintf(stderr, "%s: %zu planner configurations x %d runs x at most %.1f s\n",
               experiment.c_str(), entries.size(), settings.runs, settings.timeLimit);
  benchmark.benchmark(request);
  if (interactive) std::fprintf(stderr, "\n");

  fs::create_directories(settings.outDir);
  log = fs::path(settings.outDir) / (experiment + ".log");
  if (!benchmark.saveResultsToFile(log.c_str()))
    throw Error("could not write the benchmark log " + log.string());
  return summarise(benchmark.getRecordedExperimentData());
}

/// `db` from `logs` by ompl_benchmark_statistics (which, without -a,
/// replaces the database: it holds these logs alone).
void makeDatabase(std::vector<std::string> logs, const fs::path& db) {
  std::sort(logs.begin(), logs.end());
  std::string command = kStatistics;
  for (const std::string& l : logs)
    command += " " + shellQuote(l);
  command += " -d " + shellQuote(db.string()) + " 1>&2";
  std::fprintf(stderr, "making %s from %zu log(s)\n", db.c_str(), logs.size());
  if (const int status = std::system(command.c_str()); status != 0)
    throw Error(std::string(kStatistics) + " failed (status " + std::to_string(status) +
                "): " + command);
}

/// Both motion validators at `resolution` on the same random segments,
/// printed and recorded in `report`.
void compareValidators(const co::Problem& problem, int count, double maxLength, double resolution,
                       std::uint64_t seed, nlohmann::json& report) {
  bench::ProgressBar bar("motion validators");
  // No dense re-check of the accepted segments: tests/test_ompl_plugin.cpp
  // makes it, and for 2000 Panda segments it would cost more than the rest.
  const co::ValidatorComparison c =
      co::compareMotionValidators(problem, co::randomMotions(problem, count, maxLength, seed),
                                  resolution, false, [&](double done) { bar.update(done); });

  std::printf(
      "\nMotion validators on the same %d random segments (%s; free start, length up to "
      "%.2f rad), resolution %.3f rad:\n",
      count, problem.name.c_str(), maxLength, resolution);
  std::printf("  %-26s accepts %5d  exact checks %10zu  field certificates %9zu  %7.3f s\n",
              "CdfMotionValidator", c.acceptedByCdf, c.cdfExactChecks, c.cdfCertificates,
              c.cdfSeconds);
  std::printf("  %-26s accepts %5d  exact checks %10zu  %29s %7.3f s\n", "DiscreteMotionValidator",
              c.acceptedByDiscrete, c.discreteExactChecks, "", c.discreteSeconds);
  std::printf(
      "  %.1fx fewer exact checks; %d segments judged differently (collisions thinner "
      "than the resolution)\n",
      static_cast<double>(c.discreteExactChecks) /
          static_cast<double>(std::max<std::size_t>(1, c.cdfExactChecks)),
      c.disagreements);
  const auto counts = [](int accepted, std::size_t exactChecks, std::size_t certificates,
                         double seconds) {
    return nlohmann::json{{"accepted", accepted},
                          {"exact_checks", exactChecks},
                          {"field_certificates", certificates},
                          {"seconds", seconds}};
  };
  report["motion_validators"] = {
      {"segments", count},
      {"max_length", maxLength},
      {"resolution", resolution},
      {"disagreements", c.disagreements},
      {"cdf", counts(c.acceptedByCdf, c.cdfExactChecks, c.cdfCertificates, c.cdfSeconds)},
      {"discrete", counts(c.acceptedByDiscrete, c.discreteExactChecks, 0, c.discreteSeconds)}};
}

/// The single problem of --problem: two_link (the paper's pair or a trial),
/// panda_s1 or panda_s2.
void runNamedProblem(const std::string& problemName, int trial, bool trialGiven,
                     const std::string& libraryPath, int segments, double segmentLength,
                     const std::string& json, const BenchmarkSettings& settings) {
  co::ProblemOptions options;
  if (problemName != "two_link") {
    const auto robot = std::make_shared<const RobotModel>(bench::loadRobot("panda"));
    options.library = bench::cachedLibrary(*robot, libraryPath, "full", 1);
  }
  std::fprintf(stderr, "setting up %s...\n", problemName.c_str());
  const co::Problem problem = co::namedProblem(problemName, trial, options);

  std::string experiment = problemName;
  if (trialGiven) experiment += "_trial_" + std::to_string(trial);
  fs::path log;
  const std::vector<PlannerSummary> summary = benchmarkProblem(
      problem, experiment, {{"trial", "INTEGER", std::to_string(trial)}}, settings, log);
  std::vector<std::string> logs;  // every log of the folder, earlier runs' too
  for (const auto& file : fs::directory_iterator(settings.outDir))
    if (file.path().extension() == ".log") logs.push_back(file.path().string());
  const fs::path db = fs::path(settings.outDir) / "benchmark.db";
  makeDatabase(logs, db);

  std::printf("\n%s (%s), %d runs of at most %.1f s per planner, seed %llu\n", experiment.c_str(),
              problem.name.c_str(), settings.runs, settings.timeLimit,
              static_cast<unsigned long long>(settings.seed));
  std::printf("success: an exact solution whose path the exact checker finds free at %.3f rad\n",
              kJudgeResolution);
  std::printf("%-24s %8s %10s %12s %10s\n", "planner", "solved %", "success %", "length (rad)",
              "time (s)");
  for (const PlannerSummary& s : summary)
    std::printf("%-24s %8.1f %10.1f %12.3f %10.3f\n", s.name.c_str(), s.solvedPct(), s.successPct(),
                s.meanLength(), s.meanTime());
  const auto find = [&](const std::string& name) -> const PlannerSummary* {
    for (const PlannerSummary& s : summary)
      if (s.name == name) return &s;
    return nullptr;
  };
  const PlannerSummary *mppi = find("CDF-MPPI"), *connect = find("RRTConnect");
  if (mppi != nullptr && connect != nullptr)
    std::printf(
        "CDF-MPPI beside RRTConnect: success %.1f%% vs %.1f%%, mean length %.3f vs %.3f "
        "rad, mean time %.3f vs %.3f s\n",
        mppi->successPct(), connect->successPct(), mppi->meanLength(), connect->meanLength(),
        mppi->meanTime(), connect->meanTime());
  std::printf("log %s, database %s\n", log.c_str(), db.c_str());

  nlohmann::json report = {{"benchmark", "ompl_" + experiment},
                           {"runs", settings.runs},
                           {"time_limit", settings.timeLimit},
                           {"seed", settings.seed},
                           {"methods", nlohmann::json::array()}};
  for (const PlannerSummary& s : summary)
    report["methods"].push_back({{"name", s.name},
                                 {"solved_pct", s.solvedPct()},
                                 {"success_pct", s.successPct()},
                                 {"path_length", s.meanLength()},
                                 {"time_mean", s.meanTime()}});
  if (segments > 0) {
    const double length = std::isnan(segmentLength)
                              ? 0.2 * problem.setup->getSpaceInformation()->getMaximumExtent()
                              : segmentLength;
    compareValidators(problem, segments, length, 0.001, settings.seed, report);
  }
  if (!json.empty()) bench::writeJson(json, report);
}

/// A problem set of --problems (one slice of it with --shard): every
/// problem checked before the first runs, each problem's log `<name>.log`,
/// a benchmark.db of these logs, and the summary across them per planner
/// configuration.
/// `message` as an Error of the set's file and the problem, naming the
/// problem once.
Error inProblem(const std::string& file, const co::ProblemSpec& spec, const std::string& message) {
  const std::string named = "problem '" + spec.name + "'";
  return Error(file + ": " + (message.rfind(named, 0) == 0 ? message : named + ": " + message));
}

co::ProblemOptions optionsFor(const co::ProblemSpec& spec) {
  co::ProblemOptions options;
  options.heldJoints = spec.heldJoints;
  options.name = spec.name;
  return options;
}

/// Every problem of the slice checked before anything runs or is written:
/// robot, scene, start and goal, as sceneProblem checks them. Their robots.
std::vector<std::shared_ptr<const RobotModel>> checkProblems(const co::ProblemSet& set,
                                                             const std::string& file,
                                                             const std::string& slice) {
  std::vector<std::shared_ptr<const RobotModel>> robots;
  std::fprintf(stderr, "checking the %zu problems of %s...\n", set.size(), slice.c_str());
  for (const co::ProblemSpec& spec : set.problems()) {
    if (spec.name.find('/') != std::string::npos || spec.name == "." || spec.name == "..")
      throw inProblem(file, spec, "the name names its log, '<name>.log', and cannot hold '/'");
    try {
      robots.push_back(std::make_shared<const RobotModel>(co::checkSceneProblem(
          spec.urdf, spec.srdf, spec.scene, spec.start, spec.goal, optionsFor(spec))));
    } catch (const Error& e) {
      throw inProblem(file, spec, e.what());
    }
  }
  return robots;
}

/// A contact library per distinct robot model that needs one (held joints
/// change the model): cache/<robot>_full.cdflib, or --library's file.
std::map<std::uint64_t, std::shared_ptr<const ContactLibrary>> contactLibraries(
    const co::ProblemSet& set, const std::vector<std::shared_ptr<const RobotModel>>& robots,
    const std::string& explicitLibrary, const std::string& slice) {
  std::map<std::uint64_t, std::string> libraryPaths;
  for (std::size_t k = 0; k < set.size(); ++k) {
    CollisionChecker::Options judge;
    judge.srdfPath = set.problems()[k].srdf;
    const RobotModel& robot = *robots[k];
    if (libraryPaths.count(robot.hash()) || !co::needsContactLibrary(robots[k], judge)) continue;
    std::string path =
        explicitLibrary.empty() ? bench::defaultLibraryPath(robot, "full") : explicitLibrary;
    for (const auto& [hash, taken] : libraryPaths) {
      if (taken != path) continue;
      if (!explicitLibrary.empty())
        throw Error("--library names one file, but the problems of " + slice +
                    " have several robot models that need a library (" + robot.name() +
                    " in problem '" + set.problems()[k].name +
                    "' is another): leave --library out, each gets its own in cache/");
      char suffix[32];
      std::snprintf(suffix, sizeof suffix, "_%016llx",
                    static_cast<unsigned long long>(robot.hash()));
      path = "cache/" + robot.name() + suffix + "_full.cdflib";
    }
    libraryPaths[robot.hash()] = path;
  }
  std::map<std::uint64_t, std::shared_ptr<const ContactLibrary>> libraries;
  for (std::size_t k = 0; k < set.size(); ++k) {
    const auto path = libraryPaths.find(robots[k]->hash());
    if (path != libraryPaths.end() && !libraries.count(path->first))
      libraries[path->first] = bench::cachedLibrary(*robots[k], path->second, "full", 2);
  }
  return libraries;
}

/// The set's table: per problem, its successes of runs; per planner
/// configuration, runs, success, median time and length.
void printSetSummary(const std::string& slice, std::size_t problems,
                     const std::vector<std::string>& lines,
                     const std::vector<PlannerSummary>& total, const BenchmarkSettings& settings) {
  std::printf(
      "\n%s: %zu problem(s), %d runs of at most %.1f s per planner and problem, seed %llu\n",
      slice.c_str(), problems, settings.runs, settings.timeLimit,
      static_cast<unsigned long long>(settings.seed));
  std::printf("successes of runs per problem:\n");
  for (const std::string& line : lines)
    std::printf("  %s\n", line.c_str());
  std::printf("success: an exact solution whose path the exact checker finds free at %.3f rad\n",
              kJudgeResolution);
  std::printf("%-24s %6s %10s %16s %20s\n", "planner", "runs", "success %", "median time (s)",
              "median length (rad)");
  for (const PlannerSummary& s : total) {
    char length[32] = "-";  // no successful run, no length
    if (s.judged()) std::snprintf(length, sizeof length, "%.3f", s.medianLength());
    std::printf("%-24s %6d %10.1f %16.3f %20s\n", s.name.c_str(), s.runs(), s.successPct(),
                s.medianTime(), length);
  }
}

void runProblemSet(const std::string& file, const std::string& shardText,
                   const std::string& explicitLibrary, int segments, double segmentLength,
                   const std::string& json, const BenchmarkSettings& settings) {
  const co::ProblemSet all = co::ProblemSet::load(file);
  co::ProblemSet set = all;
  if (!shardText.empty()) {
    const auto [index, count] = co::parseShard(shardText);
    set = all.shard(index, count);
  }
  const std::string slice = shardText.empty() ? file : "shard " + shardText + " of " + file;
  if (set.size() == 0) {
    std::fprintf(stderr, "%s holds no problems (the set has %zu): nothing to run\n", slice.c_str(),
                 all.size());
    return;
  }

  const std::vector<std::shared_ptr<const RobotModel>> robots = checkProblems(set, file, slice);
  const std::map<std::uint64_t, std::shared_ptr<const ContactLibrary>> libraries =
      contactLibraries(set, robots, explicitLibrary, slice);

  std::vector<PlannerSummary> total;  // per configuration, in the order first run
  std::vector<std::string> logs;
  nlohmann::json problems = nlohmann::json::array();
  std::vector<std::string> lines;  // one per problem
  for (std::size_t k = 0; k < set.size(); ++k) {
    const co::ProblemSpec& spec = set.problems()[k];
    std::fprintf(stderr, "problem %zu/%zu: %s\n", k + 1, set.size(), spec.name.c_str());
    co::ProblemOptions options = optionsFor(spec);
    if (const auto library = libraries.find(robots[k]->hash()); library != libraries.end())
      options.library = library->second;
    co::Problem problem;
    try {
      problem = co::sceneProblem(spec.urdf, spec.srdf, spec.scene, spec.start, spec.goal, options);
    } catch (const Error& e) {
      throw inProblem(file, spec, e.what());
    }
    fs::path log;
    const std::vector<PlannerSummary> summary =
        benchmarkProblem(problem, spec.name, {}, settings, log);
    logs.push_back(log.string());
    nlohmann::json entry = {
        {"name", spec.name}, {"log", log.string()}, {"methods", nlohmann::json::array()}};
    std::string line = spec.name + ":";
    for (const PlannerSummary& s : summary) {
      entry["methods"].push_back({{"name", s.name},
                                  {"runs", s.runs()},
                                  {"success_pct", s.successPct()},
                                  {"time_median", s.medianTime()},
                                  {"length_median", s.medianLength()}});
      line += " " + s.name + " " + std::to_string(s.judged()) + "/" + std::to_string(s.runs());
      const auto same = std::find_if(total.begin(), total.end(),
                                     [&](const PlannerSummary& t) { return t.name == s.name; });
      if (same == total.end())
        total.push_back(s);
      else
        same->add(s);
    }
    lines.push_back(line);
    if (segments > 0) {
      const double length = std::isnan(segmentLength)
                                ? 0.2 * problem.setup->getSpaceInformation()->getMaximumExtent()
                                : segmentLength;
      compareValidators(problem, segments, length, 0.001, settings.seed, entry);
    }
    problems.push_back(entry);
  }
  const fs::path db = fs::path(settings.outDir) / "benchmark.db";
  makeDatabase(logs, db);  // this slice's logs alone

  printSetSummary(slice, set.size(), lines, total, settings);
  std::printf("logs and database %s in %s\n", db.filename().c_str(), settings.outDir.c_str());

  nlohmann::json report = {
      {"benchmark", "ompl_problems"},      {"problem_set", file},   {"runs", settings.runs},
      {"time_limit", settings.timeLimit},  {"seed", settings.seed}, {"problems", problems},
      {"methods", nlohmann::json::array()}};
  if (!shardText.empty()) report["shard"] = shardText;
  for (const PlannerSummary& s : total)
    report["methods"].push_back({{"name", s.name},
                                 {"runs", s.runs()},
                                 {"solved_pct", s.solvedPct()},
                                 {"success_pct", s.successPct()},
                                 {"path_length", s.meanLength()},
                                 {"length_median", s.medianLength()},
                                 {"time_mean", s.meanTime()},
                                 {"time_median", s.medianTime()}});
  if (!json.empty()) bench::writeJson(json, report);
}

}  // namespace

int main(int argc, char** argv) {
  std::string problemName, problemsFile, shard, outDir, plannerList, libraryPath, json;
  int runs = 10, trial = -1, segments = 2000;
  double timeLimit = 5.0, segmentLength = 0.0;
  std::uint64_t seed = 1;
  bool simplify = false;
  po::options_description desc("ompl_bench options");
  desc.add_options()("help", "show this help")("problem",
                                               po::value(&problemName)->default_value("two_link"),
                                               "two_link, panda_s1 or panda_s2")(
      "problems", po::value(&problemsFile),
      "a problem set (YAML, include/cdf_mppi/experiments/ProblemSet.h) in place of --problem: "
      "one log per problem, named by it")(
      "shard", po::value(&shard),
      "with --problems, slice i/n of the set only (1-based: problems i, i + n, ...), for a "
      "job array")("runs", po::value(&runs)->default_value(10), "runs per planner")(
      "time", po::value(&timeLimit)->default_value(5.0), "seconds per run")(
      "out", po::value(&outDir)->required(), "folder for the .log files and benchmark.db")(
      "trial", po::value(&trial),
      "trial index (two_link: a random free pair instead of the paper's; Panda: default 0)")(
      "seed", po::value(&seed)->default_value(1),
      "seed of OMPL's sampling, CDF-MPPI's sample streams (seed + run) and the segments")(
      "planners",
      po::value(&plannerList)->default_value("CDF-MPPI,RRT,RRTConnect,PRM,RRTstar,BITstar,KPIECE1"),
      "comma-separated planners (each in both of its configurations)")(
      "segments", po::value(&segments),
      "random segments for the motion validator comparison (0: skip it); default 2000 with "
      "--problem, 0 (off) with --problems")(
      "segment-length", po::value(&segmentLength),
      "longest segment (rad); default RRT's range, 0.2 of the space's extent")(
      "simplify", po::bool_switch(&simplify), "let the benchmark simplify solutions")(
      "library", po::value(&libraryPath)->default_value("cache/panda_full.cdflib"),
      "Panda contact library (built there if missing or stale); with --problems, default "
      "cache/<robot>_full.cdflib per robot")("json", po::value(&json),
                                             "also write the summary to this file");
  try {
    const std::optional<po::variables_map> vm = bench::parseCommandLine(argc, argv, desc);
    if (!vm) return 0;  // --help
    const bool set = vm->count("problems") > 0;
    if (set && !(*vm)["problem"].defaulted())
      throw Error("--problem and --problems exclude each other");
    if (set && vm->count("trial")) throw Error("--trial is for --problem, not --problems");
    if (!set && vm->count("shard")) throw Error("--shard slices a --problems set");
    if (!vm->count("segments")) segments = set ? 0 : 2000;
    if (runs < 1) throw Error("--runs must be at least 1");
    if (!(timeLimit > 0)) throw Error("--time must be positive");
    if (segments < 0) throw Error("--segments must not be negative");
    // Fail before any work when the database cannot be made.
    if (std::system((std::string("command -v ") + kStatistics + " > /dev/null 2>&1").c_str()) != 0)
      throw Error(std::string(kStatistics) +
                  " is not on PATH: it comes with OMPL (Debian: libompl-dev) and makes "
                  "benchmark.db from the logs");
    BenchmarkSettings settings;
    settings.plannerNames = bench::splitList(plannerList);
    if (settings.plannerNames.empty()) throw Error("--planners names no planner");
    settings.runs = runs;
    settings.timeLimit = timeLimit;
    settings.seed = seed;
    settings.simplify = simplify;
    settings.outDir = outDir;
    if (!vm->count("segment-length"))
      segmentLength = std::numeric_limits<double>::quiet_NaN();  // RRT's range, per problem
    else if (segments > 0 && !(segmentLength > 0))
      throw Error("--segment-length must be positive");

    ::ompl::msg::setLogLevel(::ompl::msg::LOG_WARN);
    ::ompl::RNG::setSeed(seed);  // before any planner makes its sampler
    if (set)
      runProblemSet(problemsFile, shard, (*vm)["library"].defaulted() ? "" : libraryPath, segments,
                    segmentLength, json, settings);
    else
      runNamedProblem(problemName, trial, vm->count("trial") > 0, libraryPath, segments,
                      segmentLength, json, settings);
  } catch (const std::exception& e) {
    std::cerr << "ompl_bench: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
