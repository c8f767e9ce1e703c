#include "commands.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <thread>
#include <iomanip>
#include <iostream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "coactive/collision/collision_world.h"
#include "coactive/collision/task_check.h"
#include "coactive/eval/evaluation.h"
#include "coactive/eval/feature_arrays.h"
#include "coactive/eval/linear_user.h"
#include "coactive/eval/rule_user.h"
#include "coactive/eval/experiments.h"
#include "coactive/features/feature_sets.h"
#include "coactive/features/features.h"
#include "coactive/learning/baselines.h"
#include "coactive/learning/scaling.h"
#include "coactive/learning/learner.h"
#include "coactive/learning/metrics.h"
#include "coactive/learning/explain.h"
#include "coactive/learning/mmp.h"
#include "coactive/learning/preference_learners.h"
#include "coactive/planning/ros_formats.h"
#include "coactive/planning/sampler.h"
#include "coactive/planning/time_parameterization.h"
#include "coactive/core/error.h"
#include "coactive/core/files.h"
#include "coactive/core/scene.h"
#include "coactive/robot/robot_model.h"
#include "coactive/suites/expert.h"
#include "coactive/suites/expert_user.h"
#include "coactive/suites/suite.h"
#include "errors.h"
#include "progress.h"

namespace coactive::cli {
namespace {

Eigen::VectorXd rank_scores(const Scene& scene, const CollisionWorld& world, const std::vector<Trajectory>& trajectories,
                            const std::string& model_file, const std::string& learner, std::string& used);

/// Writes a JSON document to the file named by --out, whole or not at all: a path that cannot
/// be opened is bad input (exit 2), a failed write an environment failure (exit 1).
void write_json_file(const std::string& path, const nlohmann::json& document) {
  write_file_atomically(path, document.dump() + "\n", "--out");
}

std::optional<ChainSpec> parse_chain(const std::string& text) {
  if (text.empty()) return std::nullopt;
  const auto colon = text.find(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == text.size())
    throw InputError("", "--chain", "expected BASE:TIP (two link names), got '" + text + "'");
  return ChainSpec{text.substr(0, colon), text.substr(colon + 1)};
}

RobotModel load_selected(const RobotSelection& selection, const CommonOptions& common) {
  return RobotModel::load(selection.robot, selection.arm, parse_chain(selection.chain), common.package_paths,
                          selection.srdf, selection.group);
}

/// Finite numbers as numbers; infinity (no such surface) as null.
nlohmann::json metres(double value) { return std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(); }

std::string fixed(double value, int digits = 3) {
  if (!std::isfinite(value)) return "none";
  std::ostringstream text;
  text << std::fixed << std::setprecision(digits) << value;
  return text.str();
}

/// "0.123 m", or "none" when there is no such surface.
std::string metres_text(double value) { return std::isfinite(value) ? fixed(value) + " m" : "none"; }

/// "0.123 m (a to b)", or "none (no objects)".
std::string closest_text(double value, const Contact& pair) {
  if (!std::isfinite(value)) return "none (no objects)";
  return fixed(value) + " m (" + pair.first + " to " + pair.second + ")";
}

std::string vector_text(const Eigen::VectorXd& q, int digits = 4) {
  std::ostringstream text;
  text << "[";
  for (Eigen::Index i = 0; i < q.size(); ++i) text << (i ? ", " : "") << fixed(q[i], digits);
  return text.str() + "]";
}

std::vector<double> to_std(const Eigen::VectorXd& q) { return {q.data(), q.data() + q.size()}; }

const char* joint_type_name(JointType type) {
  switch (type) {
    case JointType::kRevolute: return "revolute";
    case JointType::kContinuous: return "continuous";
    case JointType::kPrismatic: return "prismatic";
  }
  return "?";
}

nlohmann::json robot_json(const RobotModel& robot) {
  nlohmann::json joints = nlohmann::json::array();
  for (const ChainJoint& joint : robot.joints()) {
    nlohmann::json entry = {{"name", joint.name}, {"type", joint_type_name(joint.type)}, {"velocity", joint.velocity}};
    if (joint.continuous()) {
      entry["lower"] = nullptr;
      entry["upper"] = nullptr;
    } else {
      entry["lower"] = joint.lower;
      entry["upper"] = joint.upper;
    }
    joints.push_back(entry);
  }
  nlohmann::json links = nlohmann::json::array();
  for (const ChainFrame& frame : robot.frames()) links.push_back(frame.link);
  nlohmann::json states = nlohmann::json::object();
  for (const auto& [name, q] : robot.named_states()) states[name] = to_std(q);
  nlohmann::json allowed = nlohmann::json::array();
  for (const auto& [a, b] : robot.allowed_collisions()) allowed.push_back({a, b});
  nlohmann::json collisions = nlohmann::json::array();
  for (const LinkCollision& c : robot.collisions())
    collisions.push_back({{"label", c.label}, {"shape", shape_type_name(c.shape)}, {"moving", c.frame >= 0}});
  return {{"name", robot.name()},
          {"source", robot.source()},
          {"arm", robot.arm()},
          {"chain", {{"base", robot.frames().front().link}, {"tip", robot.frames().back().link}}},
          {"links", links},
          {"joints", joints},
          {"tool_frame", robot.frames()[robot.tool_frame()].link},
          {"landmarks",
           {{"shoulder", robot.frames()[robot.shoulder_frame()].link},
            {"elbow", robot.frames()[robot.elbow_frame()].link},
            {"wrist", robot.frames()[robot.wrist_frame()].link}}},
          {"locked_joints", robot.locked_joints()},
          {"default_start", to_std(robot.default_start())},
          {"srdf", robot.srdf_source().empty() ? nlohmann::json() : nlohmann::json(robot.srdf_source())},
          {"group", robot.group().empty() ? nlohmann::json() : nlohmann::json(robot.group())},
          {"named_states", states},
          {"allowed_collisions", allowed},
          {"collision_elements", collisions}};
}

void print_robot(const RobotModel& robot) {
  // Which arm is said only of the robots with a preset per arm (PR2, Baxter); another robot's
  // chain is the one its scene or --chain names.
  const std::string arm = !robot.group().empty()                     ? ", SRDF group " + robot.group()
                          : robot_preset(robot.name(), robot.arm()) ? ", " + robot.arm() + " arm"
                                                                    : std::string(", chain as given");
  std::cout << "robot      " << robot.name() << " (" << robot.source() << ")" << arm << "\n"
            << "chain      " << robot.frames().front().link << " -> " << robot.frames().back().link << ", "
            << robot.dof() << " joints; tool frame " << robot.frames()[robot.tool_frame()].link << "\n"
            << "landmarks  shoulder " << robot.frames()[robot.shoulder_frame()].link << ", elbow "
            << robot.frames()[robot.elbow_frame()].link << ", wrist " << robot.frames()[robot.wrist_frame()].link << "\n";
  if (!robot.srdf_source().empty()) {
    std::string states;
    for (const auto& [name, q] : robot.named_states()) states += (states.empty() ? "" : ", ") + name;
    std::cout << "srdf       " << robot.srdf_source() << ": " << robot.allowed_collisions().size()
              << " disabled link pairs; start states " << (states.empty() ? "none" : states) << "\n";
  }
}

nlohmann::json task_json(const Scene& scene, const RobotModel& robot, const TaskCheck& check) {
  nlohmann::json objects = nlohmann::json::array();
  for (const ObjectDistance& d : check.goal_distances)
    objects.push_back({{"name", scene.objects[d.object].name},
                       {"distance", d.distance},
                       {"vector", {d.vector().x(), d.vector().y(), d.vector().z()}},
                       {"below", d.below}});
  const Clearance& c = check.goal_clearance;
  nlohmann::json goal = {{"reachable", check.goal.success},
                         {"ik_attempts", check.goal.attempts},
                         {"object_pose", pose_to_json(scene.manipulated.goal)},
                         {"clearance",
                          {{"vertical", metres(c.vertical)},
                           {"vertical_surface", c.vertical_surface ? nlohmann::json(scene.objects[*c.vertical_surface].name) : nlohmann::json()},
                           {"horizontal", metres(c.horizontal)},
                           {"horizontal_surface", c.horizontal_surface ? nlohmann::json(scene.objects[*c.horizontal_surface].name) : nlohmann::json()},
                           {"table", metres(c.table)}}},
                         {"object_distances", objects}};
  if (check.goal.success) {
    goal["q"] = to_std(check.goal.q);
    goal["position_error"] = check.goal.position_error;
    goal["orientation_error"] = check.goal.orientation_error;
    goal["arm_clearance"] = metres(check.goal_arm_clearance);
    goal["tool_pose"] = pose_to_json(robot.tool_pose(check.goal.q));
  } else {
    goal["reason"] = check.goal.reason;
  }
  return {{"scene", scene.name},
          {"source", scene.source},
          {"objects", scene.objects.size()},
          {"manipulated", {{"name", scene.manipulated.name}, {"attributes", scene.vocabulary.names_of(scene.manipulated.attributes)}}},
          {"table", scene.table ? nlohmann::json(*scene.table) : nlohmann::json()},
          {"joint_names", robot.joint_names()},
          {"start", {{"q", to_std(check.start)}, {"arm_clearance", metres(check.start_clearance)}}},
          {"goal", goal}};
}

void print_task(const Scene& scene, const TaskCheck& check) {
  std::size_t surfaces = 0;
  for (const auto& object : scene.objects) surfaces += object.surface ? 1 : 0;
  const auto attributes = scene.vocabulary.names_of(scene.manipulated.attributes);
  std::string attribute_text;
  for (const auto& a : attributes) attribute_text += (attribute_text.empty() ? "" : ", ") + a;
  std::cout << "scene      " << scene.name << " (" << scene.source << "): " << scene.objects.size() << " objects ("
            << surfaces << " support surfaces)" << (scene.table ? ", table '" + *scene.table + "'" : std::string()) << "\n"
            << "object     " << scene.manipulated.name << " [" << attribute_text << "]\n"
            << "start      q = " << vector_text(check.start) << "\n"
            << "           collision-free, clearance " << closest_text(check.start_clearance, check.start_closest) << "\n";
  if (!check.goal.success) {
    std::cout << "goal       UNREACHABLE: " << check.goal.reason << "\n";
    return;
  }
  const Clearance& c = check.goal_clearance;
  std::cout << "goal       reachable, q = " << vector_text(check.goal.q) << "\n"
            << "           IK " << check.goal.attempts << " attempt(s), error " << std::scientific << std::setprecision(1)
            << check.goal.position_error << " m / " << check.goal.orientation_error << " rad" << std::defaultfloat << "\n"
            << "clearance  arm " << closest_text(check.goal_arm_clearance, check.goal_closest) << "\n"
            << "           object: vertical " << metres_text(c.vertical)
            << (c.vertical_surface ? " above " + scene.objects[*c.vertical_surface].name : std::string())
            << ", horizontal " << metres_text(c.horizontal)
            << (c.horizontal_surface ? " from " + scene.objects[*c.horizontal_surface].name : std::string())
            << ", table " << metres_text(c.table) << "\n"
            << "distances  object at its goal to each scene object (m):\n";
  for (const ObjectDistance& d : check.goal_distances)
    std::cout << "           " << std::left << std::setw(22) << scene.objects[d.object].name << std::right << std::setw(8)
              << fixed(d.distance) << (d.below ? "  below" : "") << "\n";
}

Scene load_scene(const SceneCommandOptions& options) {
  return options.scene_file.empty() ? default_scene() : read_scene(options.scene_file);
}

/// A scene with its robot and collision world, as every scene command needs them.
struct LoadedTask {
  LoadedTask(Scene s, const CommonOptions& common)
      : scene(std::move(s)), robot(RobotModel::load(scene.robot, scene.source, common.package_paths)), world(scene, robot) {}
  Scene scene;
  RobotModel robot;
  CollisionWorld world;
};

/// The task check of a loaded scene, IK seeded by the command's seed.
TaskCheck checked(const LoadedTask& task, const SceneCommandOptions& options) {
  IkOptions ik;
  ik.seed = options.seed;
  return check_task(task.world, ik);
}

int check_scene(const SceneCommandOptions& options, const CommonOptions& common) {
  const LoadedTask task(load_scene(options), common);
  const Scene& scene = task.scene;
  const RobotModel& robot = task.robot;
  const TaskCheck check = checked(task, options);
  if (common.json) {
    nlohmann::json out = task_json(scene, robot, check);
    out["seed"] = options.seed;
    std::cout << out.dump(2) << "\n";
  } else {
    print_task(scene, check);
  }
  if (!check.goal.success) {
    return report_error(common.json, ExitCode::kInfeasible, scene.source, "manipulated.goal", "unreachable: " + check.goal.reason);
  }
  return static_cast<int>(ExitCode::kOk);
}

SamplerOptions sampler_options(const SampleCommandOptions& options) {
  SamplerOptions sampler;
  sampler.count = options.count;
  sampler.seed = options.seed;
  sampler.planner = options.planner;
  sampler.waypoints = options.waypoints;
  sampler.threads = options.threads;
  sampler.time_per_trajectory = options.time_per_trajectory;
  sampler.time_budget = options.time_budget;
  sampler.diversity.min_separation = options.min_separation;
  sampler.diversity.level_focus_fraction = options.level_focus_fraction;
  sampler.diversity.level_focus_sigma = options.level_focus_sigma;
  sampler.diversity.random_goal_bias = !options.no_goal_bias;
  sampler.diversity.random_obstacles = !options.no_random_obstacles;
  sampler.diversity.block_waypoints = !options.no_block_waypoints;
  sampler.diversity.level = !options.no_level;
  sampler.segment_resolution.certified = !options.sampled_segments;
  return sampler;
}

nlohmann::json report_json(const SampleReport& report, const SamplerOptions& options) {
  return {{"status", sample_status_name(report.status)},
          {"seed", options.seed},
          {"planner", options.planner},
          {"requested", options.count},
          {"found", report.trajectories.size()},
          {"attempts", report.attempts},
          {"planner_failures", report.planner_failures},
          {"duplicates", report.duplicates},
          {"invalid_after_smoothing", report.invalid},
          {"goal_configurations", report.goal_configurations},
          {"time_budget_hit", report.time_budget_hit},
          {"min_separation", options.diversity.min_separation},
          {"level_focus", {{"fraction", options.diversity.level_focus_fraction}, {"sigma", options.diversity.level_focus_sigma}}},
          {"segment_resolution",
           {{"joint", options.segment_resolution.joint},
            {"cartesian", options.segment_resolution.cartesian},
            {"certified", options.segment_resolution.certified}}},
          {"message", report.message}};
}

/// Smallest distance between the arm or held object and the scene along a trajectory.
double trajectory_clearance(const CollisionWorld& world, const Trajectory& trajectory, CollisionWorkspace& workspace) {
  double best = std::numeric_limits<double>::infinity();
  for (const Waypoint& w : trajectory.waypoints) best = std::min(best, world.arm_clearance(w.q, workspace).first);
  return best;
}

void print_candidates(const CollisionWorld& world, const SampleReport& report, const std::vector<std::size_t>& order,
                      const Eigen::VectorXd& scores, const std::string& ranker) {
  auto workspace = world.make_workspace();
  std::cout << "candidates " << report.trajectories.size() << " sampled in " << fixed(report.seconds, 2) << " s ("
            << report.attempts << " attempts, " << report.duplicates << " near-duplicates dropped), ranked by " << ranker
            << "\n"
            << "           " << std::left << std::setw(6) << "rank" << std::setw(6) << "id" << std::right << std::setw(10)
            << "score" << std::setw(11) << "joint rad" << std::setw(11) << "object m" << std::setw(10) << "time s"
            << std::setw(13) << "clearance m" << std::setw(13) << "max height m" << "\n";
  for (std::size_t r = 0; r < order.size(); ++r) {
    const Trajectory& t = report.trajectories[order[r]];
    double height = -std::numeric_limits<double>::infinity();
    for (const Waypoint& w : t.waypoints) height = std::max(height, w.object.translation().z());
    std::cout << "           " << std::left << std::setw(6) << r + 1 << std::setw(6) << t.id << std::right << std::setw(10)
              << fixed(scores[static_cast<Eigen::Index>(order[r])], 3) << std::setw(11) << fixed(t.joint_length, 2)
              << std::setw(11) << fixed(t.object_length, 3) << std::setw(10) << fixed(t.duration, 2) << std::setw(13)
              << fixed(trajectory_clearance(world, t, workspace), 3) << std::setw(13) << fixed(height, 3) << "\n";
  }
}

}  // namespace

int run_main_job(const SceneCommandOptions& options, const CommonOptions& common) {
  const LoadedTask task(load_scene(options), common);
  const Scene& scene = task.scene;
  const RobotModel& robot = task.robot;
  const CollisionWorld& world = task.world;
  const TaskCheck check = checked(task, options);
  if (!check.goal.success) {
    if (common.json) std::cout << task_json(scene, robot, check).dump(2) << "\n";
    else print_task(scene, check);
    return report_error(common.json, ExitCode::kInfeasible, scene.source, "manipulated.goal", "unreachable: " + check.goal.reason);
  }
  SampleCommandOptions sample;
  sample.count = options.count;
  sample.seed = options.seed;
  const SamplerOptions sampler = sampler_options(sample);
  SampleReport report;
  {
    Progress bar(!common.json);
    report = sample_trajectories(world, check.start, sampler, [&](std::size_t d, std::size_t t) { bar(d, t); });
  }
  std::string ranker;
  Eigen::VectorXd scores = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(report.trajectories.size()));
  if (!report.trajectories.empty()) scores = rank_scores(scene, world, report.trajectories, options.model, "manual", ranker);
  const auto order = rank_by_score(scores, options.seed);
  if (common.json) {
    nlohmann::json out = task_json(scene, robot, check);
    out["seed"] = options.seed;
    out["robot"] = robot_json(robot);
    out["sampling"] = report_json(report, sampler);
    out["candidates"] = trajectory_set_to_json(scene.name, robot, report.trajectories, nlohmann::json::object())["trajectories"];
    nlohmann::json ranking = nlohmann::json::array();
    for (std::size_t r = 0; r < order.size(); ++r)
      ranking.push_back({{"rank", r + 1}, {"id", report.trajectories[order[r]].id}, {"score", scores[static_cast<Eigen::Index>(order[r])]}});
    out["ranking"] = {{"ranker", ranker}, {"order", ranking}};
    std::cout << out.dump(2) << "\n";
  } else {
    print_robot(robot);
    print_task(scene, check);
    print_candidates(world, report, order, scores, ranker);
  }
  if (report.status != SampleStatus::kComplete)
    return report_error(common.json, ExitCode::kInfeasible, scene.source, "", report.message);
  return static_cast<int>(ExitCode::kOk);
}

