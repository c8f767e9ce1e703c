#include "commands.h"

#include <cmath>
#include <iomanip>
#include <iostream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "coactive/collision/collision_world.h"
#include "coactive/collision/task_check.h"
#include "coactive/core/error.h"
#include "coactive/core/scene.h"
#include "coactive/robot/robot_model.h"

namespace coactive::cli {
namespace {

std::optional<ChainSpec> parse_chain(const std::string& text) {
  if (text.empty()) return std::nullopt;
  const auto colon = text.find(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == text.size())
    throw InputError("", "--chain", "expected BASE:TIP (two link names), got '" + text + "'");
  return ChainSpec{text.substr(0, colon), text.substr(colon + 1)};
}

RobotModel load_selected(const RobotSelection& selection, const CommonOptions& common) {
  return RobotModel::load(selection.robot, selection.arm, parse_chain(selection.chain), common.package_paths);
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
          {"collision_elements", collisions}};
}

void print_robot(const RobotModel& robot) {
  std::cout << "robot      " << robot.name() << " (" << robot.source() << "), " << robot.arm() << " arm\n"
            << "chain      " << robot.frames().front().link << " -> " << robot.frames().back().link << ", "
            << robot.dof() << " joints; tool frame " << robot.frames()[robot.tool_frame()].link << "\n"
            << "landmarks  shoulder " << robot.frames()[robot.shoulder_frame()].link << ", elbow "
            << robot.frames()[robot.elbow_frame()].link << ", wrist " << robot.frames()[robot.wrist_frame()].link << "\n";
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
            << "           collision-free, clearance " << fixed(check.start_clearance) << " m ("
            << check.start_closest.first << " to " << check.start_closest.second << ")\n";
  if (!check.goal.success) {
    std::cout << "goal       UNREACHABLE: " << check.goal.reason << "\n";
    return;
  }
  const Clearance& c = check.goal_clearance;
  std::cout << "goal       reachable, q = " << vector_text(check.goal.q) << "\n"
            << "           IK " << check.goal.attempts << " attempt(s), error " << std::scientific << std::setprecision(1)
            << check.goal.position_error << " m / " << check.goal.orientation_error << " rad" << std::defaultfloat << "\n"
            << "clearance  arm " << fixed(check.goal_arm_clearance) << " m (" << check.goal_closest.first << " to "
            << check.goal_closest.second << ")\n"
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
  return options.scene_file.empty() ? default_scene() : read_scene_file(options.scene_file);
}

int check_scene(const SceneCommandOptions& options, const CommonOptions& common, bool main_job) {
  const Scene scene = load_scene(options);
  const RobotModel robot = RobotModel::load(scene.robot, scene.source, common.package_paths);
  const CollisionWorld world(scene, robot);
  IkOptions ik;
  ik.seed = options.seed;
  const TaskCheck check = check_task(world, ik);
  if (common.json) {
    nlohmann::json out = task_json(scene, robot, check);
    out["seed"] = options.seed;
    if (main_job) out["robot"] = robot_json(robot);
    std::cout << out.dump(2) << "\n";
  } else {
    if (main_job) print_robot(robot);
    print_task(scene, check);
  }
  if (!check.goal.success) {
    if (!common.json) std::cerr << "error: " << scene.source << ": manipulated.goal: unreachable: " << check.goal.reason << "\n";
    return static_cast<int>(ExitCode::kInfeasible);
  }
  return static_cast<int>(ExitCode::kOk);
}

}  // namespace

int run_main_job(const SceneCommandOptions& options, const CommonOptions& common) {
  return check_scene(options, common, true);
}

int run_scene_check(const SceneCommandOptions& options, const CommonOptions& common) {
  return check_scene(options, common, false);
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
    nlohmann::json out = nlohmann::json::object();
    for (std::size_t i = 0; i < frames.size(); ++i) out[robot.frames()[i].link] = pose_to_json(frames[i]);
    std::cout << nlohmann::json{{"robot", robot.name()}, {"frames", out}}.dump(2) << "\n";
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
