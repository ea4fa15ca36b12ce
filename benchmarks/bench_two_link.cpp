// bench_two_link: the paper's 2-DoF experiment (Table `tab:method_comparison_1`).
//
// 500 start/goal pairs drawn uniformly inside the joint limits and free of the
// two circles (the same draws for every method, from --seed); each method runs
// from start to goal; a trial fails on a collision found by the exact FCL
// checker on any step's segment, on leaving the joint limits, on the step
// limit, or on stalling. Prints the table and writes --json.
#include <boost/program_options.hpp>
#include <cstdio>
#include <iostream>
#include <map>

#include "ProgramSupport.h"
#include "TrialRunner.h"
#include "TwoLinkMethods.h"
#include "cdf_mppi/Error.h"

using namespace cdf_mppi;
namespace po = boost::program_options;

int main(int argc, char** argv) {
  int trials = 500, resolution = 1024, threads = 2, replay = -1;
  std::uint64_t seed = 1;
  std::string json, methods;
  double temperature = 0.03;
  EpisodeOptions options = bench::twoLinkEpisodeOptions();
  po::options_description desc("bench_two_link options");
  desc.add_options()("help", "show this help")("trials", po::value(&trials)->default_value(500),
                                               "start/goal pairs")(
      "seed", po::value(&seed)->default_value(1), "seed of the draws and the sample streams")(
      "json", po::value(&json), "write the report to this file")(
      "methods",
      po::value(&methods)->default_value(
          "cdf_mppi,random_sampling,mppi_original,mppi_original_code_stay,qp_ipopt,"
          "cdf_mppi_paper,cdf_mppi_authors"),
      "comma-separated methods")("temperature", po::value(&temperature)->default_value(0.03),
                                 "beta of cdf_mppi (chosen on --seed 1000 draws, see README)")(
      "resolution", po::value(&resolution)->default_value(1024), "grid CDF nodes per joint")(
      "max-steps", po::value(&options.maxSteps)->default_value(options.maxSteps),
      "step limit per trial")(
      "stall-steps", po::value(&options.stallSteps)->default_value(20),
      "consecutive steps shorter than 1e-6 rad that end a trial as stalled (0: never)")(
      "threads", po::value(&threads)->default_value(2), "worker threads (each trial on one)")(
      "trial", po::value(&replay), "replay only this trial index, printing each step");
  try {
    const std::optional<po::variables_map> vm = bench::parseCommandLine(argc, argv, desc);
    if (!vm) return 0;  // --help
    if (trials < 1) throw Error("--trials must be at least 1");

    std::fprintf(stderr, "building the grid CDF (%d x %d nodes per obstacle)...\n", resolution,
                 resolution);
    const bench::Setup setup = bench::twoLinkSetup(resolution, temperature);

    // The same draws for every method.
    std::vector<bench::Trial> draws;
    {
      const auto judge = bench::makeJudge(setup);
      std::mt19937_64 rng(seed);
      while (static_cast<int>(draws.size()) < trials) {
        bench::Trial t;
        t.start = sampleFreeConfiguration(*judge, rng);
        t.goal = sampleFreeConfiguration(*judge, rng);
        if ((t.goal - t.start).norm() <= options.goalTolerance) continue;
        t.seed = bench::trialSeed(seed, draws.size());
        draws.push_back(t);
      }
    }
    if (replay >= 0) {
      if (replay >= trials) throw Error("--trial must be below --trials");
      draws = {draws[replay]};
      options.recordTrajectory = true;
      threads = 1;
    }

    std::vector<bench::MethodReport> reports;
    for (const std::string& method : bench::splitList(methods)) {
      bench::makeController(method, setup);  // unknown names fail before any work
      // IPOPT's MUMPS solver is not thread-safe: the QP's workers are processes.
      const auto makeWorker = [&]() -> bench::TrialFunction {
        std::shared_ptr<Controller> controller = bench::makeController(method, setup);
        std::shared_ptr<CollisionChecker> judge = bench::makeJudge(setup);
        return [=, &draws, &options](std::size_t i) {
          return bench::runTrial(*controller, *judge, draws[i], options);
        };
      };
      reports.push_back(
          bench::runMethod(method, makeWorker, draws.size(), {threads, method == "qp_ipopt"}));
      if (replay >= 0) {
        const EpisodeResult& r = reports.back().outcomes[0].result;
        std::printf("%s: %s after %d steps, path %.3f rad %s\n", method.c_str(),
                    toString(r.outcome), r.steps, r.pathLength,
                    reports.back().outcomes[0].contact.c_str());
        std::printf("  goal (%+.4f, %+.4f)\n", draws[0].goal[0], draws[0].goal[1]);
        for (std::size_t t = 0; t < r.trajectory.size(); t += 10) {
          const FieldValue f = setup.field->nearest(r.trajectory[t]);
          std::printf("  step %4zu  q = (%+.4f, %+.4f)  field %.3f towards (%+.3f, %+.3f)\n", t,
                      r.trajectory[t][0], r.trajectory[t][1], f.distance, f.gradient[0],
                      f.gradient[1]);
        }
      }
    }
    std::printf("\nTwo-link arm, %d trials, seed %llu, grid CDF %d^2, step limit %d:\n", trials,
                static_cast<unsigned long long>(seed), resolution, options.maxSteps);
    bench::printTable(reports);
    std::printf(
        "paper (Table 1): MPPI (Ours) 99.6%% / 5.17 / 213; MPPI (Original) 71.2%% / 4.40 / "
        "155; QP (IPOPT) 64.1%% / 3.75 / 107\n");
    if (!json.empty()) {
      nlohmann::json report = {{"benchmark", "two_link"},
                               {"trials", trials},
                               {"seed", seed},
                               {"grid_resolution", resolution},
                               {"max_steps", options.maxSteps},
                               {"goal_tolerance", options.goalTolerance},
                               {"check_resolution", options.checkResolution},
                               {"cdf_mppi_temperature", setup.temperature},
                               {"methods", nlohmann::json::array()}};
      std::vector<std::uint64_t> seeds;
      for (const bench::Trial& t : draws)
        seeds.push_back(t.seed);
      for (const auto& r : reports)
        report["methods"].push_back(r.toJson(seeds));
      bench::writeJson(json, report);
    }
  } catch (const std::exception& e) {
    std::cerr << "bench_two_link: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
