#include "command_support.h"

namespace coactive::cli {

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

nlohmann::json metres(double value) { return std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(); }

std::string fixed(double value, int digits) {
  if (!std::isfinite(value)) return "none";
  std::ostringstream text;
  text << std::fixed << std::setprecision(digits) << value;
  return text.str();
}

std::string metres_text(double value) { return std::isfinite(value) ? fixed(value) + " m" : "none"; }

std::string closest_text(double value, const Contact& pair) {
  if (!std::isfinite(value)) return "none (no objects)";
  return fixed(value) + " m (" + pair.first + " to " + pair.second + ")";
}

std::string vector_text(const Eigen::VectorXd& q, int digits) {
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
    nlohmann::json entry = {{"name", joint.name}, {"type", joint_type_name(joint.type)}, {"velocity", joint.velocity},
                            {"acceleration", joint.acceleration > 0.0 ? nlohmann::json(joint.acceleration) : nlohmann::json()}};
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
  sampler.timing = options.timing;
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
          {"timing",
           {{"joint_speed", options.timing.joint_speed},
            {"velocity_scale", options.timing.velocity_scale},
            {"acceleration_scale", options.timing.acceleration_scale},
            {"default_velocity", options.timing.default_velocity},
            {"max_acceleration", options.timing.acceleration}}},
          {"message", report.message}};
}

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

// The dataset's features, from the arrays beside it when they still hold; says on stderr
// when they were there but stale (and were not used).
void featurize(Dataset& dataset) {
  const FeaturizeReport report = featurize_dataset_cached(dataset);
  if (!report.stale.empty())
    std::cerr << "note: the feature arrays beside the dataset were not used (" << report.stale
              << "); the features were computed again (coactive dataset featurize --dataset "
              << dataset.directory.string() << " rewrites them)\n";
}

}  // namespace coactive::cli
