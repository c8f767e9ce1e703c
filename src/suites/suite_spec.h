#pragma once

// Internal to the suites module: the tables a suite is generated from (environments,
// carried objects, tasks) and the generator that turns them into scenes.

#include <array>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "coactive/suites/suite.h"
#include "scene_builder.h"

namespace coactive::suites {

/// An environment object placed when it fits (it yields to the task's own objects).
struct Clutter {
  Item item;
  std::string support;
  double x = 0.0, y = 0.0;
};

/// A place: furniture, support surfaces, the spots goals go to, where a person stands, clutter.
struct Environment {
  std::string id;
  std::string description;
  std::map<std::string, double> locked_joints;  ///< e.g. the PR2 torso height
  std::function<void(SceneBuilder&)> furniture;  ///< surfaces and fixed parts, standing on the floor
  std::string table;                             ///< the surface the task is performed on
  std::string goal_support;                      ///< where goals rest (usually `table`)
  std::vector<Eigen::Vector2d> goal_slots;       ///< goal centres on `goal_support`, at least two
  Eigen::Vector2d person = Eigen::Vector2d::Zero();  ///< where a person stands in human-centric tasks
  std::vector<Clutter> clutter;
};

/// A task object placed next to the goal: `along` (m) toward the start of the motion,
/// `across` (m) away from the robot.
struct Hazard {
  Hazard(Item item_, double along_, double across_, std::string on_ = "")
      : item(std::move(item_)), along(along_), across(across_), on(std::move(on_)) {}
  Item item;
  double along = 0.0, across = 0.0;
  std::string on;  ///< support; empty: the environment's goal support
};

/// How the object reaches its goal.
enum class Activity { kPlace, kPour, kInsertContainer, kInsertGap };

struct TaskSpec {
  TaskSpec(std::string id_, std::string category_, Activity activity_, std::string description_,
           std::array<std::string, 2> environments_, std::array<std::string, 2> objects_, std::string target_ = "",
           std::vector<Hazard> hazards_ = {}, bool person_ = false)
      : id(std::move(id_)),
        category(std::move(category_)),
        activity(activity_),
        description(std::move(description_)),
        environments(std::move(environments_)),
        objects(std::move(objects_)),
        target(std::move(target_)),
        hazards(std::move(hazards_)),
        person(person_) {}
  std::string id;
  std::string category;
  Activity activity = Activity::kPlace;
  std::string description;
  std::array<std::string, 2> environments;  ///< training environment, new environment
  std::array<std::string, 2> objects;       ///< training object, new object (carried-object catalogue ids)
  /// kPour: the receptacle's item id; kInsertContainer: "pen-holder" or "utensil-holder";
  /// kInsertGap: the neighbours' item id.
  std::string target;
  std::vector<Hazard> hazards;
  bool person = false;
};

/// The robot-specific part of a suite.
struct Rig {
  std::string suite;
  std::string robot;
  double floor_z = 0.0;
  bool top_grasp = false;              ///< Baxter: from above; PR2: from the side (-x)
  Eigen::Vector2d toward_start;        ///< unit direction on the table from the goals to the start
  Eigen::AlignedBox3d start_keep_out;  ///< around the arm and the object at the start
  /// When set, the start configuration holds the object upright with its centre at (x, y) and
  /// its bottom z above the table top, found by IK from the ready pose; otherwise the start is
  /// the ready pose.
  std::optional<Eigen::Vector3d> start_object;
  std::map<std::string, Item> catalogue;       ///< carried objects by id
  std::map<std::string, Environment> environments;
  std::vector<TaskSpec> tasks;
};

Rig household_rig();
Rig grocery_rig();

/// Generates the suite of a rig (2 train + 3 test scenarios per task).
Suite generate_suite(const Rig& rig, std::uint64_t seed);

const char* activity_name(Activity activity);

/// Writes `text` and a newline to `path`, creating its folder.
/// @throws InputError naming `--out` when the file cannot be opened
void write_text_file(const std::filesystem::path& path, const std::string& text);

}  // namespace coactive::suites
