// plot_two_link: the paper's Figure 3 for the two-link arm, as an SVG.
//
// One row per goal of the paper. Left: the joint space [-pi, pi]^2 coloured by
// the CDF (the signed minimum over both circles), its zero contour (the
// configurations where the arm touches a circle), and the trajectories of the
// four methods from the paper's start, each ending in a marker when it did not
// reach the goal. Right: the arm in the workspace at configurations along
// cdf_mppi's trajectory, with its end-effector path. The methods are
// bench_two_link's (TwoLinkMethods), run by runEpisode and judged by the exact
// checker exactly as in its table.
#include <algorithm>
#include <array>
#include <boost/program_options.hpp>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <thread>

#include "ProgramSupport.h"
#include "SvgCanvas.h"
#include "TwoLinkMethods.h"
#include "cdf_mppi/Error.h"
#include "cdf_mppi/experiments/Scenarios.h"

using namespace cdf_mppi;
using bench::SvgCanvas;
namespace po = boost::program_options;

namespace {

constexpr int kGridResolution = 1024;  // the field the methods run on: bench_two_link's default
constexpr double kLinkLength = 2.0;    // robots/two_link: two links of 2 m from the origin

/// How each method is drawn: distinct hues and dash patterns, each line over a
/// black halo so that it reads on every colour of the map.
struct MethodLook {
  const char* name;
  const char* colour;
  const char* dash;
};
const MethodLook kMethods[] = {{"cdf_mppi", "#ff3b3b", ""},
                               {"random_sampling", "#ffffff", ""},
                               {"mppi_original", "#ff9f1c", "9 5"},
                               {"qp_ipopt", "#4de8ff", "3 4"}};

/// The field sampled at the centres of n x n pixels over the joint limits;
/// row 0 is the top of the picture (q2 at its upper limit).
struct FieldImage {
  int n = 0;
  Eigen::Vector2d lower, upper;
  std::vector<double> values;  // row-major

