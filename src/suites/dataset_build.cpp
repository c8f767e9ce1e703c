#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <set>
#include <stdexcept>

#include "coactive/collision/task_check.h"
#include "coactive/core/error.h"
#include "coactive/core/random.h"
#include "coactive/robot/robot_model.h"
#include "coactive/suites/suite.h"
#include "suite_spec.h"

namespace coactive {

bool DatasetBuildReport::complete() const {
  for (const ScenarioBuildResult& result : scenarios)
    if (result.found < result.wanted) return false;
  return excluded_tasks.empty();
}

namespace {

/// The ids of the tasks to build (empty: every task), each checked to be one of the suite's.
std::set<std::string> wanted_task_ids(const Suite& suite, const DatasetBuildOptions& options) {
  std::set<std::string> wanted_tasks(options.tasks.begin(), options.tasks.end());
  for (const std::string& id : wanted_tasks) {
    bool known = false;
    for (const SuiteTask& task : suite.tasks) known = known || task.id == id;
    if (!known) throw InputError("", "tasks", "the suite " + suite.name + " has no task '" + id + "'");
  }
  return wanted_tasks;
}

/// The labels of a scenario's candidates by trajectory id, each checked to be in 1..5.
nlohmann::json label_map_of(const Labeller& labeller, const Scene& scene, const CollisionWorld& world,
                            const std::vector<Trajectory>& trajectories) {
  const std::vector<int> labels = labeller(scene, world, trajectories);
  if (labels.size() != trajectories.size())
    throw std::runtime_error("build_dataset: the labeller returned " + std::to_string(labels.size()) + " labels for " +
                             std::to_string(trajectories.size()) + " trajectories");
  nlohmann::json label_map = nlohmann::json::object();
  for (std::size_t i = 0; i < labels.size(); ++i) {
    if (labels[i] < 1 || labels[i] > 5)
      throw std::runtime_error("build_dataset: label " + std::to_string(labels[i]) + " outside 1..5");
    label_map[trajectories[i].id] = labels[i];
  }
  return label_map;
}

/// One scenario sampled with the seed of its `index` in the suite and, when it has candidates,
/// labelled and written to out/TASK/SCENARIO (scene.json, trajectories.json, labels.json).
ScenarioBuildResult build_scenario(const Suite& suite, const SuiteTask& task, const SuiteScenario& scenario,
                                   const DatasetBuildOptions& options, const Labeller& labeller, std::uint64_t index,
                                   const std::filesystem::path& out) {
  const Scene& scene = scenario.scene;
  const RobotModel robot = RobotModel::load(scene.robot, scene.source);
  const CollisionWorld world(scene, robot);
  SamplerOptions sampler = options.sampler;
  sampler.count = options.candidates;
  sampler.seed = derive_seed(options.seed, index);
  const SampleReport sampled = sample_trajectories(world, start_configuration(scene, robot), sampler);

  ScenarioBuildResult result;
  result.task = task.id;
  result.scenario = scenario.id;
  result.wanted = options.candidates;
  result.found = sampled.trajectories.size();
  result.status = sampled.status;
  result.message = sampled.message;
  result.seconds = sampled.seconds;
  result.included = result.found > 0;
  if (!result.included) return result;

  const nlohmann::json label_map = label_map_of(labeller, scene, world, sampled.trajectories);
  const std::filesystem::path dir = out / task.id / scenario.id;
  suites::write_text_file(dir / "scene.json", scene_to_json(scene).dump(2));
  nlohmann::json info = {{"suite", suite.name},
                         {"task", task.id},
                         {"scenario", scenario.id},
                         {"seed", sampler.seed},
                         {"status", sample_status_name(sampled.status)},
                         {"wanted", result.wanted}};
  suites::write_text_file(dir / "trajectories.json",
                          trajectory_set_to_json(scene.name, robot, sampled.trajectories, info).dump());
  suites::write_text_file(dir / "labels.json", nlohmann::json{{"labels", label_map}}.dump(2));
  return result;
}

/// The scenarios that got fewer candidates than wanted, for suite.json.
nlohmann::json shortfalls_of(const DatasetBuildReport& report) {
  nlohmann::json shortfalls = nlohmann::json::array();
  for (const ScenarioBuildResult& result : report.scenarios)
    if (result.found < result.wanted)
      shortfalls.push_back({{"task", result.task},
                            {"scenario", result.scenario},
                            {"found", result.found},
                            {"wanted", result.wanted},
                            {"included", result.included}});
  return shortfalls;
}

/// build_dataset's work, written into `out` as it goes.
DatasetBuildReport build_dataset_into(const Suite& suite, const DatasetBuildOptions& options, const Labeller& labeller,
                                      const std::filesystem::path& out, const DatasetBuildProgress& progress) {
  if (options.candidates == 0) throw InputError("", "candidates", "at least one candidate per scenario is needed");
  if (!labeller) throw std::logic_error("build_dataset: no labeller");
  const std::set<std::string> wanted_tasks = wanted_task_ids(suite, options);
  const auto started = std::chrono::steady_clock::now();

  std::size_t total = 0;
  for (const SuiteTask& task : suite.tasks)
    if (wanted_tasks.empty() || wanted_tasks.count(task.id)) total += task.scenarios.size();

  DatasetBuildReport report;
  nlohmann::json document = suite_to_json(suite);
  nlohmann::json tasks = nlohmann::json::array();
  std::uint64_t index = 0;  // over every scenario of the suite, so a subset samples as the whole would
  std::size_t done = 0;
  for (std::size_t t = 0; t < suite.tasks.size(); ++t) {
    const SuiteTask& task = suite.tasks[t];
    if (!wanted_tasks.empty() && !wanted_tasks.count(task.id)) {
      index += task.scenarios.size();
      continue;
    }
    nlohmann::json task_json = document["tasks"][t];
    nlohmann::json scenarios = nlohmann::json::array();
    bool has_train = false, has_test = false;
    for (std::size_t s = 0; s < task.scenarios.size(); ++s, ++index) {
      const SuiteScenario& scenario = task.scenarios[s];
      const ScenarioBuildResult result = build_scenario(suite, task, scenario, options, labeller, index, out);
      if (result.included) {
        nlohmann::json entry = task_json["scenarios"][s];
        entry["candidates_wanted"] = result.wanted;
        entry["candidates_found"] = result.found;
        scenarios.push_back(entry);
        has_train = has_train || scenario.role == "train";
        has_test = has_test || scenario.role == "test";
        report.trajectories += result.found;
      }
      report.scenarios.push_back(result);
      ++done;
      if (progress) progress(done, total, report.scenarios.back());
    }
    // A task is kept, with its included scenarios, only when they hold a training and a test one.
    if (has_train && has_test) {
      task_json["scenarios"] = scenarios;
      tasks.push_back(task_json);
    } else {
      report.excluded_tasks.push_back(task.id);
    }
  }
  document["tasks"] = tasks;
  document["candidates_per_scenario"] = options.candidates;
  document["sampling_seed"] = options.seed;
  document["shortfalls"] = shortfalls_of(report);
  document["excluded_tasks"] = report.excluded_tasks;
  suites::write_text_file(out / "suite.json", document.dump(2));
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return report;
}

}  // namespace

DatasetBuildReport build_dataset(const Suite& suite, const DatasetBuildOptions& options, const Labeller& labeller,
                                 const std::filesystem::path& out, const DatasetBuildProgress& progress) {
  namespace fs = std::filesystem;
  std::error_code error;
  fs::path target = fs::absolute(out, error).lexically_normal();
  if (!target.has_filename()) target = target.parent_path();
  if (fs::exists(target, error) && !fs::is_directory(target, error))
    throw InputError(out.string(), "--out", "exists and is not a directory");
  fs::create_directories(target, error);
  if (error) throw InputError(out.string(), "--out", "cannot create the directory: " + error.message());
  // Built beside `out` and moved into it once complete: a build that fails half way leaves
  // `out` as it was instead of a dataset whose files do not match its suite.json.
  const fs::path staging = target.parent_path() / (target.filename().string() + ".partial-" + std::to_string(::getpid()));
  fs::remove_all(staging, error);
  fs::create_directories(staging, error);
  if (error) throw InputError(out.string(), "--out", "cannot create a directory beside it: " + error.message());
  DatasetBuildReport report;
  try {
    report = build_dataset_into(suite, options, labeller, staging, progress);
    for (const auto& entry : fs::directory_iterator(staging)) {
      const fs::path destination = target / entry.path().filename();
      fs::remove_all(destination);
      fs::rename(entry.path(), destination);
    }
  } catch (...) {
    fs::remove_all(staging, error);
    throw;
  }
  fs::remove_all(staging, error);
  return report;
}

}  // namespace coactive
