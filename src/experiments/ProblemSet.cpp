#include "cdf_mppi/experiments/ProblemSet.h"

#include <yaml-cpp/yaml.h>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "cdf_mppi/Error.h"
#include "cdf_mppi/robot/MeshLoader.h"
#include "cdf_mppi/scene/Scene.h"

namespace cdf_mppi::planning {

namespace fs = std::filesystem;

namespace {

/// Throws unless every key of `node` is one of `known`: a misspelt field is
/// never silently ignored.
void checkKeys(const YAML::Node& node, const std::set<std::string>& known,
               const std::string& where) {
  for (const auto& entry : node) {
    const std::string key = entry.first.as<std::string>();
    if (!known.count(key)) {
      std::string list;
      for (const std::string& k : known)
        list += (list.empty() ? "" : ", ") + k;
      throw Error(where + ": unknown field '" + key + "' (known: " + list + ")");
    }
  }
}

std::string text(const YAML::Node& node, const char* key, const std::string& where) {
  const YAML::Node value = node[key];
  if (!value || !value.IsScalar() || value.Scalar().empty())
    throw Error(where + ": '" + key + "' must be a non-empty string");
  return value.Scalar();
}

double finite(const YAML::Node& node, const std::string& where) {
  double v = 0.0;
  try {
    v = node.as<double>();
  } catch (const YAML::Exception&) {
    throw Error(where + " is not a number");
  }
  if (!std::isfinite(v)) throw Error(where + " is not finite");
  return v;
}

Eigen::VectorXd configuration(const YAML::Node& node, const char* key, const std::string& where) {
  const YAML::Node value = node[key];
  if (!value || !value.IsSequence() || value.size() == 0)
    throw Error(where + ": '" + key + "' must be a list of joint values (rad)");
  Eigen::VectorXd q(static_cast<Eigen::Index>(value.size()));
  for (std::size_t i = 0; i < value.size(); ++i)
    q[static_cast<Eigen::Index>(i)] =
        finite(value[i], where + ": " + key + " value " + std::to_string(i));
  return q;
}

std::string resolve(const std::string& path, const std::string& folder) {
  const fs::path p(path);
  return p.is_absolute() || folder.empty() ? path
                                           : (fs::path(folder) / p).lexically_normal().string();
}

std::string relativeTo(const std::string& path, const fs::path& folder) {
  if (path.empty()) return path;
  const fs::path relative = fs::absolute(path).lexically_normal().lexically_relative(folder);
  return relative.empty() ? fs::absolute(path).string() : relative.string();
}

YAML::Node flowList(const Eigen::VectorXd& q) {
  YAML::Node list(YAML::NodeType::Sequence);
  for (Eigen::Index i = 0; i < q.size(); ++i)
    list.push_back(q[i]);
  list.SetStyle(YAML::EmitterStyle::Flow);
  return list;
}

}  // namespace

ProblemSet::ProblemSet(std::vector<ProblemSpec> problems) : problems_(std::move(problems)) {
  std::set<std::string> names;
  for (const ProblemSpec& p : problems_) {
    if (p.name.empty()) throw Error("problem set: a problem has no name");
    if (!names.insert(p.name).second)
      throw Error("problem set: two problems are named '" + p.name + "'");
  }
}

ProblemSet ProblemSet::load(const std::string& path) {
  return parse(readFileWithin(path, Scene::kMaxFileBytes, "problem set"), path,
               fs::path(path).parent_path().string());
}

ProblemSet ProblemSet::parse(const std::string& yaml, const std::string& source,
                             const std::string& folder) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    throw Error(source + ": not YAML: " + e.what());
  }
  if (!root.IsMap()) throw Error(source + ": a problem set is a map with 'problems'");
  checkKeys(root, {"robot", "problems"}, source);
  std::string urdf, srdf;
  if (const YAML::Node robot = root["robot"]) {
    if (!robot.IsMap()) throw Error(source + ": 'robot' must be a map with 'urdf'");
    checkKeys(robot, {"urdf", "srdf"}, source + ": robot");
    urdf = text(robot, "urdf", source + ": robot");
    if (robot["srdf"]) srdf = text(robot, "srdf", source + ": robot");
  }
  const YAML::Node list = root["problems"];
  if (!list || !list.IsSequence() || list.size() == 0)
    throw Error(source + ": 'problems' must be a non-empty list");
  std::vector<ProblemSpec> problems;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const YAML::Node node = list[i];
    std::string where = source + ": problem " + std::to_string(i);
    if (!node.IsMap()) throw Error(where + " is not a map");
    ProblemSpec p;
    p.name = text(node, "name", where);
    where += " ('" + p.name + "')";
    checkKeys(node, {"name", "scene", "start", "goal", "joints", "urdf", "srdf"}, where);
    p.urdf = node["urdf"] ? text(node, "urdf", where) : urdf;
    if (p.urdf.empty()) throw Error(where + ": no 'urdf', and the set's 'robot' names none");
    p.srdf = node["srdf"] ? text(node, "srdf", where) : node["urdf"] ? "" : srdf;
    p.urdf = resolve(p.urdf, folder);
    if (!p.srdf.empty()) p.srdf = resolve(p.srdf, folder);
    p.scene = resolve(text(node, "scene", where), folder);
    p.start = configuration(node, "start", where);
    p.goal = configuration(node, "goal", where);
    if (const YAML::Node joints = node["joints"]) {
      if (!joints.IsMap()) throw Error(where + ": 'joints' must map joint names to positions");
      for (const auto& entry : joints) {
        const std::string joint = entry.first.as<std::string>();
        p.heldJoints[joint] = finite(entry.second, where + ": joints: '" + joint + "'");
      }
    }
    problems.push_back(std::move(p));
  }
  try {
    return ProblemSet(std::move(problems));
  } catch (const Error& e) {
    throw Error(source + ": " + e.what());
  }
}

