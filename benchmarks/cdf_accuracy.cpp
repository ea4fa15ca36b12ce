// cdf_accuracy: measures the contact-library CDF against a brute-force
// reference on random (point, configuration) pairs.
//
// Points are drawn in the reachable workspace: near the surface of a random
// body of the robot at a random configuration (points the static base covers
// are left out: no motion avoids them). For every pair the reference projects
// onto each body's contact set from many more starts than the field uses
// (random configurations, the library cells around the point, and every start
// the field itself uses) and keeps the nearest; so the field can beat it only
// where it misses, which `reference_miss_pct` counts. Errors and gradient
// cosines are over pairs whose reference distance is in [0, 1) rad; false
// free counts field > margin while the exact FCL checker finds the point in
// the robot.
//
//   cdf_accuracy --robot panda --pairs 1000 --seed 1 --json FILE
#include <algorithm>
#include <atomic>
#include <boost/program_options.hpp>
#include <chrono>
#include <cmath>
#include <iostream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <thread>

#include "ProgramSupport.h"
#include "TrialRunner.h"
#include "cdf_mppi/Error.h"
#include "cdf_mppi/cdf/ContactLibraryCdf.h"
#include "cdf_mppi/collision/CollisionChecker.h"

using namespace cdf_mppi;
namespace po = boost::program_options;

namespace {

struct Pair {
  Eigen::VectorXd q;
  Sphere point;
};

struct Measured {
  double field = 0.0, reference = 0.0, seconds = 0.0, cosine = 1.0;
  bool exactCollision = false;
};

/// A point near the surface of a random moving body at a random configuration.
Sphere reachablePoint(const ContactSet& contacts, std::mt19937_64& rng) {
  const RobotModel& robot = contacts.robot();
  Eigen::VectorXd q(robot.dof());
  for (std::size_t j = 0; j < robot.dof(); ++j)
    q[j] =
        std::uniform_real_distribution<double>(robot.lowerLimits()[j], robot.upperLimits()[j])(rng);
  ContactSet::Workspace ws;
  contacts.place(q.data(), ws);
  const int b = static_cast<int>(rng() % contacts.bodyCount());
  const CapsuleBody& body = contacts.body(b);
  const Capsule& c = body.capsules[rng() % body.capsules.size()];
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> normal;
  Eigen::Vector3d direction(normal(rng), normal(rng), normal(rng));
  direction.normalize();
  const Eigen::Vector3d axisPoint = c.a + unit(rng) * (c.b - c.a);
  const Eigen::Vector3d local = axisPoint + direction * (c.outerRadius() + 0.15 * unit(rng));
  return {ws.frames[body.joint] * local, 0.0, 0};
}

/// Brute force: every start the field uses plus `extra` random ones and the
/// stored configurations of the point's cell, each projected with more
/// iterations; the nearest converged contact, over all bodies.
double reference(const ContactLibraryCdf& field, const ContactLibrary& library, const Pair& pair,
                 int libraryStarts, int extra, std::mt19937_64& rng,
                 Eigen::VectorXd* contactDirection) {
  const ContactSet& contacts = field.contacts();
  ContactSet::Workspace ws;
  contacts.place(pair.q.data(), ws);
  double deepest = std::numeric_limits<double>::infinity();
  for (int b = 0; b < contacts.bodyCount(); ++b)
    deepest = std::min(deepest, contacts.bodyClearance(pair.point, b, ws));
  if (deepest <= 0) return field.evaluate(pair.q, 0).distance;  // inside: same construction
  double best = std::numeric_limits<double>::infinity();
  std::vector<ContactSet::Vector> starts;
  FieldWorkspace fieldWs = field.makeWorkspace();
  for (int b = 0; b < contacts.bodyCount(); ++b) {
    const int n = contacts.dimension(b);
    field.starts(pair.q, pair.point, b, 4 * libraryStarts + 4, fieldWs,
                 starts);  // both rounds' starts
    for (int k = 0; k < extra; ++k) {
      ContactSet::Vector s(n);
      for (int j = 0; j < n; ++j)
        s[j] =
            std::uniform_real_distribution<double>(contacts.lower()[j], contacts.upper()[j])(rng);
      starts.push_back(s);
    }
    const Eigen::Vector3d local = contacts.chain().firstJointFrame().inverse() * pair.point.centre;
    const double azimuth = std::atan2(local.y(), local.x());
    int count = 0;
    const float* stored = library.cell(b, std::hypot(local.x(), local.y()), local.z(), &count);
    for (int k = 0; k < count; ++k) {
      ContactSet::Vector s(n);
      for (int j = 0; j < n; ++j)
        s[j] = stored[k * n + j];
      s[0] = std::remainder(s[0] + azimuth, 2 * M_PI);
      starts.push_back(s);
    }
    const ContactSet::Vector query = pair.q.head(n);
    for (const ContactSet::Vector& start : starts) {
      const ContactSet::Projection p = contacts.project(query, start, pair.point, b, ws, 150, 1e-7);
      if (p.converged && p.distance < best) {
        best = p.distance;
        contactDirection->setZero(pair.q.size());
        contactDirection->head(n) = (query - p.q) / std::max(p.distance, 1e-12);
      }
    }
  }
  return best;
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * (v.size() - 1) + 0.5))];
}

}  // namespace

