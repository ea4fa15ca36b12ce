// make_problems: writes a family of Panda planning problems (ProblemFamilies.h)
// as MoveIt scenes and a problem set (ProblemSet.h) that names them.
//
//   make_problems --family table|shelf|box --count 100 --seed 1 --out DIR
//                 [--urdf robots/panda/panda.urdf --srdf robots/panda/panda.srdf]
//
// Writes DIR/<family>_NNN.yaml (moveit_msgs/PlanningScene, saveMoveItScene)
// and DIR/<family>.yaml (the ProblemSet: problems <family>_NNN with the
// fingers held at panda_finger_joint1 = 0.04). The same seed gives
// byte-identical files. Prints what drawing them took.
#include <boost/program_options.hpp>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <string>
#include <vector>

#include "ProgramSupport.h"
#include "cdf_mppi/DataPath.h"
#include "cdf_mppi/Error.h"
#include "cdf_mppi/experiments/ProblemFamilies.h"
#include "cdf_mppi/experiments/ProblemSet.h"
#include "cdf_mppi/scene/MoveItScene.h"

using namespace cdf_mppi;
namespace po = boost::program_options;
namespace fs = std::filesystem;

int main(int argc, char** argv) {
  std::string familyName, out, urdf = dataPath("robots/panda/panda.urdf"),
                               srdf = dataPath("robots/panda/panda.srdf");
  std::size_t count = 100;
  std::uint64_t seed = 1;
  po::options_description desc("make_problems options");
  desc.add_options()("help", "show this help")("family", po::value(&familyName),
                                               "table, shelf or box (required)")(
      "count", po::value(&count)->default_value(100), "problems to write")(
      "seed", po::value(&seed)->default_value(1), "seed of the draws")(
      "out", po::value(&out), "folder to write the scenes and the problem set into (required)")(
      "urdf", po::value(&urdf), "the Panda's URDF (default: the shipped one)")(
      "srdf", po::value(&srdf), "its SRDF (default: the shipped one)");
  try {
    const std::optional<po::variables_map> vm = bench::parseCommandLine(argc, argv, desc);
    if (!vm) return 0;  // --help
    if (familyName.empty() || out.empty()) throw Error("--family and --out are required");
    const ProblemFamily family = parseProblemFamily(familyName);
    const std::map<std::string, double> held{{"panda_finger_joint1", 0.04}};
    RobotModel::LoadOptions load;
    load.heldJointValues = held;
    CollisionChecker::Options options;
    options.srdfPath = srdf;
    CollisionChecker judge(std::make_shared<const RobotModel>(RobotModel::loadUrdf(urdf, load)),
                           options);
    const std::unique_ptr<CollisionChecker> bodies = fieldBodiesChecker(judge);
    fs::create_directories(out);

    std::vector<planning::ProblemSpec> specs;
    FamilyDraws total;
    std::size_t most = 0;
    bench::ProgressBar progress(std::string("make_problems ") + toString(family));
    const auto begin = std::chrono::steady_clock::now();
    for (std::size_t i = 0; i < count; ++i) {
      const FamilyProblem problem = familyProblem(family, judge, *bodies, seed, i);
      total += problem.draws;
      most = std::max(most, problem.draws.candidates);
      char name[64];
      std::snprintf(name, sizeof name, "%s_%03zu", toString(family), i);
      const std::string scene = (fs::path(out) / (std::string(name) + ".yaml")).string();
      saveMoveItScene(problem.trial.scene, scene);
      planning::ProblemSpec spec;
      spec.name = name;
      spec.urdf = fs::absolute(urdf).lexically_normal().string();
      spec.srdf = srdf.empty() ? "" : fs::absolute(srdf).lexically_normal().string();
      spec.scene = fs::absolute(scene).lexically_normal().string();
      spec.start = problem.trial.start;
      spec.goal = problem.trial.goal;
      spec.heldJoints = held;
      specs.push_back(std::move(spec));
      progress.update(static_cast<double>(i + 1) / static_cast<double>(count));
    }
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
    const std::string setPath =
        (fs::path(out) / (std::string(toString(family)) + ".yaml")).string();
    planning::ProblemSet(std::move(specs)).save(setPath);

    const double n = static_cast<double>(std::max<std::size_t>(count, 1));
    std::printf("%-6s problems %zu  seed %llu  -> %s\n", toString(family), count,
                static_cast<unsigned long long>(seed), setPath.c_str());
    std::printf("  candidates per problem  %.2f (most %zu)\n", total.candidates / n, most);
    std::printf(
        "  rejected per problem    off its support %.2f  unreachable %.2f  goal in collision "
        "%.2f  start in collision %.2f  straight line free %.2f\n",
        total.misplaced / n, total.unreachable / n, total.goalInCollision / n,
        total.startInCollision / n, total.lineFree / n);
    std::printf("  time                    %.2f s (%.1f ms a problem)\n", seconds,
                1000.0 * seconds / n);
  } catch (const std::exception& e) {
    std::cerr << "make_problems: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
