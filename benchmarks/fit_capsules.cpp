// fit_capsules: covers each collision mesh of a URDF with a few capsules and
// prints them as URDF <collision> elements (a cylinder capped by two balls).
//
// This is how robots/panda/panda.urdf got its collision geometry: every
// triangle of a link's mesh lies inside one capsule (all three corners do,
// and capsules are convex), so the capsule model covers the mesh model.
//
//   fit_capsules --urdf ../shared/reference/panda/panda.urdf --tip panda_hand
#include <boost/program_options.hpp>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <random>

#include "ProgramSupport.h"
#include "cdf_mppi/Error.h"
#include "cdf_mppi/cdf/CapsuleModel.h"
#include "cdf_mppi/robot/RobotModel.h"

using namespace cdf_mppi;
namespace po = boost::program_options;

namespace {

Capsule enclose(const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& a,
                const Eigen::Vector3d& b) {
  Capsule c{a, b, 0.0};
  for (const auto& p : points)
    c.radius = std::max(c.radius, c.signedDistance(p));
  return c;
}

/// Smallest-volume capsule around the points: Nelder-Mead over the two ends,
/// started from the principal axis, the radius being whatever encloses all.
Capsule fitCapsule(const std::vector<Eigen::Vector3d>& points, std::mt19937& rng) {
  const Capsule initial = boundingCapsule(points);
  const Eigen::Vector3d mid = (initial.a + initial.b) / 2, half = (initial.b - initial.a) / 2;
  using Vec6 = Eigen::Matrix<double, 6, 1>;
  const auto cost = [&](const Vec6& x) {
    return enclose(points, x.head<3>(), x.tail<3>()).volume();
  };
  Capsule best = initial;
  std::normal_distribution<double> noise(0.0, 0.02);
  for (int restart = 0; restart < 6; ++restart) {
    const double keep = 1.0 - 0.15 * restart;
    Vec6 start;
    start << mid - keep * half, mid + keep * half;
    std::vector<Vec6> simplex(7, start);
    for (int i = 1; i < 7; ++i)
      simplex[i][i - 1] += 0.02 + std::abs(noise(rng));
    std::vector<double> f(7);
    for (int i = 0; i < 7; ++i)
      f[i] = cost(simplex[i]);
    for (int iter = 0; iter < 3000; ++iter) {
      std::vector<int> order{0, 1, 2, 3, 4, 5, 6};
      std::sort(order.begin(), order.end(), [&](int i, int j) { return f[i] < f[j]; });
      std::vector<Vec6> s;
      std::vector<double> g;
      for (int i : order)
        s.push_back(simplex[i]), g.push_back(f[i]);
      simplex = s;
      f = g;
      if (f[6] - f[0] < 1e-12) break;
      Vec6 centroid = Vec6::Zero();
      for (int i = 0; i < 6; ++i)
        centroid += simplex[i] / 6;
      const Vec6 reflected = centroid + (centroid - simplex[6]);
      const double fr = cost(reflected);
      if (fr < f[0]) {
        const Vec6 expanded = centroid + 2 * (centroid - simplex[6]);
        const double fe = cost(expanded);
        simplex[6] = fe < fr ? expanded : reflected;
        f[6] = std::min(fe, fr);
      } else if (fr < f[5]) {
        simplex[6] = reflected;
        f[6] = fr;
      } else {
        const Vec6 contracted = centroid + 0.5 * (simplex[6] - centroid);
        const double fc = cost(contracted);
        if (fc < f[6]) {
          simplex[6] = contracted;
          f[6] = fc;
        } else {
          for (int i = 1; i < 7; ++i) {
            simplex[i] = simplex[0] + 0.5 * (simplex[i] - simplex[0]);
            f[i] = cost(simplex[i]);
          }
        }
      }
    }
    const Capsule c = enclose(points, simplex[0].head<3>(), simplex[0].tail<3>());
    if (c.volume() < best.volume()) best = c;
  }
  return best;
}

/// Splits triangles by planes through the centroid along sampled directions and
/// offsets, covering each side with one capsule; keeps the smallest total volume.
std::vector<Capsule> fitCapsules(const Mesh& mesh, int count, std::mt19937& rng) {
  const std::vector<Eigen::Vector3d>& vertices = mesh.vertices;
  if (count == 1) return {fitCapsule(vertices, rng)};
  std::vector<Eigen::Vector3d> centroids;
  for (const auto& t : mesh.triangles)
    centroids.push_back((vertices[t[0]] + vertices[t[1]] + vertices[t[2]]) / 3);
  std::vector<Capsule> best;
  double bestVolume = 1e18;
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (int trial = 0; trial < 60; ++trial) {
    Eigen::Vector3d n(unit(rng), unit(rng), unit(rng));
    if (trial < 3) n = Eigen::Vector3d::Unit(trial);
    n.normalize();
    double lo = 1e9, hi = -1e9;
    for (const auto& c : centroids)
      lo = std::min(lo, c.dot(n)), hi = std::max(hi, c.dot(n));
    for (double f : {0.3, 0.4, 0.5, 0.6, 0.7}) {
      const double cut = lo + f * (hi - lo);
      std::vector<Eigen::Vector3d> side[2];
      for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
        const int s = centroids[t].dot(n) < cut ? 0 : 1;
        for (int k = 0; k < 3; ++k)
          side[s].push_back(vertices[mesh.triangles[t][k]]);
      }
      if (side[0].empty() || side[1].empty()) continue;
      const std::vector<Capsule> pair{fitCapsule(side[0], rng), fitCapsule(side[1], rng)};
      const double volume = pair[0].volume() + pair[1].volume();
      if (volume < bestVolume) bestVolume = volume, best = pair;
    }
  }
  return best;
}

