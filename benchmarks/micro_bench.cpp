// micro_bench: where a control step's time goes (Google Benchmark), and how
// it grows with the number of obstacle points.
//
//   build/bin/micro_bench [--benchmark_filter=Step] [--benchmark_repetitions=5]
//   build/bin/micro_bench --json FILE [--max-points 1000000]
//
// The first form times the field query (cold: a fresh configuration and no
// memory; warm: successive states of an episode with the field's memory), one
// control step of cdf_mppi on Panda scenarios 1 and 2 (as bench_panda runs it:
// the balls' centres and the robot's own field), of its barrier variant, of
// the two-link robot, and the step's pieces (sampling, cost, update, the
// barrier's projection). The second writes the scaling table instead: rows
// {points, us_per_step, field_us} for 10^3 .. max-points obstacle points on
// the surfaces of scenario 2's balls and of a table, and a table "floors":
// scenario 2 on a floor of 1, 4 and 100 m a side. The Panda uses
// cache/panda_full.cdflib (built there when missing), as bench_panda does.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <iostream>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "ProgramSupport.h"
#include "TrialRunner.h"
#include "cdf_mppi/cdf/CapsuleModel.h"
#include "cdf_mppi/cdf/ContactLibraryCdf.h"
#include "cdf_mppi/control/ControlBarrier.h"
#include "cdf_mppi/control/OneStepMppi.h"
#include "cdf_mppi/experiments/ProblemFactory.h"
#include "cdf_mppi/experiments/Scenarios.h"

using namespace cdf_mppi;
namespace co = cdf_mppi::planning;

namespace {

const char* const kLibrary = "cache/panda_full.cdflib";

/// The Panda's library, loaded once.
const std::shared_ptr<const ContactLibrary>& pandaLibrary() {
  static const std::shared_ptr<const ContactLibrary> library = [] {
    const RobotModel robot = bench::loadRobot("panda");
    return bench::cachedLibrary(robot, kLibrary, "full", 2);
  }();
  return library;
}

/// A problem as bench_panda's cdf_mppi sees it: the obstacle field of the
/// given points and the robot's own field.
struct Setup {
  co::Problem problem;
  DistanceFields fields;
  OneStepMppi::Parameters parameters;
};

/// `cellSize`: ContactLibraryCdf::Options's (infinite: every ball at every query).
DistanceFields pandaFields(const co::Problem& problem, std::vector<Sphere> points,
                           double cellSize = ContactLibraryCdf::Options().cellSize,
                           std::vector<FieldSolid> solids = {}) {
  const std::shared_ptr<const ContactLibrary>& library = pandaLibrary();
  ContactLibraryCdf::Options self, obstacles;
  self.selfPairs = problem.makeChecker()->selfCollisionPairs();
  obstacles.cellSize = cellSize;
  return {std::make_shared<ContactLibraryCdf>(problem.robot, library, std::move(points),
                                              std::move(solids), obstacles),
          std::make_shared<ContactLibraryCdf>(problem.robot, library, std::vector<Sphere>{}, self)};
}

std::vector<Sphere> centres(const Scene& scene) {
  std::vector<Sphere> balls = scene.spheres();
  for (Sphere& b : balls)
    b.radius = 0.0;
  return balls;
}

Setup pandaSetup(int scenario) {
  co::ProblemOptions options;
  options.library = pandaLibrary();
  Setup s{co::pandaProblem(scenario, 0, options), {}, co::pandaParameters()};
  s.fields = pandaFields(s.problem, centres(s.problem.scene));
  return s;
}

const Setup& panda(int scenario) {
  static const Setup s1 = pandaSetup(1), s2 = pandaSetup(2);
  return scenario == 1 ? s1 : s2;
}

const Setup& twoLink() {
  static const Setup s = [] {
    co::Problem problem = co::twoLinkProblem();
    return Setup{problem, problem.fields, problem.parameters};
  }();
  return s;
}

/// Configurations uniform in the joint limits, the same for every run.
std::vector<Eigen::VectorXd> randomConfigurations(const RobotModel& robot, int count) {
  std::mt19937_64 rng(7);
  std::vector<Eigen::VectorXd> qs;
  for (int i = 0; i < count; ++i) {
    Eigen::VectorXd q(robot.dof());
    for (Eigen::Index j = 0; j < q.size(); ++j)
      q[j] = std::uniform_real_distribution<double>(robot.lowerLimits()[j],
                                                    robot.upperLimits()[j])(rng);
    qs.push_back(q);
  }
  return qs;
}

/// Control steps of one controller from the problem's start, restarting the
/// episode (same seed) at the goal or after `episodeSteps`, so that every
/// run times the same sequence of states.
class SteppedEpisode {
 public:
  SteppedEpisode(const Setup& s, const OneStepMppi::Parameters& p, int episodeSteps = 300)
      : setup_(s),
        controller_(s.fields, s.problem.robot->lowerLimits(), s.problem.robot->upperLimits(), p),
        episodeSteps_(episodeSteps) {
    restart();
  }
  void step() {
    controller_.step(q_, next_);
    q_.swap(next_);
    if (++steps_ == episodeSteps_ || (q_ - setup_.problem.goal).norm() < 0.03) restart();
  }
  const Eigen::VectorXd& state() const { return q_; }
  OneStepMppi& controller() { return controller_; }

