#include "cdf_mppi/scene/PointCloudFile.h"

#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <sstream>

#include "cdf_mppi/Error.h"
#include "cdf_mppi/robot/MeshLoader.h"

namespace cdf_mppi {

namespace {

/// Where x, y and z lie in a point's record: as value indices for text, byte
/// offsets for binary, with each one's size in bytes (4 or 8).
struct Layout {
  std::array<int, 3> at{-1, -1, -1};
  std::array<int, 3> bytes{0, 0, 0};
  int recordValues = 0, recordBytes = 0;
  std::size_t count = 0;
  bool binary = false;
};

/// Extracts one record's x, y, z; false when a value is missing.
bool readText(std::istringstream& line, const Layout& layout, Eigen::Vector3d& p) {
  std::vector<double> values;
  double v = 0.0;
  std::string token;
  while (line >> token) {
    std::istringstream in(token);
    if (!(in >> v)) v = std::nan("");  // "nan" as some writers spell it
    values.push_back(v);
  }
  if (static_cast<int>(values.size()) < layout.recordValues) return false;
  for (int k = 0; k < 3; ++k)
    p[k] = values[layout.at[k]];
  return true;
}

double readBinary(const char* record, int offset, int bytes) {
  if (bytes == 8) {
    double d;
    std::memcpy(&d, record + offset, 8);
    return d;
  }
  float f;
  std::memcpy(&f, record + offset, 4);
  return f;
}

std::vector<Eigen::Vector3d> readBody(const std::string& text, std::size_t start,
                                      const Layout& layout, const std::string& what) {
  std::vector<Eigen::Vector3d> points;
  const auto keep = [&](const Eigen::Vector3d& p) {
    if (p.allFinite()) points.push_back(p);
  };
  if (layout.binary) {
    const std::size_t need = layout.count * static_cast<std::size_t>(layout.recordBytes);
    if (text.size() - start < need)
      throw Error(what + ": truncated: the header promises " + std::to_string(layout.count) +
                  " points (" + std::to_string(need) + " bytes), the file holds " +
                  std::to_string(text.size() - start) + " bytes of them");
    for (std::size_t i = 0; i < layout.count; ++i) {
      const char* record = text.data() + start + i * layout.recordBytes;
      keep({readBinary(record, layout.at[0], layout.bytes[0]),
            readBinary(record, layout.at[1], layout.bytes[1]),
            readBinary(record, layout.at[2], layout.bytes[2])});
    }
    return points;
  }
  std::istringstream body(text.substr(start));
  std::string line;
  std::size_t read = 0;
  while (read < layout.count && std::getline(body, line)) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    std::istringstream in(line);
    Eigen::Vector3d p;
    if (!readText(in, layout, p))
      throw Error(what + ": point " + std::to_string(read) + " has fewer than " +
                  std::to_string(layout.recordValues) + " values");
    keep(p);
    ++read;
  }
  if (read < layout.count)
    throw Error(what + ": truncated: the header promises " + std::to_string(layout.count) +
                " points, the file holds " + std::to_string(read));
  return points;
}

/// The header's end (offset of the body) and the layout, for PCD.
std::size_t pcdHeader(const std::string& text, Layout& layout, const std::string& what) {
  std::istringstream in(text);
  std::string line, key;
  std::vector<std::string> fields;
  std::vector<int> sizes, counts;
  std::vector<char> types;
  std::size_t offset = 0, points = 0;
  bool sawPoints = false;
  while (std::getline(in, line)) {
    offset += line.size() + 1;
    std::istringstream words(line);
    if (!(words >> key) || key[0] == '#') continue;
    if (key == "FIELDS") {
      for (std::string f; words >> f;)
        fields.push_back(f);
    } else if (key == "SIZE") {
      for (int s; words >> s;)
        sizes.push_back(s);
    } else if (key == "TYPE") {
      for (char t; words >> t;)
        types.push_back(t);
    } else if (key == "COUNT") {
      for (int c; words >> c;)
        counts.push_back(c);
    } else if (key == "POINTS") {
      sawPoints = static_cast<bool>(words >> points);
    } else if (key == "DATA") {
      std::string mode;
      words >> mode;
      if (mode != "ascii" && mode != "binary")
        throw Error(what + ": DATA " + mode + " is not read (ascii or binary)");
      layout.binary = mode == "binary";
      break;
    }
  }
  if (!sawPoints) throw Error(what + ": no POINTS line before DATA");
  if (counts.empty()) counts.assign(fields.size(), 1);
  if (sizes.size() != fields.size() || types.size() != fields.size() ||
      counts.size() != fields.size())
    throw Error(what + ": FIELDS, SIZE, TYPE and COUNT differ in length");
  layout.count = points;
  for (std::size_t f = 0; f < fields.size(); ++f) {
    for (int k = 0; k < 3; ++k)
      if (fields[f] == std::string(1, "xyz"[k])) {
        if (types[f] != 'F' || (sizes[f] != 4 && sizes[f] != 8) || counts[f] != 1)
          throw Error(what + ": field " + fields[f] + " must be one float or double");
        layout.at[k] = layout.binary ? layout.recordBytes : layout.recordValues;
        layout.bytes[k] = sizes[f];
      }
    layout.recordValues += counts[f];
    layout.recordBytes += sizes[f] * counts[f];
  }
  return offset;
}

int plyBytes(const std::string& type) {
  static const std::map<std::string, int> sizes{
      {"char", 1},  {"uchar", 1},   {"int8", 1},   {"uint8", 1},  {"short", 2}, {"ushort", 2},
      {"int16", 2}, {"uint16", 2},  {"int", 4},    {"uint", 4},   {"int32", 4}, {"uint32", 4},
      {"float", 4}, {"float32", 4}, {"double", 8}, {"float64", 8}};
  const auto it = sizes.find(type);
  return it == sizes.end() ? 0 : it->second;
}

/// The header's end and the layout of the vertex element, for PLY.
std::size_t plyHeader(const std::string& text, Layout& layout, const std::string& what) {
  std::istringstream in(text);
  std::string line, key;
  std::size_t offset = 0;
  bool inVertex = false, sawVertex = false, first = true;
  while (std::getline(in, line)) {
    offset += line.size() + 1;
    std::istringstream words(line);
    if (!(words >> key)) continue;
    if (first && key != "ply") throw Error(what + ": not a PLY file");
    first = false;
    if (key == "format") {
      std::string format;
      words >> format;
      if (format != "ascii" && format != "binary_little_endian")
        throw Error(what + ": format " + format + " is not read (ascii, binary_little_endian)");
      layout.binary = format != "ascii";
    } else if (key == "element") {
      std::string name;
      words >> name;
      inVertex = !sawVertex;  // elements after the vertices are not read
      if (sawVertex) continue;
      if (name != "vertex")
        throw Error(what + ": the first element must be 'vertex', got '" + name + "'");
      sawVertex = true;
      if (!(words >> layout.count)) throw Error(what + ": 'element vertex' has no count");
    } else if (key == "property" && inVertex) {
      std::string type, name;
      words >> type >> name;
      const int bytes = plyBytes(type);
      if (type == "list" || bytes == 0)
        throw Error(what + ": vertex property '" + name + "' of type '" + type + "' is not read");
      for (int k = 0; k < 3; ++k)
        if (name == std::string(1, "xyz"[k])) {
          if (type != "float" && type != "float32" && type != "double" && type != "float64")
            throw Error(what + ": property " + name + " must be float or double");
          layout.at[k] = layout.binary ? layout.recordBytes : layout.recordValues;
          layout.bytes[k] = bytes;
        }
      ++layout.recordValues;
      layout.recordBytes += bytes;
    } else if (key == "end_header") {
      if (!sawVertex) throw Error(what + ": no vertex element");
      return offset;
    }
  }
  throw Error(what + ": no end_header");
}

}  // namespace

