#include "cdf_mppi/scene/MoveItScene.h"

#include <yaml-cpp/yaml.h>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <set>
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

/// The rotation of a quaternion whose norm is 1 but for an export's
/// rounding (off by at most 1e-3, normalised); any other is refused.
Eigen::Matrix3d unitRotation(const Eigen::Quaterniond& q, const Context& at) {
  const double norm = q.norm();
  if (std::abs(norm - 1.0) > 1e-3) {
    std::ostringstream message;
    message << "the quaternion's norm is " << norm << ", not 1";
    at.fail(message.str());
  }
  return q.normalized().toRotationMatrix();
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
    p.linear() =
        unitRotation(Eigen::Quaterniond(number(orientation, "w", o), number(orientation, "x", o),
                                        number(orientation, "y", o), number(orientation, "z", o)),
                     o);
  }
  return p;
}

/// Dimension `index` of a shape, refused unless positive and finite.
double positiveDimension(double value, std::size_t index, const Context& at) {
  if (!(value > 0) || !std::isfinite(value))
    at.fail("dimension " + std::to_string(index) + " must be positive and finite");
  return value;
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
    d.push_back(v);  // solidObstacle checks it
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

/// The solids both of MoveIt's formats have.
enum class Solid { Box, Sphere, Cylinder, Cone };

/// How many dimensions a solid has.
std::size_t dimensionCount(Solid solid) {
  return solid == Solid::Box ? 3 : solid == Solid::Sphere ? 1 : 2;
}

/// A solid obstacle from its dimensions (dimensionCount of them, each
/// checked), in shape_msgs/SolidPrimitive's order: box x y z; sphere radius;
/// cylinder and cone height, radius.
Obstacle solidObstacle(Solid solid, const std::vector<double>& d,
                       const Eigen::Isometry3d& placement, std::string id, const Context& at) {
  for (std::size_t i = 0; i < dimensionCount(solid); ++i)
    positiveDimension(d[i], i, at);
  Obstacle o;
  o.id = std::move(id);
  o.pose = placement;
  switch (solid) {
    case Solid::Box:
      o.type = Obstacle::Type::Box;
      o.size = Eigen::Vector3d(d[0], d[1], d[2]);
      break;
    case Solid::Sphere:
      o.type = Obstacle::Type::Sphere;
      o.radius = d[0];
      break;
    case Solid::Cylinder:
      o.type = Obstacle::Type::Cylinder;
      o.length = d[0];
      o.radius = d[1];
      break;
    case Solid::Cone:
      o.type = Obstacle::Type::Mesh;
      o.mesh = coneMesh(d[0], d[1], at.where());
      break;
  }
  return o;
}

Obstacle primitiveObstacle(const YAML::Node& primitive, const Eigen::Isometry3d& placement,
                           std::string id, const Context& at) {
  int type = 0;
  try {
    type = primitive["type"].as<int>();
  } catch (const YAML::Exception&) {
    at.fail("no integer 'type' (1 BOX, 2 SPHERE, 3 CYLINDER, 4 CONE)");
  }
  Solid solid = Solid::Box;
  switch (type) {
    case kBox:
      solid = Solid::Box;
      break;
    case kSphere:
      solid = Solid::Sphere;
      break;
    case kCylinder:
      solid = Solid::Cylinder;
      break;
    case kCone:
      solid = Solid::Cone;
      break;
    default:
      at.fail("unknown primitive type " + std::to_string(type) +
              " (1 BOX, 2 SPHERE, 3 CYLINDER, 4 CONE)");
  }
  return solidObstacle(solid, dimensions(primitive, dimensionCount(solid), at), placement,
                       std::move(id), at);
}

/// Checks a triangle's corner `index` (as the file wrote it: `text`)
/// against the mesh's `vertexCount` vertices.
int vertexIndex(long long index, const std::string& text, std::size_t vertexCount,
                const Context& at) {
  if (index < 0 || index >= static_cast<long long>(vertexCount))
    at.fail("vertex index " + text + " is not one of the " + std::to_string(vertexCount) +
            " vertices");
  return static_cast<int>(index);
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
    for (int k = 0; k < 3; ++k)
      corner[k] = vertexIndex(corners[k].as<long long>(-1), corners[k].as<std::string>("?"),
                              mesh->vertices.size(), t);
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

// ------------------------------------------------- MoveIt's .scene text

namespace {

/// Reads a .scene text token by token, as MoveIt does, keeping each token's
/// line for messages.
class SceneTextReader {
 public:
  SceneTextReader(const std::string& text, std::string source)
      : text_(text), source_(std::move(source)) {}

  /// Where the last token read (or the end) is: "scene.scene: line 7: <where>".
  Context at(const std::string& where = "") const {
    const Context line(source_ + ": line " + std::to_string(line_));
    return where.empty() ? line : line / where;
  }

  /// The rest of the current line, trimmed (the scene's name, an object's id).
  std::string restOfLine() {
    const std::size_t end = std::min(text_.find('\n', position_), text_.size());
    std::string rest = text_.substr(position_, end - position_);
    position_ = end;
    const std::size_t first = rest.find_first_not_of(" \t\r");
    if (first == std::string::npos) return "";
    return rest.substr(first, rest.find_last_not_of(" \t\r") + 1 - first);
  }

  /// The next token; "" at the end of the text.
  std::string token() {
    while (position_ < text_.size() && std::isspace(static_cast<unsigned char>(text_[position_])))
      if (text_[position_++] == '\n') ++line_;
    const std::size_t begin = position_;
    while (position_ < text_.size() && !std::isspace(static_cast<unsigned char>(text_[position_])))
      ++position_;
    return text_.substr(begin, position_ - begin);
  }

  /// The next token, which must be there: the file must not end before `what`.
  std::string required(const std::string& what, const std::string& where) {
    std::string t = token();
    if (t.empty())
      at(where).fail("truncated: the file ends before " + what + " (no '.' closes the scene)");
    return t;
  }

  double number(const std::string& what, const std::string& where) {
    const std::string t = required(what, where);
    char* end = nullptr;
    const double v = std::strtod(t.c_str(), &end);
    if (end != t.c_str() + t.size()) at(where).fail(what + ": '" + t + "' is not a number");
    if (!std::isfinite(v)) at(where).fail(what + ": '" + t + "' is not finite");
    return v;
  }

  /// A non-negative integer: a count or an index.
  long long integer(const std::string& what, const std::string& where,
                    std::string* text = nullptr) {
    const std::string t = required(what, where);
    long long v = 0;
    const auto [end, error] = std::from_chars(t.data(), t.data() + t.size(), v);
    if (error != std::errc() || end != t.data() + t.size())
      at(where).fail(what + ": '" + t + "' is not an integer");
    if (text != nullptr) *text = t;
    return v;
  }

  std::size_t count(const std::string& what, const std::string& where) {
    const long long v = integer(what, where);
    if (v < 0) at(where).fail(what + ": " + std::to_string(v) + " is negative");
    return static_cast<std::size_t>(v);
  }

  /// Two lines "x y z" and "qx qy qz qw". `unit`: the quaternion is checked
  /// (unitRotation); otherwise only read.
  Eigen::Isometry3d pose(const std::string& where, bool unit = true) {
    Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
    for (int i = 0; i < 3; ++i)
      p.translation()[i] = number("position", where);
    double q[4];
    for (double& v : q)
      v = number("quaternion", where);
    if (unit) p.linear() = unitRotation(Eigen::Quaterniond(q[3], q[0], q[1], q[2]), at(where));
    return p;
  }

  /// Whether the lines after the current one hold 3 and then 4 tokens (an
  /// object's pose) rather than 1 (its number of shapes): MoveIt >= 1.1.
  bool poseFollows() const {
    std::size_t from = text_.find('\n', position_);
    std::vector<std::size_t> counts;
    while (from != std::string::npos && counts.size() < 2) {
      const std::size_t end = std::min(text_.find('\n', from + 1), text_.size());
      std::istringstream line(text_.substr(from + 1, end - from - 1));
      std::size_t n = 0;
      for (std::string t; line >> t;)
        ++n;
      if (n > 0) counts.push_back(n);
      from = end < text_.size() ? end : std::string::npos;
    }
    return counts.size() == 2 && counts[0] == 3 && counts[1] == 4;
  }

 private:
  const std::string& text_;
  std::string source_;
  std::size_t position_ = 0;
  std::size_t line_ = 1;
};

/// One shape of geometric_shapes' text (shapes::saveAsText), in its own frame.
Obstacle textShape(SceneTextReader& in, std::string id, const std::string& where) {
  const std::string type = in.required("the shape's type", where);
  const std::string at = where + " (" + type + ")";
  static const std::map<std::string, Solid> solids = {{"box", Solid::Box},
                                                      {"sphere", Solid::Sphere},
                                                      {"cylinder", Solid::Cylinder},
                                                      {"cone", Solid::Cone}};
  if (const auto solid = solids.find(type); solid != solids.end()) {
    std::vector<double> d;
    for (std::size_t i = 0; i < dimensionCount(solid->second); ++i) {
      const double v = in.number("dimension " + std::to_string(i), at);
      d.push_back(positiveDimension(v, i, in.at(at)));  // in the file's order, on its line
    }
    // .scene writes a cylinder's and a cone's radius, then its length.
    if (d.size() == 2) std::swap(d[0], d[1]);
    return solidObstacle(solid->second, d, Eigen::Isometry3d::Identity(), std::move(id), in.at(at));
  }
  if (type == "mesh") {
    auto mesh = std::make_shared<Mesh>();
    mesh->source = in.at(at).where();
    const std::size_t vertices = in.count("the number of vertices", at);
    const std::size_t triangles = in.count("the number of triangles", at);
    for (std::size_t i = 0; i < vertices; ++i) {
      Eigen::Vector3d v;
      for (int k = 0; k < 3; ++k)
        v[k] = in.number("vertex " + std::to_string(i), at);
      mesh->vertices.push_back(v);
    }
    for (std::size_t i = 0; i < triangles; ++i) {
      const std::string what = "triangle " + std::to_string(i);
      Eigen::Vector3i corner;
      for (int k = 0; k < 3; ++k) {
        std::string text;
        const long long index = in.integer(what, at, &text);
        corner[k] = vertexIndex(index, text, vertices, in.at(at + ": " + what));
      }
      mesh->triangles.push_back(corner);
    }
    Obstacle o;
    o.id = std::move(id);
    o.type = Obstacle::Type::Mesh;
    o.mesh = std::move(mesh);
    return o;
  }
  if (type == "plane") in.at(at).fail("a plane is infinite: not an obstacle this reader takes");
  in.at(where).fail("unknown shape type '" + type + "' (box, sphere, cylinder, cone, mesh)");
}

}  // namespace

Scene parseMoveItSceneText(const std::string& text, const std::string& source) {
  SceneTextReader in(text, source);
  in.restOfLine();  // the scene's name
  Scene scene;
  bool newFormat = false;
  std::set<std::string> objects;
  for (;;) {
    const std::string marker = in.token();
    if (marker.empty())
      in.at().fail("truncated: the file ends without the '.' that closes the scene");
    if (marker == ".") break;  // MoveIt reads no further
    if (marker != "*")
      in.at().fail("expected '* <object id>' or the closing '.', not '" + marker + "'");
    const std::string id = in.restOfLine();
    if (id.empty()) in.at().fail("an object without an id after '*'");
    if (!objects.insert(id).second) in.at().fail("object '" + id + "' appears twice");
    const std::string object = "object '" + id + "'";
    if (objects.size() == 1) newFormat = in.poseFollows();  // once per file, as MoveIt decides
    const Eigen::Isometry3d objectPose =
        newFormat ? in.pose(object + ": pose") : Eigen::Isometry3d::Identity();
    const std::size_t shapes = in.count("the number of shapes", object);
    for (std::size_t k = 0; k < shapes; ++k) {
      const std::string where = object + ": shape " + std::to_string(k);
      // One shape keeps the object's id; several are id/0, id/1, ... (as in the YAML).
      Obstacle o = textShape(in, shapes == 1 ? id : id + "/" + std::to_string(k), where);
      o.pose = objectPose * in.pose(where + ": pose");
      for (int c = 0; c < 4; ++c)
        in.number("colour", where);
      const Context at = in.at(where);
      try {
        scene.add(std::move(o));
      } catch (const Error& e) {
        at.fail(e.what());
      }
    }
    if (newFormat) {  // subframes: named poses, read past
      const std::size_t subframes = in.count("the number of subframes", object);
      for (std::size_t k = 0; k < subframes; ++k)
        in.pose(object + ": subframe '" + in.required("a subframe's name", object) + "'", false);
    }
  }
  return scene;
}

Scene loadMoveItSceneText(const std::string& path) {
  return parseMoveItSceneText(readFileWithin(path, Scene::kMaxFileBytes, "scene"), path);
}

Scene loadSceneFile(const std::string& path) {
  const auto endsWith = [&](const std::string& suffix) {
    return path.size() >= suffix.size() &&
           path.compare(path.size() - suffix.size(), suffix.size(), suffix) == 0;
  };
  if (endsWith(".json")) return Scene::load(path);
  if (endsWith(".yaml") || endsWith(".yml")) return loadMoveItScene(path);
  if (endsWith(".scene")) return loadMoveItSceneText(path);
  throw Error(path +
              ": unknown scene format (.json: the project's scene; .yaml / .yml: a MoveIt "
              "PlanningScene; .scene: MoveIt's scene text)");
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
