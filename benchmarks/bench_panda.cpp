// bench_panda: the paper's 7-DoF experiments (Table `tab:method_comparison`).
//
// Scenario 1: the fixed start and goal, a cross of 60 balls shifted per trial
// so that the linear input collides. Scenario 2: 123 balls in walls and a
// ring, random free start and goal whose linear input collides. Each method
// runs from start to goal; a trial fails on a collision the exact FCL checker
// finds on any step's segment (self-collision included), on leaving the
// limits, on the step limit, or on coming to rest. The field sees the balls'
// centres (the paper) or the balls themselves (`_spheres` methods).
#include <boost/program_options.hpp>
#include <cstdio>
#include <iostream>

#include "ProgramSupport.h"
#include "TrialRunner.h"
#include "cdf_mppi/DataPath.h"
#include "cdf_mppi/Error.h"
#include "cdf_mppi/cdf/ContactLibraryCdf.h"
#include "cdf_mppi/control/OneStepMppi.h"
#include "cdf_mppi/experiments/CdfQp.h"
#include "cdf_mppi/experiments/HorizonMppi.h"
#include "cdf_mppi/experiments/ProblemFactory.h"
#include "cdf_mppi/experiments/Scenarios.h"
#include "cdf_mppi/ompl/GuidedMppi.h"

using namespace cdf_mppi;
namespace po = boost::program_options;

