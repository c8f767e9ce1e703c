#pragma once

// Internal to the suites module: building readable scenes from named items resting on
// support surfaces, with seeded jitter and collision-free placement.

#include <cstdint>
#include <initializer_list>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "coactive/core/random.h"
#include "coactive/core/scene.h"

namespace coactive::suites {

/// A named object before it is placed: shape and attributes (default vocabulary).
struct Item {
  std::string name;
  Shape shape;
  AttributeMask attributes = 0;
};

AttributeMask attribute_mask(std::initializer_list<const char*> names);
Item box_item(const std::string& name, double x, double y, double z, std::initializer_list<const char*> attributes = {});
Item cylinder_item(const std::string& name, double radius, double length,
                   std::initializer_list<const char*> attributes = {});
Item sphere_item(const std::string& name, double radius, std::initializer_list<const char*> attributes = {});

/// Half extents of an unrotated shape (box, upright cylinder or sphere).
Eigen::Vector3d half_extents(const Shape& shape);

/// Builds the objects of a scene. Every object is axis-aligned (no rotation) and rests on
/// the floor or on the top face of another object; placements that would overlap an object
/// already placed, enter a keep-out box or hang over the support's edge are refused.
class SceneBuilder {
 public:
  explicit SceneBuilder(double floor_z) : floor_z_(floor_z) {}

  double floor() const { return floor_z_; }
  const std::vector<SceneObject>& objects() const { return objects_; }
  std::vector<SceneObject> take_objects() { return std::move(objects_); }

  /// An object standing on the floor at (x, y) (furniture, a person).
  void stand(const Item& item, double x, double y, bool surface);
  /// Places `item` resting on the top face of `support` with its centre at (x, y), at least
  /// `margin` (m, horizontally) from every other object. Returns false and adds nothing
  /// when it does not fit.
  bool place(const Item& item, const std::string& support, double x, double y, double margin, bool surface = false);
  /// As place, for objects the task needs: not fitting is a bug of the suite definition.
  /// @throws std::logic_error when it does not fit
  void require(const Item& item, const std::string& support, double x, double y, bool surface = false);
  /// An object at an explicit centre, unchecked (a shelf board spanning two side panels).
  void add_at(const Item& item, const Eigen::Vector3d& centre, bool surface);
  /// A box region no later placement may enter.
  void keep_out(const Eigen::AlignedBox3d& box) { keep_outs_.push_back(box); }
  /// An open-topped container of four walls (a pen holder, a utensil crock) centred at (x, y)
  /// on `support`, inner size `inner_x` by `inner_y`, walls `wall` thick and `height` tall.
  void container(const std::string& name, const std::string& support, double x, double y, double inner_x,
                 double inner_y, double height, double wall, AttributeMask attributes = 0);

  /// World z of the top face of the named object.
  double top_of(const std::string& name) const;
  /// World bounds of the named object.
  Eigen::AlignedBox3d bounds_of(const std::string& name) const;
  bool has(const std::string& name) const;
  /// `base`, or `base_2`, `base_3`, ... when the name is taken.
  std::string unique_name(const std::string& base) const;

 private:
  const SceneObject& find(const std::string& name) const;
  bool fits(const Eigen::AlignedBox3d& box, const SceneObject& support, double margin) const;
  double floor_z_;
  std::vector<SceneObject> objects_;
  std::vector<Eigen::AlignedBox3d> keep_outs_;
};

/// World bounds of an unrotated object.
Eigen::AlignedBox3d object_bounds(const SceneObject& object);

/// Uniform jitter in [-amount, amount].
inline double jitter(Rng& rng, double amount) { return uniform(rng, -amount, amount); }

}  // namespace coactive::suites
