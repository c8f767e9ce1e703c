// The scene and robot commands: the main job, sample, scene check, suite list and scenes,
// robot info and fk.
#include "command_support.h"

namespace coactive::cli {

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
  check_timing_options(robot, options.timing);  // before the sampling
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
            << std::setw(10) << "lower" << std::setw(10) << "upper" << std::setw(10) << "velocity" << std::setw(14)
            << "acceleration" << "\n";
  for (const ChainJoint& joint : robot.joints())
    std::cout << "           " << std::left << std::setw(26) << joint.name << std::setw(12) << joint_type_name(joint.type)
              << std::right << std::setw(10) << (joint.continuous() ? "-inf" : fixed(joint.lower, 4)) << std::setw(10)
              << (joint.continuous() ? "inf" : fixed(joint.upper, 4)) << std::setw(10) << fixed(joint.velocity, 3)
              << std::setw(14) << (joint.acceleration > 0.0 ? fixed(joint.acceleration, 2) : std::string("-")) << "\n";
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