namespace {

struct Setup {
  std::shared_ptr<const RobotModel> robot;
  std::shared_ptr<const ContactLibrary> library;
  std::string srdf;
  std::vector<std::pair<int, int>> selfPairs;  // what the judge calls self-collision
  int scenario = 1;
  std::uint64_t seed = 1;
  double temperature = 0.03;
  double covarianceFloor = 1e-3;
  OneStepMppi::Parameters extensions = cdf_mppi::planning::withExtensions({});  // their values
  int refreshSteps = 10;
  double giveUpMargin = ContactLibraryCdf::Options().giveUpMargin;
};

/// Table `tab:hyper7d`, "Ours", with the given temperature and covariance
/// floor (the paper: beta = 1, no floor; `cdf_mppi`: 0.03 and 1e-3).
OneStepMppi::Parameters pandaOneStep(double temperature, double floor) {
  OneStepMppi::Parameters p = cdf_mppi::planning::pandaParameters();
  p.update.temperature = temperature;
  p.update.covarianceFloor = floor;
  return p;
}

/// A one-step method's name: cdf_mppi, then any of _paper (Table
/// `tab:hyper7d` exactly: beta = 1, no covariance floor), _safe (the barrier),
/// _escape (deadlock escape), _arrive (slowing on arrival), _guided (a
/// planned guide out of deadlocks, GuidedMppi), _spheres (balls with their
/// radii), in order.
struct OneStepVariant {
  bool known = false, paper = false, safe = false, escape = false, arrive = false, guided = false,
       spheres = false;
};

OneStepVariant oneStepVariant(std::string name) {
  OneStepVariant v;
  const std::string base = "cdf_mppi";
  if (name.compare(0, base.size(), base) != 0) return v;
  name.erase(0, base.size());
  for (auto [flag, token] : {std::pair{&v.paper, "_paper"},
                             {&v.safe, "_safe"},
                             {&v.escape, "_escape"},
                             {&v.arrive, "_arrive"},
                             {&v.guided, "_guided"},
                             {&v.spheres, "_spheres"}}) {
    const std::string t = token;
    if (name.compare(0, t.size(), t) == 0) *flag = true, name.erase(0, t.size());
  }
  v.known = name.empty();
  return v;
}

/// What a method sees: the obstacle field (ball centres, or the balls with
/// their radii for `_spheres` methods) and the robot's own field (its self
/// pairs, including the base), as separate fields so that the nearest of one
/// does not hide the other.
DistanceFields fieldsFor(const std::string& method, const Setup& s, const Scene& scene) {
  std::vector<Sphere> balls = scene.spheres();
  if (!oneStepVariant(method).spheres)
    for (Sphere& b : balls)
      b.radius = 0.0;
  ContactLibraryCdf::Options options;
  options.refreshSteps = s.refreshSteps;
  options.giveUpMargin = s.giveUpMargin;
  ContactLibraryCdf::Options self = options;
  self.selfPairs = s.selfPairs;
  return {std::make_shared<ContactLibraryCdf>(s.robot, s.library, balls, options),
          std::make_shared<ContactLibraryCdf>(s.robot, s.library, std::vector<Sphere>{}, self)};
}

std::unique_ptr<CollisionChecker> makeJudge(const Setup& s) {
  CollisionChecker::Options options;
  options.srdfPath = s.srdf;
  return std::make_unique<CollisionChecker>(s.robot, options);
}

std::unique_ptr<Controller> makeController(const std::string& method, const Setup& s,
                                           const Scene& scene, const DistanceFields& fields) {
  const Eigen::VectorXd lo = s.robot->lowerLimits(), hi = s.robot->upperLimits();
  if (const OneStepVariant v = oneStepVariant(method); v.known) {
    OneStepMppi::Parameters p =
        v.paper ? pandaOneStep(1.0, 0.0) : pandaOneStep(s.temperature, s.covarianceFloor);
    if (v.safe) {
      p.safetyRate = s.extensions.safetyRate;
      p.safetyMargin = s.extensions.safetyMargin;
    }
    if (v.escape) p.escapeWindow = s.extensions.escapeWindow;
    if (v.arrive) p.goalGain = s.extensions.goalGain;
    if (v.guided) {  // the guide's planner has a checker of its own, like OMPL's in ompl_bench
      std::shared_ptr<CollisionChecker> checker = makeJudge(s);
      checker->setObstacles(scene.collisionShapes());
      return std::make_unique<cdf_mppi::planning::GuidedMppi>(
          fields, lo, hi, p, cdf_mppi::planning::GuidedMppi::Parameters(),
          [checker](const Eigen::VectorXd& q) { return !checker->inCollision(q); });
    }
    return std::make_unique<OneStepMppi>(fields, lo, hi, p);
  }
  if (method == "mppi_original" || method == "mppi_original_code_stay") {
    HorizonMppi::Parameters p;
    p.maxVelocity = 2.7;
    if (method == "mppi_original_code_stay") p.stayTimesGoal = true, p.stayCap = 10.0;
    // Its collision cost sums depths: one field with the balls and the self
    // pairs places the robot once per predicted state.
    const auto& obstacles = static_cast<const ContactLibraryCdf&>(*fields.front());
    ContactLibraryCdf::Options both;
    both.selfPairs = s.selfPairs;
    return std::make_unique<HorizonMppi>(DistanceFields{std::make_shared<ContactLibraryCdf>(
                                             s.robot, s.library, obstacles.obstacles(), both)},
                                         lo, hi, p);
  }
  if (method == "qp_ipopt") {
    CdfQp::Parameters p;
    p.trackingWeights.resize(7);
    p.trackingWeights << 150, 190, 80, 70, 70, 90, 100;
    p.effortWeights = Eigen::VectorXd::Constant(7, 0.01);
    p.maxVelocity = 2.7;
    return std::make_unique<CdfQp>(fields.front(), lo, hi, p);  // the paper's QP: obstacles
  }
  throw Error("unknown method '" + method +
              "' (cdf_mppi[_safe][_escape][_arrive][_guided][_spheres], qp_ipopt, mppi_original, "
              "mppi_original_code_stay)");
}

/// One line per printed state: the distance to the goal, what the method's
/// fields (obstacles, self) say there, and q; the goal's own line first, since
/// a goal close to an obstacle is what a barrier holds the arm off.
void printReplay(const std::vector<Eigen::VectorXd>& trajectory, const Eigen::VectorXd& goal,
                 const DistanceFields& fields, int every) {
  const auto print = [&](const char* label, const Eigen::VectorXd& q) {
    std::printf("  %s  to goal %.3f rad  field", label, (goal - q).norm());
    for (const auto& field : fields) {
      const FieldValue v = field->nearest(q);
      std::printf(" %+.3f (link %d)", v.distance, v.link);
    }
    std::printf("  q =");
    for (Eigen::Index j = 0; j < q.size(); ++j)
      std::printf(" %+.3f", q[j]);
    std::printf("\n");
  };
  print("goal     ", goal);
  char label[32];
  for (std::size_t t = 0; t < trajectory.size(); t += every) {
    std::snprintf(label, sizeof label, "step %4zu", t);
    print(label, trajectory[t]);
  }
}

ScenarioTrial makeTrial(const Setup& s, CollisionChecker& judge, std::size_t index) {
  return s.scenario == 1 ? pandaScenario1Trial(judge, s.seed, index)
                         : pandaScenario2Trial(judge, s.seed, index);
}

}  // namespace

