#include "cdf_mppi/scene/MoveItScene.h"

#include <yaml-cpp/yaml.h>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

#include "cdf_mppi/Error.h"
#include "cdf_mppi/robot/MeshLoader.h"

namespace cdf_mppi {

namespace {

/// moveit_msgs/CollisionObject's operations and shape_msgs/SolidPrimitive's types.
constexpr int kRemove = 1;
enum PrimitiveType { kBox = 1, kSphere = 2, kCylinder = 3, kCone = 4 };

/// Where a field is, for messages: "scene.yaml: object 'table': primitive 0".
class Context {
 public:
  explicit Context(std::string where) : where_(std::move(where)) {}
  Context operator/(const std::string& part) const { return Context(where_ + ": " + part); }
  [[noreturn]] void fail(const std::string& what) const { throw Error(where_ + ": " + what); }
  const std::string& where() const { return where_; }

 private:
  std::string where_;
};

double number(const YAML::Node& node, const char* key, const Context& at) {
  const YAML::Node value = node[key];
  if (!value) at.fail(std::string("no '") + key + "'");
  try {
    const double v = value.as<double>();
    if (!std::isfinite(v)) at.fail(std::string("'") + key + "' is not finite");
    return v;
  } catch (const YAML::Exception&) {
    at.fail(std::string("'") + key + "' is not a number");
  }
}

/// A geometry_msgs/Pose; an absent pose is the identity.
Eigen::Isometry3d pose(const YAML::Node& node, const Context& at) {
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  if (!node) return p;
  if (const YAML::Node position = node["position"])
    p.translation() = Eigen::Vector3d(number(position, "x", at / "position"),
                                      number(position, "y", at / "position"),
                                      number(position, "z", at / "position"));
  if (const YAML::Node orientation = node["orientation"]) {
    const Context o = at / "orientation";
    Eigen::Quaterniond q(number(orientation, "w", o), number(orientation, "x", o),
                         number(orientation, "y", o), number(orientation, "z", o));
    const double norm = q.norm();
    if (std::abs(norm - 1.0) > 1e-3) {
      std::ostringstream message;
      message << "the quaternion's norm is " << norm << ", not 1";
      o.fail(message.str());
    }
    p.linear() = q.normalized().toRotationMatrix();
  }
  return p;
}

std::vector<double> dimensions(const YAML::Node& primitive, std::size_t count, const Context& at) {
  const YAML::Node node = primitive["dimensions"];
  if (!node || !node.IsSequence() || node.size() < count)
    at.fail("needs " + std::to_string(count) + " dimensions");
  std::vector<double> d;
  for (std::size_t i = 0; i < count; ++i) {
    double v = 0.0;
    try {
      v = node[i].as<double>();
    } catch (const YAML::Exception&) {
      at.fail("dimension " + std::to_string(i) + " is not a number");
    }
    if (!(v > 0) || !std::isfinite(v))
      at.fail("dimension " + std::to_string(i) + " must be positive and finite");
    d.push_back(v);
  }
  return d;
}

/// A CONE (tip up along +z, its bounding box centred on the origin) as the
/// convex mesh of a pyramid on a 32-gon around its base circle: it holds the
/// cone, standing out by at most 0.5 % of the radius.
std::shared_ptr<const Mesh> coneMesh(double height, double radius, const std::string& source) {
  constexpr int kSides = 32;
  auto mesh = std::make_shared<Mesh>();
  mesh->source = source;
  const double around = radius / std::cos(M_PI / kSides);
  for (int k = 0; k < kSides; ++k) {
    const double a = 2 * M_PI * k / kSides;
    mesh->vertices.emplace_back(around * std::cos(a), around * std::sin(a), -height / 2);
  }
  const int tip = kSides, centre = kSides + 1;
  mesh->vertices.emplace_back(0, 0, height / 2);
  mesh->vertices.emplace_back(0, 0, -height / 2);
  for (int k = 0; k < kSides; ++k) {
    const int next = (k + 1) % kSides;
    mesh->triangles.emplace_back(k, next, tip);
    mesh->triangles.emplace_back(next, k, centre);
  }
  return mesh;
}

Obstacle primitiveObstacle(const YAML::Node& primitive, const Eigen::Isometry3d& placement,
                           std::string id, const Context& at) {
  Obstacle o;
  o.id = std::move(id);
  o.pose = placement;
  int type = 0;
  try {
    type = primitive["type"].as<int>();
  } catch (const YAML::Exception&) {
    at.fail("no integer 'type' (1 BOX, 2 SPHERE, 3 CYLINDER, 4 CONE)");
  }
  switch (type) {
    case kBox: {
      const std::vector<double> d = dimensions(primitive, 3, at);
      o.type = Obstacle::Type::Box;
      o.size = Eigen::Vector3d(d[0], d[1], d[2]);
      return o;
    }
    case kSphere:
      o.type = Obstacle::Type::Sphere;
      o.radius = dimensions(primitive, 1, at)[0];
      return o;
    case kCylinder: {
      const std::vector<double> d = dimensions(primitive, 2, at);
      o.type = Obstacle::Type::Cylinder;
      o.length = d[0];
      o.radius = d[1];
      return o;
    }
    case kCone: {
      const std::vector<double> d = dimensions(primitive, 2, at);
      o.type = Obstacle::Type::Mesh;
      o.mesh = coneMesh(d[0], d[1], at.where());
      return o;
    }
    default:
      at.fail("unknown primitive type " + std::to_string(type) +
              " (1 BOX, 2 SPHERE, 3 CYLINDER, 4 CONE)");
  }
}

/// A shape_msgs/Mesh: vertices {x, y, z}, triangles {vertex_indices: [i, j, k]}.
Obstacle meshObstacle(const YAML::Node& node, const Eigen::Isometry3d& placement, std::string id,
                      const Context& at) {
  Obstacle o;
  o.id = std::move(id);
  o.pose = placement;
  o.type = Obstacle::Type::Mesh;
  auto mesh = std::make_shared<Mesh>();
  mesh->source = at.where();
  const YAML::Node vertices = node["vertices"], triangles = node["triangles"];
  if (!vertices || !vertices.IsSequence() || !triangles || !triangles.IsSequence())
    at.fail("a mesh needs 'vertices' and 'triangles' lists");
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    const Context v = at / ("vertex " + std::to_string(i));
    mesh->vertices.emplace_back(number(vertices[i], "x", v), number(vertices[i], "y", v),
                                number(vertices[i], "z", v));
  }
  for (std::size_t i = 0; i < triangles.size(); ++i) {
    const YAML::Node corners = triangles[i]["vertex_indices"];
    const Context t = at / ("triangle " + std::to_string(i));
    if (!corners || !corners.IsSequence() || corners.size() != 3)
      t.fail("needs 3 'vertex_indices'");
    Eigen::Vector3i corner;
    for (int k = 0; k < 3; ++k) {
      const long long c = corners[k].as<long long>(-1);
      if (c < 0 || c >= static_cast<long long>(mesh->vertices.size()))
        t.fail("vertex index " + corners[k].as<std::string>("?") + " is not one of the " +
               std::to_string(mesh->vertices.size()) + " vertices");
      corner[k] = static_cast<int>(c);
    }
    mesh->triangles.push_back(corner);
  }
  o.mesh = std::move(mesh);
  return o;
}

void addObject(const YAML::Node& object, std::size_t index, const Context& source, Scene& scene) {
  const std::string id =
      object["id"] ? object["id"].as<std::string>() : "object_" + std::to_string(index);
  const Context at = source / ("object '" + id + "'");
  if (object["operation"] && object["operation"].as<int>() == kRemove) return;
  const Eigen::Isometry3d objectPose = pose(object["pose"], at / "pose");
  const YAML::Node primitives = object["primitives"], poses = object["primitive_poses"];
  const YAML::Node meshes = object["meshes"], meshPoses = object["mesh_poses"];
  const std::size_t count = primitives ? primitives.size() : 0;
  const std::size_t meshCount = meshes ? meshes.size() : 0;
  if ((poses ? poses.size() : 0) != count)
    at.fail(std::to_string(count) + " primitives but " + std::to_string(poses ? poses.size() : 0) +
            " primitive_poses");
  if ((meshPoses ? meshPoses.size() : 0) != meshCount)
    at.fail(std::to_string(meshCount) + " meshes but " +
            std::to_string(meshPoses ? meshPoses.size() : 0) + " mesh_poses");
  // One shape keeps the object's id; several are id/0, id/1, ..., meshes last.
  const auto shapeId = [&](std::size_t k) {
    return count + meshCount == 1 ? id : id + "/" + std::to_string(k);
  };
  for (std::size_t i = 0; i < count; ++i) {
    const Context p = at / ("primitive " + std::to_string(i));
    const Eigen::Isometry3d placement = objectPose * pose(poses[i], p / "pose");
    scene.add(primitiveObstacle(primitives[i], placement, shapeId(i), p));
  }
  for (std::size_t i = 0; i < meshCount; ++i) {
    const Context m = at / ("mesh " + std::to_string(i));
    const Eigen::Isometry3d placement = objectPose * pose(meshPoses[i], m / "pose");
    scene.add(meshObstacle(meshes[i], placement, shapeId(count + i), m));
  }
}

/// robot_state.joint_state: name and position lists of the same length.
void readJointState(const YAML::Node& state, const Context& at, Scene& scene) {
  if (!state || !state.IsMap() || !state["joint_state"]) return;
  const YAML::Node js = state["joint_state"];
  const YAML::Node names = js["name"], positions = js["position"];
  if (!names && !positions) return;
  if (!names.IsSequence() || !positions.IsSequence() || names.size() != positions.size())
    at.fail("robot_state.joint_state: 'name' and 'position' must be lists of one length");
  for (std::size_t i = 0; i < names.size(); ++i)
    scene.setJointValue(names[i].as<std::string>(), positions[i].as<double>());
}

}  // namespace