  double at(int row, int col) const { return values[row * n + col]; }
  Eigen::Vector2d centre(int row, int col) const {
    const Eigen::Vector2d cell = (upper - lower) / n;
    return {lower.x() + (col + 0.5) * cell.x(), upper.y() - (row + 0.5) * cell.y()};
  }
  double min() const { return *std::min_element(values.begin(), values.end()); }
  double max() const { return *std::max_element(values.begin(), values.end()); }
};

FieldImage sampleField(const bench::Setup& setup, int n) {
  FieldImage image;
  image.n = n;
  image.lower = setup.robot->lowerLimits();
  image.upper = setup.robot->upperLimits();
  image.values.resize(std::size_t(n) * n);
  // Rows split between two threads: queries are const and thread-safe.
  const auto sampleRows = [&](int first) {
    for (int row = first; row < n; row += 2)
      for (int col = 0; col < n; ++col)
        image.values[row * n + col] = setup.field->nearest(image.centre(row, col)).distance;
  };
  std::thread other(sampleRows, 1);
  sampleRows(0);
  other.join();
  return image;
}

SvgCanvas::Raster colourMap(const FieldImage& image, double lo, double hi) {
  SvgCanvas::Raster raster{image.n, image.n, {}};
  for (double v : image.values)
    raster.pixels.push_back(bench::viridis((v - lo) / (hi - lo)));
  return raster;
}

/// The zero contour of the sampled field by marching squares: in every cell
/// whose corners change sign, the crossings on its edges (linearly
/// interpolated) joined in pairs. Pairing in edge order resolves the rare
/// saddle cell arbitrarily, which no one can see at this resolution.
std::vector<std::array<Eigen::Vector2d, 2>> zeroContour(const FieldImage& image) {
  std::vector<std::array<Eigen::Vector2d, 2>> out;
  static const int corner[4][2] = {{0, 0}, {0, 1}, {1, 1}, {1, 0}};  // (row, col), around the cell
  for (int row = 0; row + 1 < image.n; ++row) {
    for (int col = 0; col + 1 < image.n; ++col) {
      std::vector<Eigen::Vector2d> crossings;
      for (int e = 0; e < 4; ++e) {
        const int* a = corner[e];
        const int* b = corner[(e + 1) % 4];
        const double va = image.at(row + a[0], col + a[1]), vb = image.at(row + b[0], col + b[1]);
        if ((va < 0) == (vb < 0)) continue;
        const double t = va / (va - vb);
        crossings.push_back((1 - t) * image.centre(row + a[0], col + a[1]) +
                            t * image.centre(row + b[0], col + b[1]));
      }
      for (std::size_t k = 0; k + 1 < crossings.size(); k += 2)
        out.push_back({crossings[k], crossings[k + 1]});
    }
  }
  return out;
}

/// What the CDF looks like, computed once for both rows.
struct FieldPicture {
  SvgCanvas::Raster colours;
  std::vector<std::array<Eigen::Vector2d, 2>> contour;
  double lo = 0, hi = 1;  // the colour map's range (rad)
};

FieldPicture fieldPicture(const bench::Setup& setup, int resolution) {
  std::fprintf(stderr, "sampling the CDF on %d x %d pixels...\n", resolution, resolution);
  const FieldImage field = sampleField(setup, resolution);
  FieldPicture p;
  p.lo = field.min();
  p.hi = field.max();
  p.colours = colourMap(field, p.lo, p.hi);
  p.contour = zeroContour(field);
  return p;
}

struct Run {
  MethodLook look;
  EpisodeResult result;
};

std::vector<Run> runMethods(const bench::Setup& setup, const Eigen::VectorXd& start,
                            const Eigen::VectorXd& goal, std::uint64_t seed) {
  EpisodeOptions options = bench::twoLinkEpisodeOptions();
  options.recordTrajectory = true;
  const auto judge = bench::makeJudge(setup);
  std::vector<Run> runs;
  for (const MethodLook& look : kMethods) {
    const auto controller = bench::makeController(look.name, setup);
    runs.push_back({look, runEpisode(*controller, *judge, start, goal, seed, options)});
    const EpisodeResult& r = runs.back().result;
    std::fprintf(stderr, "  %-16s %-10s %4d steps, path %.2f rad\n", look.name, toString(r.outcome),
                 r.steps, r.pathLength);
  }
  return runs;
}

std::vector<Eigen::Vector2d> asPoints(const std::vector<Eigen::VectorXd>& trajectory) {
  std::vector<Eigen::Vector2d> points;
  for (const Eigen::VectorXd& q : trajectory)
    points.emplace_back(q[0], q[1]);
  return points;
}

// The figure's styles, shared by the pictures and their legends.

SvgCanvas::Style lineStyle(const MethodLook& look) {  // a trajectory in joint space
  SvgCanvas::Style s;
  s.stroke = look.colour;
  s.width = 2.2;
  s.dash = look.dash;
  s.halo = "black";
  s.round = true;
  return s;
}

SvgCanvas::Style markerStyle(const char* fill) {
  SvgCanvas::Style s;
  s.fill = fill;
  s.width = 1.5;
  return s;
}

SvgCanvas::Style boundaryStyle() {  // CDF = 0
  SvgCanvas::Style s;
  s.stroke = "white";
  s.width = 1.6;
  return s;
}

SvgCanvas::Style armStyle(double opacity) {
  SvgCanvas::Style s;
  s.stroke = "#1f4e9c";
  s.width = 4;
  s.round = true;
  s.opacity = opacity;
  return s;
}

SvgCanvas::Style goalArmStyle() {
  SvgCanvas::Style s;
  s.stroke = "#555555";
  s.width = 2.5;
  s.dash = "6 4";
  s.round = true;
  return s;
}

SvgCanvas::Style tipStyle() {  // cdf_mppi's end-effector path, in its colour
  SvgCanvas::Style s;
  s.stroke = kMethods[0].colour;
  s.width = 2;
  return s;
}

/// How a failed trajectory's end is marked; a success ends at the goal.
SvgCanvas::Marker endMarker(Outcome outcome) {
  switch (outcome) {
    case Outcome::Collision:
      return SvgCanvas::Marker::Cross;
    case Outcome::Stalled:
      return SvgCanvas::Marker::Square;
    default:
      return SvgCanvas::Marker::Diamond;  // step or joint limit
  }
}

std::string outcomeText(const EpisodeResult& r) {
  char buffer[96];
  std::snprintf(buffer, sizeof buffer, "%s after %d steps (path %.2f rad)",
                r.outcome == Outcome::Reached ? "reached" : toString(r.outcome), r.steps,
                r.pathLength);
  return buffer;
}

std::vector<SvgCanvas::Tick> piTicks() {
  return {{-M_PI, "\u2212\u03c0"},
          {-M_PI / 2, "\u2212\u03c0/2"},
          {0.0, "0"},
          {M_PI / 2, "\u03c0/2"},
          {M_PI, "\u03c0"}};
}

void drawJointSpace(SvgCanvas& canvas, const SvgCanvas::Panel& panel, const FieldPicture& field,
                    const std::vector<Run>& runs, const Eigen::Vector2d& start,
                    const Eigen::Vector2d& goal) {
  canvas.image(panel, field.colours);
  canvas.segments(panel, field.contour, boundaryStyle());
  for (auto run = runs.rbegin(); run != runs.rend(); ++run)  // cdf_mppi last, on top
    canvas.polyline(panel, asPoints(run->result.trajectory), lineStyle(run->look));
  for (const Run& run : runs)
    if (!run.result.success())
      canvas.marker(panel, asPoints(run.result.trajectory).back(), endMarker(run.result.outcome),
                    13, markerStyle(run.look.colour));
  canvas.marker(panel, start, SvgCanvas::Marker::Circle, 12, markerStyle("white"));
  canvas.marker(panel, goal, SvgCanvas::Marker::Star, 20, markerStyle("yellow"));
  canvas.frame(panel);
  canvas.axis(panel, SvgCanvas::Side::Bottom, piTicks(), "q\u2081 (rad)", 13);
  canvas.axis(panel, SvgCanvas::Side::Left, piTicks(), "q\u2082 (rad)", 13);
}

void drawColourBar(SvgCanvas& canvas, const SvgCanvas::Panel& panel, double lo, double hi) {
  SvgCanvas::Raster bar{1, 256, {}};
  for (int i = 0; i < 256; ++i)
    bar.pixels.push_back(bench::viridis(1.0 - i / 255.0));
  canvas.image(panel, bar);
  canvas.frame(panel);
  canvas.axis(panel, SvgCanvas::Side::Right,
              SvgCanvas::ticks(std::ceil(lo / 0.5) * 0.5, hi, 0.5, "%.1f"), "CDF (rad)", 13);
}

/// The arm's elbow and tip at q: forward kinematics of the project's model.
std::array<Eigen::Vector2d, 3> armPoints(const RobotModel& robot, const Eigen::VectorXd& q) {
  const std::vector<Eigen::Isometry3d> poses = robot.forwardKinematics(q);
  const Eigen::Vector3d elbow = poses[robot.findLink("link2")].translation();
  const Eigen::Vector3d tip = poses[robot.tipLink()].translation();
  return {Eigen::Vector2d::Zero(), elbow.head<2>(), tip.head<2>()};
}

void drawArm(SvgCanvas& canvas, const SvgCanvas::Panel& panel, const RobotModel& robot,
             const Eigen::VectorXd& q, const SvgCanvas::Style& style) {
  const auto points = armPoints(robot, q);
  canvas.polyline(panel, {points.begin(), points.end()}, style);
  SvgCanvas::Style joint;
  joint.fill = "white";
  joint.stroke = style.stroke;
  joint.width = 1.2;
  joint.opacity = style.opacity;
  canvas.marker(panel, points[1], SvgCanvas::Marker::Circle, 7, joint);
}

/// The circles, the arm's reach, the arm at the goal and at `snapshots`
/// configurations along `run`, and its end-effector path.
void drawWorkspace(SvgCanvas& canvas, const SvgCanvas::Panel& panel, const bench::Setup& setup,
                   const Run& run, const Eigen::Vector2d& goal, int snapshots) {
  const RobotModel& robot = *setup.robot;
  SvgCanvas::Style reach;
  reach.stroke = "#bbbbbb";
  reach.dash = "4 4";
  canvas.circle(panel, Eigen::Vector2d::Zero(), 2 * kLinkLength, reach);
  SvgCanvas::Style obstacle;
  obstacle.fill = "#6b6b6b";
  obstacle.stroke = "#333333";
  for (const Obstacle& o : setup.scene.obstacles())
    canvas.circle(panel, o.pose.translation().head<2>(), o.radius, obstacle);

  drawArm(canvas, panel, robot, goal, goalArmStyle());

  const std::vector<Eigen::VectorXd>& path = run.result.trajectory;
  for (int k = 0; k < snapshots; ++k) {  // light to dark as time goes on
    const std::size_t i = (path.size() - 1) * k / (snapshots - 1);
    drawArm(canvas, panel, robot, path[i], armStyle(0.25 + 0.75 * k / (snapshots - 1)));
  }
  std::vector<Eigen::Vector2d> tipPath;
  for (const Eigen::VectorXd& q : path)
    tipPath.push_back(armPoints(robot, q)[2]);
  canvas.polyline(panel, tipPath, tipStyle());
  canvas.marker(panel, Eigen::Vector2d::Zero(), SvgCanvas::Marker::Circle, 10,
                markerStyle("black"));  // the base
  canvas.frame(panel);
  const auto metres = SvgCanvas::ticks(-4, 4, 2, "%g");
  canvas.axis(panel, SvgCanvas::Side::Bottom, metres, "x (m)", 13);
  canvas.axis(panel, SvgCanvas::Side::Left, metres, "y (m)", 13);
}

SvgCanvas::LegendEntry lineEntry(const std::string& label, const SvgCanvas::Style& style) {
  SvgCanvas::LegendEntry e;
  e.label = label;
  e.style = style;
  return e;
}

SvgCanvas::LegendEntry markerEntry(const std::string& label, SvgCanvas::Marker shape,
                                   const char* fill) {
  SvgCanvas::LegendEntry e;
  e.label = label;
  e.line = false;
  e.marker = true;
  e.shape = shape;
  e.markerStyle = markerStyle(fill);
  return e;
}

/// Under the rows: the methods with their outcome for each goal; beneath,
/// what the markers mean and what the lines of the pictures are.
double drawLegends(SvgCanvas& canvas, double x, double y, const std::vector<std::vector<Run>>& rows,
                   int snapshots) {
  const double font = 13, gap = 16;
  std::vector<SvgCanvas::LegendEntry> methods;
  for (std::size_t m = 0; m < std::size(kMethods); ++m)
    methods.push_back(lineEntry(std::string(kMethods[m].name) + ": A " +
                                    outcomeText(rows[0][m].result) + "; B " +
                                    outcomeText(rows[1][m].result),
                                lineStyle(kMethods[m])));
  y += canvas.legend(x, y, methods, font).y() + gap;

  const Eigen::Vector2d markers =
      canvas.legend(x, y,
                    {markerEntry("start", SvgCanvas::Marker::Circle, "white"),
                     markerEntry("goal", SvgCanvas::Marker::Star, "yellow"),
                     markerEntry("collision on the next step", SvgCanvas::Marker::Cross, "white"),
                     markerEntry("stalled (at rest 20 steps)", SvgCanvas::Marker::Square, "white"),
                     markerEntry("step limit (1000)", SvgCanvas::Marker::Diamond, "white")},
                    font);
  SvgCanvas::Style contour = boundaryStyle(), arm = armStyle(1.0), target = goalArmStyle();
  contour.halo = "#440154";  // as over the map's darkest colour
  const Eigen::Vector2d lines = canvas.legend(
      x + markers.x() + gap, y,
      {lineEntry("CDF = 0: the arm touches a circle", contour),
       lineEntry("arm, " + std::to_string(snapshots) + " times along cdf_mppi (light to dark)",
                 arm),
       lineEntry("arm at the goal", target),
       lineEntry("end-effector path of cdf_mppi", tipStyle())},
      font);
  return y + std::max(markers.y(), lines.y());
}

SvgCanvas::Font font(double size, bool bold) {
  SvgCanvas::Font f;
  f.size = size;
  f.bold = bold;
  return f;
}

/// One goal's row, its top at y: runs the methods and draws both panels.
std::vector<Run> drawRow(SvgCanvas& canvas, double y, int goalIndex, const bench::Setup& setup,
                         const FieldPicture& field, std::uint64_t seed, int snapshots) {
  const Eigen::Vector2d start = twoLinkPaperStart(), goal = twoLinkPaperGoal(goalIndex);
  const char name = char('A' + goalIndex);
  std::fprintf(stderr, "goal %c (%+.1f, %+.1f):\n", name, goal.x(), goal.y());
  std::vector<Run> runs = runMethods(setup, start, goal, seed);

  const double size = 400;
  const SvgCanvas::Panel joints{80, y, size, size, -M_PI, M_PI, -M_PI, M_PI};
  const SvgCanvas::Panel bar{80 + size + 14, y, 16, size, 0, 1, field.lo, field.hi};
  const SvgCanvas::Panel work{620, y, size, size, -4.6, 4.6, -4.6, 4.6};
  char title[96];
  std::snprintf(title, sizeof title, "Goal %c (%.1f, %.1f): joint space", name, goal.x(), goal.y());
  canvas.text(joints.left, y - 10, title, font(16, true));
  canvas.text(work.left, y - 10, "Workspace: cdf_mppi", font(16, true));
  drawJointSpace(canvas, joints, field, runs, start, goal);
  drawColourBar(canvas, bar, field.lo, field.hi);
  drawWorkspace(canvas, work, setup, runs.front(), goal, snapshots);
  return runs;
}

void plot(const bench::Setup& setup, int resolution, std::uint64_t seed, const std::string& out) {
  const FieldPicture field = fieldPicture(setup, resolution);
  SvgCanvas canvas(1040, 1600);  // its height is set once the legends are placed
  char line[200];
  std::snprintf(line, sizeof line,
                "Two-link arm: the four methods from the paper's start (%.1f, %.1f)",
                twoLinkPaperStart().x(), twoLinkPaperStart().y());
  canvas.text(30, 36, line, font(20, true));
  std::snprintf(line, sizeof line,
                "bench_two_link's controllers, seed %llu; background: CDF (rad) over both circles, "
                "grid %d\u00b2, sampled %d\u00b2",
                static_cast<unsigned long long>(seed), kGridResolution, resolution);
  canvas.text(30, 60, line, font(14, false));

  const int snapshots = 8;
  const double rowTop = 120, rowHeight = 510;
  std::vector<std::vector<Run>> rows;
  for (int g = 0; g < 2; ++g)
    rows.push_back(drawRow(canvas, rowTop + g * rowHeight, g, setup, field, seed, snapshots));
  const double bottom = drawLegends(canvas, 30, rowTop + 2 * rowHeight - 20, rows, snapshots);
  canvas.setSize(canvas.width(), int(bottom + 20));
  canvas.save(out);
  std::fprintf(stderr, "wrote %s\n", out.c_str());
}

}  // namespace

int main(int argc, char** argv) {
  std::string out;
  int resolution = 512;
  std::uint64_t seed = 1;
  po::options_description desc("plot_two_link options");
  desc.add_options()("help", "show this help")("out", po::value(&out), "SVG file to write")(
      "resolution", po::value(&resolution)->default_value(512),
      "pixels per joint of the CDF colour map")("seed", po::value(&seed)->default_value(1),
                                                "seed of the controllers' sample streams");
  try {
    const std::optional<po::variables_map> vm = bench::parseCommandLine(argc, argv, desc);
    if (!vm) return 0;  // --help
    if (out.empty()) throw Error("--out FILE.svg is required");
    if (resolution < 16 || resolution > 2048) throw Error("--resolution must be in 16..2048");
    std::fprintf(stderr, "building the grid CDF (%d x %d nodes per obstacle)...\n", kGridResolution,
                 kGridResolution);
    const bench::Setup setup = bench::twoLinkSetup(kGridResolution);
    plot(setup, resolution, seed, out);
  } catch (const std::exception& e) {
    std::cerr << "plot_two_link: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
