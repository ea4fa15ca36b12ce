// cdf_plan: plans one motion for a user's robot in a user's scene with any
// planner ompl_bench knows, re-checks the path with the exact checker and
// writes it out.
//
//   cdf_plan --urdf robot.urdf [--srdf robot.srdf] --scene scene.yaml
//            --start "q1 ... qn" --goal "q1 ... qn" [--planner CDF-MPPI+guided]
//            [--time 5] [--out path]      (writes path.json and path.csv)
//
// Scenes: the project's JSON, a MoveIt PlanningScene YAML or MoveIt's .scene text
// (loadSceneFile).
// Robots of more than 2 joints, and those whose self-collision the SRDF
// leaves to check, need a contact library (--library, built and cached there
// when missing); other 2-joint robots get the exact grid field.
#include <ompl/base/PlannerData.h>
#include <ompl/util/Console.h>
#include <boost/program_options.hpp>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "ProgramSupport.h"
#include "cdf_mppi/Error.h"
#include "cdf_mppi/experiments/ProblemFactory.h"
#include "cdf_mppi/ompl/JointStateMap.h"

using namespace cdf_mppi;
namespace co = cdf_mppi::planning;
namespace ob = ::ompl::base;
namespace po = boost::program_options;

namespace {

constexpr double kDenseResolution = 0.001;  // rad: the re-check of the returned path

/// "0.1 -0.2 0.3" (spaces or commas) as joint values; `what` names it in errors.
Eigen::VectorXd parseConfiguration(const std::string& text, const std::string& what) {
  std::string spaced = text;
  for (char& c : spaced)
    if (c == ',') c = ' ';
  std::istringstream in(spaced);
  std::vector<double> values;
  std::string token;
  while (in >> token) {
    try {
      std::size_t used = 0;
      values.push_back(std::stod(token, &used));
      if (used != token.size()) throw std::invalid_argument(token);
    } catch (const std::exception&) {
      throw Error(what + ": '" + token + "' is not a number");
    }
  }
  if (values.empty()) throw Error(what + ": no joint values given");
  return Eigen::Map<const Eigen::VectorXd>(values.data(), static_cast<Eigen::Index>(values.size()));
}

/// "name=value" pairs of --joints.
std::map<std::string, double> parseJoints(const std::vector<std::string>& items) {
  std::map<std::string, double> joints;
  for (const std::string& item : items) {
    const std::size_t eq = item.find('=');
    if (eq == std::string::npos || eq == 0)
      throw Error("--joints: '" + item + "' is not NAME=VALUE");
    joints[item.substr(0, eq)] = parseConfiguration(item.substr(eq + 1), "--joints " + item)[0];
  }
  return joints;
}

/// Sets the planner's parameters (OMPL's ParamSet names, as benchmark logs
/// record them) from NAME=VALUE items; an unknown name or a refused value is
/// an Error naming it.
void setPlannerParameters(ob::Planner& planner, const std::vector<std::string>& items) {
  for (const std::string& item : items) {
    const std::size_t eq = item.find('=');
    if (eq == std::string::npos || eq == 0)
      throw Error("--param: '" + item + "' is not NAME=VALUE");
    const std::string name = item.substr(0, eq), value = item.substr(eq + 1);
    if (!planner.params().hasParam(name)) {
      std::vector<std::string> known;
      planner.params().getParamNames(known);
      std::string list;
      for (const std::string& k : known)
        list += (list.empty() ? "" : ", ") + k;
      throw Error("--param: " + planner.getName() + " has no parameter '" + name +
                  "' (it has: " + list + ")");
    }
    if (!planner.params().setParam(name, value))
      throw Error("--param: " + planner.getName() + " refuses " + name + " = '" + value + "'");
  }
}

/// What the planner reports of its run (PlannerData's properties: CDF-MPPI's
/// control steps, rate and guide plans), as OMPL's benchmark logs them.
std::map<std::string, std::string> plannerProperties(const ob::Planner& planner,
                                                     const co::Problem& problem) {
  ob::PlannerData data(problem.setup->getSpaceInformation());
  planner.getPlannerData(data);
  return data.properties;
}

void writePath(const std::string& out, const co::Problem& problem,
               const ::ompl::geometric::PathGeometric& path, const nlohmann::json& summary) {
  const co::JointStateMap joints(problem.setup->getStateSpace(), "cdf_plan");
  const std::vector<std::string> names = problem.robot->activeJointNames();
  nlohmann::json j = summary;
  j["joint_names"] = names;
  j["states"] = nlohmann::json::array();
  std::ofstream csv(out + ".csv");
  if (!csv) throw Error(out + ".csv: cannot write the path");
  for (std::size_t i = 0; i < names.size(); ++i)
    csv << (i ? "," : "") << names[i];
  csv << "\n";
  csv.precision(17);
  for (std::size_t s = 0; s < path.getStateCount(); ++s) {
    const Eigen::VectorXd q = joints.configuration(path.getState(s));
    j["states"].push_back(std::vector<double>(q.data(), q.data() + q.size()));
    for (Eigen::Index i = 0; i < q.size(); ++i)
      csv << (i ? "," : "") << q[i];
    csv << "\n";
  }
  std::ofstream json(out + ".json");
  if (!json) throw Error(out + ".json: cannot write the path");
  json << j.dump(1) << "\n";
}

}  // namespace

