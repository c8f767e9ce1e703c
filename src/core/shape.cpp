#include "coactive/core/shape.h"

#include <filesystem>
#include <system_error>

#include "coactive/core/files.h"

namespace coactive {
namespace {

double size_value(const JsonField& field) {
  const double value = field.as_positive_number();
  if (value > kMaxShapeSize) field.fail("sizes and scales beyond 1000 are not objects a robot handles");
  return value;
}

Eigen::Vector3d size_vector(const JsonField& field) {
  if (field.array_size() != 3) field.fail("expected 3 numbers, found " + std::to_string(field.array_size()));
  return {size_value(field.at(0)), size_value(field.at(1)), size_value(field.at(2))};
}
}  // namespace

const char* shape_type_name(const Shape& shape) {
  static constexpr const char* kNames[] = {"box", "cylinder", "sphere", "mesh"};
  return kNames[shape.index()];
}

Shape shape_from_json(const JsonField& field, const std::string& base_dir) {
  const std::string type = field.at("type").as_string();
  if (type == "box") {
    field.allow_only({"type", "size"});
    return Box{size_vector(field.at("size"))};
  }
  if (type == "cylinder") {
    field.allow_only({"type", "radius", "length"});
    return Cylinder{size_value(field.at("radius")), size_value(field.at("length"))};
  }
  if (type == "sphere") {
    field.allow_only({"type", "radius"});
    return Sphere{size_value(field.at("radius"))};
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
    if (const std::string problem = file_problem(resolved); !problem.empty())
      file_field.fail("mesh file '" + resolved.string() + "' " + problem);
    mesh.resolved_path = std::filesystem::absolute(resolved).lexically_normal().string();
    if (const auto scale = field.find("scale")) mesh.scale = size_vector(*scale);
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
