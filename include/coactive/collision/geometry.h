#pragma once

#include <memory>

#include <Eigen/Geometry>

#include "coactive/core/pose.h"
#include "coactive/core/shape.h"

namespace fcl {
template <typename S>
class CollisionGeometry;
}

namespace coactive {

/// Triangles of a mesh file, read with assimp (every mesh of the file, node transforms
/// applied, COLLADA up-axis ignored so vertices are taken as written), scaled per axis.
struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector3i> triangles;
};

/// @throws InputError naming the file when it cannot be read or holds no triangles
std::shared_ptr<const TriangleMesh> load_triangle_mesh(const std::string& path, const Eigen::Vector3d& scale);

/// Tight world-frame axis-aligned bounds of a shape at `pose`: exact for boxes, cylinders and
/// spheres (support function along each axis), the vertex bounds for meshes.
Eigen::AlignedBox3d world_bounds(const Shape& shape, const Pose& pose, const TriangleMesh* mesh = nullptr);

/// An FCL geometry for a shape (meshes as an OBBRSS bounding-volume hierarchy).
std::shared_ptr<fcl::CollisionGeometry<double>> make_fcl_geometry(const Shape& shape,
                                                                  const TriangleMesh* mesh = nullptr);

}  // namespace coactive
