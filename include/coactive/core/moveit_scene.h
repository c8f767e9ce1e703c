#pragma once

#include <string>
#include <vector>

#include "coactive/core/pose.h"
#include "coactive/core/shape.h"

namespace coactive {

/// One shape of a MoveIt planning-scene object, placed in the scene's frame.
struct MoveItSceneShape {
  std::string name;  ///< the object's id; "<id>/<k>" for the k-th shape of an object of several
  Shape shape;
  Pose pose = Pose::Identity();  ///< the object's pose times the shape's
};

/// The geometry of a MoveIt `.scene` file (the text format of MoveIt's planning-scene tools:
/// RViz's "Export" and `moveit_ros_planning`'s publish_scene_from_text).
struct MoveItScene {
  std::string name;
  std::vector<MoveItSceneShape> shapes;
};

/// Reads a `.scene` text: the scene name, then per object `* <id>`, (in the format with object
/// poses, MoveIt 1.1 and later, which is recognised as MoveIt recognises it) the object's pose,
/// its shapes each with type, sizes, pose and colour, and (same format) its subframes, and a
/// closing `.`. Boxes, spheres and cylinders are read; cones, planes and inline meshes are
/// refused (coactive's shapes cannot hold them; give a mesh as a file in a scene JSON).
/// @throws InputError naming `source`, the line and the object: a missing or non-numeric
///         value, a non-positive size, a zero quaternion, an unknown shape or marker, a
///         missing `.`, two objects with one id
MoveItScene parse_moveit_scene(const std::string& text, const std::string& source);

}  // namespace coactive
