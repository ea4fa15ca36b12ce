// Builds a RobotModel from urdfdom's parse tree: orders the links from the
// base, picks the planning chain, resolves and loads collision geometry.
#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

#include <yaml-cpp/yaml.h>
#include <boost/property_tree/ptree.hpp>

#include <algorithm>
#include <boost/property_tree/xml_parser.hpp>
#include <cmath>
#include <filesystem>
#include <functional>
#include <iostream>
#include <limits>
#include <map>
#include <mutex>
#include <sstream>

#include "cdf_mppi/Error.h"
#include "cdf_mppi/robot/MeshLoader.h"
#include "cdf_mppi/robot/RobotModel.h"

namespace cdf_mppi {

namespace {

/// Collects what urdfdom logs while parsing, so errors can carry its reasons.
class CapturedLog : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN) lines_ += "\n  " + text;
  }
  const std::string& lines() const { return lines_; }

 private:
  std::string lines_;
};

std::mutex& parserMutex() {
  static std::mutex m;  // console_bridge's handler is process-global
  return m;
}

Eigen::Isometry3d toIsometry(const urdf::Pose& pose) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z);
  t.linear() =
      Eigen::Quaterniond(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z)
          .normalized()
          .toRotationMatrix();
  return t;
}

}  // namespace

/// Does the work of RobotModel::parseUrdf; a class so that it may fill the model.
class UrdfReader {
 public:
  UrdfReader(const std::string& source, const std::string& baseDir,
             const RobotModel::LoadOptions& options)
      : source_(source), baseDir_(baseDir), options_(options) {}

  RobotModel read(const std::string& xml) {
    const urdf::ModelInterfaceSharedPtr urdfModel = parse(xml);
    RobotModel model;
    model.name_ = urdfModel->getName();
    model.source_ = source_;
    addLinks(*urdfModel, model);
    holdJoints(model);
    addFieldBodies(model);
    const int tip = chooseTip(model);
    markChain(model, tip);
    model.finalize(tip);
    return model;
  }

 private:
  Error error(const std::string& what) const { return Error(source_ + ": " + what); }

  urdf::ModelInterfaceSharedPtr parse(const std::string& xml) {
    requireXmlNesting(xml, source_ + ": malformed URDF");
    const boost::property_tree::ptree tree = readTree(xml);
    requireJointTree(tree);
    readExtension(tree);
    std::lock_guard<std::mutex> lock(parserMutex());
    CapturedLog log;
    console_bridge::useOutputHandler(&log);
    urdf::ModelInterfaceSharedPtr model;
    try {
      model = urdf::parseURDF(xml);
    } catch (const std::exception& e) {
      console_bridge::restorePreviousOutputHandler();
      throw error(std::string("malformed URDF: ") + e.what());
    }
    console_bridge::restorePreviousOutputHandler();
    if (!model) throw error("malformed URDF:" + log.lines());
    return model;
  }

  /// The XML as boost reads it, for what urdfdom does not check or read;
  /// text that boost refuses is refused, lest it pass unseen to the more
  /// lenient tinyxml of urdfdom.
  boost::property_tree::ptree readTree(const std::string& xml) const {
    namespace pt = boost::property_tree;
    pt::ptree tree;
    std::istringstream in(xml);
    try {
      pt::read_xml(in, tree);
    } catch (const pt::xml_parser_error& e) {
      throw error("malformed URDF: line " + std::to_string(e.line()) + ": " + e.message());
    }
    return tree;
  }

