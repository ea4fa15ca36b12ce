// disable_collisions: writes the SRDF of link pairs whose self-collision need
// not be checked, found as MoveIt's setup assistant finds them: pairs
// adjacent in the tree (joined through links without geometry), pairs in
// collision in nearly every sampled configuration of some finger opening
// (closed fingers touch each other), and pairs never in collision in any
// sample. The samples are uniform in the joint limits, at each opening asked
// for. Unlike the assistant, pairs in collision at q = 0 are not disabled:
// the Panda's q = 0 folds the hand onto link 5, which happens in 8 % of
// configurations.
//
// This is how robots/panda/panda.srdf was made:
//
//   disable_collisions --urdf robots/panda/panda.urdf --out robots/panda/panda.srdf
//
// A pair called "Never" did not touch in the samples; it can still touch in a
// configuration none of them hit. More samples make that less likely.
#include <boost/program_options.hpp>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <random>
#include <set>

#include "ProgramSupport.h"
#include "cdf_mppi/Error.h"
#include "cdf_mppi/collision/CollisionChecker.h"

using namespace cdf_mppi;
namespace po = boost::program_options;

namespace {

/// Link pairs joined by a joint, or through links that carry no geometry.
std::set<std::pair<int, int>> adjacentPairs(const RobotModel& robot) {
  std::set<std::pair<int, int>> pairs;
  const auto& links = robot.links();
  for (std::size_t i = 1; i < links.size(); ++i) {
    if (links[i].collision.empty()) continue;
    int parent = links[i].parent;
    while (parent > 0 && links[parent].collision.empty())
      parent = links[parent].parent;
    if (parent >= 0 && !links[parent].collision.empty())
      pairs.insert(std::minmax(static_cast<int>(i), parent));
  }
  return pairs;
}

}  // namespace

int main(int argc, char** argv) {
  po::options_description desc("disable_collisions options");
  std::string urdf, out, heldJoint;
  int samples = 100000;
  double always = 0.95;
  std::vector<double> openings;
  desc.add_options()("help", "show this help")("urdf", po::value(&urdf)->required(), "URDF file")(
      "out", po::value(&out)->required(), "SRDF file to write")(
      "samples", po::value(&samples)->default_value(100000), "configurations per opening")(
      "always", po::value(&always)->default_value(0.95),
      "share of one opening's samples in collision that makes a pair 'Always'")(
      "held-joint", po::value(&heldJoint)->default_value("panda_finger_joint1"),
      "the joint --openings sets (empty: none)")(
      "openings", po::value(&openings)->multitoken()->default_value({0.0, 0.04}, "0 0.04"),
      "values of --held-joint to sample at");
  try {
    const std::optional<po::variables_map> vm = bench::parseCommandLine(argc, argv, desc);
    if (!vm) return 0;  // --help
    if (heldJoint.empty()) openings = {0.0};
    std::map<std::pair<int, int>, long> touching;  // pair -> samples in collision
    std::set<std::pair<int, int>> adjacent, nearlyAlways;
    std::vector<std::pair<int, int>> all;
    std::vector<std::string> names;
    long total = 0;
    std::mt19937 rng(1);
    for (const double opening : openings) {
      RobotModel::LoadOptions options;
      if (!heldJoint.empty()) options.heldJointValues[heldJoint] = opening;
      const auto robot = std::make_shared<const RobotModel>(RobotModel::loadUrdf(urdf, options));
      CollisionChecker checker(robot);
      adjacent = adjacentPairs(*robot);
      all = checker.selfCollisionPairs();
      names.clear();
      for (const Link& link : robot->links())
        names.push_back(link.name);
      std::map<std::pair<int, int>, long> here;  // at this opening
      for (int s = 0; s < samples; ++s, ++total) {
        Eigen::VectorXd q(robot->dof());
        for (std::size_t j = 0; j < robot->dof(); ++j)
          q[j] = std::uniform_real_distribution<double>(robot->lowerLimits()[j],
                                                        robot->upperLimits()[j])(rng);
        for (const auto& pair : checker.collidingLinkPairs(q))
          ++touching[pair], ++here[pair];
      }
      for (const auto& [pair, hits] : here)
        if (hits >= always * samples) nearlyAlways.insert(pair);
    }
    std::ofstream srdf(out);
    if (!srdf) throw Error("cannot write '" + out + "'");
    srdf << "<?xml version=\"1.0\"?>\n<!-- Link pairs of " << urdf
         << " whose self-collision is not checked.\n     Written by build/bin/disable_collisions"
            " (benchmarks/disable_collisions.cpp) from "
         << total << "\n     uniform samples of the joint limits";
    if (!heldJoint.empty()) {
      srdf << " (" << samples << " at each of " << heldJoint << " =";
      for (double o : openings)
        srdf << " " << o;
      srdf << ")";
    }
    srdf << ". -->\n<robot name=\"" << std::filesystem::path(urdf).stem().string() << "\">\n";
    std::map<std::string, int> counts;
    // Every link pair with geometry, adjacent ones included (the checker's
    // selfCollisionPairs leaves those out).
    std::set<std::pair<int, int>> candidates(all.begin(), all.end());
    candidates.insert(adjacent.begin(), adjacent.end());
    for (const auto& pair : candidates) {
      const long hits = touching.count(pair) ? touching.at(pair) : 0;
      const char* reason = adjacent.count(pair)       ? "Adjacent"
                           : nearlyAlways.count(pair) ? "Always"
                           : hits == 0                ? "Never"
                                                      : nullptr;
      std::printf("%-18s %-18s in collision in %7ld of %ld samples%s%s\n",
                  names[pair.first].c_str(), names[pair.second].c_str(), hits, total,
                  reason ? ": disabled, " : "", reason ? reason : "");
      if (!reason) continue;
      ++counts[reason];
      srdf << "  <disable_collisions link1=\"" << names[pair.first] << "\" link2=\""
           << names[pair.second] << "\" reason=\"" << reason << "\"/>\n";
    }
    srdf << "</robot>\n";
    if (!srdf) throw Error("cannot write '" + out + "'");
    for (const auto& [reason, n] : counts)
      std::printf("%s: %d pairs\n", reason.c_str(), n);
  } catch (const std::exception& e) {
    std::cerr << "disable_collisions: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
