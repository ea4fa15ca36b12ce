#include "cdf_mppi/robot/MeshLoader.h"

#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <assimp/Importer.hpp>
#include <filesystem>

#include "cdf_mppi/Error.h"

namespace cdf_mppi {

namespace fs = std::filesystem;

namespace {

void collect(const aiScene& scene, const aiNode& node, const aiMatrix4x4& parent,
             const Eigen::Vector3d& scale, Mesh& out) {
  const aiMatrix4x4 transform = parent * node.mTransformation;
  for (unsigned m = 0; m < node.mNumMeshes; ++m) {
    const aiMesh& mesh = *scene.mMeshes[node.mMeshes[m]];
    const int offset = static_cast<int>(out.vertices.size());
    for (unsigned v = 0; v < mesh.mNumVertices; ++v) {
      const aiVector3D p = transform * mesh.mVertices[v];
      out.vertices.emplace_back(p.x * scale.x(), p.y * scale.y(), p.z * scale.z());
    }
    for (unsigned f = 0; f < mesh.mNumFaces; ++f) {
      const aiFace& face = mesh.mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines carry no volume
      out.triangles.emplace_back(offset + static_cast<int>(face.mIndices[0]),
                                 offset + static_cast<int>(face.mIndices[1]),
                                 offset + static_cast<int>(face.mIndices[2]));
    }
  }
  for (unsigned c = 0; c < node.mNumChildren; ++c)
    collect(scene, *node.mChildren[c], transform, scale, out);
}

}  // namespace

std::shared_ptr<Mesh> loadMesh(const std::string& path, const Eigen::Vector3d& scale) {
  if (!fs::is_regular_file(path)) throw Error("mesh file '" + path + "' does not exist");
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile(
      path, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_SortByPType);
  if (!scene || !scene->mRootNode)
    throw Error("cannot read mesh '" + path + "': " + importer.GetErrorString());
  auto mesh = std::make_shared<Mesh>();
  mesh->source = path;
  collect(*scene, *scene->mRootNode, aiMatrix4x4(), scale, *mesh);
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

}  // namespace cdf_mppi