  /// urdfdom links its tree from the joints without checking that it is one:
  /// a link that is its own ancestor keeps the links of the loop alive (shared
  /// pointers in a cycle, leaked) and out of the tree, a link that two joints
  /// name as their child hangs under both parents. Checked on the XML first.
  void requireJointTree(const boost::property_tree::ptree& tree) const {
    const auto robot = tree.get_child_optional("robot");
    if (!robot) return;
    std::map<std::string, std::pair<std::string, std::string>> parentOf;  // link: joint, parent
    for (const auto& [tag, node] : *robot) {
      if (tag != "joint") continue;
      const std::string joint = node.get("<xmlattr>.name", "");
      const std::string parent = node.get("parent.<xmlattr>.link", "");
      const std::string child = node.get("child.<xmlattr>.link", "");
      if (parent.empty() || child.empty()) continue;  // urdfdom names what is missing
      const auto [known, added] = parentOf.try_emplace(child, joint, parent);
      if (!added)
        throw error("link '" + child + "' is the child of two joints, '" + known->second.first +
                    "' and '" + joint + "'");
    }
    // Up from every link: a walk that meets its own path has gone round a
    // loop; one that meets a walked link stops, so that each is walked once.
    enum class Walk { OnPath, ToRoot };
    std::map<std::string, Walk> walked;
    for (const auto& start : parentOf) {
      std::vector<std::string> path;
      for (std::string link = start.first;;) {
        const auto seen = walked.find(link);
        if (seen != walked.end()) {
          if (seen->second == Walk::OnPath)
            throw error("joint '" + parentOf.at(link).first + "' makes link '" + link +
                        "' its own ancestor");
          break;
        }
        const auto up = parentOf.find(link);
        if (up == parentOf.end()) break;
        walked[link] = Walk::OnPath;
        path.push_back(link);
        link = up->second.second;
      }
      for (const std::string& link : path)
        walked[link] = Walk::ToRoot;
    }
  }

  /// The project's <cdf_mppi> element (RobotModel's documentation).
  void readExtension(const boost::property_tree::ptree& tree) {
    held_ = options_.heldJointValues;
    fieldBodies_ = options_.fieldBodies;
    const auto robot = tree.get_child_optional("robot");
    if (!robot) return;
    for (const auto& [tag, node] : *robot) {
      if (tag != "cdf_mppi") continue;
      const std::string file = node.get("<xmlattr>.field_bodies", "");
      if (fieldBodies_.empty() && !file.empty())
        fieldBodies_ = (std::filesystem::path(baseDir_) / file).string();
      for (const auto& [childTag, child] : node) {
        if (childTag != "held_joint") continue;
        const std::string name = child.get("<xmlattr>.name", "");
        const std::string value = child.get("<xmlattr>.value", "");
        double v = 0.0;
        std::istringstream in(value);
        if (name.empty() || !(in >> v) || !in.eof())
          throw error("<cdf_mppi><held_joint name='" + name + "' value='" + value +
                      "'>: expected a joint name and a number");
        held_.try_emplace(name, v);  // LoadOptions win
      }
    }
  }

  /// Gives every joint named to be held its value, refusing what cannot be held.
  void holdJoints(RobotModel& model) const {
    for (const auto& [name, value] : held_) {
      const int index = model.findJoint(name);
      if (index < 0) throw error("held joint '" + name + "' is not a joint of the robot");
      Joint& joint = model.joints_[index];
      if (!joint.movable()) throw error("held joint '" + name + "' is fixed");
      if (joint.mimicOf >= 0)
        throw error("held joint '" + name + "' mimics '" + model.joints_[joint.mimicOf].name +
                    "': hold that joint instead");
      if (!(value >= joint.lower - 1e-9 && value <= joint.upper + 1e-9)) {
        std::ostringstream msg;
        msg << "held joint '" << name << "': value " << value << " is outside its limits ["
            << joint.lower << ", " << joint.upper << "]";
        throw error(msg.str());
      }
      joint.heldValue = value;
    }
  }

  void addFieldBodies(RobotModel& model) const {
    if (fieldBodies_.empty() || fieldBodies_ == "none") return;
    const std::string text = readFileWithin(fieldBodies_, kMaxRobotFileBytes, "field bodies");
    const std::string what = fieldBodies_ + " (field bodies of " + source_ + ")";
    YAML::Node root;
    try {
      root = YAML::Load(text);
    } catch (const YAML::Exception& e) {
      throw Error(what + ": malformed YAML: " + e.what());
    }
    if (!root.IsMap()) throw Error(what + ": expected a map from link names to capsule lists");
    for (const auto& entry : root) {
      const std::string name = entry.first.as<std::string>("");
      const int link = model.findLink(name);
      if (link < 0) throw Error(what + ": '" + name + "' is not a link of the robot");
      if (!entry.second.IsSequence())
        throw Error(what + ": link '" + name + "': expected a list of capsules");
      std::size_t k = 0;
      for (const YAML::Node& item : entry.second) {
        model.links_[link].fieldBodies.push_back(
            readCapsule(item, what + ": link '" + name + "' capsule " + std::to_string(k++), link));
      }
      requireCovered(model.links_[link], what);
    }
  }

