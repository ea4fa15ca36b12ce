#include "cdf_mppi/scene/Scene.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "cdf_mppi/Error.h"
#include "cdf_mppi/robot/MeshLoader.h"
#include "cdf_mppi/scene/PointCloudFile.h"

namespace cdf_mppi {

using nlohmann::json;

namespace {

const char* typeName(Obstacle::Type type) {
  switch (type) {
    case Obstacle::Type::Sphere:
      return "sphere";
    case Obstacle::Type::Box:
      return "box";
    case Obstacle::Type::Cylinder:
      return "cylinder";
    case Obstacle::Type::PointCloud:
      return "points";
    case Obstacle::Type::Mesh:
      return "mesh";
  }
  return "?";
}

/// Reads one obstacle object, naming the obstacle and field in every error.
class ObstacleReader {
 public:
  ObstacleReader(const json& node, std::string where, std::string baseDir)
      : node_(node), where_(std::move(where)), baseDir_(std::move(baseDir)) {}

  Obstacle read() {
    if (!node_.is_object()) fail("must be an object");
    Obstacle o;
    o.id = string("id");
    where_ += " ('" + o.id + "')";
    const std::string type = string("type");
    if (type == "sphere") {
      o.type = Obstacle::Type::Sphere;
      allow({"id", "type", "center", "radius"});
      o.pose.translation() = vector("center");
      o.radius = number("radius");
    } else if (type == "box") {
      o.type = Obstacle::Type::Box;
      allow({"id", "type", "center", "size", "rpy"});
      o.pose = pose();
      o.size = vector("size");
    } else if (type == "cylinder") {
      o.type = Obstacle::Type::Cylinder;
      allow({"id", "type", "center", "radius", "length", "rpy"});
      o.pose = pose();
      o.radius = number("radius");
      o.length = number("length");
    } else if (type == "points") {
      o.type = Obstacle::Type::PointCloud;
      allow({"id", "type", "points", "radius", "file", "voxel"});
      o.radius = node_.contains("radius") ? number("radius") : 0.0;
      if (node_.contains("file")) {
        if (node_.contains("points")) fail("a cloud has 'points' or a 'file', not both");
        try {
          o.points = loadPointCloud((std::filesystem::path(baseDir_) / string("file")).string());
        } catch (const Error& e) {
          fail(std::string("field 'file': ") + e.what());
        }
      } else {
        const json& points = field("points");
        if (!points.is_array()) fail("field 'points' must be an array of [x, y, z]");
        for (std::size_t i = 0; i < points.size(); ++i)
          o.points.push_back(toVector(points[i], "points[" + std::to_string(i) + "]"));
      }
      if (node_.contains("voxel")) {
        try {
          o.points = voxelDownsample(o.points, number("voxel"));
        } catch (const Error& e) {
          fail(std::string("field 'voxel': ") + e.what());
        }
      }
    } else if (type == "mesh") {
      o.type = Obstacle::Type::Mesh;
      allow({"id", "type", "center", "rpy", "file", "scale", "vertices", "triangles"});
      o.pose = pose();
      o.mesh = node_.contains("file") ? meshFile() : inlineMesh();
    } else {
      fail("field 'type' must be sphere, box, cylinder, points or mesh, got '" + type + "'");
    }
    return o;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const { throw Error(where_ + ": " + what); }

  const json& field(const char* name) const {
    if (!node_.contains(name)) fail(std::string("field '") + name + "' is missing");
    return node_.at(name);
  }
  void allow(std::set<std::string> names) const {
    for (const auto& item : node_.items())
      if (!names.count(item.key())) fail("unknown field '" + item.key() + "'");
  }
  std::string string(const char* name) const {
    const json& v = field(name);
    if (!v.is_string()) fail(std::string("field '") + name + "' must be a string");
    return v.get<std::string>();
  }
  double number(const char* name) const {
    const json& v = field(name);
    if (!v.is_number()) fail(std::string("field '") + name + "' must be a number, got " + v.dump());
    return v.get<double>();
  }
  Eigen::Vector3d toVector(const json& v, const std::string& name) const {
    if (!v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() ||
        !v[2].is_number())
      fail("field '" + name + "' must be [x, y, z], got " + v.dump());
    return Eigen::Vector3d(v[0].get<double>(), v[1].get<double>(), v[2].get<double>());
  }
  Eigen::Vector3d vector(const char* name) const { return toVector(field(name), name); }
  Eigen::Isometry3d pose() const {
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.translation() = vector("center");
    if (node_.contains("rpy")) {
      const Eigen::Vector3d rpy = vector("rpy");
      t.linear() = (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
                    Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
                    Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
                       .toRotationMatrix();
    }
    return t;
  }

  std::shared_ptr<const Mesh> meshFile() const {
    if (node_.contains("vertices") || node_.contains("triangles"))
      fail("a mesh has a 'file' or 'vertices' and 'triangles', not both");
    const Eigen::Vector3d scale =
        node_.contains("scale") ? vector("scale") : Eigen::Vector3d::Ones();
    if (!(scale.array() > 0).all() || !scale.allFinite())
      fail("field 'scale' must be positive and finite");
    const std::string file = string("file");
    const std::filesystem::path path = std::filesystem::path(baseDir_) / file;
    try {
      return loadMesh(path.string(), scale);
    } catch (const Error& e) {
      fail(std::string("field 'file': ") + e.what());
    }
  }
  std::shared_ptr<const Mesh> inlineMesh() const {
    auto mesh = std::make_shared<Mesh>();
    mesh->source = where_;
    const json& vertices = field("vertices");
    const json& triangles = field("triangles");
    if (!vertices.is_array() || !triangles.is_array())
      fail("fields 'vertices' and 'triangles' must be arrays");
    for (std::size_t i = 0; i < vertices.size(); ++i)
      mesh->vertices.push_back(toVector(vertices[i], "vertices[" + std::to_string(i) + "]"));
    for (std::size_t i = 0; i < triangles.size(); ++i) {
      const json& t = triangles[i];
      const std::string name = "triangles[" + std::to_string(i) + "]";
      if (!t.is_array() || t.size() != 3) fail("field '" + name + "' must be [i, j, k]");
      Eigen::Vector3i corner;
      for (int k = 0; k < 3; ++k) {
        if (!t[k].is_number_unsigned() || t[k].get<std::size_t>() >= vertices.size())
          fail("field '" + name + "' must index the " + std::to_string(vertices.size()) +
               " vertices, got " + t.dump());
        corner[k] = t[k].get<int>();
      }
      mesh->triangles.push_back(corner);
    }
    return mesh;
  }

  const json& node_;
  std::string where_, baseDir_;
};

void requireDimension(bool ok, const Obstacle& o, const char* field, double value) {
  if (ok) return;
  std::ostringstream msg;
  msg << "obstacle '" << o.id << "': " << field << " " << value
      << " is invalid (must be positive and at most " << Scene::kMaxLength << " m)";
  throw Error(msg.str());
}

bool positive(double v) {
  return std::isfinite(v) && v > 0.0 && v <= Scene::kMaxLength;
}

void requireNear(const Eigen::Vector3d& p, const Obstacle& o, const char* what) {
  if (!p.allFinite()) throw Error("obstacle '" + o.id + "': " + what + " is not finite");
  if (p.cwiseAbs().maxCoeff() <= Scene::kMaxLength) return;
  std::ostringstream msg;
  msg << "obstacle '" << o.id << "': " << what << " (" << p.x() << ", " << p.y() << ", " << p.z()
      << ") is more than " << Scene::kMaxLength << " m from the base";
  throw Error(msg.str());
}

void validate(const Obstacle& o) {
  if (o.id.empty()) throw Error("obstacle without an id");
  // A scene is written as JSON, which holds UTF-8 only; an id read from
  // elsewhere (a MoveIt YAML) may not be.
  try {
    static_cast<void>(json(o.id).dump());
  } catch (const json::type_error&) {
    throw Error("obstacle id " + json(o.id).dump(-1, ' ', false, json::error_handler_t::replace) +
                " is not valid UTF-8");
  }
  if (!o.pose.matrix().allFinite()) throw Error("obstacle '" + o.id + "': pose is not finite");
  requireNear(o.pose.translation(), o, "center");
  switch (o.type) {
    case Obstacle::Type::Sphere:
      requireDimension(positive(o.radius), o, "radius", o.radius);
      break;
    case Obstacle::Type::Box:
      for (int i = 0; i < 3; ++i)
        requireDimension(positive(o.size[i]), o, "size", o.size[i]);
      break;
    case Obstacle::Type::Cylinder:
      requireDimension(positive(o.radius), o, "radius", o.radius);
      requireDimension(positive(o.length), o, "length", o.length);
      break;
    case Obstacle::Type::PointCloud:
      requireDimension(o.radius == 0.0 || positive(o.radius), o, "radius", o.radius);
      if (o.points.empty()) throw Error("obstacle '" + o.id + "': point cloud has no points");
      for (const Eigen::Vector3d& p : o.points)
        requireNear(p, o, "a point");
      break;
    case Obstacle::Type::Mesh:
      if (!o.mesh || o.mesh->triangles.empty())
        throw Error("obstacle '" + o.id + "': mesh has no triangles");
      for (const Eigen::Vector3d& v : o.mesh->vertices)
        requireNear(v, o, "a mesh vertex");
      for (const Eigen::Vector3i& t : o.mesh->triangles)
        if ((t.array() < 0).any() || (t.array() >= static_cast<int>(o.mesh->vertices.size())).any())
          throw Error("obstacle '" + o.id + "': a triangle indexes no vertex");
      break;
  }
}

json toJson(const Eigen::Vector3d& v) {
  return json::array({v.x(), v.y(), v.z()});
}

}  // namespace

Obstacle Obstacle::sphere(std::string id, const Eigen::Vector3d& centre, double radius) {
  Obstacle o;
  o.id = std::move(id);
  o.type = Type::Sphere;
  o.pose.translation() = centre;
  o.radius = radius;
  return o;
}

Scene::Scene(std::vector<Obstacle> obstacles) {
  for (Obstacle& o : obstacles)
    add(std::move(o));
}

void Scene::add(Obstacle obstacle) {
  validate(obstacle);
  if (!ids_.insert(obstacle.id).second)
    throw Error("obstacle id '" + obstacle.id + "' is used twice");
  obstacles_.push_back(std::move(obstacle));
}

Scene Scene::load(const std::string& path, std::uintmax_t maxBytes) {
  return parse(readFileWithin(path, maxBytes, "scene"), path);
}

Scene Scene::parse(const std::string& text, const std::string& source) {
  json root;
  try {
    root = json::parse(text);
  } catch (const json::exception& e) {  // also a number too large for a double
    throw Error(source + ": not valid JSON: " + e.what());
  }
  if (!root.is_object() || !root.contains("obstacles") || !root["obstacles"].is_array())
    throw Error(source + ": expected an object with an array field 'obstacles'");
  for (const auto& item : root.items())
    if (item.key() != "obstacles" && item.key() != "joints")
      throw Error(source + ": unknown field '" + item.key() + "'");
  Scene scene;
  if (root.contains("joints")) {
    if (!root["joints"].is_object())
      throw Error(source + ": 'joints' must map joint names to positions");
    for (const auto& [name, value] : root["joints"].items()) {
      if (!value.is_number()) throw Error(source + ": joints['" + name + "'] is not a number");
      try {
        scene.setJointValue(name, value.get<double>());
      } catch (const Error& e) {
        throw Error(source + ": " + e.what());
      }
    }
  }
  const json& list = root["obstacles"];
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string where = source + ": obstacles[" + std::to_string(i) + "]";
    Obstacle o =
        ObstacleReader(list[i], where, std::filesystem::path(source).parent_path().string()).read();
    try {
      scene.add(std::move(o));
    } catch (const Error& e) {
      throw Error(where + ": " + e.what());
    }
  }
  return scene;
}

std::string Scene::toJson() const {
  json list = json::array();
  for (const Obstacle& o : obstacles_) {
    json node = {{"id", o.id}, {"type", typeName(o.type)}};
    const Eigen::Vector3d rpy = o.pose.linear().eulerAngles(2, 1, 0).reverse();
    switch (o.type) {
      case Obstacle::Type::Sphere:
        node["center"] = cdf_mppi::toJson(o.pose.translation());
        node["radius"] = o.radius;
        break;
      case Obstacle::Type::Box:
        node["center"] = cdf_mppi::toJson(o.pose.translation());
        node["size"] = cdf_mppi::toJson(o.size);
        node["rpy"] = cdf_mppi::toJson(rpy);
        break;
      case Obstacle::Type::Cylinder:
        node["center"] = cdf_mppi::toJson(o.pose.translation());
        node["radius"] = o.radius;
        node["length"] = o.length;
        node["rpy"] = cdf_mppi::toJson(rpy);
        break;
      case Obstacle::Type::PointCloud: {
        json points = json::array();
        for (const Eigen::Vector3d& p : o.points)
          points.push_back(cdf_mppi::toJson(p));
        node["points"] = points;
        node["radius"] = o.radius;
        break;
      }
      case Obstacle::Type::Mesh: {
        node["center"] = cdf_mppi::toJson(o.pose.translation());
        node["rpy"] = cdf_mppi::toJson(rpy);
        json vertices = json::array(), triangles = json::array();
        for (const Eigen::Vector3d& v : o.mesh->vertices)
          vertices.push_back(cdf_mppi::toJson(v));
        for (const Eigen::Vector3i& t : o.mesh->triangles)
          triangles.push_back(json::array({t[0], t[1], t[2]}));
        node["vertices"] = vertices;
        node["triangles"] = triangles;
        break;
      }
    }
    list.push_back(node);
  }
  json root{{"obstacles", list}};
  if (!jointValues_.empty()) root["joints"] = jointValues_;
  return root.dump(1);
}

void Scene::setJointValue(const std::string& joint, double value) {
  if (!std::isfinite(value))
    throw Error("joint '" + joint + "': position " + std::to_string(value) + " is not finite");
  jointValues_[joint] = value;
}

void Scene::save(const std::string& path) const {
  std::ofstream out(path);
  if (!out) throw Error(path + ": cannot write scene file");
  out << toJson() << "\n";
}

std::vector<PlacedShape> Scene::collisionShapes() const {
  std::vector<PlacedShape> shapes;
  for (const Obstacle& o : obstacles_) {
    switch (o.type) {
      case Obstacle::Type::Sphere:
        shapes.push_back({Shape::sphere(o.radius), o.pose, o.id});
        break;
      case Obstacle::Type::Box:
        shapes.push_back({Shape::box(o.size), o.pose, o.id});
        break;
      case Obstacle::Type::Cylinder:
        shapes.push_back({Shape::cylinder(o.radius, o.length), o.pose, o.id});
        break;
      case Obstacle::Type::PointCloud:
        for (std::size_t i = 0; i < o.points.size(); ++i) {
          Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
          pose.translation() = o.points[i];
          // A bare point gets a ball far below any tolerance, so FCL can test it.
          shapes.push_back({Shape::sphere(std::max(o.radius, 1e-9)), pose, o.id});
        }
        break;
      case Obstacle::Type::Mesh:
        shapes.push_back({Shape::fromMesh(o.mesh), o.pose, o.id});
        break;
    }
  }
  return shapes;
}

namespace {

/// Intervals that cut `length` into pieces no longer than `spacing`; a double,
/// so that an absurd length is counted before it could overflow an int.
double divisions(double length, double spacing) {
  return std::max(1.0, std::ceil(length / spacing));
}

/// Balls around a circle of `radius`, no further than `spacing` apart.
double around(double radius, double spacing) {
  return std::max(3.0, std::ceil(2 * M_PI * radius / spacing));
}

/// The first and last of the grid nodes lo + (hi - lo) i / n (i = 0..n)
/// that lie in [from, to] (either may be infinite).
struct NodeRange {
  double first = 0, last = -1;
  double count() const { return last >= first ? last - first + 1 : 0; }
};

NodeRange nodesWithin(double lo, double hi, double n, double from, double to) {
  const double step = (hi - lo) / n;
  return {std::max(0.0, std::ceil((from - lo) / step)), std::min(n, std::floor((to - lo) / step))};
}

/// Pieces each edge of the triangle is cut into, so that no piece is longer
/// than `spacing`: every point of it is then within spacing / sqrt(3) of a
/// corner of a piece.
double triangleDivisions(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                         const Eigen::Vector3d& c, double spacing) {
  return divisions(std::max({(b - a).norm(), (c - b).norm(), (a - c).norm()}), spacing);
}

/// The balls of one obstacle's surface (radius `spacing`) that touch the
/// reach. Without an output it only counts the grid nodes it would test,
/// with no loop over them: what the limit is checked on before any is made.
class SurfaceBalls {
 public:
  SurfaceBalls(double spacing, const Reach& reach, int obstacle, std::vector<Sphere>* out)
      : spacing_(spacing), reach_(reach), obstacle_(obstacle), out_(out) {}