void ProblemSet::save(const std::string& path) const {
  const fs::path folder = fs::absolute(path).parent_path().lexically_normal();
  YAML::Emitter out;
  out << YAML::BeginMap << YAML::Key << "problems" << YAML::Value << YAML::BeginSeq;
  for (const ProblemSpec& p : problems_) {
    YAML::Node node;
    node["name"] = p.name;
    node["urdf"] = relativeTo(p.urdf, folder);
    if (!p.srdf.empty()) node["srdf"] = relativeTo(p.srdf, folder);
    node["scene"] = relativeTo(p.scene, folder);
    node["start"] = flowList(p.start);
    node["goal"] = flowList(p.goal);
    for (const auto& [joint, value] : p.heldJoints)
      node["joints"][joint] = value;
    out << node;
  }
  out << YAML::EndSeq << YAML::EndMap;
  const fs::path temporary = fs::path(path + ".partial");
  {
    std::ofstream file(temporary);
    if (!(file << out.c_str() << "\n")) throw Error(path + ": cannot write the problem set");
  }
  fs::rename(temporary, path);
}

ProblemSet ProblemSet::shard(std::size_t index, std::size_t count) const {
  if (count == 0 || index >= count)
    throw Error("shard " + std::to_string(index + 1) + "/" + std::to_string(count) +
                " does not exist (1 <= i <= n)");
  std::vector<ProblemSpec> slice;
  for (std::size_t i = index; i < problems_.size(); i += count)
    slice.push_back(problems_[i]);
  return ProblemSet(std::move(slice));
}

std::pair<std::size_t, std::size_t> parseShard(const std::string& shardText) {
  std::size_t i = 0, n = 0;
  char slash = 0, rest = 0;
  std::istringstream in(shardText);
  if (!(in >> i >> slash >> n) || slash != '/' || (in >> rest) || i < 1 || n < 1 || i > n ||
      shardText.find('-') != std::string::npos)
    throw Error("--shard '" + shardText + "': expected i/n with 1 <= i <= n (e.g. 3/8)");
  return {i - 1, n};
}

}  // namespace cdf_mppi::planning