int main(int argc, char** argv) {
  std::string robotName, json, libraryPath, preset;
  int pairs = 1000, threads = 2, extra = 300, libraryStarts = 1, iterations = 25;
  bool verbose = false;
  std::uint64_t seed = 1;
  double margin = 1e-6;
  po::options_description desc("cdf_accuracy options");
  desc.add_options()("help", "show this help")(
      "robot", po::value(&robotName)->default_value("panda"), "panda, two_link or a URDF path")(
      "pairs", po::value(&pairs)->default_value(1000), "random (point, configuration) pairs")(
      "seed", po::value(&seed)->default_value(1), "seed of the draws")(
      "json", po::value(&json), "write the report to this file")(
      "library", po::value(&libraryPath),
      "contact library (default cache/<robot>_<preset>.cdflib)")(
      "preset", po::value(&preset)->default_value("full"), "library preset if it must be built")(
      "reference-starts", po::value(&extra)->default_value(300),
      "random starts per body of the reference, besides the field's and the library cell's")(
      "library-starts", po::value(&libraryStarts)->default_value(1), "the field's library starts")(
      "iterations", po::value(&iterations)->default_value(25), "the field's SQP iterations")(
      "verbose", po::bool_switch(&verbose), "print every pair the field misses by over 0.05 rad")(
      "margin", po::value(&margin)->default_value(1e-6),
      "field value above which q counts as free")("threads", po::value(&threads)->default_value(2),
                                                  "worker threads");
  try {
    const std::optional<po::variables_map> vm = bench::parseCommandLine(argc, argv, desc);
    if (!vm) return 0;  // --help
    const auto robot = std::make_shared<const RobotModel>(bench::loadRobot(robotName));
    if (libraryPath.empty()) libraryPath = bench::defaultLibraryPath(*robot, preset);
    const auto library = bench::cachedLibrary(*robot, libraryPath, preset, threads);
    const ContactSet contacts(*robot);

    // Draw the pairs up front, so the result does not depend on the threads.
    std::mt19937_64 rng(seed);
    std::vector<Pair> draws;
    CollisionChecker::Options noSelf;
    noSelf.selfCollision = false;
    std::vector<Capsule> base;
    for (const PlacedShape& s : robot->links()[0].collision)
      base.push_back(coveringCapsule(s));
    while (static_cast<int>(draws.size()) < pairs) {
      const Sphere point = reachablePoint(contacts, rng);
      if (std::any_of(base.begin(), base.end(),
                      [&](const Capsule& c) { return c.signedDistance(point.centre) < 0.02; }))
        continue;
      Pair p;
      p.point = point;
      p.q = Eigen::VectorXd(robot->dof());
      for (std::size_t j = 0; j < robot->dof(); ++j)
        p.q[j] = std::uniform_real_distribution<double>(robot->lowerLimits()[j],
                                                        robot->upperLimits()[j])(rng);
      draws.push_back(p);
    }

    std::vector<Measured> results(draws.size());
    std::atomic<std::size_t> next{0}, done{0};
    std::mutex barMutex;
    bench::ProgressBar bar("pairs");
    const auto work = [&] {
      CollisionChecker judge(robot, noSelf);
      for (std::size_t i = next++; i < draws.size(); i = next++) {
        const Pair& pair = draws[i];
        ContactLibraryCdf::Options options;
        options.libraryStarts = libraryStarts;
        options.iterations = iterations;
        const ContactLibraryCdf field(robot, library, {pair.point}, options);
        Measured& m = results[i];
        FieldValue value;
        FieldWorkspace ws = field.makeWorkspace();
        const int repeats = 5;  // a query is microseconds: time a few
        const auto begin = std::chrono::steady_clock::now();
        for (int r = 0; r < repeats; ++r)
          field.nearest(pair.q, ws, value);
        m.seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count() /
            repeats;
        m.field = value.distance;
        std::mt19937_64 local(bench::trialSeed(seed, i));
        Eigen::VectorXd direction;
        m.reference = reference(field, *library, pair, libraryStarts, extra, local, &direction);
        // A value without a gradient (no contact found) counts as cosine 0.
        m.cosine = direction.size() == value.gradient.size() && value.gradient.norm() > 0
                       ? direction.dot(value.gradient) / value.gradient.norm()
                       : 0.0;
        judge.setObstacles({{Shape::sphere(1e-9),
                             Eigen::Isometry3d(Eigen::Translation3d(pair.point.centre)), "point"}});
        m.exactCollision = judge.inCollision(pair.q);
        std::lock_guard<std::mutex> lock(barMutex);
        bar.update(static_cast<double>(++done) / draws.size());
      }
    };
    std::vector<std::thread> pool;
    for (int t = 1; t < threads; ++t)
      pool.emplace_back(work);
    work();
    for (auto& t : pool)
      t.join();

    std::vector<double> errors, cosines, times;
    int near = 0, inside = 0, falseFree = 0, misses = 0, unreachable = 0;
    for (const Measured& m : results) {
      times.push_back(m.seconds * 1e6);
      falseFree += m.field > margin && m.exactCollision;
      if (!std::isfinite(m.reference)) ++unreachable;
      // -0 is inside too: a ball no motion of its body's joints moves out of
      // (on the first joint's axis, in its housing) has a depth of -0 and no
      // direction.
      const bool isInside = std::signbit(m.reference);
      inside += isInside;
      if (isInside || !(m.reference < 1.0)) continue;
      ++near;
      errors.push_back(std::abs(m.field - m.reference));
      cosines.push_back(m.cosine);
      misses += m.field < m.reference - 1e-4;
      if (verbose && std::abs(m.field - m.reference) > 0.05)
        std::fprintf(
            stderr, "pair %zu: field %.4f reference %.4f cos %.3f q %s p %s\n", &m - results.data(),
            m.field, m.reference, m.cosine,
            [&] {
              std::ostringstream o;
              o << draws[&m - results.data()].q.transpose();
              return o.str();
            }()
                .c_str(),
            [&] {
              std::ostringstream o;
              o << draws[&m - results.data()].point.centre.transpose();
              return o.str();
            }()
                .c_str());
    }
    double meanTime = 0.0;
    for (double t : times)
      meanTime += t / times.size();
    const nlohmann::json report = {{"robot", robot->name()},
                                   {"pairs", pairs},
                                   {"seed", seed},
                                   {"library", libraryPath},
                                   {"library_configurations", library->size()},
                                   {"library_starts", libraryStarts},
                                   {"reference_random_starts_per_body", extra},
                                   {"pairs_below_1rad", near},
                                   {"pairs_inside", inside},
                                   {"pairs_unreachable", unreachable},
                                   {"median_abs_err", quantile(errors, 0.5)},
                                   {"p95_abs_err", quantile(errors, 0.95)},
                                   {"max_abs_err", quantile(errors, 1.0)},
                                   {"median_grad_cos", quantile(cosines, 0.5)},
                                   {"p05_grad_cos", quantile(cosines, 0.05)},
                                   {"false_free_pct", 100.0 * falseFree / pairs},
                                   {"false_free_margin", margin},
                                   {"query_us_per_point", meanTime},
                                   {"query_us_median", quantile(times, 0.5)},
                                   {"reference_miss_pct", near ? 100.0 * misses / near : 0.0}};
    std::cout << report.dump(1) << "\n";
    if (!json.empty()) bench::writeJson(json, report);
  } catch (const std::exception& e) {
    std::cerr << "cdf_accuracy: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
