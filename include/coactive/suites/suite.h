#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "coactive/collision/collision_world.h"
#include "coactive/core/scene.h"
#include "coactive/planning/sampler.h"
#include "coactive/planning/trajectory.h"

namespace coactive {

/// One scenario of a benchmark task: a scene and where it stands in the generalisation splits.
struct SuiteScenario {
  std::string id;
  std::string role;         ///< "train" or "test"
  std::string environment;  ///< e.g. "kitchen-counter"
  std::string object;       ///< the manipulated object, e.g. "cup"
  /// "train"; for tests "new-object" (the training environment, another object),
  /// "new-environment" (the training object in another environment) or "new-both".
  std::string split;
  Scene scene;
};

/// A benchmark task: one activity (pick-and-place, pouring, ...) in several scenarios.
struct SuiteTask {
  std::string id;
  std::string category;  ///< "manipulation", "environment" or "human"
  std::string activity;  ///< "pick-and-place", "pour", "insert", ...
  std::string description;
  std::vector<SuiteScenario> scenarios;
};

/// A benchmark suite of the paper (section 6.1): its tasks, all on one robot (docs/suites.md).
struct Suite {
  std::string name;   ///< "household" or "grocery"
  std::string robot;  ///< built-in robot model of every scene
  std::uint64_t seed = 1;
  std::vector<SuiteTask> tasks;

  /// Number of scenarios over all tasks.
  std::size_t scenario_count() const;
};

/// Names of the suites make_suite knows, in order: "household", "grocery".
std::vector<std::string> suite_names();

/// Generates a suite: 35 household tasks on the PR2 or 16 grocery checkout tasks on the
/// Baxter, each with two training scenarios and three test scenarios (new object, new
/// environment, both). Clutter placements and goal poses are jittered by generators derived
/// from `seed`; the same name and seed give identical scenes.
/// @throws InputError naming `--suite` for an unknown name
Suite make_suite(const std::string& name, std::uint64_t seed = 1);

/// The suite description in the dataset format of docs/protocol.md (suite.json), with the
/// paths DIR-relative: <task>/<scenario>/scene.json, trajectories.json and labels.json; extra
/// fields "robot", "seed", "description", "activity" and "split".
nlohmann::json suite_to_json(const Suite& suite);

/// Writes every scenario's scene to DIR/<task>/<scenario>/scene.json and the suite skeleton
/// DIR/suite.json (suite_to_json). Creates DIR when missing.
/// @throws InputError naming `--out` when a file cannot be written
void write_suite_scenes(const Suite& suite, const std::filesystem::path& directory);

/// Judges candidate trajectories of one scene: one Likert label (1..5) per trajectory, in order.
using Labeller = std::function<std::vector<int>(const Scene&, const CollisionWorld&, const std::vector<Trajectory>&)>;

/// Options of build_dataset.
struct DatasetBuildOptions {
  std::size_t candidates = 60;  ///< candidates wanted per scenario
  std::uint64_t seed = 1;       ///< scenario k (over the whole suite, in order) samples with SplitMix64(seed, k)
  /// Sampler settings; `count` and `seed` are overridden by the two fields above.
  SamplerOptions sampler;
  /// Only these task ids (empty: every task).
  std::vector<std::string> tasks;
};

/// What happened to one scenario.
struct ScenarioBuildResult {
  std::string task;
  std::string scenario;
  std::size_t wanted = 0;
  std::size_t found = 0;     ///< candidates written (all of them are labelled)
  SampleStatus status = SampleStatus::kNoPath;
  bool included = false;     ///< listed in suite.json (false only when nothing was found)
  std::string message;       ///< the sampler's explanation when not complete
  double seconds = 0.0;      ///< sampling time
};

/// Result of build_dataset.
struct DatasetBuildReport {
  std::vector<ScenarioBuildResult> scenarios;
  std::vector<std::string> excluded_tasks;  ///< tasks left without a train or a test scenario
  std::size_t trajectories = 0;             ///< labelled trajectories written
  double seconds = 0.0;
  /// True when every scenario reached the wanted count.
  bool complete() const;
};

/// Progress: (scenarios done, scenarios to do, the one just done).
using DatasetBuildProgress = std::function<void(std::size_t, std::size_t, const ScenarioBuildResult&)>;

/// Samples `candidates` trajectories per scenario, labels them with `labeller` and writes a
/// dataset read_dataset reads (docs/protocol.md): DIR/suite.json and, per scenario,
/// DIR/<task>/<scenario>/{scene,trajectories,labels}.json. A scenario where the sampler
/// finds fewer candidates keeps what it found and is reported (found < wanted; suite.json
/// records "candidates_found"); a scenario with none is left out of suite.json, and so is a
/// task left without a train or a test scenario; both are in the report. The files are
/// written into a directory beside `out` and moved into `out` once the build is complete (an
/// entry of the same name there is replaced; others are kept), so a build that fails leaves
/// `out` as it was.
/// @throws InputError for bad options (zero candidates, unknown task ids) or an unwritable `out`
/// @throws std::runtime_error when the labeller returns a wrong number of labels or one outside 1..5
DatasetBuildReport build_dataset(const Suite& suite, const DatasetBuildOptions& options, const Labeller& labeller,
                                 const std::filesystem::path& out, const DatasetBuildProgress& progress = {});

}  // namespace coactive
