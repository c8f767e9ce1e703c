#include "coactive/suites/suite.h"

#include <cmath>
#include <fstream>
#include <map>
#include <memory>
#include <stdexcept>

#include <Eigen/Geometry>

#include "coactive/core/error.h"
#include "coactive/core/files.h"
#include "coactive/core/random.h"
#include "coactive/robot/ik.h"
#include "coactive/robot/robot_model.h"
#include "suite_spec.h"

namespace coactive {

std::size_t Suite::scenario_count() const {
  std::size_t count = 0;
  for (const SuiteTask& task : tasks) count += task.scenarios.size();
  return count;
}

std::vector<std::string> suite_names() { return {"household", "grocery"}; }

Suite make_suite(const std::string& name, std::uint64_t seed) {
  if (name == "household") return suites::generate_suite(suites::household_rig(), seed);
  if (name == "grocery") return suites::generate_suite(suites::grocery_rig(), seed);
  throw InputError("", "--suite", "unknown suite '" + name + "' (expected household or grocery)");
}

namespace suites {
namespace {

/// The scenarios of every task, in order: (id, role, split, environment index, object index,
/// goal slot index).
struct ScenarioPlan {
  const char* id;
  const char* role;
  const char* split;
  int environment;
  int object;
  int slot;
};
constexpr ScenarioPlan kPlans[] = {
    {"train-1", "train", "train", 0, 0, 0},
    {"train-2", "train", "train", 0, 0, 1},
    {"new-object", "test", "new-object", 0, 1, 0},
    {"new-environment", "test", "new-environment", 1, 0, 0},
    {"new-both", "test", "new-both", 1, 1, 1},
};

/// World bounds of a shape at a pose (the box around its rotated bounding box).
Eigen::AlignedBox3d posed_bounds(const Shape& shape, const Pose& pose) {
  const Eigen::Vector3d half = half_extents(shape);
  Eigen::AlignedBox3d box;
  for (int corner = 0; corner < 8; ++corner) {
    const Eigen::Vector3d local((corner & 1 ? 1 : -1) * half.x(), (corner & 2 ? 1 : -1) * half.y(),
                                (corner & 4 ? 1 : -1) * half.z());
    box.extend(pose * local);
  }
  return box;
}

Pose translation(double x, double y, double z) {
  Pose pose = Pose::Identity();
  pose.translation() = Eigen::Vector3d(x, y, z);
  return pose;
}

/// The carried object in the tool frame: PR2 from the side (tool x forward, the tool 4 cm
/// below the object's top, at least 8 cm above its bottom), Baxter from above (tool z down,
/// 1.5 cm above the object).
Pose grasp_for(const Rig& rig, const Item& item) {
  const double half_height = half_extents(item.shape).z();
  if (rig.top_grasp) {
    Pose grasp = translation(0, 0, half_height + 0.015);
    grasp.linear() = Eigen::Quaterniond(0, 1, 0, 0).toRotationMatrix();  // half a turn about x
    return grasp;
  }
  // Low objects are held higher, so that the hand stays 8 cm above the surface they rest on.
  return translation(0, 0, -std::max(half_height - 0.04, 0.08 - half_height));
}

Item rename(Item item, const std::string& name) {
  item.name = name;
  return item;
}

/// The held object's goal pose for the task's activity, with what the activity puts at the goal
/// slot (a receptacle, a container, neighbours): on the support at `slot` for placing, tilted
/// above the receptacle for pouring, lowered into the container, between its neighbours.
Pose activity_goal(const Rig& rig, const TaskSpec& task, const Environment& environment, const Item& carried,
                   const Eigen::Vector2d& slot, double support_top, SceneBuilder& builder) {
  const Eigen::Vector3d half = half_extents(carried.shape);
  Pose goal = translation(slot.x(), slot.y(), support_top + half.z() + 0.001);
  switch (task.activity) {
    case Activity::kPlace:
      break;
    case Activity::kPour: {
      if (rig.top_grasp) throw std::logic_error("suites: pouring is defined for the side grasp only");
      const Item& receptacle = rig.catalogue.at(task.target);
      builder.require(receptacle, environment.goal_support, slot.x(), slot.y());
      // Tilted 109 degrees about x, the mouth away from the start, above the receptacle's centre.
      const double angle = std::copysign(1.9, rig.toward_start.y());
      goal = Pose::Identity();
      goal.linear() = Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitX()).toRotationMatrix();
      const Eigen::Vector3d mouth_direction = goal.linear() * Eigen::Vector3d::UnitZ();
      Eigen::Vector3d centre = Eigen::Vector3d(slot.x(), slot.y(), 0.0) - half.z() * mouth_direction;
      goal.translation() = centre;
      const double lowest = posed_bounds(carried.shape, goal).min().z();
      centre.z() += builder.top_of(receptacle.name) + 0.04 - lowest;
      goal.translation() = centre;
      break;
    }
    case Activity::kInsertContainer: {
      const bool pen = task.target == "pen-holder";
      const double inner = pen ? 0.07 : 0.10;
      const double height = pen ? 0.08 : 0.12;
      builder.container(pen ? "pen_holder" : "utensil_holder", environment.goal_support, slot.x(), slot.y(), inner,
                        inner, height, 0.01);
      goal = translation(slot.x(), slot.y(), support_top + half.z() + 0.03);
      break;
    }
    case Activity::kInsertGap: {
      // Neighbours 4 cm to either side; for objects deeper than the fingers they stand back so
      // that their front is 2 cm behind the fingertips (the object's back half slides in).
      const Item& neighbour = rig.catalogue.at(task.target);
      const Eigen::Vector3d neighbour_half = half_extents(neighbour.shape);
      const double offset = half.y() + 0.04 + neighbour_half.y();
      const double x = half.x() > 0.04 ? slot.x() + 0.02 + neighbour_half.x() : slot.x();
      builder.require(rename(neighbour, "left_" + neighbour.name), environment.goal_support, x, slot.y() + offset);
      builder.require(rename(neighbour, "right_" + neighbour.name), environment.goal_support, x, slot.y() - offset);
      break;
    }
  }
  return goal;
}

/// Room for the object at its goal and the hand that brings it there, and for the start.
void keep_room_for_goal(const Rig& rig, const Item& carried, const Pose& goal, double support_top,
                        SceneBuilder& builder) {
  const Eigen::AlignedBox3d at_goal = posed_bounds(carried.shape, goal);
  Eigen::AlignedBox3d approach = at_goal;
  if (rig.top_grasp) {
    approach.min() -= Eigen::Vector3d(0.05, 0.05, 0.0);
    approach.max() += Eigen::Vector3d(0.05, 0.05, 1.0);
  } else {
    approach.min() -= Eigen::Vector3d(0.40, 0.06, 0.0);
    approach.max() += Eigen::Vector3d(0.04, 0.06, 0.25);
  }
  approach.min().z() = std::max(approach.min().z(), support_top + 1e-4);
  builder.keep_out(approach);
  builder.keep_out(rig.start_keep_out);
}

/// The task's hazards near the goal slot: at the given offsets or, when something is in the
/// way there, the nearest of a few positions 2 cm steps away.
void place_hazards(const Rig& rig, const TaskSpec& task, const Environment& environment, const Eigen::Vector2d& slot,
                   SceneBuilder& builder) {
  const Eigen::Vector2d along = rig.toward_start;
  const Eigen::Vector2d across(1.0, 0.0);
  for (const Hazard& hazard : task.hazards) {
    const Item item = rename(hazard.item, builder.unique_name(hazard.item.name));
    const std::string& support = hazard.on.empty() ? environment.goal_support : hazard.on;
    bool placed = false;
    for (int step = 0; step <= 6 && !placed; ++step) {
      const double d = 0.02 * step;
      for (const auto& [da, dc] : {std::pair{0.0, 0.0}, {d, 0.0}, {0.0, -d}, {-d, 0.0}, {0.0, d}, {d, -d}}) {
        const Eigen::Vector2d at = slot + (hazard.along + da) * along + (hazard.across + dc) * across;
        if (builder.place(item, support, at.x(), at.y(), 0.0)) {
          placed = true;
          break;
        }
      }
    }
    if (!placed) {
      const Eigen::Vector2d at = slot + hazard.along * along + hazard.across * across;
      builder.require(item, support, at.x(), at.y());  // throws, naming what is in the way
    }
  }
}

/// The environment's clutter, each piece jittered by up to 2 cm, where it fits.
void place_clutter(const Environment& environment, const Item& carried, Rng& rng, SceneBuilder& builder) {
  for (const Clutter& clutter : environment.clutter) {
    std::string name = builder.unique_name(clutter.item.name);
    if (name == carried.name) name = builder.unique_name(name + "_2");
    const double dx = jitter(rng, 0.02), dy = jitter(rng, 0.02);
    builder.place(rename(clutter.item, name), clutter.support, clutter.x + dx, clutter.y + dy, 0.02);
  }
}

/// The scenario's scene from the builder's objects: the robot, the held object and its goal,
/// the names and the suite's metadata.
Scene scenario_scene(const Rig& rig, const TaskSpec& task, const ScenarioPlan& plan, const Environment& environment,
                     const Item& carried, const Pose& goal, SceneBuilder& builder) {
  Scene scene;
  scene.name = rig.suite + "-" + task.id + "-" + plan.id;
  scene.description = task.description + " " + environment.description;
  scene.source = "suite " + rig.suite + ": " + task.id + "/" + plan.id;
  scene.robot.model = rig.robot;
  scene.robot.arm = "right";
  scene.robot.locked_joints = environment.locked_joints;
  scene.objects = builder.take_objects();
  scene.manipulated.name = carried.name;
  scene.manipulated.shape = carried.shape;
  scene.manipulated.attributes = carried.attributes;
  scene.manipulated.grasp = grasp_for(rig, carried);
  scene.manipulated.goal = goal;
  scene.table = environment.table;
  scene.meta = {{"suite", rig.suite},
                {"task", task.id},
                {"scenario", plan.id},
                {"category", task.category},
                {"activity", activity_name(task.activity)},
                {"environment", environment.id},
                {"object", carried.name},
                {"split", plan.split}};
  return scene;
}

Scene build_scene(const Rig& rig, const TaskSpec& task, const ScenarioPlan& plan, Rng& rng) {
  const Environment& environment = rig.environments.at(task.environments[plan.environment]);
  const Item& carried = rig.catalogue.at(task.objects[plan.object]);
  SceneBuilder builder(rig.floor_z);
  environment.furniture(builder);

  const double support_top = builder.top_of(environment.goal_support);
  const Eigen::Vector2d slot = environment.goal_slots.at(static_cast<std::size_t>(plan.slot)) +
                               Eigen::Vector2d(jitter(rng, 0.03), jitter(rng, 0.03));
  const Pose goal = activity_goal(rig, task, environment, carried, slot, support_top, builder);
  keep_room_for_goal(rig, carried, goal, support_top, builder);
  place_hazards(rig, task, environment, slot, builder);
  if (task.person)
    builder.stand(cylinder_item("person", 0.22, 1.7, {"human"}), environment.person.x(), environment.person.y(), false);
  place_clutter(environment, carried, rng, builder);
  return scenario_scene(rig, task, plan, environment, carried, goal, builder);
}

}  // namespace

const char* activity_name(Activity activity) {
  switch (activity) {
    case Activity::kPlace: return "pick-and-place";
    case Activity::kPour: return "pour";
    case Activity::kInsertContainer:
    case Activity::kInsertGap: return "insert";
  }
  return "?";
}

namespace {

/// The arm model and IK solver of one environment (its locked joints fix the torso).
struct ArmSolver {
  explicit ArmSolver(const Scene& scene) : model(RobotModel::load(scene.robot, scene.source)), solver(model) {}
  RobotModel model;
  IkSolver solver;
};

/// The start configuration that holds the object upright at the rig's start spot: IK from the
/// ready pose, so the arm keeps the ready pose's posture.
std::vector<double> start_configuration_for(const Rig& rig, const Scene& scene, ArmSolver& arm, std::uint64_t seed) {
  const double top = object_bounds(scene.objects[*scene.find_object(*scene.table)]).max().z();
  const double half_height = half_extents(scene.manipulated.shape).z();
  const Pose object = translation(rig.start_object->x(), rig.start_object->y(), top + rig.start_object->z() + half_height);
  IkOptions options;
  options.seed = seed;
  options.initial_guess = arm.model.default_start();
  const IkResult result = arm.solver.solve(object * scene.manipulated.grasp.inverse(), options);
  if (!result.success) throw std::logic_error("suites: no start configuration for " + scene.name + ": " + result.reason);
  // Rounded so that the scene file reads well; 1e-6 rad moves the tool by under a micrometre.
  std::vector<double> q;
  for (Eigen::Index i = 0; i < result.q.size(); ++i) q.push_back(std::round(result.q[i] * 1e6) / 1e6);
  return q;
}

}  // namespace

Suite generate_suite(const Rig& rig, std::uint64_t seed) {
  std::map<std::string, std::unique_ptr<ArmSolver>> arms;  // by environment
  Suite suite;
  suite.name = rig.suite;
  suite.robot = rig.robot;
  suite.seed = seed;
  std::uint64_t index = 0;
  for (const TaskSpec& spec : rig.tasks) {
    SuiteTask task;
    task.id = spec.id;
    task.category = spec.category;
    task.activity = activity_name(spec.activity);
    task.description = spec.description;
    for (const ScenarioPlan& plan : kPlans) {
      Rng rng(derive_seed(seed, index++));
      SuiteScenario scenario;
      scenario.id = plan.id;
      scenario.role = plan.role;
      scenario.split = plan.split;
      scenario.environment = spec.environments[plan.environment];
      scenario.object = spec.objects[plan.object];
      scenario.scene = build_scene(rig, spec, plan, rng);
      if (rig.start_object) {
        auto& arm = arms[scenario.environment];
        if (!arm) arm = std::make_unique<ArmSolver>(scenario.scene);
        scenario.scene.robot.start = start_configuration_for(rig, scenario.scene, *arm, 1);
      }
      scenario.scene.meta["seed"] = seed;
      task.scenarios.push_back(std::move(scenario));
    }
    suite.tasks.push_back(std::move(task));
  }
  return suite;
}

}  // namespace suites