  double count() const { return count_; }

  void ball(const Eigen::Vector3d& centre, double radius) {
    count_ += 1;
    emit(centre, radius);
  }

  /// The grid over [-a, a] x [-b, b] in the plane z = 0 of `frame` (on the
  /// disc of radius a only, when `disc`), cut to the part whose balls may
  /// touch the reach: the disc where the plane meets the reach's ball grown
  /// by the spacing.
  void plane(const Eigen::Isometry3d& frame, double a, double b, bool disc) {
    const Eigen::Vector3d c = frame.inverse() * reach_.centre;
    const double r = reach_.radius + spacing_;
    if (std::abs(c.z()) > r) return;
    const double rho = std::sqrt(r * r - c.z() * c.z());
    const double na = divisions(2 * a, spacing_), nb = divisions(2 * b, spacing_);
    const NodeRange u = nodesWithin(-a, a, na, c.x() - rho, c.x() + rho);
    const NodeRange v = nodesWithin(-b, b, nb, c.y() - rho, c.y() + rho);
    count_ += u.count() * v.count();
    if (!out_) return;
    for (double i = u.first; i <= u.last; ++i)
      for (double j = v.first; j <= v.last; ++j) {
        const Eigen::Vector2d g(-a + 2 * a * i / na, -b + 2 * b * j / nb);
        if (!disc || g.norm() <= a) emit(frame * Eigen::Vector3d(g.x(), g.y(), 0), spacing_);
      }
  }