int main(int argc, char** argv) {
  int trials = 100, threads = 2, replay = -1, horizonTrials = 20, printEvery = 20;
  std::string json, methods, libraryPath;
  Setup setup;
  EpisodeOptions options;
  options.goalTolerance = 0.03;
  options.maxSteps = 1000;
  po::options_description desc("bench_panda options");
  desc.add_options()("help", "show this help")(
      "scenario", po::value(&setup.scenario)->default_value(1), "1 (cross) or 2 (walls and ring)")(
      "trials", po::value(&trials)->default_value(100), "trials")(
      "seed", po::value(&setup.seed)->default_value(1), "seed of the scenes, starts and goals")(
      "json", po::value(&json), "write the report to this file")(
      "methods",
      po::value(&methods)->default_value(
          "cdf_mppi_paper,cdf_mppi,cdf_mppi_spheres,cdf_mppi_safe_spheres,cdf_mppi_safe_arrive_"
          "spheres,"
          "cdf_mppi_safe_escape_arrive_spheres,cdf_mppi_safe_arrive_guided_spheres,qp_ipopt,"
          "mppi_original"),
      "comma-separated methods")("temperature", po::value(&setup.temperature)->default_value(0.03),
                                 "beta of cdf_mppi")(
      "covariance-floor", po::value(&setup.covarianceFloor)->default_value(1e-3),
      "added to cdf_mppi's covariance each step")(
      "safety-rate",
      po::value(&setup.extensions.safetyRate)->default_value(setup.extensions.safetyRate),
      "kappa (1/s) of the barrier of the _safe methods")(
      "safety-margin",
      po::value(&setup.extensions.safetyMargin)->default_value(setup.extensions.safetyMargin),
      "field value (rad) below which a ball or pair is in the barrier of the _safe methods")(
      "escape-window",
      po::value(&setup.extensions.escapeWindow)->default_value(setup.extensions.escapeWindow),
      "steps of the progress window and of an escape, _escape methods")(
      "goal-gain", po::value(&setup.extensions.goalGain)->default_value(setup.extensions.goalGain),
      "k (1/s) of the speed cap k |q_f - q| of the _arrive methods")(
      "refresh-steps", po::value(&setup.refreshSteps)->default_value(10),
      "queries between full searches of a remembered contact (0: always full)")(
      "give-up-margin", po::value(&setup.giveUpMargin)->default_value(setup.giveUpMargin),
      "rad past what a field query needs at which a projection from q stops (inf: never)")(
      "max-steps", po::value(&options.maxSteps)->default_value(1000), "step limit per trial")(
      "library", po::value(&libraryPath)->default_value("cache/panda_full.cdflib"),
      "contact library (built there if missing or stale)")(
      "horizon-trials", po::value(&horizonTrials)->default_value(20),
      "the horizon MPPI runs on the first this many trials only (it is some 50 times slower)")(
      "threads", po::value(&threads)->default_value(2), "worker threads or processes")(
      "trial", po::value(&replay), "run only this trial index, printing its states")(
      "print-every", po::value(&printEvery)->default_value(20),
      "with --trial: print every this many states");
  try {
    const std::optional<po::variables_map> vm = bench::parseCommandLine(argc, argv, desc);
    if (!vm) return 0;  // --help
    if (setup.scenario != 1 && setup.scenario != 2) throw Error("--scenario must be 1 or 2");
    if (trials < 1) throw Error("--trials must be at least 1");
    if (printEvery < 1) throw Error("--print-every must be at least 1");
    ::ompl::msg::setLogLevel(::ompl::msg::LOG_WARN);  // the guide's planner would narrate
    setup.robot = std::make_shared<const RobotModel>(bench::loadRobot("panda"));
    setup.srdf = dataPath("robots/panda/panda.srdf");
    setup.library = bench::cachedLibrary(*setup.robot, libraryPath, "full", threads);

    // Draw the trials once: every method sees the same scenes, starts and goals.
    std::vector<ScenarioTrial> scenario;
    {
      const auto judge = makeJudge(setup);
      setup.selfPairs = judge->selfCollisionPairs();
      for (int i = 0; i < trials; ++i)
        scenario.push_back(makeTrial(setup, *judge, i));
    }
    std::vector<std::size_t> indices;
    for (int i = 0; i < trials; ++i)
      indices.push_back(i);
    if (replay >= 0) {
      if (replay >= trials) throw Error("--trial must be below --trials");
      indices = {static_cast<std::size_t>(replay)};
      options.recordTrajectory = true;
      threads = 1;
    }

    std::vector<bench::MethodReport> reports;
    std::vector<std::vector<std::uint64_t>> methodSeeds;  // per method, its trials' seeds
    const std::vector<std::size_t> allIndices = indices;
    for (const std::string& method : bench::splitList(methods)) {
      indices = allIndices;
      if (method.rfind("mppi_original", 0) == 0 && replay < 0 &&
          static_cast<int>(indices.size()) > horizonTrials)
        indices.resize(std::max(1, horizonTrials));
      makeController(method, setup, scenario[0].scene,
                     fieldsFor(method, setup, scenario[0].scene));  // names first
      const auto makeWorker = [&]() -> bench::TrialFunction {
        std::shared_ptr<CollisionChecker> judge = makeJudge(setup);
        return [=, &scenario, &indices, &options](std::size_t k) {
          const ScenarioTrial& t = scenario[indices[k]];
          const auto controller =
              makeController(method, setup, t.scene, fieldsFor(method, setup, t.scene));
          judge->setObstacles(t.scene.collisionShapes());
          return bench::runTrial(*controller, *judge, {t.start, t.goal, t.seed}, options);
        };
      };
      reports.push_back(
          bench::runMethod(method, makeWorker, indices.size(), {threads, method == "qp_ipopt"}));
      std::vector<std::uint64_t> seeds;
      for (std::size_t i : indices)
        seeds.push_back(scenario[i].seed);
      methodSeeds.push_back(seeds);
      if (replay >= 0) {
        const EpisodeResult& r = reports.back().outcomes[0].result;
        std::printf("%s: %s after %d steps, path %.3f rad %s\n", method.c_str(),
                    toString(r.outcome), r.steps, r.pathLength,
                    reports.back().outcomes[0].contact.c_str());
        printReplay(r.trajectory, scenario[replay].goal,
                    fieldsFor(method, setup, scenario[replay].scene), printEvery);
      }
    }
    std::printf(
        "\nPanda scenario %d, %d trials (mppi_original: the first %d), seed %llu, step "
        "limit %d:\n",
        setup.scenario, trials, std::min(trials, horizonTrials),
        static_cast<unsigned long long>(setup.seed), options.maxSteps);
    bench::printTable(reports);
    double oneStep = 0.0, horizon = 0.0;
    for (const auto& r : reports) {
      if (r.name == "cdf_mppi") oneStep = r.hzMean();
      if (r.name == "mppi_original") horizon = r.hzMean();
    }
    if (oneStep > 0 && horizon > 0)
      std::printf("control rate cdf_mppi / mppi_original: %.1fx\n", oneStep / horizon);
    std::printf(
        "paper (Table 2): scenario 1 MPPI (Ours) 100%% / 4.57 / 776 Hz, QP 13%% / 4.30; "
        "scenario 2 MPPI (Ours) 86%% / 7.85 / 718 Hz, QP 14%% / 6.74 (desktop GPU)\n");
    if (!json.empty()) {
      nlohmann::json report = {{"benchmark", "panda_scenario_" + std::to_string(setup.scenario)},
                               {"trials", trials},
                               {"seed", setup.seed},
                               {"max_steps", options.maxSteps},
                               {"goal_tolerance", options.goalTolerance},
                               {"check_resolution", options.checkResolution},
                               {"cdf_mppi_temperature", setup.temperature},
                               {"library", libraryPath},
                               {"methods", nlohmann::json::array()}};
      if (oneStep > 0 && horizon > 0)
        report["hz_ratio_cdf_mppi_to_mppi_original"] = oneStep / horizon;
      for (std::size_t m = 0; m < reports.size(); ++m) {
        nlohmann::json j = reports[m].toJson(methodSeeds[m]);
        j["trials"] = reports[m].outcomes.size();
        report["methods"].push_back(j);
      }
      bench::writeJson(json, report);
    }
  } catch (const std::exception& e) {
    std::cerr << "bench_panda: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