nlohmann::json suite_to_json(const Suite& suite) {
  nlohmann::json tasks = nlohmann::json::array();
  for (const SuiteTask& task : suite.tasks) {
    nlohmann::json scenarios = nlohmann::json::array();
    for (const SuiteScenario& scenario : task.scenarios) {
      const std::string dir = task.id + "/" + scenario.id + "/";
      scenarios.push_back({{"id", scenario.id},
                           {"role", scenario.role},
                           {"split", scenario.split},
                           {"environment", scenario.environment},
                           {"object", scenario.object},
                           {"scene", dir + "scene.json"},
                           {"trajectories", dir + "trajectories.json"},
                           {"labels", dir + "labels.json"}});
    }
    tasks.push_back({{"id", task.id},
                     {"category", task.category},
                     {"activity", task.activity},
                     {"description", task.description},
                     {"scenarios", scenarios}});
  }
  return {{"name", suite.name},
          {"robot", suite.robot},
          {"seed", suite.seed},
          {"attributes", AttributeVocabulary::default_vocabulary().names()},
          {"tasks", tasks}};
}

namespace suites {

void write_text_file(const std::filesystem::path& path, const std::string& text) {
  std::error_code error;
  std::filesystem::create_directories(path.parent_path(), error);
  write_file_atomically(path, text + "\n", "--out");
}

}  // namespace suites

void write_suite_scenes(const Suite& suite, const std::filesystem::path& directory) {
  for (const SuiteTask& task : suite.tasks)
    for (const SuiteScenario& scenario : task.scenarios)
      suites::write_text_file(directory / task.id / scenario.id / "scene.json", scene_to_json(scenario.scene).dump(2));
  suites::write_text_file(directory / "suite.json", suite_to_json(suite).dump(2));
}

}  // namespace coactive