int run_sample(const SampleCommandOptions& options, const CommonOptions& common) {
  SceneCommandOptions scene_options;
  scene_options.scene_file = options.scene_file;
  const LoadedTask task(load_scene(scene_options), common);
  const Scene& scene = task.scene;
  const RobotModel& robot = task.robot;
  const CollisionWorld& world = task.world;
  // A start in collision is a task the sampler cannot plan (exit code 3, as for an unreachable
  // goal); the other inconsistencies (the robot's body or the goal inside an object) are bad
  // input (exit code 2).
  {
    const Eigen::VectorXd start = start_configuration(scene, robot);
    auto workspace = world.make_workspace();
    if (const auto contacts = world.contacts(start, workspace); !contacts.empty()) {
      return report_error(common.json, ExitCode::kInfeasible, scene.source,
                          scene.robot.start || !scene.robot.start_state.empty() ? "robot.start" : "robot.start (default)",
                          "cannot plan from a start configuration in collision: " + contacts.front().first + " with " +
                              contacts.front().second);
    }
  }
  const Eigen::VectorXd start = validate_task(world);
  const SamplerOptions sampler = sampler_options(options);
  if (options.format != "coactive") check_timing_options(robot, options.timing);  // before the sampling
  SampleReport report;
  {
    Progress bar(!options.quiet && !options.geometric);
    report = options.geometric ? geometric_trajectory(world, start, sampler)
                               : sample_trajectories(world, start, sampler, [&](std::size_t d, std::size_t t) { bar(d, t); });
  }
  const bool complete = report.status == SampleStatus::kComplete;
  const bool write = complete || (options.partial && !report.trajectories.empty());
  nlohmann::json info = report_json(report, sampler);
  if (options.geometric) {
    info["planner"] = "geometric";
    info["requested"] = 1;
  }
  if (write && options.format == "coactive") {
    const nlohmann::json document = trajectory_set_to_json(scene.name, robot, report.trajectories, info);
    if (options.out.empty()) {
      std::cout << document.dump() << "\n" << std::flush;
      if (!std::cout) throw std::runtime_error("writing the trajectory set to stdout failed");
    } else {
      write_json_file(options.out, document);
    }
  } else if (write) {
    write_joint_trajectories({options.format, options.out, options.timing}, world, report.trajectories, {{"sampling", info}});
  }
  if (common.json && !options.out.empty()) std::cout << info.dump(2) << "\n";
  if (!complete) {
    report_error(common.json, ExitCode::kInfeasible, scene.source, "", report.message + (write ? " (partial set written)" : ""));
  } else if (!options.quiet && !options.out.empty() && !common.json) {
    std::cerr << scene.source << ": sampled " << report.trajectories.size() << " trajectories in " << fixed(report.seconds, 2)
              << " s\n";
  }
  return complete ? 0 : static_cast<int>(ExitCode::kInfeasible);
}