 private:
  void restart() {
    controller_.reset(setup_.problem.start, setup_.problem.goal, 1);
    q_ = setup_.problem.start;
    steps_ = 0;
  }
  const Setup& setup_;
  OneStepMppi controller_;
  Eigen::VectorXd q_, next_;
  int episodeSteps_, steps_ = 0;
};

/// The states an episode of the controller with `p` visits.
std::vector<Eigen::VectorXd> episodeStates(const Setup& s, const OneStepMppi::Parameters& p,
                                           int count) {
  SteppedEpisode episode(s, p, count);
  std::vector<Eigen::VectorXd> states;
  for (int i = 0; i < count; ++i) {
    states.push_back(episode.state());
    episode.step();
  }
  return states;
}

void FieldQueryCold(benchmark::State& state, const Setup& s) {
  const auto qs = randomConfigurations(*s.problem.robot, 256);
  const DistanceField& field = *s.fields.front();
  FieldWorkspace ws = field.makeWorkspace();
  FieldValue value;
  std::size_t i = 0;
  for (auto _ : state) {
    field.nearest(qs[i++ % qs.size()], ws, value);
    benchmark::DoNotOptimize(value.distance);
  }
}

void FieldQueryWarm(benchmark::State& state, const Setup& s) {
  const auto qs = episodeStates(s, s.parameters, 300);
  const DistanceField& field = *s.fields.front();
  FieldWorkspace ws = field.makeWorkspace();
  FieldValue value;
  std::size_t i = 0;
  for (auto _ : state) {
    if (i % qs.size() == 0) ws.forget();  // the episode starts again
    field.track(qs[i++ % qs.size()], ws, value);
    benchmark::DoNotOptimize(value.distance);
  }
}

void Step(benchmark::State& state, const Setup& s, double safetyRate) {
  OneStepMppi::Parameters p = s.parameters;
  p.safetyRate = safetyRate;
  SteppedEpisode episode(s, p);
  for (auto _ : state)
    episode.step();
  state.SetItemsProcessed(state.iterations());
}

/// The step's pieces on one state of the episode (its 50th).
struct Pieces {
  Eigen::VectorXd q, toGoal;
  std::vector<FieldValue> values;
  Eigen::MatrixXd samples;
  Eigen::VectorXd costs, weights;
  GaussianPolicy policy;
  NormalSampler rng;
  OneStepMppi::Parameters parameters;

