#include "coactive/core/shape.h"

#include <filesystem>
#include <system_error>

namespace coactive {

const char* shape_type_name(const Shape& shape) {
  static constexpr const char* kNames[] = {"box", "cylinder", "sphere", "mesh"};
  return kNames[shape.index()];
}

Shape shape_from_json(const JsonField& field, const std::string& base_dir) {
  const std::string type = field.at("type").as_string();
  if (type == "box") {
    field.allow_only({"type", "size"});
    const JsonField size_field = field.at("size");
    const Eigen::Vector3d size = size_field.as_vector3();
    for (int i = 0; i < 3; ++i)
      if (!(size[i] > 0.0)) size_field.at(static_cast<std::size_t>(i)).as_positive_number();
    return Box{size};
  }
  if (type == "cylinder") {
    field.allow_only({"type", "radius", "length"});
    return Cylinder{field.at("radius").as_positive_number(), field.at("length").as_positive_number()};
  }
  if (type == "sphere") {
    field.allow_only({"type", "radius"});
    return Sphere{field.at("radius").as_positive_number()};
  }
  if (type == "mesh") {
    field.allow_only({"type", "file", "scale"});
    Mesh mesh;
    const JsonField file_field = field.at("file");
    mesh.file = file_field.as_nonempty_string();
    std::string path = mesh.file;
    if (path.rfind("file://", 0) == 0) path = path.substr(7);
    std::filesystem::path resolved(path);
    if (resolved.is_relative()) resolved = std::filesystem::path(base_dir) / resolved;
    std::error_code error;
    if (!std::filesystem::is_regular_file(resolved, error))
      file_field.fail("mesh file '" + resolved.string() + "' does not exist");
    mesh.resolved_path = std::filesystem::absolute(resolved).lexically_normal().string();
    if (const auto scale = field.find("scale")) {
      mesh.scale = scale->as_vector3();
      for (int i = 0; i < 3; ++i)
        if (!(mesh.scale[i] > 0.0)) scale->at(static_cast<std::size_t>(i)).as_positive_number();
    }
    return mesh;
  }
  field.at("type").fail("unknown shape type '" + type + "' (expected box, cylinder, sphere or mesh)");
}

nlohmann::json shape_to_json(const Shape& shape) {
  struct Writer {
    nlohmann::json operator()(const Box& box) const {
      return {{"type", "box"}, {"size", {box.size.x(), box.size.y(), box.size.z()}}};
    }
    nlohmann::json operator()(const Cylinder& c) const {
      return {{"type", "cylinder"}, {"radius", c.radius}, {"length", c.length}};
    }
    nlohmann::json operator()(const Sphere& s) const { return {{"type", "sphere"}, {"radius", s.radius}}; }
    nlohmann::json operator()(const Mesh& m) const {
      return {{"type", "mesh"}, {"file", m.resolved_path.empty() ? m.file : m.resolved_path},
              {"scale", {m.scale.x(), m.scale.y(), m.scale.z()}}};
    }
  };
  return std::visit(Writer{}, shape);
}

}  // namespace coactive