int run_scene_check(const SceneCommandOptions& options, const CommonOptions& common) { return check_scene(options, common); }

namespace {

nlohmann::json suite_summary_json(const Suite& suite) {
  nlohmann::json tasks = nlohmann::json::array();
  for (const SuiteTask& task : suite.tasks) {
    nlohmann::json scenarios = nlohmann::json::array();
    for (const SuiteScenario& scenario : task.scenarios)
      scenarios.push_back({{"id", scenario.id},
                           {"role", scenario.role},
                           {"split", scenario.split},
                           {"environment", scenario.environment},
                           {"object", scenario.object},
                           {"scene", scenario.scene.name},
                           {"objects", scenario.scene.objects.size()}});
    tasks.push_back({{"id", task.id},
                     {"category", task.category},
                     {"activity", task.activity},
                     {"description", task.description},
                     {"scenarios", scenarios}});
  }
  return {{"name", suite.name},
          {"robot", suite.robot},
          {"seed", suite.seed},
          {"scenarios", suite.scenario_count()},
          {"tasks", tasks}};
}

void print_suite(const Suite& suite) {
  std::cout << suite.name << ": " << suite.tasks.size() << " tasks, " << suite.scenario_count() << " scenarios on the "
            << suite.robot << " (seed " << suite.seed << ")\n";
  for (const SuiteTask& task : suite.tasks) {
    std::cout << "  " << std::left << std::setw(32) << task.id << std::setw(13) << task.category << std::setw(15)
              << task.activity << task.description << "\n";
    for (const SuiteScenario& scenario : task.scenarios)
      std::cout << "      " << std::setw(16) << scenario.id << std::setw(6) << scenario.role << std::setw(17)
                << scenario.environment << scenario.object << " (" << scenario.scene.objects.size() << " objects)\n";
  }
  std::cout << std::right;
}

}  // namespace

int run_suite_list(const SuiteCommandOptions& options, const CommonOptions& common) {
  const std::vector<std::string> names = options.suite.empty() ? suite_names() : std::vector<std::string>{options.suite};
  nlohmann::json suites = nlohmann::json::array();
  for (const std::string& name : names) {
    const Suite suite = make_suite(name, options.seed);
    if (common.json)
      suites.push_back(suite_summary_json(suite));
    else
      print_suite(suite);
  }
  if (common.json) std::cout << nlohmann::json{{"suites", suites}}.dump(2) << "\n";
  return 0;
}

int run_suite_scenes(const SuiteCommandOptions& options, const CommonOptions& common) {
  const Suite suite = make_suite(options.suite, options.seed);
  write_suite_scenes(suite, options.out);
  if (common.json)
    std::cout << nlohmann::json{{"suite", suite.name},
                                {"seed", suite.seed},
                                {"out", options.out},
                                {"tasks", suite.tasks.size()},
                                {"scenarios", suite.scenario_count()}}
                     .dump(2)
              << "\n";
  else
    std::cout << "wrote " << suite.scenario_count() << " scenes of " << suite.tasks.size() << " " << suite.name
              << " tasks and suite.json to " << options.out << "\n";
  return 0;
}

int run_robot_info(const RobotSelection& selection, const CommonOptions& common) {
  const RobotModel robot = load_selected(selection, common);
  if (common.json) {
    std::cout << robot_json(robot).dump(2) << "\n";
    return 0;
  }
  print_robot(robot);
  std::cout << "joints     " << std::left << std::setw(26) << "name" << std::setw(12) << "type" << std::right
            << std::setw(10) << "lower" << std::setw(10) << "upper" << std::setw(10) << "velocity" << "\n";
  for (const ChainJoint& joint : robot.joints())
    std::cout << "           " << std::left << std::setw(26) << joint.name << std::setw(12) << joint_type_name(joint.type)
              << std::right << std::setw(10) << (joint.continuous() ? "-inf" : fixed(joint.lower, 4)) << std::setw(10)
              << (joint.continuous() ? "inf" : fixed(joint.upper, 4)) << std::setw(10) << fixed(joint.velocity, 3) << "\n";
  std::size_t moving = 0;
  for (const auto& c : robot.collisions()) moving += c.frame >= 0 ? 1 : 0;
  std::cout << "collision  " << moving << " moving and " << robot.collisions().size() - moving << " static elements\n";
  if (!robot.locked_joints().empty()) {
    std::cout << "locked     ";
    std::size_t i = 0;
    for (const auto& [name, value] : robot.locked_joints())
      std::cout << (i++ ? ", " : "") << name << "=" << fixed(value, 4);
    std::cout << "\n";
  }
  return 0;
}

int run_fk(const RobotSelection& selection, const std::string& joint_values, const CommonOptions& common) {
  const RobotModel robot = load_selected(selection, common);
  std::vector<double> values;
  std::stringstream stream(joint_values);
  std::string item;
  if (!joint_values.empty() && joint_values.back() == ',')
    throw InputError("", "--q", "trailing comma: expected one number per joint");
  while (std::getline(stream, item, ',')) {
    std::size_t used = 0;
    double value = 0.0;
    try {
      value = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || item.find_first_not_of(" \t", used) != std::string::npos)
      throw InputError("", "--q[" + std::to_string(values.size()) + "]", "not a number: '" + item + "'");
    values.push_back(value);
  }
  const Eigen::VectorXd q = robot.checked_configuration(values, "", "--q");
  const auto frames = robot.forward_kinematics(q);
  if (common.json) {
    // Frames in chain order, base first, each with the joint that moves it; the joints as read.
    nlohmann::json out = nlohmann::json::array();
    for (std::size_t i = 0; i < frames.size(); ++i) {
      const ChainFrame& frame = robot.frames()[i];
      nlohmann::json entry = pose_to_json(frames[i]);
      entry["link"] = frame.link;
      entry["joint"] = frame.joint >= 0 ? nlohmann::json(robot.joints()[static_cast<std::size_t>(frame.joint)].name)
                                        : nlohmann::json();
      out.push_back(entry);
    }
    nlohmann::json joints = nlohmann::json::array();
    for (std::size_t j = 0; j < robot.dof(); ++j)
      joints.push_back({{"name", robot.joints()[j].name}, {"value", q[static_cast<Eigen::Index>(j)]}});
    std::cout << nlohmann::json{{"robot", robot.name()}, {"joints", joints}, {"frames", out}}.dump(2) << "\n";
    return 0;
  }
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const auto p = frames[i].translation();
    const Eigen::Quaterniond r(frames[i].rotation());
    std::cout << std::left << std::setw(28) << robot.frames()[i].link << std::right << " p = [" << fixed(p.x(), 6) << ", "
              << fixed(p.y(), 6) << ", " << fixed(p.z(), 6) << "]  q = [" << fixed(r.x(), 6) << ", " << fixed(r.y(), 6)
              << ", " << fixed(r.z(), 6) << ", " << fixed(r.w(), 6) << "]\n";
  }
  return 0;
}

}  // namespace coactive::cli

