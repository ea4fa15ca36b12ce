#include "cdf_mppi/robot/Shape.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "cdf_mppi/Error.h"

namespace cdf_mppi {

Shape Shape::sphere(double radius) {
  Shape s;
  s.type = Type::Sphere;
  s.radius = radius;
  return s;
}

Shape Shape::box(const Eigen::Vector3d& size) {
  Shape s;
  s.type = Type::Box;
  s.size = size;
  return s;
}

Shape Shape::cylinder(double radius, double length) {
  Shape s;
  s.type = Type::Cylinder;
  s.radius = radius;
  s.length = length;
  return s;
}

Shape Shape::fromMesh(std::shared_ptr<const cdf_mppi::Mesh> mesh) {
  Shape s;
  s.type = Type::Mesh;
  s.mesh = std::move(mesh);
  return s;
}

namespace {
void requirePositive(double value, const char* field, const std::string& what) {
  if (!(std::isfinite(value) && value > 0.0)) {
    std::ostringstream msg;
    msg << what << ": " << field << " must be a positive finite number, got " << value;
    throw Error(msg.str());
  }
}
}  // namespace

void Shape::validate(const std::string& what) const {
  switch (type) {
    case Type::Sphere:
      requirePositive(radius, "radius", what);
      break;
    case Type::Cylinder:
      requirePositive(radius, "radius", what);
      requirePositive(length, "length", what);
      break;
    case Type::Box:
      for (int i = 0; i < 3; ++i)
        requirePositive(size[i], "size", what);
      break;
    case Type::Mesh:
      if (!mesh || mesh->triangles.empty())
        throw Error(what + ": mesh has no triangles" + (mesh ? " (" + mesh->source + ")" : ""));
      break;
  }
}

double Capsule::volume() const {
  return M_PI * radius * radius * (b - a).norm() + 4.0 / 3.0 * M_PI * std::pow(radius, 3);
}

Eigen::Vector3d Capsule::closestPoint(const Eigen::Vector3d& p) const {
  const Eigen::Vector3d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return a + t * ab;
}

const char* toString(Shape::Type type) {
  switch (type) {
    case Shape::Type::Sphere:
      return "sphere";
    case Shape::Type::Box:
      return "box";
    case Shape::Type::Cylinder:
      return "cylinder";
    case Shape::Type::Mesh:
      return "mesh";
  }
  return "?";
}

}  // namespace cdf_mppi
