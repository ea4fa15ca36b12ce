// plot_scene: a picture of one trial of the Panda scenarios, as an SVG.
//
// Three orthographic views (top, front, side) of the obstacle balls and of the
// robot at the trial's start and goal, each drawn as the capsules that cover
// its links (linkCapsules): the geometry the distance fields see. Shapes are
// painted far to near in each view; the robots and balls are translucent so
// that what lies behind them stays visible.
#include <algorithm>
#include <boost/program_options.hpp>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <tuple>

#include "ProgramSupport.h"
#include "SvgCanvas.h"
#include "cdf_mppi/DataPath.h"
#include "cdf_mppi/Error.h"
#include "cdf_mppi/cdf/CapsuleModel.h"
#include "cdf_mppi/experiments/Scenarios.h"

using namespace cdf_mppi;
using bench::SvgCanvas;
namespace po = boost::program_options;

namespace {

const char* kStartColour = "#1f77b4";
const char* kGoalColour = "#e8590c";

/// A view of the workspace along one axis: `right` and `up` span the
/// picture; right x up points towards the viewer.
struct View {
  const char* title;
  Eigen::Vector3d right, up;
  const char *rightLabel, *upLabel;

  Eigen::Vector2d project(const Eigen::Vector3d& p) const { return {right.dot(p), up.dot(p)}; }
  double depth(const Eigen::Vector3d& p) const { return right.cross(up).dot(p); }
};

const View kViews[] = {
    {"Top (from +z)", Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), "x (m)", "y (m)"},
    {"Front (from +x)", Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ(), "y (m)", "z (m)"},
    {"Side (from \u2212y)", Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitZ(), "x (m)", "z (m)"}};

/// Something to draw: a capsule (a ball when a == b) in the base frame.
struct Solid {
  Eigen::Vector3d a, b;
  double radius;
  SvgCanvas::Style style;  // its width is set per view, from the radius
};

SvgCanvas::Style solidStyle(const char* colour, const char* outline, double opacity) {
  SvgCanvas::Style s;
  s.stroke = colour;
  s.halo = outline;  // separates overlapping capsules of one colour
  s.round = true;
  s.opacity = opacity;
  return s;
}

/// The robot's capsules at q, in the base frame.
std::vector<Solid> robotSolids(const RobotModel& robot, const Eigen::VectorXd& q,
                               const SvgCanvas::Style& style) {
  const std::vector<Eigen::Isometry3d> poses = robot.forwardKinematics(q);
  std::vector<Solid> out;
  for (std::size_t link = 0; link < robot.links().size(); ++link)
    for (const Capsule& c : linkCapsules(robot, static_cast<int>(link)))
      out.push_back({poses[link] * c.a, poses[link] * c.b, c.radius, style});
  return out;
}

std::vector<Solid> obstacleSolids(const Scene& scene) {
  const SvgCanvas::Style style = solidStyle("#8c8c8c", "#3a3a3a", 0.55);
  std::vector<Solid> out;
  for (const Sphere& s : scene.spheres())
    out.push_back({s.centre, s.centre, s.radius, style});
  return out;
}

/// The smallest box (base frame) that holds every solid, with a margin.
Eigen::AlignedBox3d bounds(const std::vector<Solid>& solids) {
  Eigen::AlignedBox3d box;
  for (const Solid& s : solids)
    for (const Eigen::Vector3d& end : {s.a, s.b}) {
      box.extend(end - Eigen::Vector3d::Constant(s.radius));
      box.extend(end + Eigen::Vector3d::Constant(s.radius));
    }
  box.min() -= Eigen::Vector3d::Constant(0.05);
  box.max() += Eigen::Vector3d::Constant(0.05);
  return box;
}

/// The view's panel at canvas point (left, top), `scale` px per metre.
SvgCanvas::Panel viewPanel(const View& view, const Eigen::AlignedBox3d& box, double left,
                           double top, double scale) {
  const Eigen::Vector2d lo(view.right.dot(box.min()), view.up.dot(box.min()));
  const Eigen::Vector2d hi(view.right.dot(box.max()), view.up.dot(box.max()));
  return {left,   top,   scale * (hi.x() - lo.x()), scale * (hi.y() - lo.y()), lo.x(), hi.x(),
          lo.y(), hi.y()};
}

/// Every solid as a thick round-capped segment (2 r wide), far to near.
void drawView(SvgCanvas& canvas, const SvgCanvas::Panel& panel, const View& view,
              std::vector<Solid> solids) {
  std::sort(solids.begin(), solids.end(), [&](const Solid& x, const Solid& y) {
    return view.depth(x.a + x.b) < view.depth(y.a + y.b);
  });
  SvgCanvas::Style floor;
  floor.stroke = "#999999";
  floor.dash = "5 4";
  if (view.up.z() > 0.5)  // a side view: the floor the robot stands on
    canvas.line(panel, {panel.xMin, 0}, {panel.xMax, 0}, floor);
  for (const Solid& s : solids) {
    SvgCanvas::Style style = s.style;
    style.width = 2 * s.radius * panel.pixelsPerUnitX();
    canvas.line(panel, view.project(s.a), view.project(s.b), style);
  }
  canvas.frame(panel);
  const auto ticks = [](double lo, double hi) {
    return SvgCanvas::ticks(std::ceil(lo / 0.2) * 0.2, hi, 0.2, "%.1f");
  };
  canvas.axis(panel, SvgCanvas::Side::Bottom, ticks(panel.xMin, panel.xMax), view.rightLabel, 13);
  canvas.axis(panel, SvgCanvas::Side::Left, ticks(panel.yMin, panel.yMax), view.upLabel, 13);
  SvgCanvas::Font heading;
  heading.size = 15;
  heading.bold = true;
  canvas.text(panel.left, panel.top - 10, view.title, heading);
}