  static Capsule readCapsule(const YAML::Node& item, const std::string& what, int link) {
    std::vector<double> v;
    if (item.IsSequence())
      for (const YAML::Node& x : item)
        v.push_back(x.as<double>(std::numeric_limits<double>::quiet_NaN()));
    const bool finite = (v.size() == 7 || v.size() == 8) &&
                        std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
    const double disc = v.size() == 8 ? v[7] : 0.0;
    if (!finite || !(v[6] > 0.0) || !(std::abs(v[6]) < 1e6) || !(disc >= 0.0 && disc < 1e6))
      throw Error(what +
                  ": expected [ax, ay, az, bx, by, bz, radius] or [ax, ay, az, bx, by, bz, radius, "
                  "disc] with radius > 0 and disc >= 0");
    Capsule c{{v[0], v[1], v[2]}, {v[3], v[4], v[5]}, v[6], link, disc};
    if (disc > 0.0 && !((c.b - c.a).norm() > 1e-9))
      throw Error(what + ": a disc of radius " + std::to_string(disc) +
                  " needs an axis: a and b are the same point");
    return c;
  }

  /// The bodies must hold the link's collision meshes and boxes, or the
  /// field would call free what the judge calls in collision.
  static void requireCovered(const Link& link, const std::string& what) {
    for (const PlacedShape& s : link.collision) {
      std::vector<Eigen::Vector3d> corners;
      if (s.shape.type == Shape::Type::Mesh) corners = s.shape.mesh->vertices;
      if (s.shape.type == Shape::Type::Box) corners = boxCorners(s.shape.size);
      for (const Eigen::Vector3d& corner : corners) {
        const Eigen::Vector3d p = s.pose * corner;
        double outside = std::numeric_limits<double>::infinity();
        for (const Capsule& c : link.fieldBodies)
          outside = std::min(outside, c.signedDistance(p));
        if (outside > 1e-6) {
          std::ostringstream msg;
          msg << what << ": link '" << link.name << "': the capsules leave its collision " << s.name
              << " uncovered, by " << outside * 1000 << " mm at (" << p.transpose() << ")";
          throw Error(msg.str());
        }
      }
    }
  }

  void addLinks(const urdf::ModelInterface& urdfModel, RobotModel& model) {
    urdf::LinkConstSharedPtr base =
        options_.baseLink.empty() ? urdfModel.getRoot() : urdfModel.getLink(options_.baseLink);
    if (!base) throw error("base link '" + options_.baseLink + "' does not exist");
    // Breadth-first, so that every parent precedes its children.
    std::vector<std::pair<urdf::LinkConstSharedPtr, int>> queue{{base, -1}};
    for (std::size_t i = 0; i < queue.size(); ++i) {
      const auto [urdfLink, parent] = queue[i];
      Link link;
      link.name = urdfLink->name;
      link.parent = parent;
      const int index = static_cast<int>(model.links_.size());
      if (parent >= 0) {
        link.parentJoint = static_cast<int>(model.joints_.size());
        model.joints_.push_back(makeJoint(*urdfLink->parent_joint, parent, index));
      }
      addGeometry(*urdfLink, link);
      model.links_.push_back(std::move(link));
      for (const urdf::LinkSharedPtr& child : urdfLink->child_links)
        queue.emplace_back(child, index);
    }
    resolveMimics(urdfModel, model);
  }