int main(int argc, char** argv) {
  std::string urdf, srdf, scenePath, start, goal, plannerName, out, libraryPath;
  std::vector<std::string> joints, parameters;
  double seconds = 5.0;
  po::options_description desc("cdf_plan options");
  desc.add_options()("help", "show this help")("urdf", po::value(&urdf), "robot URDF (required)")(
      "srdf", po::value(&srdf), "its SRDF (disable_collisions pairs)")(
      "scene", po::value(&scenePath),
      "obstacles: .json, MoveIt PlanningScene .yaml or MoveIt .scene (required)")(
      "start", po::value(&start), "start joint values, e.g. \"0.1 -0.2 ...\" (rad, required)")(
      "goal", po::value(&goal), "goal joint values (rad, required)")(
      "joints", po::value(&joints)->multitoken(),
      "joints held still, NAME=VALUE ... (a gripper's opening: "
      "panda_finger_joint1=0.02); over the scene's and the URDF's values")(
      "planner", po::value(&plannerName)->default_value("CDF-MPPI+guided"),
      "CDF-MPPI, CDF-MPPI+restarts, CDF-MPPI+safe, CDF-MPPI+guided, RRT, RRTConnect, PRM, "
      "RRTstar, BITstar, KPIECE1")(
      "param", po::value(&parameters)->multitoken(),
      "planner parameters, NAME=VALUE ... (OMPL ParamSet names: guide_plan_seconds=2, "
      "samples=400; an unknown name lists the planner's)")(
      "time", po::value(&seconds)->default_value(5.0), "seconds to plan")(
      "out", po::value(&out), "write the path to OUT.json and OUT.csv")(
      "library", po::value(&libraryPath),
      "contact library for robots of more than 2 joints (default cache/<robot>_full.cdflib)");
  try {
    const std::optional<po::variables_map> vm = bench::parseCommandLine(argc, argv, desc);
    if (!vm) return 0;  // --help
    for (const auto& [value, name] : {std::pair{&urdf, "--urdf"},
                                      {&scenePath, "--scene"},
                                      {&start, "--start"},
                                      {&goal, "--goal"}})
      if (value->empty()) throw Error(std::string(name) + " is required (see --help)");
    ::ompl::msg::setLogLevel(::ompl::msg::LOG_WARN);
    co::ProblemOptions options;
    options.heldJoints = parseJoints(joints);
    const Eigen::VectorXd from = parseConfiguration(start, "--start"),
                          to = parseConfiguration(goal, "--goal");
    // The problem checked before a contact library is built for it (some
    // 20 s the first time), and the library only where sceneProblem needs one.
    const auto robot = std::make_shared<const RobotModel>(
        co::checkSceneProblem(urdf, srdf, scenePath, from, to, options));
    CollisionChecker::Options judge;
    judge.srdfPath = srdf;
    if (co::needsContactLibrary(robot, judge)) {
      if (libraryPath.empty()) libraryPath = bench::defaultLibraryPath(*robot, "full");
      options.library = bench::cachedLibrary(*robot, libraryPath, "full", 2);
    }
    co::Problem problem = co::sceneProblem(urdf, srdf, scenePath, from, to, options);
    const ob::PlannerPtr planner = co::makePlanner(plannerName, problem);
    setPlannerParameters(*planner, parameters);
    problem.setup->setPlanner(planner);
    const auto begin = std::chrono::steady_clock::now();
    const ob::PlannerStatus status = problem.setup->solve(seconds);
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
    const bool exact = problem.setup->haveExactSolutionPath();
    std::map<std::string, std::string> values;
    planner->params().getParams(values);
    nlohmann::json summary = {{"planner", planner->getName()},
                              {"parameters", values},
                              {"status", status.asString()},
                              {"time_seconds", elapsed},
                              {"properties", plannerProperties(*planner, problem)}};
    std::printf("%s: %s in %.3f s", summary["planner"].get<std::string>().c_str(),
                status.asString().c_str(), elapsed);
    if (problem.setup->haveSolutionPath()) {
      const auto& path = problem.setup->getSolutionPath();
      const bool free = co::judgedFree(path, *problem.makeChecker(), kDenseResolution);
      summary["exact"] = exact;
      summary["length"] = path.length();
      summary["dense_check_free"] = free;
      std::printf(", %zu states, length %.3f rad; exact checker at %g rad: %s\n",
                  path.getStateCount(), path.length(), kDenseResolution,
                  free ? "free" : "IN COLLISION");
      if (!out.empty()) {
        writePath(out, problem, path, summary);
        std::printf("path written to %s.json and %s.csv\n", out.c_str(), out.c_str());
      }
      return exact && free ? 0 : 1;
    }
    std::printf(", no path\n");
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "cdf_plan: " << e.what() << "\n";
    return 2;
  }
}