  explicit Pieces(const Setup& s) : parameters(s.parameters) {
    SteppedEpisode episode(s, s.parameters);
    for (int i = 0; i < 50; ++i)
      episode.step();
    q = episode.state();
    toGoal = s.problem.goal - q;
    policy = episode.controller().policy();
    for (const auto& field : s.fields)
      values.push_back(field->nearest(q));
    samples.resize(q.size(), parameters.samples);
    policy.sample(rng, parameters.maxVelocity, samples);
    parameters.cost.score(samples, toGoal, values, costs);
    GaussianPolicy::weightsFromCosts(costs, parameters.update.temperature, weights);
  }
};

void Sampling(benchmark::State& state, const Setup& s) {
  Pieces p(s);
  for (auto _ : state) {
    p.policy.sample(p.rng, p.parameters.maxVelocity, p.samples);
    benchmark::DoNotOptimize(p.samples.data());
  }
}

void Cost(benchmark::State& state, const Setup& s) {
  Pieces p(s);
  for (auto _ : state) {
    p.parameters.cost.score(p.samples, p.toGoal, p.values, p.costs);
    benchmark::DoNotOptimize(p.costs.data());
  }
}

void Update(benchmark::State& state, const Setup& s) {
  Pieces p(s);
  // The update's arithmetic does not depend on the policy it starts from, so
  // the policy is not restored between iterations (restoring it, or pausing
  // the clock to, cost more than the update).
  for (auto _ : state) {
    GaussianPolicy::weightsFromCosts(p.costs, p.parameters.update.temperature, p.weights);
    benchmark::DoNotOptimize(p.policy.update(p.samples, p.weights, p.parameters.update).data());
  }
}

/// What the barrier adds to a step, along the barrier variant's own episode:
/// ControlBarrier's half-spaces (trackWithin after the step's track() at the
/// same state, as the controller calls them; the track() is not timed) and
/// the projection of the straight motion to the goal onto them. `constraints`: the mean number of
/// half-spaces.
void BarrierProjection(benchmark::State& state, const Setup& s) {
  OneStepMppi::Parameters parameters = s.parameters;
  parameters.safetyRate = co::withExtensions({}).safetyRate;
  const auto qs = episodeStates(s, parameters, 300);
  const Eigen::VectorXd lower = s.problem.robot->lowerLimits(),
                        upper = s.problem.robot->upperLimits();
  std::vector<FieldWorkspace> workspaces = makeWorkspaces(s.fields);
  // The controller lowers delta to half the goal's clearance where that is less.
  const std::vector<double> deltas(s.fields.size(), parameters.safetyDistance);
  FieldValue tracked;
  ControlBarrier barrier;
  Eigen::VectorXd control;
  std::size_t i = 0, constraints = 0;
  for (auto _ : state) {
    const Eigen::VectorXd& q = qs[i++ % qs.size()];
    state.PauseTiming();
    for (std::size_t k = 0; k < s.fields.size(); ++k) {
      if (i % qs.size() == 1) workspaces[k].forget();  // the episode starts again
      s.fields[k]->track(q, workspaces[k], tracked);
    }
    state.ResumeTiming();
    barrier.constrain(s.fields, workspaces, q, parameters.safetyRate, parameters.safetyMargin,
                      deltas);
    constraints += barrier.halfSpaces();
    barrier.limit(q, lower, upper, parameters.timeStep);
    control = (s.problem.goal - q).normalized() * parameters.maxVelocity;
    barrier.project(control);
    benchmark::DoNotOptimize(control.data());
  }
  state.counters["constraints"] =
      static_cast<double>(constraints) / static_cast<double>(std::max<std::size_t>(i, 1));
}

void registerBenchmarks() {
  // Each problem is built on first use, by the benchmarks that ask for it.
  using Run = std::function<void(benchmark::State&)>;
  const std::pair<const char*, Run> runs[] = {
      {"FieldQueryCold/panda_s1", [](benchmark::State& st) { FieldQueryCold(st, panda(1)); }},
      {"FieldQueryCold/panda_s2", [](benchmark::State& st) { FieldQueryCold(st, panda(2)); }},
      {"FieldQueryWarm/panda_s1", [](benchmark::State& st) { FieldQueryWarm(st, panda(1)); }},
      {"FieldQueryWarm/panda_s2", [](benchmark::State& st) { FieldQueryWarm(st, panda(2)); }},
      {"Step/panda_s1", [](benchmark::State& st) { Step(st, panda(1), 0.0); }},
      {"Step/panda_s2", [](benchmark::State& st) { Step(st, panda(2), 0.0); }},
      {"StepBarrier/panda_s2",
       [](benchmark::State& st) { Step(st, panda(2), co::withExtensions({}).safetyRate); }},
      {"Step/two_link", [](benchmark::State& st) { Step(st, twoLink(), 0.0); }},
      {"Sampling/panda_s2", [](benchmark::State& st) { Sampling(st, panda(2)); }},
      {"Cost/panda_s2", [](benchmark::State& st) { Cost(st, panda(2)); }},
      {"Update/panda_s2", [](benchmark::State& st) { Update(st, panda(2)); }},
      {"Sampling/two_link", [](benchmark::State& st) { Sampling(st, twoLink()); }},
      {"Cost/two_link", [](benchmark::State& st) { Cost(st, twoLink()); }},
      {"Update/two_link", [](benchmark::State& st) { Update(st, twoLink()); }},
      {"BarrierProjection/panda_s2", [](benchmark::State& st) { BarrierProjection(st, panda(2)); }},
  };
  for (const auto& [name, run] : runs)
    benchmark::RegisterBenchmark(name, run)->Unit(benchmark::kMicrosecond);
}

// ---- The scaling table -------------------------------------------------

/// `count` points spread evenly over a sphere (a Fibonacci lattice).
void sphereSurface(const Sphere& ball, int count, std::vector<Sphere>& out) {
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  for (int k = 0; k < count; ++k) {
    const double z = 1.0 - 2.0 * (k + 0.5) / count, r = std::sqrt(1.0 - z * z);
    const Eigen::Vector3d direction(r * std::cos(golden * k), r * std::sin(golden * k), z);
    out.push_back({ball.centre + ball.radius * direction, 0.0, 0});
  }
}

/// About `points` obstacle points: half on the surfaces of scenario 2's
/// balls (in proportion to their areas), half on a grid over a table top in
/// front of the robot (0.4 x 0.8 m at x = 0.3 .. 0.7, z = 0.1).
std::vector<Sphere> scalingPoints(const Scene& scene, long points) {
  std::vector<Sphere> out;
  const std::vector<Sphere> balls = scene.spheres();
  double area = 0.0;
  for (const Sphere& b : balls)
    area += b.radius * b.radius;
  for (const Sphere& b : balls)
    sphereSurface(
        b, std::max(1, static_cast<int>(std::lround(points / 2.0 * b.radius * b.radius / area))),
        out);
  const int side = std::max(1, static_cast<int>(std::lround(std::sqrt(points / 2.0 / 2.0))));
  for (int i = 0; i < side; ++i)
    for (int j = 0; j < 2 * side; ++j)
      out.push_back(
          {Eigen::Vector3d(0.3 + 0.4 * (i + 0.5) / side, -0.4 + 0.8 * (j + 0.5) / (2 * side), 0.1),
           0.0, 0});
  return out;
}

template <typename F>
double medianMicroseconds(int repetitions, F&& f) {
  std::vector<double> times;
  for (int r = 0; r < repetitions; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    times.push_back(
        std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
  }
  std::nth_element(times.begin(), times.begin() + times.size() / 2, times.end());
  return times[times.size() / 2];
}

/// The mean step over the first steps of the setup's episode (at least 20
/// steps and 1 s) and the median cold field query at its start (us).
std::pair<double, double> stepAndQuery(const Setup& s) {
  SteppedEpisode episode(s, s.parameters);
  int steps = 0;
  const auto t0 = std::chrono::steady_clock::now();
  double elapsed = 0.0;
  while (steps < 20 || (elapsed < 1e6 && steps < 300)) {
    episode.step();
    ++steps;
    elapsed =
        std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
  }
  const DistanceField& field = *s.fields.front();
  FieldWorkspace ws = field.makeWorkspace();
  FieldValue value;
  const double fieldUs = medianMicroseconds(5, [&] { field.nearest(s.problem.start, ws, value); });
  return {elapsed / steps, fieldUs};
}

/// Scenario 2's trial 0 on a floor (a 2 cm slab whose top is 1 mm below the
/// base) of 1 m, 4 m and 100 m a side, its balls made as the problems make
/// them (Scene::spheres within the robot's reach, 2 cm); beside each, the
/// same with every ball's clearance at every query (one cell): what the
/// cells save; and the floor as one box term (Scene::fieldObstacles, what
/// the problems give the field): what a box's own distance saves, in the
/// same run.
nlohmann::json floorTable() {
  const Setup& s = panda(2);
  nlohmann::json rows = nlohmann::json::array();
  std::printf("\n%10s %10s %14s %12s %18s %16s %10s %10s\n", "floor_m", "balls", "us_per_step",
              "field_us", "every_ball_step", "every_ball_field", "box_step", "box_field");
  for (double side : {1.0, 4.0, 100.0}) {
    Obstacle floor;
    floor.id = "floor";
    floor.type = Obstacle::Type::Box;
    floor.size = Eigen::Vector3d(side, side, 0.02);
    floor.pose.translation() = Eigen::Vector3d(0, 0, -0.011);
    std::vector<Sphere> points =
        Scene({floor}).spheres(Scene::kSpacing, Scene::kMaxSpheres, fieldReach(*s.problem.robot));
    const std::vector<Sphere> balls = centres(s.problem.scene);
    points.insert(points.end(), balls.begin(), balls.end());
    const Setup floored{s.problem, pandaFields(s.problem, points), s.parameters};
    const Setup plain{s.problem,
                      pandaFields(s.problem, points, std::numeric_limits<double>::infinity()),
                      s.parameters};
    FieldObstacles whole = Scene({floor}).fieldObstacles(Scene::kSpacing, Scene::kMaxSpheres,
                                                         fieldReach(*s.problem.robot));
    const Setup boxed{s.problem,
                      pandaFields(s.problem, balls, ContactLibraryCdf::Options().cellSize,
                                  std::move(whole.solids)),
                      s.parameters};
    const long count = static_cast<long>(points.size());
    const auto [perStep, fieldUs] = stepAndQuery(floored);
    const auto [plainStep, plainField] = stepAndQuery(plain);
    const auto [boxStep, boxField] = stepAndQuery(boxed);
    std::printf("%10.0f %10ld %14.1f %12.1f %18.1f %16.1f %10.1f %10.1f\n", side, count, perStep,
                fieldUs, plainStep, plainField, boxStep, boxField);
    std::fflush(stdout);
    rows.push_back({{"floor_m", side},
                    {"balls", count},
                    {"us_per_step", perStep},
                    {"field_us", fieldUs},
                    {"every_ball_us_per_step", plainStep},
                    {"every_ball_field_us", plainField},
                    {"box_us_per_step", boxStep},
                    {"box_field_us", boxField}});
  }
  return rows;
}

/// One row per decade of points on scenario 2's trial 0 (stepAndQuery), and
/// the floor table.
int writeScalingTable(const std::string& path, long maxPoints) {
  const Setup& s = panda(2);
  nlohmann::json rows = nlohmann::json::array();
  std::printf("%10s %14s %12s\n", "points", "us_per_step", "field_us");
  for (long points = 1000; points <= maxPoints; points *= 10) {
    Setup scaled{s.problem, pandaFields(s.problem, scalingPoints(s.problem.scene, points)),
                 s.parameters};
    const long actual = static_cast<long>(scaled.fields.front()->obstacles().size());
    const auto [perStep, fieldUs] = stepAndQuery(scaled);
    std::printf("%10ld %14.1f %12.1f\n", actual, perStep, fieldUs);
    std::fflush(stdout);
    rows.push_back({{"points", actual}, {"us_per_step", perStep}, {"field_us", fieldUs}});
  }
  bench::writeJson(path, {{"benchmark", "micro_bench scaling"},
                          {"scene", "panda scenario 2 trial 0: ball surfaces and a table"},
                          {"rows", rows},
                          {"floors", floorTable()}});
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::string json;
  long maxPoints = 1000000;
  std::vector<char*> rest;
  for (int i = 0; i < argc; ++i) {
    if (i + 1 < argc && std::strcmp(argv[i], "--json") == 0) {
      json = argv[++i];
    } else if (i + 1 < argc && std::strcmp(argv[i], "--max-points") == 0) {
      maxPoints = std::stol(argv[++i]);
    } else {
      rest.push_back(argv[i]);
    }
  }
  try {
    if (!json.empty()) return writeScalingTable(json, maxPoints);
    int count = static_cast<int>(rest.size());
    benchmark::Initialize(&count, rest.data());
    registerBenchmarks();
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
  } catch (const std::exception& e) {
    std::cerr << "micro_bench: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