  Joint makeJoint(const urdf::Joint& j, int parent, int child) const {
    Joint joint;
    joint.name = j.name;
    joint.parentLink = parent;
    joint.childLink = child;
    joint.origin = toIsometry(j.parent_to_joint_origin_transform);
    joint.axis = Eigen::Vector3d(j.axis.x, j.axis.y, j.axis.z);
    switch (j.type) {
      case urdf::Joint::REVOLUTE:
        joint.type = Joint::Type::Revolute;
        break;
      case urdf::Joint::CONTINUOUS:
        joint.type = Joint::Type::Continuous;
        break;
      case urdf::Joint::PRISMATIC:
        joint.type = Joint::Type::Prismatic;
        break;
      case urdf::Joint::FIXED:
        joint.type = Joint::Type::Fixed;
        break;
      default:
        throw error("joint '" + j.name +
                    "': only revolute, continuous, prismatic and fixed joints "
                    "are supported");
    }
    if (!joint.movable()) return joint;
    if (!(joint.axis.norm() > 1e-12)) throw error("joint '" + j.name + "': axis is zero");
    joint.axis.normalize();
    if (joint.type == Joint::Type::Continuous) {
      // A continuous joint gets one turn so that limit projection stays defined.
      joint.lower = -M_PI;
      joint.upper = M_PI;
    } else {
      if (!j.limits) throw error("joint '" + j.name + "': <limit> is missing");
      joint.lower = j.limits->lower;
      joint.upper = j.limits->upper;
      if (!(std::isfinite(joint.lower) && std::isfinite(joint.upper) && joint.lower <= joint.upper))
        throw error("joint '" + j.name + "': limits lower=" + std::to_string(joint.lower) +
                    " upper=" + std::to_string(joint.upper) + " are not an interval");
    }
    // urdfdom asks every <limit> for a velocity; files write 0 for none.
    if (j.limits) {
      const double velocity = j.limits->velocity;
      if (!(velocity >= 0))
        throw error("joint '" + j.name + "': velocity limit " + std::to_string(velocity) +
                    " is not a speed");
      if (velocity > 0) joint.velocityLimit = velocity;
    }
    joint.heldValue =
        std::min(std::max(0.0, joint.lower), joint.upper);  // holdJoints may change it
    return joint;
  }

  void resolveMimics(const urdf::ModelInterface& urdfModel, RobotModel& model) const {
    for (Joint& joint : model.joints_) {
      const urdf::JointConstSharedPtr j = urdfModel.getJoint(joint.name);
      if (!j->mimic) continue;
      for (std::size_t k = 0; k < model.joints_.size(); ++k)
        if (model.joints_[k].name == j->mimic->joint_name) joint.mimicOf = static_cast<int>(k);
      if (joint.mimicOf < 0)
        throw error("joint '" + joint.name + "' mimics unknown joint '" + j->mimic->joint_name +
                    "'");
      joint.mimicMultiplier = j->mimic->multiplier;
      joint.mimicOffset = j->mimic->offset;
    }
  }

  void addGeometry(const urdf::Link& urdfLink, Link& link) const {
    for (const urdf::VisualSharedPtr& visual : urdfLink.visual_array) {
      if (!visual || !visual->geometry || visual->geometry->type != urdf::Geometry::MESH) continue;
      const auto& mesh = static_cast<const urdf::Mesh&>(*visual->geometry);
      if (resolveResourcePath(mesh.filename, baseDir_, options_.packagePaths).empty())
        std::cerr << "warning: " << source_ << ": link '" << link.name << "': visual mesh '"
                  << mesh.filename << "' not found; visual geometry is not used\n";
    }
    int count = 0;
    for (const urdf::CollisionSharedPtr& collision : urdfLink.collision_array) {
      if (!collision || !collision->geometry) continue;
      PlacedShape placed;
      placed.pose = toIsometry(collision->origin);
      placed.name = link.name + "/" + std::to_string(count++);
      placed.shape = makeShape(*collision->geometry, link.name);
      placed.shape.validate(source_ + ": link '" + link.name + "' collision " + placed.name);
      link.collision.push_back(std::move(placed));
    }
  }