  /// Rings of balls around the side of a cylinder along `pose`'s z, cut to
  /// the heights the reach's ball spans.
  void side(const Eigen::Isometry3d& pose, double radius, double length) {
    const Eigen::Vector3d c = pose.inverse() * reach_.centre;
    const double r = reach_.radius + spacing_;
    const double rings = divisions(length, spacing_), balls = around(radius, spacing_);
    const NodeRange z = nodesWithin(-length / 2, length / 2, rings, c.z() - r, c.z() + r);
    count_ += z.count() * balls;
    if (!out_) return;
    for (double i = z.first; i <= z.last; ++i)
      for (double k = 0; k < balls; ++k) {
        const double a = 2 * M_PI * k / balls;
        emit(pose * Eigen::Vector3d(radius * std::cos(a), radius * std::sin(a),
                                    -length / 2 + length * i / rings),
             spacing_);
      }
  }

  /// A triangle's grid, unless its bounding ball is out of the reach.
  void triangle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
    const Eigen::Vector3d middle = (a + b + c) / 3;
    const double extent = std::max({(a - middle).norm(), (b - middle).norm(), (c - middle).norm()});
    if (!reach_.touches(middle, extent + spacing_)) return;
    const double n = triangleDivisions(a, b, c, spacing_);
    count_ += (n + 1) * (n + 2) / 2;
    if (!out_) return;
    for (double i = 0; i <= n; ++i)
      for (double j = 0; i + j <= n; ++j)
        emit(a + (b - a) * i / n + (c - a) * j / n, spacing_);
  }

