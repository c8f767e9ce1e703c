#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "coactive/core/attributes.h"
#include "coactive/core/pose.h"
#include "coactive/core/shape.h"

namespace coactive {

/// Base and tip links of the kinematic chain of the arm that moves the object.
struct ChainSpec {
  std::string base;
  std::string tip;
};

/// Names of the links whose origins stand for the shoulder, elbow and wrist in the arm
/// configuration features. Empty fields take the robot's defaults (docs/robots.md).
struct LandmarkSpec {
  std::string shoulder;
  std::string elbow;
  std::string wrist;
};

/// The robot part of a scene: which model, which arm, where it stands, where it starts.
/// A joint's limits as a scene gives them, overriding the URDF's velocity and giving the
/// acceleration it has none of (the keys of MoveIt's joint_limits.yaml).
struct JointLimitSpec {
  std::optional<double> max_velocity;      ///< rad/s or m/s
  std::optional<double> max_acceleration;  ///< rad/s^2 or m/s^2
};

struct RobotSpec {
  std::string model = "pr2";  ///< "pr2", "baxter", "panda" or a path to a .urdf file
  std::string urdf_path;      ///< absolute path when `model` is a file, else empty
  std::string srdf_path;      ///< absolute path of the robot's SRDF file, if the scene names one
  std::string group;          ///< SRDF planning group used as the chain (empty: its only arm group)
  std::string arm = "right";  ///< "right" or "left"
  std::optional<ChainSpec> chain;
  LandmarkSpec landmarks;
  Pose base_pose = Pose::Identity();  ///< URDF root in the world frame
  std::optional<std::vector<double>> start;  ///< one value per chain joint
  std::string start_state;  ///< or the name of an SRDF group state ("start": "ready")
  /// Values of movable joints that are not on the chain (PR2 torso, the other arm, head).
  std::map<std::string, double> locked_joints;
  /// Pairs of link names whose contact is ignored in self-collision checks.
  std::vector<std::pair<std::string, std::string>> allowed_collisions;
  /// Absolute path of a MoveIt joint_limits.yaml for the robot, if the scene names one.
  std::string joint_limits_path;
  /// Per chain joint, applied after the file's (they win).
  std::map<std::string, JointLimitSpec> joint_limits;
};

/// True for the names of the built-in robot models: "pr2", "baxter" and "panda".
bool is_builtin_robot(const std::string& model);

/// An object of the environment (the context x): never moved by the robot.
struct SceneObject {
  std::string name;
  Shape shape;
  Pose pose = Pose::Identity();
  AttributeMask attributes = 0;
  bool surface = false;  ///< supports other objects (tables, shelves, counters)
};

/// The object the robot carries: held in the tool frame at `grasp`, to be placed at `goal`.
struct ManipulatedObject {
  std::string name;
  Shape shape;
  AttributeMask attributes = 0;
  Pose grasp = Pose::Identity();  ///< object frame in the tool frame
  Pose goal = Pose::Identity();   ///< object frame in the world at the end of the task
};

/// A task context: robot, environment objects, the manipulated object and its goal.
struct Scene {
  std::string name;
  std::string description;
  std::string source;               ///< file the scene was read from ("<built-in>" otherwise)
  std::filesystem::path directory;  ///< relative paths inside the scene resolve against this
  AttributeVocabulary vocabulary = AttributeVocabulary::default_vocabulary();
  RobotSpec robot;
  std::vector<SceneObject> objects;
  ManipulatedObject manipulated;
  std::optional<std::string> table;  ///< name of the surface the task is performed on
  nlohmann::json meta = nlohmann::json::object();  ///< free-form, preserved on output

  /// Index of the object named `name`, if any.
  std::optional<std::size_t> find_object(const std::string& name) const;
};

/// Options for reading scenes.
struct SceneReadOptions {
  /// Vocabulary used when the scene has no "attribute_vocabulary" of its own.
  AttributeVocabulary vocabulary = AttributeVocabulary::default_vocabulary();
};

/// Validates and reads a scene (format: docs/scene-format.md). Checks everything that needs
/// no robot model: types, finite numbers, unit quaternions, positive sizes, unique names,
/// known attributes, existing mesh and URDF files, the table naming an object.
/// @param source name of the input, used in error messages
/// @param directory relative paths resolve against it
/// @throws InputError naming the source and the field
Scene parse_scene(const nlohmann::json& document, const std::string& source,
                  const std::filesystem::path& directory, const SceneReadOptions& options = {});

/// Reads and validates a scene file.
/// @throws InputError naming the file and the field
Scene read_scene_file(const std::filesystem::path& path, const SceneReadOptions& options = {});

/// The built-in default scene (a PR2 moving a cup of water past a laptop on a kitchen table).
Scene default_scene();

/// Names of the scenes compiled into the library ("default", "baxter-checkout", ...).
std::vector<std::string> builtin_scene_names();
/// A built-in scene by name.
/// @throws InputError when there is no such scene
Scene builtin_scene(const std::string& name);

/// Reads `spec` as a built-in scene name when it names one (and is not an existing file),
/// else as a scene file.
Scene read_scene(const std::string& spec, const SceneReadOptions& options = {});

/// Writes a scene in the file format; parse_scene(scene_to_json(s)) reproduces s.
nlohmann::json scene_to_json(const Scene& scene);

}  // namespace coactive