std::vector<Eigen::Vector3d> loadPointCloud(const std::string& path, std::uintmax_t maxBytes) {
  const std::string text = readFileWithin(path, maxBytes, "point cloud");
  const std::string extension = std::filesystem::path(path).extension().string();
  const std::string what = "point cloud '" + path + "'";
  Layout layout;
  std::size_t start = 0;
  if (extension == ".pcd")
    start = pcdHeader(text, layout, what);
  else if (extension == ".ply")
    start = plyHeader(text, layout, what);
  else
    throw Error(what + ": unknown extension (.pcd or .ply)");
  for (int k = 0; k < 3; ++k)
    if (layout.at[k] < 0) throw Error(what + ": no field " + std::string(1, "xyz"[k]));
  if (start > text.size()) throw Error(what + ": the header does not end");
  return readBody(text, start, layout, what);
}

std::vector<Eigen::Vector3d> voxelDownsample(const std::vector<Eigen::Vector3d>& points,
                                             double voxel) {
  if (!(voxel > 0.0 && std::isfinite(voxel)))
    throw Error("voxel size " + std::to_string(voxel) + " must be positive and finite");
  std::map<std::array<long long, 3>, std::size_t> cell;  // -> index into sums
  std::vector<Eigen::Vector3d> sums;
  std::vector<int> counts;
  for (const Eigen::Vector3d& p : points) {
    if (!(p.cwiseAbs().maxCoeff() / voxel < 1e15))
      throw Error("voxel size " + std::to_string(voxel) + " is too small for a point " +
                  std::to_string(p.cwiseAbs().maxCoeff()) + " m away");
    const std::array<long long, 3> key{static_cast<long long>(std::floor(p.x() / voxel)),
                                       static_cast<long long>(std::floor(p.y() / voxel)),
                                       static_cast<long long>(std::floor(p.z() / voxel))};
    const auto [it, added] = cell.try_emplace(key, sums.size());
    if (added) sums.push_back(Eigen::Vector3d::Zero()), counts.push_back(0);
    sums[it->second] += p;
    ++counts[it->second];
  }
  for (std::size_t i = 0; i < sums.size(); ++i)
    sums[i] /= counts[i];
  return sums;
}

}  // namespace cdf_mppi
