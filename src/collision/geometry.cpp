#include "coactive/collision/geometry.h"

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/math/bv/OBBRSS.h>

#include <stdexcept>

#include "coactive/core/error.h"

namespace coactive {

std::shared_ptr<const TriangleMesh> load_triangle_mesh(const std::string& path, const Eigen::Vector3d& scale) {
  Assimp::Importer importer;
  importer.SetPropertyBool(AI_CONFIG_IMPORT_COLLADA_IGNORE_UP_DIRECTION, true);
  const aiScene* scene = importer.ReadFile(path, aiProcess_Triangulate |
                                                     aiProcess_PreTransformVertices | aiProcess_SortByPType);
  if (!scene) throw InputError(path, "", std::string("cannot read mesh: ") + importer.GetErrorString());
  auto mesh = std::make_shared<TriangleMesh>();
  for (unsigned int m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* part = scene->mMeshes[m];
    const int offset = static_cast<int>(mesh->vertices.size());
    for (unsigned int v = 0; v < part->mNumVertices; ++v) {
      const aiVector3D& p = part->mVertices[v];
      mesh->vertices.emplace_back(p.x * scale.x(), p.y * scale.y(), p.z * scale.z());
    }
    for (unsigned int f = 0; f < part->mNumFaces; ++f) {
      const aiFace& face = part->mFaces[f];
      if (face.mNumIndices != 3) continue;
      mesh->triangles.emplace_back(offset + static_cast<int>(face.mIndices[0]), offset + static_cast<int>(face.mIndices[1]),
                                   offset + static_cast<int>(face.mIndices[2]));
    }
  }
  if (mesh->triangles.empty()) throw InputError(path, "", "the mesh holds no triangles");
  if (mesh->vertices.size() > 5'000'000) throw InputError(path, "", "the mesh has more than 5 million vertices");
  for (const auto& v : mesh->vertices)
    if (!v.allFinite() || v.cwiseAbs().maxCoeff() > 1e4)
      throw InputError(path, "", "the mesh has a NaN, infinite or implausibly far (> 1e4 m) vertex");
  return mesh;
}

Eigen::AlignedBox3d world_bounds(const Shape& shape, const Pose& pose, const TriangleMesh* mesh) {
  const Eigen::Matrix3d& R = pose.linear();
  const Eigen::Vector3d c = pose.translation();
  Eigen::Vector3d half;
  if (const auto* box = std::get_if<Box>(&shape)) {
    half = R.cwiseAbs() * (0.5 * box->size);
  } else if (const auto* cylinder = std::get_if<Cylinder>(&shape)) {
    // Support of a cylinder along unit e: |a.e| l/2 + r sqrt(1 - (a.e)^2), with axis a = R z.
    const Eigen::Vector3d a = R.col(2);
    for (int i = 0; i < 3; ++i) {
      const double along = std::abs(a[i]);
      half[i] = along * 0.5 * cylinder->length + cylinder->radius * std::sqrt(std::max(0.0, 1.0 - along * along));
    }
  } else if (const auto* sphere = std::get_if<Sphere>(&shape)) {
    half.setConstant(sphere->radius);
  } else {
    Eigen::AlignedBox3d bounds;
    if (mesh)
      for (const auto& v : mesh->vertices) bounds.extend(pose * v);
    return bounds;
  }
  return Eigen::AlignedBox3d(c - half, c + half);
}

std::shared_ptr<fcl::CollisionGeometry<double>> make_fcl_geometry(const Shape& shape, const TriangleMesh* mesh) {
  if (const auto* box = std::get_if<Box>(&shape)) return std::make_shared<fcl::Boxd>(box->size);
  if (const auto* cylinder = std::get_if<Cylinder>(&shape))
    return std::make_shared<fcl::Cylinderd>(cylinder->radius, cylinder->length);
  if (const auto* sphere = std::get_if<Sphere>(&shape)) return std::make_shared<fcl::Sphered>(sphere->radius);
  if (!mesh) throw std::logic_error("make_fcl_geometry: a mesh shape needs its triangles");
  auto model = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
  model->beginModel(static_cast<int>(mesh->triangles.size()), static_cast<int>(mesh->vertices.size()));
  std::vector<fcl::Triangle> triangles;
  triangles.reserve(mesh->triangles.size());
  for (const auto& t : mesh->triangles)
    triangles.emplace_back(static_cast<std::size_t>(t[0]), static_cast<std::size_t>(t[1]), static_cast<std::size_t>(t[2]));
  model->addSubModel(mesh->vertices, triangles);
  model->endModel();
  model->computeLocalAABB();
  return model;
}

}  // namespace coactive