Scene parseMoveItScene(const std::string& yaml, const std::string& source) {
  const Context at(source);
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    at.fail(std::string("malformed YAML: ") + e.what());
  }
  const YAML::Node world = root.IsMap() ? root["world"] : YAML::Node();
  if (!world.IsMap() || !world["collision_objects"])
    at.fail("no 'world.collision_objects' (is it a moveit_msgs/PlanningScene?)");
  const YAML::Node objects = world["collision_objects"];
  if (!objects.IsSequence()) at.fail("'world.collision_objects' is not a list");
  Scene scene;
  try {
    for (std::size_t i = 0; i < objects.size(); ++i)
      addObject(objects[i], i, at, scene);
    readJointState(root["robot_state"], at, scene);
  } catch (const YAML::Exception& e) {
    at.fail(std::string("malformed scene: ") + e.what());
  } catch (const Error& e) {
    // Scene::add names the obstacle but not the file.
    const std::string message = e.what();
    if (message.rfind(source, 0) == 0) throw;
    at.fail(message);
  }
  return scene;
}

Scene loadMoveItScene(const std::string& path) {
  return parseMoveItScene(readFileWithin(path, Scene::kMaxFileBytes, "scene"), path);
}

Scene loadSceneFile(const std::string& path) {
  const auto endsWith = [&](const std::string& suffix) {
    return path.size() >= suffix.size() &&
           path.compare(path.size() - suffix.size(), suffix.size(), suffix) == 0;
  };
  if (endsWith(".json")) return Scene::load(path);
  if (endsWith(".yaml") || endsWith(".yml")) return loadMoveItScene(path);
  throw Error(path +
              ": unknown scene format (.json: the project's scene; .yaml / .yml: a MoveIt "
              "PlanningScene)");
}