/// The mesh in its link's frame. A link on a prismatic joint outside the chain
/// (a finger) is held still in the model, so the mesh is repeated at both ends
/// of the joint's travel: a convex cover of both covers every opening.
Mesh inLinkFrame(const RobotModel& robot, const Link& link, const PlacedShape& s) {
  std::vector<Eigen::Vector3d> offsets{Eigen::Vector3d::Zero()};
  if (link.parentJoint >= 0) {
    const Joint& joint = robot.joints()[link.parentJoint];
    if (joint.type == Joint::Type::Prismatic && joint.activeIndex < 0)
      offsets = {(joint.lower - joint.heldValue) * joint.axis,
                 (joint.upper - joint.heldValue) * joint.axis};
  }
  Mesh out;
  for (const Eigen::Vector3d& offset : offsets) {
    const int base = static_cast<int>(out.vertices.size());
    for (const auto& v : s.shape.mesh->vertices)
      out.vertices.push_back(s.pose * v + offset);
    for (const auto& t : s.shape.mesh->triangles)
      out.triangles.push_back(t.array() + base);
  }
  return out;
}

void printCapsule(const Capsule& c, double margin) {
  const double r = c.radius + margin;
  const Eigen::Vector3d mid = (c.a + c.b) / 2, d = c.b - c.a;
  const double length = d.norm();
  const auto ball = [&](const Eigen::Vector3d& p) {
    std::printf(
        "    <collision>\n      <origin xyz=\"%.5f %.5f %.5f\"/>\n"
        "      <geometry><sphere radius=\"%.5f\"/></geometry>\n    </collision>\n",
        p.x(), p.y(), p.z(), r);
  };
  if (length > 1e-4) {
    // Cylinder z axis onto d: pitch then yaw.
    const Eigen::Vector3d u = d / length;
    const double pitch = std::acos(std::clamp(u.z(), -1.0, 1.0));
    const double yaw = std::atan2(u.y(), u.x());
    std::printf(
        "    <collision>\n      <origin xyz=\"%.5f %.5f %.5f\" rpy=\"0 %.6f %.6f\"/>\n"
        "      <geometry><cylinder radius=\"%.5f\" length=\"%.5f\"/></geometry>\n"
        "    </collision>\n",
        mid.x(), mid.y(), mid.z(), pitch, yaw, r, length);
    ball(c.a);
  }
  ball(c.b);
}

}  // namespace

int main(int argc, char** argv) {
  po::options_description desc("fit_capsules options");
  std::string urdf, tip;
  double margin = 0.002;
  int maxCapsules = 2;
  double splitGain = 0.25;
  desc.add_options()("help", "show this help")("urdf", po::value(&urdf)->required(), "URDF file")(
      "tip", po::value(&tip), "tip link")("margin", po::value(&margin)->default_value(0.002),
                                          "added to every radius (m)")(
      "max-capsules", po::value(&maxCapsules)->default_value(2), "capsules per mesh at most")(
      "split-gain", po::value(&splitGain)->default_value(0.25),
      "volume fraction a second capsule must save");
  try {
    const std::optional<po::variables_map> vm = bench::parseCommandLine(argc, argv, desc);
    if (!vm) return 0;  // --help
    RobotModel::LoadOptions options;
    options.tipLink = tip;
    const RobotModel robot = RobotModel::loadUrdf(urdf, options);
    std::mt19937 rng(1);
    for (const Link& link : robot.links()) {
      for (const PlacedShape& s : link.collision) {
        if (s.shape.type != Shape::Type::Mesh) continue;
        const Mesh mesh = inLinkFrame(robot, link, s);
        std::vector<Capsule> chosen = fitCapsules(mesh, 1, rng);
        double volume = chosen[0].volume();
        // A second capsule is worth it only when it saves enough volume.
        if (maxCapsules > 1) {
          const std::vector<Capsule> two = fitCapsules(mesh, 2, rng);
          const double v2 = two[0].volume() + two[1].volume();
          if (v2 < (1.0 - splitGain) * volume) chosen = two, volume = v2;
        }
        std::printf("  <!-- %s: %zu capsule(s), %.5f m^3 -->\n", link.name.c_str(), chosen.size(),
                    volume);
        for (const Capsule& c : chosen)
          printCapsule(c, margin);
      }
    }
  } catch (const std::exception& e) {
    std::cerr << "fit_capsules: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