/// "(a, b, ...)" with `digits` decimals; no "-0.00" for what rounds to zero.
std::string vectorText(const Eigen::VectorXd& v, int digits) {
  std::string out = "(";
  char buffer[32];
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    const double x = std::abs(v[i]) < 0.5 * std::pow(10.0, -digits) ? 0.0 : v[i];
    std::snprintf(buffer, sizeof buffer, "%s%.*f", i ? ", " : "", digits, x);
    out += buffer;
  }
  return out + ")";
}

void plot(const RobotModel& robot, const ScenarioTrial& trial, int scenario, int index,
          std::uint64_t seed, const std::string& out) {
  std::vector<Solid> solids = obstacleSolids(trial.scene);
  for (const auto& [q, colour, outline] : {std::tuple(trial.start, kStartColour, "#0b3a5e"),
                                           std::tuple(trial.goal, kGoalColour, "#7a2d03")}) {
    const std::vector<Solid> arm = robotSolids(robot, q, solidStyle(colour, outline, 0.7));
    solids.insert(solids.end(), arm.begin(), arm.end());
  }
  const Eigen::AlignedBox3d box = bounds(solids);
  const Eigen::Vector3d extent = box.sizes();
  // One scale for all three views, so that they line up and compare.
  const double gap = 80, left = 70, top = 110;
  const double scale = std::min(1200 / (2 * extent.x() + extent.y()), 460 / extent.maxCoeff());
  double x = left, bottom = 0;
  SvgCanvas canvas(int(left + scale * (2 * extent.x() + extent.y()) + 2 * gap + 30), 1000);
  for (const View& view : kViews) {
    const SvgCanvas::Panel panel = viewPanel(view, box, x, top, scale);
    drawView(canvas, panel, view, solids);
    x += panel.width + gap;
    bottom = std::max(bottom, panel.top + panel.height);
  }

  SvgCanvas::Font title;
  title.size = 19;
  title.bold = true;
  char line[200];
  std::snprintf(line, sizeof line, "Panda scenario %d (%s), trial %d, seed %llu", scenario,
                scenario == 1 ? "a cross of 60 balls" : "two walls and a ring, 123 balls", index,
                static_cast<unsigned long long>(seed));
  canvas.text(left - 40, 34, line, title);
  SvgCanvas::Font small;
  small.size = 13;
  canvas.text(left - 40, 58, "start q = " + vectorText(trial.start, 2) + " rad", small);
  canvas.text(left - 40, 78, "goal q = " + vectorText(trial.goal, 2) + " rad", small);
  if (scenario == 1) {  // what differs from trial to trial: where the cross is
    const std::vector<Sphere> balls = trial.scene.spheres();
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    for (const Sphere& s : balls)
      centre += s.centre;
    centre /= double(balls.size());
    canvas.text(left + 500, 58,
                "cross centre " + vectorText(centre, 3) + " m, shifted from (0.53, 0, 0.9)", small);
  }

  SvgCanvas::LegendEntry start, goal, ball;
  start.label = "robot at the start (its covering capsules)";
  start.style = solidStyle(kStartColour, "#0b3a5e", 0.7);
  start.style.width = 8;
  goal.label = "robot at the goal";
  goal.style = solidStyle(kGoalColour, "#7a2d03", 0.7);
  goal.style.width = 8;
  ball.label = "obstacle ball (radius 0.05 m)";
  ball.line = false;
  ball.marker = true;
  ball.markerStyle.fill = "#8c8c8c";
  ball.markerStyle.stroke = "#3a3a3a";
  ball.markerStyle.opacity = 0.55;
  const double legendTop = bottom + 60;
  const Eigen::Vector2d size = canvas.legend(left - 40, legendTop, {start, goal, ball}, 13);
  canvas.setSize(canvas.width(), int(legendTop + size.y() + 20));
  canvas.save(out);
  std::fprintf(stderr, "wrote %s\n", out.c_str());
}

}  // namespace

int main(int argc, char** argv) {
  int scenario = 1, trial = 0, trials = 100;
  std::uint64_t seed = 1;
  std::string out;
  po::options_description desc("plot_scene options");
  desc.add_options()("help", "show this help")("scenario", po::value(&scenario)->default_value(1),
                                               "1 (cross) or 2 (walls and ring)")(
      "trial", po::value(&trial)->default_value(0), "trial index, as in bench_panda --trial")(
      "trials", po::value(&trials)->default_value(100),
      "trials of the run the trial belongs to (bench_panda's default)")(
      "seed", po::value(&seed)->default_value(1), "seed of the scenes, starts and goals")(
      "out", po::value(&out), "SVG file to write");
  try {
    const std::optional<po::variables_map> vm = bench::parseCommandLine(argc, argv, desc);
    if (!vm) return 0;  // --help
    if (out.empty()) throw Error("--out FILE.svg is required");
    if (scenario != 1 && scenario != 2) throw Error("--scenario must be 1 or 2");
    if (trials < 1) throw Error("--trials must be at least 1");
    if (trial < 0 || trial >= trials)
      throw Error("--trial must be in 0.." + std::to_string(trials - 1) + " (below --trials)");

    const auto robot = std::make_shared<const RobotModel>(bench::loadRobot("panda"));
    CollisionChecker::Options options;
    options.srdfPath = dataPath("robots/panda/panda.srdf");
    CollisionChecker checker(robot, options);
    const ScenarioTrial t = scenario == 1 ? pandaScenario1Trial(checker, seed, trial)
                                          : pandaScenario2Trial(checker, seed, trial);
    plot(*robot, t, scenario, trial, seed, out);
  } catch (const std::exception& e) {
    std::cerr << "plot_scene: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
