#include "coactive/eval/dataset.h"

#include <cmath>
#include <exception>
#include <set>

#include <tbb/parallel_for.h>

#include "coactive/core/error.h"
#include "coactive/core/files.h"
#include "coactive/features/features.h"

namespace coactive {
namespace {

std::filesystem::path existing(const std::filesystem::path& base, const JsonField& field) {
  const std::filesystem::path path = base / field.as_nonempty_string();
  if (const std::string problem = file_problem(path); !problem.empty())
    field.fail("the file '" + path.string() + "' " + problem);
  return path;
}

struct ScenarioFiles {
  std::size_t task, scenario;
  JsonField entry;
};

/// Reads a scenario's scene, robot, collision world, trajectories and labels (the files its
/// entry `sf` names); one scenario's work, run in parallel with the others'.
void load_scenario_files(Scenario& scenario, const std::filesystem::path& directory, const JsonField& sf,
                         const SceneReadOptions& scene_options, const AttributeVocabulary& vocabulary,
                         const std::vector<std::filesystem::path>& package_paths) {
  scenario.scene = read_scene_file(existing(directory, sf.at("scene")), scene_options);
  if (!(scenario.scene.vocabulary == vocabulary))
    sf.at("scene").fail("the scene's attribute vocabulary differs from the suite's \"attributes\"");
  scenario.robot = std::make_shared<const RobotModel>(RobotModel::load(scenario.scene.robot, scenario.scene.source, package_paths));
  scenario.world = std::make_shared<const CollisionWorld>(scenario.scene, *scenario.robot);
  const std::filesystem::path set_path = existing(directory, sf.at("trajectories"));
  const nlohmann::json set = read_json_file(set_path);
  scenario.trajectories = trajectories_from_json(JsonField(set, set_path.string()), *scenario.world);
  if (scenario.trajectories.empty())
    throw InputError(set_path.string(), "trajectories", "the candidate set is empty");
  for (std::size_t i = 0; i < scenario.trajectories.size(); ++i)
    if (scenario.trajectories[i].waypoints.size() < 3)
      throw InputError(set_path.string(), "trajectories[" + std::to_string(i) + "].waypoints",
                       "features need at least 3 waypoints");
  const std::filesystem::path labels_path = existing(directory, sf.at("labels"));
  const nlohmann::json labels_doc = read_json_file(labels_path);
  const JsonField labels = JsonField(labels_doc, labels_path.string()).at("labels");
  if (!labels.value().is_object()) labels.fail("expected an object {\"<trajectory id>\": label}");
  {
    std::set<std::string> ids;
    for (const Trajectory& trajectory : scenario.trajectories) ids.insert(trajectory.id);
    for (const auto& [id, unused] : labels.value().items())
      if (!ids.count(id)) labels.at(id).fail("no trajectory of " + set_path.string() + " has this id");
  }
  for (const Trajectory& trajectory : scenario.trajectories) {
    const auto entry = labels.find(trajectory.id);
    if (!entry) throw InputError(labels_path.string(), "labels." + trajectory.id, "the trajectory has no label");
    const double label = entry->as_number();
    if (label < 1.0 || label > 5.0 || label != std::floor(label))
      entry->fail("a label is a whole number from 1 to 5");
    scenario.labels.push_back(label);
  }
}

}  // namespace

Dataset read_dataset(const std::filesystem::path& directory, const std::vector<std::filesystem::path>& package_paths) {
  const std::filesystem::path suite_path = directory / "suite.json";
  const nlohmann::json suite = read_json_file(suite_path);
  const JsonField root(suite, suite_path.string());
  Dataset dataset;
  dataset.directory = directory;
  dataset.name = root.at("name").as_nonempty_string();
  if (const auto attributes = root.find("attributes")) {
    try {
      dataset.vocabulary = AttributeVocabulary(attributes->as_string_array());
    } catch (const std::invalid_argument& error) {
      attributes->fail(error.what());
    }
  }
  SceneReadOptions scene_options;
  scene_options.vocabulary = dataset.vocabulary;
  const JsonField tasks = root.at("tasks");
  if (tasks.array_size() == 0) tasks.fail("a suite needs at least one task");
  std::set<std::string> task_ids;
  // First the suite's structure, then every scenario's files, in parallel (the first error in
  // suite order is reported).
  std::vector<ScenarioFiles> jobs;
  for (std::size_t t = 0; t < tasks.array_size(); ++t) {
    const JsonField tf = tasks.at(t);
    Task task;
    task.id = tf.at("id").as_nonempty_string();
    if (!task_ids.insert(task.id).second) tf.at("id").fail("the task id '" + task.id + "' is used twice");
    task.category = tf.at("category").as_string();
    if (task.category != "manipulation" && task.category != "environment" && task.category != "human")
      tf.at("category").fail("expected \"manipulation\", \"environment\" or \"human\"");
    const JsonField scenarios = tf.at("scenarios");
    bool has_train = false, has_test = false;
    std::set<std::string> scenario_ids;
    for (std::size_t s = 0; s < scenarios.array_size(); ++s) {
      const JsonField sf = scenarios.at(s);
      Scenario scenario;
      scenario.id = sf.at("id").as_nonempty_string();
      if (!scenario_ids.insert(scenario.id).second) sf.at("id").fail("the scenario id '" + scenario.id + "' is used twice");
      scenario.role = sf.at("role").as_string();
      if (scenario.role != "train" && scenario.role != "test") sf.at("role").fail("expected \"train\" or \"test\"");
      has_train = has_train || scenario.role == "train";
      has_test = has_test || scenario.role == "test";
      if (const auto e = sf.find("environment")) scenario.environment = e->as_string();
      if (const auto o = sf.find("object")) scenario.object = o->as_string();
      if (const auto split = sf.find("split")) {
        scenario.split = split->as_string();
        const bool known = scenario.role == "train" ? scenario.split == "train"
                                                    : (scenario.split == "new-object" || scenario.split == "new-environment" ||
                                                       scenario.split == "new-both" || scenario.split == "same");
        if (!known)
          split->fail(scenario.role == "train" ? "a training scenario's split is \"train\""
                                               : "expected \"new-object\", \"new-environment\", \"new-both\" or \"same\"");
      }
      jobs.push_back({t, task.scenarios.size(), sf});
      task.scenarios.push_back(std::move(scenario));
    }
    if (!has_train || !has_test) scenarios.fail("a task needs at least one train and one test scenario");
    // Splits not given: from the environments and objects of the training scenarios.
    for (Scenario& scenario : task.scenarios) {
      if (!scenario.split.empty()) continue;
      if (scenario.role == "train") {
        scenario.split = "train";
        continue;
      }
      bool seen_environment = false, seen_object = false;
      for (const Scenario& train : task.scenarios)
        if (train.role == "train") {
          seen_environment = seen_environment || train.environment == scenario.environment;
          seen_object = seen_object || train.object == scenario.object;
        }
      scenario.split = seen_environment && seen_object ? "same"
                       : seen_environment             ? "new-object"
                       : seen_object                  ? "new-environment"
                                                      : "new-both";
    }
    dataset.tasks.push_back(std::move(task));
  }
  std::vector<std::exception_ptr> errors(jobs.size());
  tbb::parallel_for(std::size_t{0}, jobs.size(), [&](std::size_t k) {
    try {
      load_scenario_files(dataset.tasks[jobs[k].task].scenarios[jobs[k].scenario], directory, jobs[k].entry, scene_options,
                          dataset.vocabulary, package_paths);
    } catch (...) {
      errors[k] = std::current_exception();
    }
  });
  for (const std::exception_ptr& error : errors)
    if (error) std::rethrow_exception(error);
  return dataset;
}

void featurize_dataset(Dataset& dataset) {
  for (Task& task : dataset.tasks)
    for (Scenario& scenario : task.scenarios)
      scenario.raw_features = candidate_features(*scenario.world, scenario.trajectories, FeatureOptions{});
}

}  // namespace coactive