  Shape makeShape(const urdf::Geometry& g, const std::string& linkName) const {
    switch (g.type) {
      case urdf::Geometry::SPHERE:
        return Shape::sphere(static_cast<const urdf::Sphere&>(g).radius);
      case urdf::Geometry::BOX: {
        const urdf::Vector3& d = static_cast<const urdf::Box&>(g).dim;
        return Shape::box(Eigen::Vector3d(d.x, d.y, d.z));
      }
      case urdf::Geometry::CYLINDER: {
        const auto& c = static_cast<const urdf::Cylinder&>(g);
        return Shape::cylinder(c.radius, c.length);
      }
      case urdf::Geometry::MESH: {
        const auto& m = static_cast<const urdf::Mesh&>(g);
        std::vector<std::string> tried;
        const std::string path =
            resolveResourcePath(m.filename, baseDir_, options_.packagePaths, &tried);
        if (path.empty()) {
          std::string where;
          for (const std::string& t : tried)
            where += "\n  " + t;
          throw error("link '" + linkName + "': collision mesh '" + m.filename +
                      "' not found; looked at:" + where);
        }
        try {
          const auto mesh = loadMesh(path, Eigen::Vector3d(m.scale.x, m.scale.y, m.scale.z));
          if (options_.requireClosedMeshes) requireClosed(*mesh);
          return Shape::fromMesh(mesh);
        } catch (const Error& e) {
          throw error("link '" + linkName + "': " + e.what());
        }
      }
    }
    throw error("link '" + linkName + "': unknown collision geometry");
  }

  /// The named tip, or the end of the chain with the most movable joints
  /// (ties: the deeper chain, then the link listed first).
  int chooseTip(const RobotModel& model) const {
    if (!options_.tipLink.empty()) {
      const int tip = model.findLink(options_.tipLink);
      if (tip < 0) throw error("tip link '" + options_.tipLink + "' is not below the base link");
      return tip;
    }
    std::vector<int> movable(model.links_.size(), 0), depth(model.links_.size(), 0);
    int best = 0;
    for (std::size_t i = 1; i < model.links_.size(); ++i) {
      const Link& link = model.links_[i];
      const Joint& joint = model.joints_[link.parentJoint];
      const bool planned = joint.movable() && joint.mimicOf < 0 && !held_.count(joint.name);
      movable[i] = movable[link.parent] + (planned ? 1 : 0);
      depth[i] = depth[link.parent] + 1;
      if (std::make_pair(movable[i], depth[i]) > std::make_pair(movable[best], depth[best]))
        best = static_cast<int>(i);
    }
    return best;
  }

  void markChain(RobotModel& model, int tip) const {
    std::vector<int> chain;
    for (int link = tip; link > 0; link = model.links_[link].parent)
      chain.push_back(model.links_[link].parentJoint);
    for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
      Joint& joint = model.joints_[*it];
      if (!joint.movable() || joint.mimicOf >= 0 || held_.count(joint.name)) continue;
      joint.activeIndex = static_cast<int>(model.active_.size());
      model.active_.push_back(*it);
    }
    if (model.active_.empty())
      throw error("no movable joint between base '" + model.links_[0].name + "' and tip '" +
                  model.links_[tip].name + "'");
  }

  std::string source_, baseDir_;
  const RobotModel::LoadOptions& options_;
  std::map<std::string, double> held_;  // LoadOptions' and the URDF's
  std::string fieldBodies_;             // path, "none" or empty
};

RobotModel RobotModel::loadUrdf(const std::string& path, const LoadOptions& options) {
  const std::string text = readFileWithin(path, kMaxRobotFileBytes, "URDF");
  const std::string dir = std::filesystem::absolute(path).parent_path().string();
  return parseUrdf(text, path, dir, options);
}

RobotModel RobotModel::parseUrdf(const std::string& xml, const std::string& sourceName,
                                 const std::string& baseDir, const LoadOptions& options) {
  return UrdfReader(sourceName, baseDir, options).read(xml);
}

}  // namespace cdf_mppi
