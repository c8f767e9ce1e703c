#include "scene_builder.h"

#include <cmath>
#include <stdexcept>

namespace coactive::suites {

AttributeMask attribute_mask(std::initializer_list<const char*> names) {
  static const AttributeVocabulary vocabulary = AttributeVocabulary::default_vocabulary();
  AttributeMask mask = 0;
  for (const char* name : names) {
    const auto index = vocabulary.index_of(name);
    if (!index) throw std::logic_error(std::string("suites: unknown attribute ") + name);
    mask |= AttributeMask{1} << *index;
  }
  return mask;
}

Item box_item(const std::string& name, double x, double y, double z, std::initializer_list<const char*> attributes) {
  return {name, Box{Eigen::Vector3d(x, y, z)}, attribute_mask(attributes)};
}

Item cylinder_item(const std::string& name, double radius, double length,
                   std::initializer_list<const char*> attributes) {
  return {name, Cylinder{radius, length}, attribute_mask(attributes)};
}

Item sphere_item(const std::string& name, double radius, std::initializer_list<const char*> attributes) {
  return {name, Sphere{radius}, attribute_mask(attributes)};
}

Eigen::Vector3d half_extents(const Shape& shape) {
  if (const auto* box = std::get_if<Box>(&shape)) return box->size / 2;
  if (const auto* cylinder = std::get_if<Cylinder>(&shape))
    return Eigen::Vector3d(cylinder->radius, cylinder->radius, cylinder->length / 2);
  if (const auto* sphere = std::get_if<Sphere>(&shape)) return Eigen::Vector3d::Constant(sphere->radius);
  throw std::logic_error("suites: meshes are not used");
}

Eigen::AlignedBox3d object_bounds(const SceneObject& object) {
  const Eigen::Vector3d centre = object.pose.translation();
  const Eigen::Vector3d half = half_extents(object.shape);
  return {centre - half, centre + half};
}

namespace {

SceneObject make_object(const Item& item, const Eigen::Vector3d& centre, bool surface) {
  SceneObject object;
  object.name = item.name;
  object.shape = item.shape;
  object.pose = Pose::Identity();
  object.pose.translation() = centre;
  object.attributes = item.attributes;
  object.surface = surface;
  return object;
}

/// True when the interiors of two boxes, the first grown by `margin` horizontally, overlap.
bool overlaps(const Eigen::AlignedBox3d& a, const Eigen::AlignedBox3d& b, double margin) {
  constexpr double kTouch = 1e-6;  // faces that touch do not overlap
  for (int k = 0; k < 3; ++k) {
    const double grow = k < 2 ? margin : 0.0;
    if (a.min()[k] - grow >= b.max()[k] - kTouch || b.min()[k] >= a.max()[k] + grow - kTouch) return false;
  }
  return true;
}

}  // namespace

void SceneBuilder::stand(const Item& item, double x, double y, bool surface) {
  if (has(item.name)) throw std::logic_error("suites: duplicate object " + item.name);
  SceneObject object = make_object(item, Eigen::Vector3d(x, y, floor_z_ + half_extents(item.shape).z()), surface);
  for (const SceneObject& other : objects_)
    if (overlaps(object_bounds(object), object_bounds(other), 0.0))
      throw std::logic_error("suites: " + item.name + " stands in " + other.name);
  objects_.push_back(std::move(object));
}

void SceneBuilder::add_at(const Item& item, const Eigen::Vector3d& centre, bool surface) {
  if (has(item.name)) throw std::logic_error("suites: duplicate object " + item.name);
  objects_.push_back(make_object(item, centre, surface));
}

const SceneObject& SceneBuilder::find(const std::string& name) const {
  for (const SceneObject& object : objects_)
    if (object.name == name) return object;
  throw std::logic_error("suites: no object " + name);
}

bool SceneBuilder::has(const std::string& name) const {
  for (const SceneObject& object : objects_)
    if (object.name == name) return true;
  return false;
}

std::string SceneBuilder::unique_name(const std::string& base) const {
  if (!has(base)) return base;
  for (int k = 2;; ++k) {
    const std::string name = base + "_" + std::to_string(k);
    if (!has(name)) return name;
  }
}

double SceneBuilder::top_of(const std::string& name) const { return object_bounds(find(name)).max().z(); }

Eigen::AlignedBox3d SceneBuilder::bounds_of(const std::string& name) const { return object_bounds(find(name)); }

bool SceneBuilder::fits(const Eigen::AlignedBox3d& box, const SceneObject& support, double margin) const {
  // The footprint lies on the support's top face.
  const Eigen::Vector3d centre = support.pose.translation();
  if (const auto* cylinder = std::get_if<Cylinder>(&support.shape)) {
    for (const double x : {box.min().x(), box.max().x()})
      for (const double y : {box.min().y(), box.max().y()})
        if (std::hypot(x - centre.x(), y - centre.y()) > cylinder->radius) return false;
  } else if (std::holds_alternative<Box>(support.shape)) {
    const Eigen::AlignedBox3d top = object_bounds(support);
    if (box.min().x() < top.min().x() || box.max().x() > top.max().x() || box.min().y() < top.min().y() ||
        box.max().y() > top.max().y())
      return false;
  } else {
    return false;
  }
  for (const SceneObject& other : objects_)
    if (overlaps(box, object_bounds(other), margin)) return false;
  for (const Eigen::AlignedBox3d& keep_out : keep_outs_)
    if (overlaps(box, keep_out, 0.0)) return false;
  return true;
}

bool SceneBuilder::place(const Item& item, const std::string& support, double x, double y, double margin,
                         bool surface) {
  if (has(item.name)) throw std::logic_error("suites: duplicate object " + item.name);
  const SceneObject& base = find(support);
  const Eigen::Vector3d half = half_extents(item.shape);
  const Eigen::Vector3d centre(x, y, object_bounds(base).max().z() + half.z());
  const Eigen::AlignedBox3d box(centre - half, centre + half);
  if (!fits(box, base, margin)) return false;
  objects_.push_back(make_object(item, centre, surface));
  return true;
}

void SceneBuilder::require(const Item& item, const std::string& support, double x, double y, bool surface) {
  if (!place(item, support, x, y, 0.0, surface)) {
    std::string blocking = "the support's edge";
    const Eigen::Vector3d half = half_extents(item.shape);
    const Eigen::Vector3d centre(x, y, top_of(support) + half.z());
    const Eigen::AlignedBox3d box(centre - half, centre + half);
    for (const SceneObject& other : objects_)
      if (overlaps(box, object_bounds(other), 0.0)) blocking = other.name;
    for (const Eigen::AlignedBox3d& keep_out : keep_outs_)
      if (overlaps(box, keep_out, 0.0)) blocking = "a keep-out region";
    throw std::logic_error("suites: " + item.name + " does not fit on " + support + " at (" + std::to_string(x) + ", " +
                           std::to_string(y) + "): " + blocking);
  }
}

void SceneBuilder::container(const std::string& name, const std::string& support, double x, double y, double inner_x,
                             double inner_y, double height, double wall, AttributeMask attributes) {
  const double outer_y = inner_y + 2 * wall;
  const double side_x = (inner_x + wall) / 2;
  const double side_y = (inner_y + wall) / 2;
  require({name + "_front", Box{Eigen::Vector3d(wall, outer_y, height)}, attributes}, support, x - side_x, y);
  require({name + "_back", Box{Eigen::Vector3d(wall, outer_y, height)}, attributes}, support, x + side_x, y);
  require({name + "_left", Box{Eigen::Vector3d(inner_x, wall, height)}, attributes}, support, x, y + side_y);
  require({name + "_right", Box{Eigen::Vector3d(inner_x, wall, height)}, attributes}, support, x, y - side_y);
}

}  // namespace coactive::suites
