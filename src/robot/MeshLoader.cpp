#include "cdf_mppi/robot/MeshLoader.h"

#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <array>
#include <assimp/Importer.hpp>
#include <climits>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>

#include "cdf_mppi/Error.h"

namespace cdf_mppi {

namespace fs = std::filesystem;

namespace {

/// Calls `visit(mesh, transform)` once for every node that names a mesh,
/// parents before children. The tree is walked without recursion: its depth
/// comes from the file.
template <class Visit>
void forEachMeshInstance(const aiScene& scene, Visit visit) {
  std::vector<std::pair<const aiNode*, aiMatrix4x4>> stack{{scene.mRootNode, aiMatrix4x4()}};
  while (!stack.empty()) {
    const auto [node, parent] = stack.back();
    stack.pop_back();
    const aiMatrix4x4 transform = parent * node->mTransformation;
    for (unsigned m = 0; m < node->mNumMeshes; ++m)
      visit(*scene.mMeshes[node->mMeshes[m]], transform);
    for (unsigned c = node->mNumChildren; c-- > 0;)
      stack.emplace_back(node->mChildren[c], transform);
  }
}

bool isTriangle(const aiFace& face) {
  return face.mNumIndices == 3;  // points and lines carry no volume
}

void collect(const aiMesh& mesh, const aiMatrix4x4& transform, const Eigen::Vector3d& scale,
             Mesh& out) {
  const int offset = static_cast<int>(out.vertices.size());
  for (unsigned v = 0; v < mesh.mNumVertices; ++v) {
    const aiVector3D p = transform * mesh.mVertices[v];
    out.vertices.emplace_back(p.x * scale.x(), p.y * scale.y(), p.z * scale.z());
  }
  for (unsigned f = 0; f < mesh.mNumFaces; ++f) {
    const aiFace& face = mesh.mFaces[f];
    if (!isTriangle(face)) continue;
    out.triangles.emplace_back(offset + static_cast<int>(face.mIndices[0]),
                               offset + static_cast<int>(face.mIndices[1]),
                               offset + static_cast<int>(face.mIndices[2]));
  }
}

}  // namespace

void requireClosed(const Mesh& mesh) {
  if (mesh.triangles.empty()) throw Error("mesh '" + mesh.source + "' has no triangles");
  // Files repeat a corner once per normal: weld by position first.
  std::map<std::array<double, 3>, int> welded;
  std::vector<int> id(mesh.vertices.size());
  for (std::size_t v = 0; v < mesh.vertices.size(); ++v) {
    const Eigen::Vector3d& p = mesh.vertices[v];
    id[v] =
        welded.try_emplace({p.x(), p.y(), p.z()}, static_cast<int>(welded.size())).first->second;
  }
  std::map<std::pair<int, int>, std::pair<int, int>> edges;  // -> (uses, a corner)
  for (const Eigen::Vector3i& t : mesh.triangles) {
    if (id[t[0]] == id[t[1]] || id[t[1]] == id[t[2]] || id[t[2]] == id[t[0]]) continue;  // no area
    for (int k = 0; k < 3; ++k) {
      const int a = id[t[k]], b = id[t[(k + 1) % 3]];
      auto& e = edges[std::minmax(a, b)];
      ++e.first;
      e.second = t[k];
    }
  }
  for (const auto& [edge, use] : edges)
    if (use.first != 2) {
      const Eigen::Vector3d& p = mesh.vertices[use.second];
      throw Error("mesh '" + mesh.source + "' is not closed: an edge at (" + std::to_string(p.x()) +
                  ", " + std::to_string(p.y()) + ", " + std::to_string(p.z()) + ") lies on " +
                  std::to_string(use.first) + " triangle(s), not 2");
    }
}

std::shared_ptr<Mesh> loadMesh(const std::string& path, const Eigen::Vector3d& scale,
                               const MeshLimits& limits) {
  std::error_code missing;  // also what a folder or a device gives
  const std::uintmax_t bytes = fs::file_size(path, missing);
  if (missing) throw Error("mesh file '" + path + "' does not exist");
  if (bytes > limits.fileBytes)
    throw Error("mesh file '" + path + "' is " + std::to_string(bytes) +
                " bytes, over the limit of " + std::to_string(limits.fileBytes) + " bytes");
  Assimp::Importer importer;
  // ValidateDataStructure: the indices below come from the file, and only
  // assimp's own check makes them safe to follow.
  const aiScene* scene =
      importer.ReadFile(path, aiProcess_ValidateDataStructure | aiProcess_Triangulate |
                                  aiProcess_JoinIdenticalVertices | aiProcess_SortByPType);
  if (!scene || !scene->mRootNode)
    throw Error("cannot read mesh '" + path + "': " + importer.GetErrorString());
  std::size_t triangles = 0, vertices = 0;
  forEachMeshInstance(*scene, [&](const aiMesh& mesh, const aiMatrix4x4&) {
    vertices += mesh.mNumVertices;
    for (unsigned f = 0; f < mesh.mNumFaces; ++f)
      triangles += isTriangle(mesh.mFaces[f]);
  });
  // Vertex indices are ints (Mesh::triangles), so their count is bounded too.
  if (triangles > limits.triangles || vertices > static_cast<std::size_t>(INT_MAX))
    throw Error("mesh file '" + path + "' has " + std::to_string(triangles) + " triangles and " +
                std::to_string(vertices) + " vertices, over the limit of " +
                std::to_string(limits.triangles) + " triangles");
  auto mesh = std::make_shared<Mesh>();
  mesh->source = path;
  mesh->vertices.reserve(vertices);
  mesh->triangles.reserve(triangles);
  forEachMeshInstance(*scene, [&](const aiMesh& instance, const aiMatrix4x4& transform) {
    collect(instance, transform, scale, *mesh);
  });
  if (mesh->triangles.empty()) throw Error("mesh '" + path + "' contains no triangles");
  return mesh;
}

std::string resolveResourcePath(const std::string& uri, const std::string& baseDir,
                                const std::vector<std::string>& packagePaths,
                                std::vector<std::string>* tried) {
  std::vector<fs::path> candidates;
  const std::string package = "package://";
  const std::string file = "file://";
  if (uri.rfind(package, 0) == 0) {
    const std::string rest = uri.substr(package.size());
    const std::string name = rest.substr(0, rest.find('/'));
    const std::string inside =
        rest.find('/') == std::string::npos ? "" : rest.substr(name.size() + 1);
    std::vector<fs::path> roots(packagePaths.begin(), packagePaths.end());
    roots.emplace_back(baseDir);
    roots.push_back(fs::path(baseDir).parent_path());
    for (const fs::path& root : roots)
      candidates.push_back(root / name / inside);
    // A URDF that lives in its package's root folder names itself.
    if (fs::path(baseDir).filename() == name) candidates.push_back(fs::path(baseDir) / inside);
  } else if (uri.rfind(file, 0) == 0) {
    candidates.emplace_back(uri.substr(file.size()));
  } else if (fs::path(uri).is_absolute()) {
    candidates.emplace_back(uri);
  } else {
    candidates.push_back(fs::path(baseDir) / uri);
  }
  for (const fs::path& c : candidates) {
    if (tried) tried->push_back(c.lexically_normal().string());
    if (fs::is_regular_file(c)) return c.lexically_normal().string();
  }
  return "";
}

std::string readFileWithin(const std::string& path, std::uintmax_t maxBytes,
                           const std::string& what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot open " + what + " file");
  const auto refuse = [&](const std::string& how) {
    return Error(path + ": " + what + " file " + how + " the limit of " + std::to_string(maxBytes) +
                 " bytes");
  };
  std::error_code noSize;  // a pipe has none
  const std::uintmax_t size = fs::file_size(path, noSize);
  if (!noSize && size > maxBytes) throw refuse("is " + std::to_string(size) + " bytes, over");
  std::string bytes;
  if (!noSize) bytes.reserve(size);
  char chunk[1 << 16];
  while (in.read(chunk, sizeof chunk) || in.gcount() > 0) {
    bytes.append(chunk, static_cast<std::size_t>(in.gcount()));
    if (bytes.size() > maxBytes) throw refuse("holds more than");
  }
  return bytes;
}

namespace {

bool isXmlSpace(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\n';
}

// Both parsers take any byte above ASCII as a name character; the ASCII ones
// are the intersection of theirs.
bool isNameStart(char c) {
  return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || c == '_' ||
         static_cast<unsigned char>(c) >= 0x80;
}

bool isNameChar(char c) {
  return isNameStart(c) || (c >= '0' && c <= '9') || c == '.' || c == '-' || c == ':';
}

}  // namespace

void requireXmlNesting(const std::string& xml, const std::string& what) {
  constexpr std::size_t npos = std::string::npos;
  std::size_t at = xml.find('\0');
  const auto fail = [&](const std::string& why) {
    const auto line = 1 + std::count(xml.begin(), xml.begin() + std::min(at, xml.size()), '\n');
    throw Error(what + ": line " + std::to_string(line) + ": " + why);
  };
  if (at != npos) fail("a NUL byte");
  at = 0;
  const auto startsWith = [&](const char* text) {
    return xml.compare(at, std::strlen(text), text) == 0;
  };
  const auto skip = [&](bool (*inside)(char)) {
    while (at < xml.size() && inside(xml[at]))
      ++at;
  };
  // Each branch either moves `at` past its construct or returns where the
  // text ends inside one: the parsers refuse that, having nested no deeper.
  int depth = 0;
  while ((at = xml.find('<', at)) != npos) {
    if (startsWith("<!--")) {
      const std::size_t end = xml.find("-->", at + 4);
      if (end == npos) return;
      at = end + 3;
    } else if (startsWith("<![CDATA[")) {
      const std::size_t end = xml.find("]]>", at + 9);
      if (end == npos) return;
      at = end + 3;
    } else if (startsWith("<!")) {
      // tinyxml ends a declaration at its first '>', rapidxml after ']'.
      const std::size_t end = xml.find('>', at);
      if (end == npos) return;
      if (xml.find('[', at) < end) fail("a document type with an internal subset");
      at = end + 1;
    } else if (startsWith("<?")) {
      // tinyxml ends an instruction at its first '>' but reads a quoted
      // version through one, rapidxml ends it at "?>": with no '>' before
      // that and quotes paired, all end there.
      const std::size_t end = xml.find("?>", at + 2);
      if (xml.find('>', at) < end) fail("'>' inside a processing instruction");
      if (end == npos) return;
      char quote = 0;
      for (std::size_t i = at + 2; i < end; ++i) {
        const char c = xml[i];
        if (c != '"' && c != '\'') continue;
        if (!quote)
          quote = c;
        else if (c == quote)
          quote = 0;
        else
          fail("a quote inside a quote in a processing instruction");
      }
      if (quote) fail("an unpaired quote in a processing instruction");
      at = end + 2;
    } else if (startsWith("</")) {
      at += 2;
      if (at < xml.size() && !isNameStart(xml[at])) fail("'</' not followed by an element name");
      skip(isNameChar);
      skip(isXmlSpace);
      if (at == xml.size()) return;
      if (xml[at] != '>') fail("an end tag with more than a name");
      ++at;
      depth = std::max(depth - 1, 0);
    } else {
      ++at;
      if (at < xml.size() && !isNameStart(xml[at])) fail("'<' not followed by an element name");
      skip(isNameChar);
      while (true) {
        skip(isXmlSpace);
        if (at == xml.size()) return;
        if (startsWith("/>")) {
          at += 2;
          break;
        }
        if (xml[at] == '>') {
          ++at;
          if (++depth > kMaxXmlDepth)
            fail("elements nest deeper than " + std::to_string(kMaxXmlDepth));
          break;
        }
        if (!isNameStart(xml[at])) fail(std::string("'") + xml[at] + "' in a tag");
        skip(isNameChar);
        skip(isXmlSpace);
        if (at == xml.size()) return;
        if (xml[at] != '=') fail("an attribute without a value");
        ++at;
        skip(isXmlSpace);
        if (at == xml.size()) return;
        if (xml[at] != '"' && xml[at] != '\'') fail("an unquoted attribute value");
        const std::size_t end = xml.find(xml[at], at + 1);
        if (end == npos) return;
        at = end + 1;
      }
    }
  }
}

}  // namespace cdf_mppi