 private:
  void emit(const Eigen::Vector3d& centre, double radius) {
    if (out_ && reach_.touches(centre, radius)) out_->push_back({centre, radius, obstacle_});
  }

  double spacing_;
  Reach reach_;
  int obstacle_;
  std::vector<Sphere>* out_;
  double count_ = 0;
};

/// Every ball spheres() makes for `o` into `balls`: spheres and cloud points
/// as they are, the surfaces of the others on grids.
void addObstacle(const Obstacle& o, SurfaceBalls& balls) {
  switch (o.type) {
    case Obstacle::Type::Sphere:
      balls.ball(o.pose.translation(), o.radius);
      return;
    case Obstacle::Type::PointCloud:
      for (const Eigen::Vector3d& p : o.points)
        balls.ball(p, o.radius);
      return;
    case Obstacle::Type::Box: {
      // Face `axis` = +-h: its grid's x and y along the next two axes, a
      // cyclic permutation and so a rotation.
      const Eigen::Vector3d h = o.size / 2;
      for (int axis = 0; axis < 3; ++axis) {
        const int u = (axis + 1) % 3, v = (axis + 2) % 3;
        Eigen::Isometry3d face = Eigen::Isometry3d::Identity();
        face.linear().col(0) = Eigen::Vector3d::Unit(u);
        face.linear().col(1) = Eigen::Vector3d::Unit(v);
        face.linear().col(2) = Eigen::Vector3d::Unit(axis);
        for (double side : {-1.0, 1.0}) {
          face.translation() = side * h[axis] * Eigen::Vector3d::Unit(axis);
          balls.plane(o.pose * face, h[u], h[v], false);
        }
      }
      return;
    }
    case Obstacle::Type::Cylinder:
      balls.side(o.pose, o.radius, o.length);
      for (double side : {-1.0, 1.0})
        balls.plane(o.pose * Eigen::Translation3d(0, 0, side * o.length / 2), o.radius, o.radius,
                    true);
      return;
    case Obstacle::Type::Mesh:
      for (const Eigen::Vector3i& t : o.mesh->triangles)
        balls.triangle(o.pose * o.mesh->vertices[t[0]], o.pose * o.mesh->vertices[t[1]],
                       o.pose * o.mesh->vertices[t[2]]);
      return;
  }
}

std::string dimensions(const Obstacle& o) {
  std::ostringstream text;
  switch (o.type) {
    case Obstacle::Type::Sphere:
      text << "sphere of radius " << o.radius << " m";
      break;
    case Obstacle::Type::PointCloud:
      text << "cloud of " << o.points.size() << " points";
      break;
    case Obstacle::Type::Box:
      text << "box of " << o.size.x() << " x " << o.size.y() << " x " << o.size.z() << " m";
      break;
    case Obstacle::Type::Cylinder:
      text << "cylinder of radius " << o.radius << " m, length " << o.length << " m";
      break;
    case Obstacle::Type::Mesh:
      text << "mesh of " << o.mesh->triangles.size() << " triangles";
      break;
  }
  return text.str();
}

}  // namespace

std::vector<Sphere> Scene::spheres(double spacing, std::size_t maxSpheres) const {
  return spheres(spacing, maxSpheres, Reach());
}

std::vector<Sphere> Scene::spheres(double spacing, std::size_t maxSpheres,
                                   const Reach& reach) const {
  return balls(spacing, maxSpheres, reach, true);
}

namespace {

bool isSolid(const Obstacle& o) {
  return o.type == Obstacle::Type::Box || o.type == Obstacle::Type::Cylinder;
}

}  // namespace

FieldObstacles Scene::fieldObstacles(double spacing, std::size_t maxSpheres,
                                     const Reach& reach) const {
  FieldObstacles out{balls(spacing, maxSpheres, reach, false), {}};
  for (std::size_t i = 0; i < obstacles_.size(); ++i) {
    const Obstacle& o = obstacles_[i];
    if (!isSolid(o)) continue;
    FieldSolid solid{FieldSolid::Type::Box, o.pose, o.size / 2, static_cast<int>(i)};
    if (o.type == Obstacle::Type::Cylinder)
      solid = {FieldSolid::Type::Cylinder, o.pose,
               Eigen::Vector3d(o.radius, o.radius, o.length / 2), static_cast<int>(i)};
    if (reach.touches(o.pose.translation(), solid.half.norm())) out.solids.push_back(solid);
  }
  return out;
}

double FieldSolid::signedDistance(const Eigen::Vector3d& p, Eigen::Vector3d* normal) const {
  const Eigen::Vector3d local = pose.inverse() * p;
  // Per axis of the solid's distance: the excess past the surface and the
  // unit direction it is measured along (the cylinder's radial one first).
  Eigen::Vector3d excess, directions[3];
  int axes = 3;
  if (type == Type::Cylinder) {
    const double radial = std::hypot(local.x(), local.y());
    axes = 2;
    excess << radial - half.x(), std::abs(local.z()) - half.z(), 0.0;
    directions[0] = radial > 0 ? Eigen::Vector3d(local.x() / radial, local.y() / radial, 0)
                               : Eigen::Vector3d::UnitX();
    directions[1] = Eigen::Vector3d(0, 0, local.z() < 0 ? -1.0 : 1.0);
  } else {
    excess = local.cwiseAbs() - half;
    for (int i = 0; i < 3; ++i)
      directions[i] = Eigen::Vector3d::Unit(i) * (local[i] < 0 ? -1.0 : 1.0);
  }
  const auto excessAt = excess.head(axes);
  if ((excessAt.array() > 0).any()) {
    Eigen::Vector3d out = Eigen::Vector3d::Zero();
    for (int i = 0; i < axes; ++i)
      out += std::max(excess[i], 0.0) * directions[i];
    const double d = out.norm();
    if (normal) *normal = pose.linear() * (out / d);
    return d;
  }
  int nearest;
  const double d = excessAt.maxCoeff(&nearest);
  if (normal) *normal = pose.linear() * directions[nearest];
  return d;
}

std::vector<Sphere> Scene::balls(double spacing, std::size_t maxSpheres, const Reach& reach,
                                 bool solids) const {
  if (!(spacing > 0.0 && std::isfinite(spacing)))
    throw Error("Scene::spheres: spacing must be positive and finite, got " +
                std::to_string(spacing));
  if (!reach.centre.allFinite() || !(reach.radius > 0))
    throw Error("Scene::spheres: the reach needs a finite centre and a positive radius");
  const auto skipped = [&](const Obstacle& o) { return !solids && isSolid(o); };
  double total = 0;
  for (std::size_t i = 0; i < obstacles_.size(); ++i) {
    const Obstacle& o = obstacles_[i];
    if (skipped(o)) continue;
    SurfaceBalls counter(spacing, reach, static_cast<int>(i), nullptr);
    addObstacle(o, counter);
    const double count = counter.count();
    if (total + count > static_cast<double>(maxSpheres)) {
      std::ostringstream msg;
      msg << std::setprecision(15) << "Scene::spheres: obstacle '" << o.id << "' (" << dimensions(o)
          << ") needs " << count << " balls at spacing " << spacing << " m";
      if (total > 0) msg << ", " << total + count << " with the obstacles before it";
      msg << ": over the limit of " << maxSpheres << " (raise maxSpheres or the spacing)";
      throw Error(msg.str());
    }
    total += count;
  }
  std::vector<Sphere> out;
  out.reserve(static_cast<std::size_t>(total));
  for (std::size_t i = 0; i < obstacles_.size(); ++i) {
    if (skipped(obstacles_[i])) continue;
    SurfaceBalls surface(spacing, reach, static_cast<int>(i), &out);
    addObstacle(obstacles_[i], surface);
  }
  return out;
}

}  // namespace cdf_mppi
