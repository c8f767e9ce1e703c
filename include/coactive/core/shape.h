#pragma once

#include <string>
#include <variant>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "coactive/core/json_input.h"

namespace coactive {

/// Largest size (m) or scale factor a shape may have: beyond it no object a robot handles.
inline constexpr double kMaxShapeSize = 1e3;

/// Axis-aligned box in its own frame, centred on the origin. `size` holds full edge lengths (m).
struct Box {
  Eigen::Vector3d size = Eigen::Vector3d::Ones();
};
/// Cylinder centred on the origin with its axis along local z (the URDF and FCL convention).
struct Cylinder {
  double radius = 0.0;  ///< m
  double length = 0.0;  ///< m, along z
};
/// Sphere centred on the origin.
struct Sphere {
  double radius = 0.0;  ///< m
};
/// Triangle mesh file (any format assimp reads: STL, COLLADA, OBJ, ...), scaled per axis.
struct Mesh {
  std::string file;           ///< as written in the input
  std::string resolved_path;  ///< absolute path of the file on disk
  Eigen::Vector3d scale = Eigen::Vector3d::Ones();
};

using Shape = std::variant<Box, Cylinder, Sphere, Mesh>;

/// Name of the shape type as written in files: "box", "cylinder", "sphere" or "mesh".
const char* shape_type_name(const Shape& shape);

/// Reads a Shape (see docs/scene-format.md). Mesh paths are resolved against `base_dir` and
/// must name an existing file.
/// @throws InputError for unknown types, missing or non-positive sizes, missing mesh files
Shape shape_from_json(const JsonField& field, const std::string& base_dir);

nlohmann::json shape_to_json(const Shape& shape);

}  // namespace coactive