namespace coactive::cli {

int run_bench_sample(const BenchSampleOptions& options, const CommonOptions& common) {
  using Clock = std::chrono::steady_clock;
  if (options.repeat == 0) throw InputError("", "--repeat", "must be at least 1");
  if (options.count == 0) throw InputError("", "--count", "must be at least 1");
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0.0 : v[v.size() / 2];
  };
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  nlohmann::json rows = nlohmann::json::array();
  if (!common.json)
    std::cout << "bench sample: " << options.count << " trajectories per run, median of " << options.repeat
              << " runs, " << cores << " hardware threads\n"
              << std::left << std::setw(26) << "scene" << std::right << std::setw(14) << "plain traj/s" << std::setw(15)
              << "diverse traj/s" << std::setw(8) << "ratio" << std::setw(16) << "diverse wall s" << std::setw(10)
              << "threads" << std::setw(14) << "plain ms/traj" << std::setw(16) << "plain distinct" << std::setw(16) << "ratio/distinct" << "\n";
  for (const std::string& name : options.scenes) {
    const LoadedTask task(read_scene(name), common);
    const Scene& scene = task.scene;
    const CollisionWorld& world = task.world;
    const Eigen::VectorXd start = validate_task(world);
    std::vector<double> plain_per, diverse_per, wall, plain_distinct;
    for (std::size_t r = 0; r < options.repeat; ++r) {
      SamplerOptions sampler;
      sampler.count = options.count;
      sampler.seed = options.seed + r;
      sampler.segment_resolution.certified = !options.sampled_segments;
      sampler.diversity.level = !options.no_level;
      sampler.diversity.level_focus_fraction = options.level_focus_fraction;
      sampler.threads = 1;
      const SampleReport plain = plain_rrtconnect_trajectories(world, start, sampler, options.count);
      const SampleReport one = sample_trajectories(world, start, sampler);
      sampler.threads = 0;
      const auto t0 = Clock::now();
      const SampleReport all = sample_trajectories(world, start, sampler);
      const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
      if (plain.trajectories.empty() || one.trajectories.empty() || all.trajectories.empty()) {
        const std::string reason = !one.message.empty() ? one.message : !plain.message.empty() ? plain.message : all.message;
        return report_error(common.json, ExitCode::kInfeasible, scene.source, "", "bench sample found no trajectory: " + reason);
      }
      plain_per.push_back(plain.seconds / static_cast<double>(plain.trajectories.size()));
      // How many of the plain trajectories are distinct by the sampler's own criterion.
      std::vector<const Trajectory*> distinct;
      for (const Trajectory& t : plain.trajectories) {
        bool far = true;
        for (const Trajectory* other : distinct) far = far && object_path_distance(t, *other) >= sampler.diversity.min_separation;
        if (far) distinct.push_back(&t);
      }
      plain_distinct.push_back(static_cast<double>(distinct.size()));
      diverse_per.push_back(one.seconds / static_cast<double>(one.trajectories.size()));
      wall.push_back(seconds);
    }
    const double p = median(plain_per), d = median(diverse_per), w = median(wall), k = median(plain_distinct);
    rows.push_back({{"scene", scene.name},
                    {"plain_trajectories_per_second", 1.0 / p},
                    {"diverse_trajectories_per_second_one_thread", 1.0 / d},
                    {"ratio_diverse_to_plain_time_per_trajectory", d / p},
                    {"diverse_wall_seconds_all_threads", w},
                    {"plain_distinct_of_count", k},
                    {"ratio_per_distinct_trajectory", d / (p * static_cast<double>(options.count) / k)},
                    {"threads", cores},
                    {"count", options.count}});
    if (!common.json)
      std::cout << std::left << std::setw(26) << scene.name << std::right << std::setw(14) << fixed(1.0 / p, 1)
                << std::setw(15) << fixed(1.0 / d, 1) << std::setw(8) << fixed(d / p, 2) << std::setw(16) << fixed(w, 3)
                << std::setw(10) << cores << std::setw(14) << fixed(1000 * p, 2) << std::setw(16) << fixed(k, 0)
                << std::setw(16) << fixed(d / (p * static_cast<double>(options.count) / k), 2) << "\n";
  }
  if (common.json) std::cout << nlohmann::json{{"bench", "sample"}, {"results", rows}}.dump(2) << "\n";
  return 0;
}

}  // namespace coactive::cli

namespace coactive::cli {

int run_features(const FeaturesCommandOptions& options, const CommonOptions& common) {
  const nlohmann::json set = read_json_file(options.trajectories_file);
  SceneCommandOptions scene_options;
  scene_options.scene_file = options.scene_file;
  if (scene_options.scene_file.empty()) {
    // Without --scene: the built-in scene the set names (by its scene name).
    const std::string named = set.is_object() && set.contains("scene") && set["scene"].is_string() ? set["scene"].get<std::string>() : "";
    for (const std::string& builtin : builtin_scene_names())
      if (!named.empty() && builtin_scene(builtin).name == named) scene_options.scene_file = builtin;
    if (scene_options.scene_file.empty())
      throw InputError(options.trajectories_file, "scene",
                       named.empty() ? "the set names no scene: give --scene"
                                     : "the set names scene '" + named + "', which is not a built-in one: give --scene FILE");
  }
  const LoadedTask task(load_scene(scene_options), common);
  const std::vector<Trajectory> trajectories =
      trajectories_from_json(JsonField(set, options.trajectories_file), task.world);
  if (trajectories.empty()) throw InputError(options.trajectories_file, "trajectories", "the candidate set is empty");
  for (std::size_t i = 0; i < trajectories.size(); ++i)
    if (trajectories[i].waypoints.size() < 3)
      throw InputError(options.trajectories_file, "trajectories[" + std::to_string(i) + "].waypoints",
                       "features need at least 3 waypoints");
  const auto table = feature_table(task.scene.vocabulary);
  std::vector<std::string> names;
  for (const auto& f : table) names.push_back(f.name);
  FeatureOptions feature_options;
  feature_options.edge_distance = options.edge_distance;
  feature_options.distance_cap = options.distance_cap;
  const Eigen::MatrixXd raw = candidate_features(task.world, trajectories, feature_options, options.threads);
  nlohmann::json out = {{"scene", task.scene.name},
                        {"names", names},
                        {"raw", options.raw},
                        {"options", {{"edge_distance", options.edge_distance}, {"distance_cap", options.distance_cap}}}};
  Eigen::MatrixXd values = raw;
  if (!options.raw && !trajectories.empty()) {
    FeatureScaling scaling;
    if (options.scaling_file.empty()) {
      scaling = FeatureScaling::fit(raw, names);
    } else {
      const nlohmann::json saved = read_json_file(options.scaling_file);
      scaling = FeatureScaling::from_json(JsonField(saved, options.scaling_file), names);
    }
    values = scaling.apply_rows(raw);
    out["scaling"] = scaling.to_json();
  }
  nlohmann::json vectors = nlohmann::json::object();
  for (std::size_t i = 0; i < trajectories.size(); ++i) {
    const Eigen::VectorXd row = values.row(static_cast<Eigen::Index>(i)).transpose();
    vectors[trajectories[i].id] = std::vector<double>(row.data(), row.data() + row.size());
  }
  out["features"] = vectors;
  if (options.out.empty()) {
    std::cout << out.dump(common.json ? 2 : -1) << "\n";
  } else {
    write_json_file(options.out, out);
  }
  return 0;
}

int run_feature_table(bool markdown, const CommonOptions& common) {
  const auto table = feature_table(AttributeVocabulary::default_vocabulary());
  if (common.json) {
    nlohmann::json rows = nlohmann::json::array();
    for (const auto& f : table)
      rows.push_back({{"index", f.index}, {"group", f.group}, {"part", f.part}, {"name", f.name}, {"meaning", f.meaning},
                      {"unit", f.unit}, {"computation", f.computation}});
    std::cout << rows.dump(2) << "\n";
    return 0;
  }
  if (markdown) std::cout << "| index | group | part | name | meaning | unit | computed as |\n|---|---|---|---|---|---|---|\n";
  for (const auto& f : table) {
    const std::string part = f.part < 0 ? "all" : std::to_string(f.part);
    if (markdown)
      std::cout << "| " << f.index << " | " << f.group << " | " << part << " | `" << f.name << "` | " << f.meaning << " | "
                << f.unit << " | " << f.computation << " |\n";
    else
      std::cout << std::setw(4) << f.index << "  " << std::left << std::setw(20) << f.group << std::setw(5) << part
                << f.name << std::right << "\n";
  }
  return 0;
}

}  // namespace coactive::cli