namespace {

/// A number in its shortest form that reads back exactly.
std::string yamlNumber(double value) {
  char text[32];
  const std::to_chars_result end = std::to_chars(text, text + sizeof text, value);
  return std::string(text, end.ptr);
}

/// A YAML double-quoted string: ids may hold any character.
std::string yamlString(const std::string& text) {
  std::string quoted = "\"";
  for (const char c : text) {
    const unsigned char u = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\') {
      quoted += '\\';
      quoted += c;
    } else if (u < 0x20 || u == 0x7f) {
      static const char* const kHex = "0123456789abcdef";
      quoted += "\\x";
      quoted += kHex[u >> 4];
      quoted += kHex[u & 0xf];
    } else {
      quoted += c;
    }
  }
  return quoted + "\"";
}

std::string yamlPoint(const Eigen::Vector3d& p) {
  return "{x: " + yamlNumber(p.x()) + ", y: " + yamlNumber(p.y()) + ", z: " + yamlNumber(p.z()) +
         "}";
}

/// A geometry_msgs/Pose in flow style; the quaternion's w is made non-negative.
std::string yamlPose(const Eigen::Isometry3d& pose) {
  Eigen::Quaterniond q(pose.linear());
  q.normalize();
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  return "{position: " + yamlPoint(pose.translation()) + ", orientation: {x: " + yamlNumber(q.x()) +
         ", y: " + yamlNumber(q.y()) + ", z: " + yamlNumber(q.z()) + ", w: " + yamlNumber(q.w()) +
         "}}";
}