namespace coactive::cli {

namespace {

/// The user of an experiment from --user / --user-command (nothing: the labels).
std::unique_ptr<UserModel> make_user(const EvalCommandOptions& options, const Dataset* dataset = nullptr) {
  if (!options.user_command.empty() && !options.user.empty())
    throw InputError("", "--user", "give either --user or --user-command, not both");
  if (!options.user_command.empty()) return std::make_unique<ExternalUser>(options.user_command, options.user_timeout);
  if (options.user == "linear") {
    if (!dataset)
      throw InputError("", "--user", "the linear user is fitted to one dataset: use it with eval or experiment");
    return std::make_unique<LinearUser>(*dataset);
  }
  if (const auto seed = rule_user_seed(options.user)) {
    if (!dataset)
      throw InputError("", "--user", "a rule user is drawn over one dataset's features: use it with eval or experiment");
    return std::make_unique<RuleUser>(*dataset, *seed);
  }
  if (!options.user.empty()) return std::make_unique<ExpertUser>(options.user, builtin_user(options.user, "--user"));
  return nullptr;
}

/// A user by name (--population, the study users): linear, rules-N or a built-in simulated user.
std::unique_ptr<UserModel> named_user(const std::string& name, const Dataset& dataset, const std::string& field) {
  if (name == "linear") return std::make_unique<LinearUser>(dataset);
  if (const auto seed = rule_user_seed(name, field)) return std::make_unique<RuleUser>(dataset, *seed);
  return std::make_unique<ExpertUser>(name, builtin_user(name, field));
}

/// The users of --population.
std::vector<std::unique_ptr<UserModel>> make_population(const EvalCommandOptions& options, const Dataset& dataset) {
  std::vector<std::unique_ptr<UserModel>> out;
  for (const std::string& name : options.population) {
    if (name == options.user)
      throw InputError("", "--population", "'" + name + "' is the user itself: a population prior is other people's feedback");
    out.push_back(named_user(name, dataset, "--population"));
  }
  return out;
}

/// The suite's simulated study users (docs/expert.md): h1, h2 on household, g1 .. g5 on
/// grocery, none on other datasets.
std::vector<std::unique_ptr<UserModel>> study_users(const Dataset& dataset) {
  std::vector<std::string> names;
  if (dataset.name == "household") names = {"h1", "h2"};
  if (dataset.name == "grocery") names = {"g1", "g2", "g3", "g4", "g5"};
  std::vector<std::unique_ptr<UserModel>> out;
  for (const std::string& name : names) out.push_back(named_user(name, dataset, "--user"));
  return out;
}

std::vector<UserModel*> pointers(const std::vector<std::unique_ptr<UserModel>>& users) {
  std::vector<UserModel*> out;
  for (const auto& u : users) out.push_back(u.get());
  return out;
}

EvalOptions base_eval_options(const EvalCommandOptions& options, UserModel* user) {
  EvalOptions eval;
  eval.iterations = options.iterations;
  eval.seed = options.seed;
  eval.seeds = options.seeds;
  eval.protocol = options.protocol;
  eval.test_split = options.split;
  eval.mmp_c_grid = options.mmp_c_grid;
  eval.threads = options.threads;
  eval.user = user;
  eval.feedback_noise = options.feedback_noise;
  eval.feedback_margin = options.feedback_margin;
  eval.pretraining = options.pretraining;
  eval.shuffle_labels = options.shuffle_labels;
  eval.features = parse_feature_set(options.features);
  eval.target_ndcg1 = options.target_ndcg1;
  return eval;
}

// The text of --discussion, read before the runs so that a bad path fails at once.
std::string read_discussion(const std::string& path) {
  if (path.empty()) return "";
  std::string out = read_text_file(path, "--discussion", "a Markdown file");
  if (!out.empty() && out.back() != '\n') out += '\n';
  return out;
}

void write_text_file(const std::filesystem::path& path, const std::string& text) {
  write_file_atomically(path, text, "--out");
}

/// Runs one experiment and writes <dir>/<name>.json and its figures.
ExperimentOutput experiment_to(const std::string& name, const Dataset& dataset, const EvalOptions& base,
                               const std::filesystem::path& dir, const std::string& prefix, RunCache* cache = nullptr) {
  ExperimentOutput out = run_experiment(name, dataset, base, cache);
  std::filesystem::create_directories(dir);
  write_text_file(dir / (prefix + name + ".json"), out.data.dump(2) + "\n");
  for (const auto& [stem, figure] : out.figures) write_text_file(dir / (prefix + stem + ".svg"), render_svg(figure));
  if (!prefix.empty()) {
    // Figure links in the Markdown name the prefixed files.
    for (const auto& [stem, figure] : out.figures) {
      const std::string from = "(" + stem + ".svg)", to = "(" + prefix + stem + ".svg)";
      for (auto at = out.markdown.find(from); at != std::string::npos; at = out.markdown.find(from, at + to.size()))
        out.markdown.replace(at, from.size(), to);
    }
  }
  return out;
}

/// The dataset's features, from the arrays beside it when they still hold; says on stderr
/// when they were there but stale (and were not used).
void featurize(Dataset& dataset) {
  const FeaturizeReport report = featurize_dataset_cached(dataset);
  if (!report.stale.empty())
    std::cerr << "note: the feature arrays beside the dataset were not used (" << report.stale
              << "); the features were computed again (coactive dataset featurize --dataset "
              << dataset.directory.string() << " rewrites them)\n";
}

std::string machine_description() {
  std::string cpu = "unknown CPU";
  std::ifstream info("/proc/cpuinfo");
  for (std::string line; std::getline(info, line);)
    if (line.rfind("model name", 0) == 0) {
      cpu = line.substr(line.find(':') + 2);
      break;
    }
  return cpu + ", " + std::to_string(std::thread::hardware_concurrency()) + " hardware threads";
}

}  // namespace

int run_dataset_build(const DatasetBuildCommandOptions& options, const CommonOptions& common) {
  if (options.out.empty()) throw InputError("", "--out", "name the directory to write the dataset into");
  const Suite suite = make_suite(options.suite, options.seed);
  const SimulatedExpert expert(builtin_user(options.labeller, "--labeller"));
  // Each scene's labels draw from a generator seeded by the build seed and the scene's name.
  const Labeller labeller = [&](const Scene& scene, const CollisionWorld& world, const std::vector<Trajectory>& candidates) {
    std::uint64_t h = 1469598103934665603ULL;  // FNV-1a of the name
    for (const unsigned char c : scene.name) h = (h ^ c) * 1099511628211ULL;
    Rng rng(derive_seed(derive_seed(options.seed, 0x1abe11e5ULL), h));
    return expert.label(scene, world, candidates, rng);
  };
  DatasetBuildOptions build;
  build.candidates = options.candidates;
  build.seed = options.seed;
  build.tasks = options.tasks;
  build.sampler.threads = options.threads;
  // Only the deterministic budgets (validity checks per attempt, attempts per scenario) end
  // sampling, so the same seed gives the same dataset on a loaded or a slow machine.
  build.sampler.time_per_trajectory = 600.0;
  build.sampler.time_budget = 36000.0;
  Progress bar(!options.quiet && !common.json, "dataset " + options.suite);
  const DatasetBuildReport report = build_dataset(
      suite, build, labeller, options.out,
      [&bar](std::size_t done, std::size_t total, const ScenarioBuildResult&) { bar(done, total); });
  bar.finish();
  std::size_t short_count = 0;
  nlohmann::json shortfalls = nlohmann::json::array();
  for (const ScenarioBuildResult& r : report.scenarios)
    if (r.found < r.wanted) {
      ++short_count;
      shortfalls.push_back({{"task", r.task}, {"scenario", r.scenario}, {"found", r.found}, {"wanted", r.wanted},
                            {"included", r.included}, {"message", r.message}});
      std::cerr << "warning: " << r.task << "/" << r.scenario << ": " << r.found << " of " << r.wanted << " candidates"
                << (r.included ? "" : " (left out)") << (r.message.empty() ? "" : ": " + r.message) << "\n";
    }
  for (const std::string& task : report.excluded_tasks) std::cerr << "warning: task " << task << " left out\n";
  const std::size_t tasks_written = (options.tasks.empty() ? suite.tasks.size() : options.tasks.size()) - report.excluded_tasks.size();
  if (common.json) {
    std::cout << nlohmann::json{{"suite", options.suite},     {"out", options.out},
                                {"seed", options.seed},       {"labeller", options.labeller},
                                {"scenarios", report.scenarios.size()}, {"trajectories", report.trajectories},
                                {"tasks", tasks_written},     {"excluded_tasks", report.excluded_tasks},
                                {"short_scenarios", shortfalls}, {"seconds", report.seconds}}
                     .dump(2)
              << "\n";
  } else {
    std::cout << "dataset " << options.suite << " -> " << options.out << ": " << tasks_written << " tasks, "
              << report.scenarios.size() << " scenarios, " << report.trajectories << " labelled trajectories ("
              << options.labeller << "), seed " << options.seed << ", " << std::fixed << std::setprecision(1)
              << report.seconds << " s" << (short_count ? ", " + std::to_string(short_count) + " scenarios short" : "")
              << "\n";
  }
  if (tasks_written > 0) {
    // The features beside the dataset, for eval and for Python (numpy.load).
    Dataset written = read_dataset(options.out, common.package_paths);
    featurize_dataset(written);
    write_feature_arrays(written);
  }
  return tasks_written == 0 ? static_cast<int>(ExitCode::kInfeasible) : 0;
}

int run_dataset_featurize(const std::string& directory, const CommonOptions& common) {
  Dataset dataset = read_dataset(directory, common.package_paths);
  const auto started = std::chrono::steady_clock::now();
  featurize_dataset(dataset);
  write_feature_arrays(dataset);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  std::size_t rows = 0;
  for (const Task& task : dataset.tasks)
    for (const Scenario& s : task.scenarios) rows += s.trajectories.size();
  const std::size_t dims = feature_table(dataset.vocabulary).size();
  if (common.json)
    std::cout << nlohmann::json{{"dataset", directory}, {"rows", rows}, {"features", dims}, {"seconds", seconds},
                                {"files", {"features.npy", "labels.npy", "features.json"}}}
                     .dump(2)
              << "\n";
  else
    std::cout << "features of " << rows << " candidates (" << dims << " each) written to " << directory
              << "/features.npy, labels.npy and features.json (" << std::fixed << std::setprecision(1) << seconds << " s)\n";
  return 0;
}

namespace {

/// `experiment carry-over` on several datasets of one suite (built with different seeds): each
/// into OUT/<dataset directory name>/, then the spread over the datasets of every row's mean
/// nDCG@1 (OUT/carry-over-datasets.md and .json).
int carry_over_over_datasets(const ExperimentCommandOptions& options, const CommonOptions& common) {
  const auto user = make_user(options.eval);
  std::vector<ExperimentOutput> outputs;
  std::vector<std::string> names;
  std::string suite;
  for (const std::string& dir : options.datasets) {
    Dataset dataset = read_dataset(dir, common.package_paths);
    if (!suite.empty() && dataset.name != suite)
      throw InputError(dir, "--dataset", "is of suite '" + dataset.name + "', the first of '" + suite + "': one suite at a time");
    suite = dataset.name;
    featurize(dataset);
    EvalOptions base = base_eval_options(options.eval, user.get());
    Progress bar(!options.eval.quiet, std::filesystem::path(dir).filename().string());
    base.progress = [&bar](std::size_t done, std::size_t total) { bar(done, total); };
    names.push_back(std::filesystem::path(dir).filename().string());
    outputs.push_back(experiment_to("carry-over", dataset, base, std::filesystem::path(options.out) / names.back(), ""));
    bar.finish();
  }
  std::ostringstream md;
  md << "### Carry-over on " << outputs.size() << " datasets of suite `" << suite << "`\n\nDatasets:";
  for (const auto& n : names) md << " `" << n << "`";
  md << " (each built with its own seed: other scenes, candidates and labels), " << options.eval.seeds
     << " seed(s) each. Mean nDCG@1 over the iterations per dataset, then the mean and sample standard deviation over "
        "the datasets; the control's mean beside it.\n\n";
  nlohmann::json data = {{"suite", suite}, {"datasets", names}, {"tables", nlohmann::json::object()}};
  const std::vector<std::pair<std::string, std::string>> tables = {
      {"held_out", "Held-out, untrained"}, {"cross_task", "Cross-task (t = 0 in brackets)"}, {"fresh_pool", "Fresh pool, untrained"},
      {"held_out_noisy", "Held-out, untrained, a noisy and indifferent user"}};
  for (const auto& [key, title] : tables) {
    md << "**" << title << "**\n\n| learner |";
    for (const auto& n : names) md << " " << n << " |";
    md << " mean +- sd | control: mean |\n|---|";
    for (std::size_t i = 0; i < names.size() + 2; ++i) md << "---|";
    md << "\n";
    const auto& first = outputs.front().data[key];
    nlohmann::json rows = nlohmann::json::array();
    for (std::size_t r = 0; r < first.size(); ++r) {
      std::vector<double> values, initial, controls;
      for (const ExperimentOutput& o : outputs) {
        values.push_back(o.data[key][r]["mean_ndcg1"].get<double>());
        initial.push_back(o.data[key][r]["initial_ndcg1"].get<double>());
        controls.push_back(o.data[key][r]["control"]["mean_ndcg1"].get<double>());
      }
      auto mean = [](const std::vector<double>& v) {
        double sum = 0.0;
        for (const double x : v) sum += x;
        return sum / static_cast<double>(v.size());
      };
      const double m = mean(values);
      double var = 0.0;
      for (const double x : values) var += (x - m) * (x - m);
      const double sd = values.size() > 1 ? std::sqrt(var / static_cast<double>(values.size() - 1)) : 0.0;
      md << "| " << first[r]["label"].get<std::string>() << " |";
      for (std::size_t d = 0; d < values.size(); ++d) {
        md << " " << fixed(values[d]);
        if (key == "cross_task") md << " (" << fixed(initial[d]) << ")";
        md << " |";
      }
      md << " " << fixed(m) << " +- " << fixed(sd) << " | " << fixed(mean(controls)) << " |\n";
      rows.push_back({{"label", first[r]["label"]}, {"mean_ndcg1", values}, {"initial_ndcg1", initial},
                      {"control_mean_ndcg1", controls}, {"mean", m}, {"sd", sd}});
    }
    std::vector<double> chance;
    for (const ExperimentOutput& o : outputs) chance.push_back(o.data[key][0]["chance_ndcg1"].get<double>());
    md << "| chance |";
    for (const double c : chance) md << " " << fixed(c) << " |";
    md << " | |\n\n";
    data["tables"][key] = rows;
  }
  write_text_file(std::filesystem::path(options.out) / "carry-over-datasets.md", md.str());
  write_text_file(std::filesystem::path(options.out) / "carry-over-datasets.json", data.dump(2) + "\n");
  if (common.json)
    std::cout << data.dump(2) << "\n";
  else
    std::cout << md.str();
  return 0;
}

}  // namespace

int run_experiment_command(const ExperimentCommandOptions& options, const CommonOptions& common) {
  if (options.name == "carry-over" && options.datasets.size() > 1) return carry_over_over_datasets(options, common);
  if (options.datasets.size() > 1)
    throw InputError("", "--dataset", "experiment " + options.name + " takes one dataset (carry-over takes several of one suite)");
  Dataset dataset = read_dataset(options.datasets.front(), common.package_paths);
  featurize(dataset);
  const auto user = make_user(options.eval, &dataset);
  EvalOptions base = base_eval_options(options.eval, user.get());
  const auto study = study_users(dataset);
  base.study_users = pointers(study);
  Progress bar(!options.eval.quiet, options.name);
  base.progress = [&bar](std::size_t done, std::size_t total) { bar(done, total); };
  const ExperimentOutput out = experiment_to(options.name, dataset, base, options.out, "");
  bar.finish();
  if (common.json)
    std::cout << out.data.dump(2) << "\n";
  else
    std::cout << out.markdown;
  return 0;
}

int run_report(const ExperimentCommandOptions& options, const CommonOptions& common) {
  const auto started = std::chrono::steady_clock::now();
  const std::string discussion = read_discussion(options.discussion);
  const std::filesystem::path markdown_path = options.out;
  const std::filesystem::path figures =
      options.figures.empty() ? markdown_path.parent_path() / "results" : std::filesystem::path(options.figures);
  const auto user = make_user(options.eval);
  std::ostringstream md;
  std::string relative = std::filesystem::relative(figures, markdown_path.parent_path().empty() ? "." : markdown_path.parent_path())
                             .generic_string();
  for (const std::string& dir : options.datasets) {
    Dataset dataset = read_dataset(dir, common.package_paths);
    featurize(dataset);
    md << "## Suite `" << dataset.name << "`\n\n";
    RunCache cache;
    const auto study = study_users(dataset);
    for (const std::string& name : experiment_names()) {
      EvalOptions base = base_eval_options(options.eval, user.get());
      base.study_users = pointers(study);
      if (name == "carry-over") base.seeds = options.carry_over_seeds;
      Progress bar(!options.eval.quiet, dataset.name + " " + name);
      base.progress = [&bar](std::size_t done, std::size_t total) { bar(done, total); };
      ExperimentOutput out = experiment_to(name, dataset, base, figures, dataset.name + "-", &cache);
      bar.finish();
      std::string text = out.markdown;
      const std::string from = "](" + dataset.name + "-", to = "](" + relative + "/" + dataset.name + "-";
      for (auto at = text.find(from); at != std::string::npos; at = text.find(from, at + to.size())) text.replace(at, from.size(), to);
      md << text;
      if (!common.json && !options.eval.quiet) std::cerr << dataset.name << ": " << name << " done\n";
    }
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  std::ostringstream head;
  head << "# Results\n\nRegenerated by `coactive report";
  for (const auto& d : options.datasets) head << " --dataset " << std::filesystem::path(d).filename().string();
  head << " --seed " << options.eval.seed << " --seeds " << options.eval.seeds << " --iterations " << options.eval.iterations
       << " --carry-over-seeds " << options.carry_over_seeds << " --protocol " << options.eval.protocol;
  if (options.eval.feedback_noise > 0.0) head << " --feedback-noise " << options.eval.feedback_noise;
  if (options.eval.feedback_margin > 0.0) head << " --feedback-margin " << options.eval.feedback_margin;
  if (!options.discussion.empty())
    head << " --discussion " << std::filesystem::path(options.discussion).filename().string();
  head << "` (all of it, datasets included: `scripts/results.sh " << options.eval.seed << "`). Machine: " << machine_description() << ". Time taken: " << std::fixed << std::setprecision(0) << seconds
       << " s. Protocol (" << options.eval.protocol << "): [protocol.md](protocol.md); experiments: [experiments.md](experiments.md)."
       << (discussion.empty() ? "" : " The discussion of these results follows the tables.") << "\n\n";
  write_text_file(markdown_path, head.str() + md.str() + (discussion.empty() ? "" : "\n" + discussion));
  if (common.json)
    std::cout << nlohmann::json{{"out", markdown_path.string()}, {"figures", figures.string()}, {"seconds", seconds}}.dump(2)
              << "\n";
  else
    std::cout << "wrote " << markdown_path.string() << " and the figures in " << figures.string() << " (" << std::fixed
              << std::setprecision(0) << seconds << " s)\n";
  return 0;
}

/// eval's JSON output (docs/cli.md).
nlohmann::json eval_json(const EvalCommandOptions& options, const Dataset& dataset, const EvalOptions& eval,
                         const EvalResult& result, bool user) {
  nlohmann::json by_category = nlohmann::json::object();
  for (const auto& [category, means] : result.by_category)
    by_category[category] = {{"mean_ndcg1", means.first}, {"mean_ndcg3", means.second}};
  nlohmann::json per_seed = nlohmann::json::array();
  for (const auto& [seed, means] : result.per_seed)
    per_seed.push_back({{"seed", seed}, {"mean_ndcg1", means.first}, {"mean_ndcg3", means.second}});
  nlohmann::json out = {{"dataset", dataset.name},
                        {"learner", options.learner},
                        {"feedback", options.feedback},
                        {"setting", options.setting},
                        {"protocol", options.protocol},
                        {"split", options.split.empty() ? nlohmann::json(nullptr) : nlohmann::json(options.split)},
                        {"user", user ? (options.user.empty() ? "external" : options.user) : "labels"},
                        {"population", options.population},
                        {"feedback_noise", options.feedback_noise},
                        {"feedback_margin", options.feedback_margin},
                        {"iterations", options.iterations},
                        {"seed", options.seed},
                        {"seeds", options.seeds},
                        {"ndcg1", result.ndcg1},
                        {"ndcg3", result.ndcg3},
                        {"ndcg1_std", result.ndcg1_std},
                        {"ndcg3_std", result.ndcg3_std},
                        {"mean_ndcg1", result.mean_ndcg1},
                        {"mean_ndcg3", result.mean_ndcg3},
                        {"by_category", by_category},
                        {"regret", result.regret},
                        {"feedbacks", result.feedbacks},
                        {"rounds", result.rounds},
                        {"initial_ndcg1", result.initial_ndcg1},
                        {"initial_ndcg3", result.initial_ndcg3},
                        {"chance_ndcg1", result.chance_ndcg1},
                        {"chance_ndcg3", result.chance_ndcg3},
                        {"mean_ndcg1_std", result.mean_ndcg1_std},
                        {"mean_ndcg3_std", result.mean_ndcg3_std},
                        {"shuffle_labels", options.shuffle_labels},
                        {"features", options.features},
                        {"teaching_effort", {{"target_ndcg1", options.target_ndcg1},
                                             {"sequences", result.sequences},
                                             {"reached", result.sequences_reaching_target},
                                             {"mean_feedbacks", result.sequences_reaching_target > 0
                                                                    ? nlohmann::json(static_cast<double>(result.feedbacks_to_target_sum) /
                                                                                     static_cast<double>(result.sequences_reaching_target))
                                                                    : nlohmann::json(nullptr)}}},
                        {"pretraining", options.setting == "pretrained" ? nlohmann::json(pretraining_tasks(eval))
                                                                        : nlohmann::json(nullptr)},
                        {"corrections_failed", result.corrections_failed},
                        {"per_seed", per_seed}};
  if (const auto& ref = result.regret_reference) out["regret_reference"] = regret_reference_to_json(*ref);
  if (const auto& h = result.hindsight)
    out["hindsight"] = {{"grid", h->grid}, {"mean_ndcg1", h->mean_ndcg1}, {"mean_ndcg3", h->mean_ndcg3}, {"picked_c", h->picked}};
  return out;
}

int run_eval(const EvalCommandOptions& options, const CommonOptions& common) {
  Dataset dataset = read_dataset(options.dataset, common.package_paths);
  featurize(dataset);
  const std::unique_ptr<UserModel> user = make_user(options, &dataset);
  EvalOptions eval = base_eval_options(options, user.get());
  const auto population = make_population(options, dataset);
  eval.population = pointers(population);
  eval.learner = options.learner;
  eval.feedback = parse_feedback_model(options.feedback);
  eval.setting = options.setting;
  Progress bar(!options.quiet, "eval");
  eval.progress = [&bar](std::size_t done, std::size_t total) { bar(done, total); };
  const EvalResult result = run_evaluation(dataset, eval);
  bar.finish();
  if (common.json) {
    std::cout << eval_json(options, dataset, eval, result, user != nullptr).dump(2) << "\n";
    return 0;
  }

  std::cout << "eval " << dataset.name << ": " << options.learner << ", " << options.feedback << ", " << options.setting
            << ", " << options.protocol << " protocol, " << dataset.tasks.size() << " tasks, seed " << options.seed;
  if (options.seeds > 1) std::cout << " (" << options.seeds << " seeds, mean +- sd)";
  if (options.features != "paper") std::cout << ", " << options.features << " features";
  if (options.shuffle_labels) std::cout << ", labels shuffled within each scenario (the control)";
  if (!options.population.empty()) {
    std::cout << ", pre-trained by the population";
    for (const std::string& name : options.population) std::cout << " " << name;
  }
  std::cout << "\niteration   nDCG@1   nDCG@3   regret\n";
  std::cout << std::setw(9) << 0 << std::setw(9) << fixed(result.initial_ndcg1) << std::setw(9)
            << fixed(result.initial_ndcg3) << "        -   (before any feedback)\n";
  for (std::size_t i = 0; i < result.ndcg1.size(); ++i) {
    std::cout << std::setw(9) << i + 1 << std::setw(9) << fixed(result.ndcg1[i]) << std::setw(9) << fixed(result.ndcg3[i])
              << std::setw(9) << fixed(result.regret[i]);
    if (options.seeds > 1) std::cout << "   +-" << fixed(result.ndcg1_std[i]) << " +-" << fixed(result.ndcg3_std[i]);
    std::cout << "\n";
  }
  std::cout << "mean      " << std::setw(8) << fixed(result.mean_ndcg1) << std::setw(9) << fixed(result.mean_ndcg3)
            << "   over iterations 1.." << result.ndcg1.size();
  if (options.seeds > 1) std::cout << " (+-" << fixed(result.mean_ndcg1_std) << " +-" << fixed(result.mean_ndcg3_std) << " over seeds)";
  std::cout << "\nchance    " << std::setw(8) << fixed(result.chance_ndcg1) << std::setw(9) << fixed(result.chance_ndcg3)
            << "   a uniformly random ranking\n"
            << "feedbacks given " << result.feedbacks << " in " << result.rounds << " iterations\n"
            << "nDCG@1 >= " << fixed(options.target_ndcg1) << " reached by " << result.sequences_reaching_target << " of "
            << result.sequences << " learning sequences";
  if (result.sequences_reaching_target > 0)
    std::cout << ", after " << fixed(static_cast<double>(result.feedbacks_to_target_sum) / static_cast<double>(result.sequences_reaching_target))
              << " feedbacks on average";
  std::cout << "\n";
  for (const auto& [category, means] : result.by_category)
    std::cout << std::left << std::setw(14) << category << std::right << fixed(means.first) << "    " << fixed(means.second)
              << "\n";
  if (const auto& h = result.hindsight) {
    std::cout << "MMP-online C in hindsight (mean nDCG@3):";
    for (std::size_t g = 0; g < h->grid.size(); ++g) std::cout << " " << h->grid[g] << ": " << fixed(h->mean_ndcg3[g]);
    std::cout << "; picked " << h->picked << "\n";
  }
  if (result.corrections_failed > 0)
    std::cout << result.corrections_failed << " waypoint corrections could not be re-planned\n";
  if (const auto& ref = result.regret_reference; ref && !ref->curve.empty())
    std::cout << "regret reference 2C|w*|/(alpha sqrt T): C " << fixed(ref->feature_bound) << ", |w*| "
              << fixed(ref->w_star_norm) << " (linear fit R^2 " << fixed(ref->w_star_r2) << "), alpha "
              << fixed(ref->alpha) << " (" << ref->alpha_samples << " feedbacks); at T = " << ref->curve.size() << ": "
              << fixed(ref->curve.back())
              << (ref->bound.empty() ? std::string()
                                     : ", with the slack term " + fixed(ref->bound.back()) + " (mean slack " +
                                           fixed(ref->slack.back()) + ")")
              << "\n";
  return 0;
}

}  // namespace coactive::cli

namespace coactive::cli {
namespace {

/// A saved model with its scaling and the feature set its scaling's names are of.
struct SavedModel {
  std::unique_ptr<Learner> learner;
  FeatureScaling scaling;
  FeatureSet set = FeatureSet::kPaper;
};

SavedModel read_saved_model(const Scene& scene, const std::string& model_file) {
  const nlohmann::json saved = read_json_file(model_file);
  SavedModel out;
  // The model's feature set is the one whose names its scaling has (else the paper's, and
  // load_model names the mismatch).
  if (saved.is_object() && saved.contains("scaling") && saved["scaling"].is_object() && saved["scaling"].contains("names") &&
      saved["scaling"]["names"].is_array()) {
    std::vector<std::string> saved_names;
    for (const auto& name : saved["scaling"]["names"])
      if (name.is_string()) saved_names.push_back(name.get<std::string>());
    out.set = feature_set_of(saved_names, scene.vocabulary).value_or(FeatureSet::kPaper);
  }
  std::vector<std::string> names;
  for (const auto& f : feature_table(scene.vocabulary, out.set)) names.push_back(f.name);
  out.learner = load_model(JsonField(saved, model_file), names, out.scaling);
  return out;
}

/// Scores of a candidate set by a saved model or a baseline ranking.
Eigen::VectorXd rank_scores(const Scene& scene, const CollisionWorld& world, const std::vector<Trajectory>& trajectories,
                            const std::string& model_file, const std::string& learner, std::string& used) {
  const Eigen::MatrixXd raw = candidate_features(world, trajectories, FeatureOptions{});
  if (!model_file.empty()) {
    SavedModel saved = read_saved_model(scene, model_file);
    const auto& model = saved.learner;
    const FeatureScaling& scaling = saved.scaling;
    const FeatureSet set = saved.set;
    used = model->name() + " (" + model_file + ")";
    const Eigen::MatrixXd phi = scaling.apply_rows(extend_features(raw, scene, trajectories, set));
    for (Eigen::Index i = 0; i < phi.rows(); ++i)
      if (!phi.row(i).allFinite())
        throw InputError(model_file, "scaling",
                         "the scaled features of trajectory '" + trajectories[static_cast<std::size_t>(i)].id +
                             "' are not finite numbers (its scale factors are too large)");
    const Eigen::VectorXd scores = model->score(CandidateSet{scene.name, phi, &trajectories, &scene, &world});
    for (Eigen::Index i = 0; i < scores.size(); ++i)
      if (!std::isfinite(scores[i]))
        throw InputError(model_file, "parameters.w",
                         "the model's score of trajectory '" + trajectories[static_cast<std::size_t>(i)].id +
                             "' is not a finite number (its weights or scaling are too large)");
    return scores;
  }
  used = learner;
  const CandidateSet set{scene.name, raw, &trajectories, &scene, &world};
  if (learner == "geometric") return GeometricRanker().score(set);
  return ManualRanker().score(set);
}

}  // namespace

int run_train(const EvalCommandOptions& options, const std::string& out, const CommonOptions& common) {
  Dataset dataset = read_dataset(options.dataset, common.package_paths);
  featurize(dataset);
  EvalOptions eval;
  eval.learner = options.learner;
  eval.feedback = parse_feedback_model(options.feedback);
  eval.iterations = options.iterations;
  eval.seed = options.seed;
  eval.mmp_c_grid = options.mmp_c_grid;
  eval.features = parse_feature_set(options.features);
  FeatureScaling scaling;
  const auto learner = train_learner(dataset, eval, scaling);
  nlohmann::json model = save_model(*learner, scaling);
  model["parameters"]["dataset"] = dataset.name;
  write_json_file(out, model);
  // What the model was learned from: TPP's updates, MMP-online's feedback events.
  nlohmann::json summary = {{"model", out}, {"learner", learner->name()}, {"tasks", dataset.tasks.size()}};
  std::string text;
  if (const auto* tpp = dynamic_cast<const TrajectoryPreferencePerceptron*>(learner.get())) {
    summary["updates"] = tpp->updates();
    text = std::to_string(tpp->updates()) + " updates from ";
  } else if (const auto* averaged = dynamic_cast<const AveragedPerceptron*>(learner.get())) {
    summary["updates"] = averaged->updates();
    text = std::to_string(averaged->updates()) + " updates from ";
  } else if (const auto* bayes = dynamic_cast<const BayesianPreferenceLearner*>(learner.get())) {
    summary["updates"] = bayes->updates();
    text = std::to_string(bayes->updates()) + " updates from ";
  } else if (const auto* mmp = dynamic_cast<const MaxMarginPlanning*>(learner.get())) {
    summary["feedbacks"] = mmp->samples();
    text = std::to_string(mmp->samples()) + " feedbacks (C = " + nlohmann::json(mmp->c()).dump() + ") from ";
  } else {
    text = "the labels of ";
  }
  if (!common.json)
    std::cout << "trained " << learner->name() << " on " << dataset.name << ": " << text << dataset.tasks.size()
              << " tasks; model written to " << out << "\n";
  else
    std::cout << summary.dump(2) << "\n";
  return 0;
}

int run_explain(const ExplainCommandOptions& options, const CommonOptions& common) {
  SceneCommandOptions scene_options;
  scene_options.scene_file = options.scene_file;
  const LoadedTask task(load_scene(scene_options), common);
  const nlohmann::json set = read_json_file(options.trajectories_file);
  const std::vector<Trajectory> trajectories = trajectories_from_json(JsonField(set, options.trajectories_file), task.world);
  auto find = [&](const std::string& id, const char* option) -> const Trajectory& {
    for (const Trajectory& t : trajectories)
      if (t.id == id) {
        if (t.waypoints.size() < 3) throw InputError(options.trajectories_file, option, "trajectory '" + id + "' has fewer than 3 waypoints");
        return t;
      }
    throw InputError(options.trajectories_file, option, "no trajectory '" + id + "' in the set");
  };
  const Trajectory& a = find(options.a, "--a");
  const Trajectory& b = find(options.b, "--b");
  SavedModel saved = read_saved_model(task.scene, options.model_file);
  const nlohmann::json parameters = saved.learner->parameters();
  if (!parameters.contains("w")) throw InputError(options.model_file, "parameters.w", "the model has no weights to explain");
  const std::vector<double> weights = parameters["w"].get<std::vector<double>>();
  const Eigen::VectorXd w = Eigen::Map<const Eigen::VectorXd>(weights.data(), static_cast<Eigen::Index>(weights.size()));
  const Eigen::MatrixXd raw = extend_features(candidate_features(task.world, {a, b}, FeatureOptions{}), task.scene, {a, b}, saved.set);
  const Eigen::MatrixXd scaled = saved.scaling.apply_rows(raw);
  const auto* bayes = dynamic_cast<const BayesianPreferenceLearner*>(saved.learner.get());
  const PreferenceExplanation why =
      explain_preference(w, scaled.row(0).transpose(), scaled.row(1).transpose(), raw.row(0).transpose(), raw.row(1).transpose(),
                         feature_table(task.scene.vocabulary, saved.set), bayes ? &bayes->covariance() : nullptr);
  const std::vector<std::string> sentences = explanation_sentences(why, a.id, b.id, options.groups);
  if (common.json) {
    nlohmann::json out = {{"scene", task.scene.name}, {"model", options.model_file}, {"learner", saved.learner->name()},
                          {"features", feature_set_name(saved.set)}};
    out.update(explanation_to_json(why, a.id, b.id, options.groups));
    std::cout << out.dump(2) << "\n";
    return 0;
  }
  const double difference = why.score_a - why.score_b;
  std::cout << saved.learner->name() << " (" << options.model_file << ") scores " << a.id << " " << fixed(why.score_a, 3)
            << " and " << b.id << " " << fixed(why.score_b, 3) << ": it prefers " << (difference >= 0 ? a.id : b.id) << " by "
            << fixed(std::abs(difference), 3);
  if (why.difference_deviation) std::cout << " (+-" << fixed(*why.difference_deviation, 3) << " under its belief)";
  std::cout << ".\n";
  for (const std::string& sentence : sentences) std::cout << "- " << sentence << "\n";
  if (why.groups.size() > options.groups)
    std::cout << "(" << why.groups.size() - options.groups << " smaller reason" << (why.groups.size() - options.groups > 1 ? "s" : "")
              << " left out; --groups N, or --json for all)\n";
  return 0;
}

int run_rank(const RankCommandOptions& options, const CommonOptions& common) {
  SceneCommandOptions scene_options;
  scene_options.scene_file = options.scene_file;
  const LoadedTask task(load_scene(scene_options), common);
  const nlohmann::json set = read_json_file(options.trajectories_file);
  const std::vector<Trajectory> trajectories = trajectories_from_json(JsonField(set, options.trajectories_file), task.world);
  if (trajectories.empty()) throw InputError(options.trajectories_file, "trajectories", "the candidate set is empty");
  for (std::size_t i = 0; i < trajectories.size(); ++i)
    if (trajectories[i].waypoints.size() < 3)
      throw InputError(options.trajectories_file, "trajectories[" + std::to_string(i) + "].waypoints",
                       "ranking needs at least 3 waypoints");
  if (options.format != "ranking") check_timing_options(task.robot, options.timing);
  std::string used;
  const Eigen::VectorXd scores = rank_scores(task.scene, task.world, trajectories, options.model_file, options.learner, used);
  const auto order = rank_by_score(scores, options.seed);
  nlohmann::json ranking = nlohmann::json::array();
  for (std::size_t r = 0; r < order.size(); ++r)
    ranking.push_back({{"rank", r + 1}, {"id", trajectories[order[r]].id}, {"score", scores[static_cast<Eigen::Index>(order[r])]}});
  if (options.format != "ranking") {  // the candidates themselves, best first, timed for a controller
    std::vector<Trajectory> ranked;
    for (const std::size_t i : order) ranked.push_back(trajectories[i]);
    write_joint_trajectories({options.format, options.out, options.timing}, task.world, ranked,
                             {{"ranker", used}, {"ranking", ranking}});
    if (common.json && !options.out.empty())
      std::cout << nlohmann::json{{"scene", task.scene.name}, {"ranker", used}, {"ranking", ranking}}.dump(2) << "\n";
    return 0;
  }
  if (common.json) {
    std::cout << nlohmann::json{{"scene", task.scene.name}, {"ranker", used}, {"ranking", ranking}}.dump(2) << "\n";
    return 0;
  }
  std::cout << "ranking of " << trajectories.size() << " candidates of " << task.scene.name << " by " << used << "\n";
  for (const auto& row : ranking)
    std::cout << std::setw(5) << row["rank"].get<std::size_t>() << "  " << std::left << std::setw(10)
              << row["id"].get<std::string>() << std::right << fixed(row["score"].get<double>(), 4) << "\n";
  return 0;
}

}  // namespace coactive::cli