std::string yamlPrimitive(int type, const std::vector<double>& dimensions) {
  std::string text = "{type: " + std::to_string(type) + ", dimensions: [";
  for (std::size_t i = 0; i < dimensions.size(); ++i)
    text += (i ? ", " : "") + yamlNumber(dimensions[i]);
  return text + "]}";
}

void writeObject(const Obstacle& o, std::ostringstream& out) {
  const std::string indent = "      ";
  const Eigen::Isometry3d identity = Eigen::Isometry3d::Identity();
  out << "    - id: " << yamlString(o.id) << "\n"
      << indent << "header: {frame_id: world}\n"
      << indent << "pose: " << yamlPose(o.type == Obstacle::Type::PointCloud ? identity : o.pose)
      << "\n";
  std::vector<std::pair<std::string, Eigen::Isometry3d>> primitives;
  switch (o.type) {
    case Obstacle::Type::Sphere:
      primitives.emplace_back(yamlPrimitive(kSphere, {o.radius}), identity);
      break;
    case Obstacle::Type::Box:
      primitives.emplace_back(yamlPrimitive(kBox, {o.size.x(), o.size.y(), o.size.z()}), identity);
      break;
    case Obstacle::Type::Cylinder:
      primitives.emplace_back(yamlPrimitive(kCylinder, {o.length, o.radius}), identity);
      break;
    case Obstacle::Type::PointCloud:
      if (!(o.radius > 0))
        throw Error("obstacle '" + o.id +
                    "': a point cloud of bare points (radius 0) has no MoveIt shape; give the "
                    "cloud a radius to write its points as spheres");
      for (const Eigen::Vector3d& p : o.points) {
        Eigen::Isometry3d at = identity;
        at.translation() = p;
        primitives.emplace_back(yamlPrimitive(kSphere, {o.radius}), at);
      }
      break;
    case Obstacle::Type::Mesh:
      break;
  }
  if (!primitives.empty()) {
    out << indent << "primitives:\n";
    for (const auto& p : primitives)
      out << indent << "  - " << p.first << "\n";
    out << indent << "primitive_poses:\n";
    for (const auto& p : primitives)
      out << indent << "  - " << yamlPose(p.second) << "\n";
  }
  if (o.type == Obstacle::Type::Mesh) {
    if (!o.mesh) throw Error("obstacle '" + o.id + "': a mesh obstacle without its mesh");
    out << indent << "meshes:\n" << indent << "  - vertices:\n";
    for (const Eigen::Vector3d& v : o.mesh->vertices)
      out << indent << "      - " << yamlPoint(v) << "\n";
    out << indent << "    triangles:\n";
    for (const Eigen::Vector3i& t : o.mesh->triangles)
      out << indent << "      - {vertex_indices: [" << t[0] << ", " << t[1] << ", " << t[2]
          << "]}\n";
    out << indent << "mesh_poses:\n" << indent << "  - " << yamlPose(identity) << "\n";
  }
  out << indent << "operation: 0\n";
}

}  // namespace

std::string toMoveItYaml(const Scene& scene) {
  std::ostringstream out;
  out << "# moveit_msgs/PlanningScene written by cdf_mppi; poses in the robot's base frame\n"
      << "name: cdf_mppi_scene\n"
      << "robot_state:\n"
      << "  joint_state:\n";
  std::string names, positions;
  for (const auto& [joint, value] : scene.jointValues()) {
    names += (names.empty() ? "" : ", ") + yamlString(joint);
    positions += (positions.empty() ? "" : ", ") + yamlNumber(value);
  }
  out << "    name: [" << names << "]\n"
      << "    position: [" << positions << "]\n"
      << "world:\n";
  if (scene.empty()) {
    out << "  collision_objects: []\n";
  } else {
    out << "  collision_objects:\n";
    for (const Obstacle& o : scene.obstacles())
      writeObject(o, out);
  }
  out << "is_diff: false\n";
  return out.str();
}

void saveMoveItScene(const Scene& scene, const std::string& path) {
  const std::string text = toMoveItYaml(scene);
  std::ofstream file(path, std::ios::binary);
  if (!file) throw Error(path + ": cannot write the scene");
  file << text;
  file.close();
  if (!file) throw Error(path + ": writing the scene failed");
}

}  // namespace cdf_mppi
