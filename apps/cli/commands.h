#pragma once

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "coactive/planning/time_parameterization.h"
#include "coactive/planning/trajectory.h"

namespace CLI {
class App;
}

namespace coactive::cli {

/// Options every command shares.
struct CommonOptions {
  bool json = false;
  std::vector<std::filesystem::path> package_paths;  ///< --package-path and COACTIVE_PACKAGE_PATH
};

struct RobotSelection {
  std::string robot = "pr2";
  std::string arm = "right";
  std::string chain;  ///< "BASE:TIP" or empty
  std::string srdf;   ///< SRDF file or empty
  std::string group;  ///< SRDF planning group or empty
};

struct SceneCommandOptions {
  std::string scene_file;  ///< empty: the built-in default scene
  std::uint64_t seed = 1;
  std::size_t count = 20;  ///< candidates the main job samples
  std::string model;       ///< a saved TPP model to rank them with (default: the Manual ranking)
};

struct SampleCommandOptions {
  std::string scene_file;  ///< empty: the built-in default scene
  std::size_t count = 20;
  std::uint64_t seed = 1;
  std::string planner = "rrtconnect";
  std::size_t waypoints = 50;
  std::string out;  ///< empty: the trajectory set goes to stdout
  bool geometric = false;
  bool quiet = false;
  bool partial = false;
  std::size_t threads = 0;
  double time_per_trajectory = 1.0;
  double time_budget = 30.0;
  double min_separation = 0.02;
  double level_focus_fraction = 0.9;  ///< share of a level attempt's samples near the straight paths (docs/planning.md)
  double level_focus_sigma = 1.0;     ///< their standard deviation per joint
  bool no_goal_bias = false;
  bool no_random_obstacles = false;
  bool no_block_waypoints = false;
  bool no_level = false;
  bool sampled_segments = false;
  /// "coactive" (the trajectory set), "joint-trajectory" (ROS 2 JointTrajectory messages in
  /// JSON, timed within the joint limits) or "joint-trajectory-yaml".
  std::string format = "coactive";
  TimeParameterizationOptions timing;
};

/// Where and how `sample` and `rank` write timed trajectories.
struct TimedOutputOptions {
  std::string format;  ///< "joint-trajectory" or "joint-trajectory-yaml"
  std::string out;     ///< empty: stdout
  TimeParameterizationOptions timing;
};

/// The candidates, in the order given, timed within the joint limits as JointTrajectory messages
/// (joint_trajectories.cpp), to options.out or stdout. `extra`'s fields join the JSON document's
/// (the sampling report, the ranking).
void write_joint_trajectories(const TimedOutputOptions& options, const CollisionWorld& world,
                              const std::vector<Trajectory>& trajectories, const nlohmann::json& extra);

struct BenchSampleOptions {
  std::vector<std::string> scenes = {"default", "baxter-checkout"};
  std::size_t count = 50;
  std::size_t repeat = 3;
  std::uint64_t seed = 1;
  bool sampled_segments = false;  ///< both samplers' final check sampled, not certified
  double level_focus_fraction = 0.9;  ///< the level attempts' focused samples (docs/planning.md)
  bool no_level = false;          ///< the diverse sampler without level candidates (method (d))
};

struct FeaturesCommandOptions {
  std::string scene_file;
  std::string trajectories_file;
  std::string scaling_file;  ///< a saved scaling to apply; empty: fit one on this set
  std::string out;
  bool raw = false;
  std::size_t threads = 0;
  double edge_distance = 0.2;
  double distance_cap = 1.0;
};

struct EvalCommandOptions {
  std::string dataset;
  std::string learner = "tpp";
  std::string feedback = "click-one-to-replace-top";
  std::string setting = "untrained";
  std::string protocol = "online";  ///< online (one reading of the paper's), held-out or fresh-pool (docs/protocol.md)
  std::string pretraining;          ///< EvalOptions::pretraining; empty: the protocol's default
  bool shuffle_labels = false;      ///< EvalOptions::shuffle_labels
  std::string features = "paper";   ///< EvalOptions::features
  double target_ndcg1 = 0.9;        ///< EvalOptions::target_ndcg1
  std::string split;                ///< only the test scenarios of this split (eval only); empty: all
  std::size_t iterations = 20;
  std::uint64_t seed = 1;
  std::size_t seeds = 1;
  std::string user;                  ///< a built-in simulated user (docs/expert.md); empty: the labels
  std::string user_command;          ///< an external user program (docs/protocol.md); empty: the labels
  std::vector<std::string> population;  ///< eval: EvalOptions::population, by user name
  double user_timeout = 300.0;       ///< s per answer of the user program
  double feedback_noise = 0.0;       ///< EvalOptions::feedback_noise
  double feedback_margin = 0.0;      ///< EvalOptions::feedback_margin
  std::vector<double> mmp_c_grid = {0.01, 0.1, 1.0, 10.0, 100.0};
  std::size_t threads = 0;
  bool quiet = false;
};

/// `coactive experiment` and `coactive report`: the eval options plus where results go.
struct ExperimentCommandOptions {
  EvalCommandOptions eval;
  std::vector<std::string> datasets;
  std::string name;  ///< experiment; empty for report
  std::string out;   ///< experiment: a directory; report: the Markdown file
  std::string figures;  ///< report: figure directory (default: beside the Markdown file)
  std::string discussion;  ///< report: a Markdown file appended after the tables; empty: none
  std::size_t carry_over_seeds = 3;  ///< report: seeds of the carry-over experiment (the others take --seeds)
};

struct RankCommandOptions {
  std::string scene_file;
  std::string trajectories_file;
  std::string model_file;       ///< a saved model (any learner with weights); empty: the learner below
  std::string learner = "manual";  ///< without a model: manual or geometric
  std::uint64_t seed = 1;
  std::string format = "ranking";  ///< "ranking", or a timed format: the candidates in rank order
  std::string out;                 ///< the timed format's file (empty: stdout)
  TimeParameterizationOptions timing;
};

/// `coactive explain`: why a model ranks candidate a above or below candidate b.
struct ExplainCommandOptions {
  std::string scene_file;
  std::string trajectories_file;
  std::string model_file;
  std::string a, b;        ///< trajectory ids
  std::size_t groups = 5;  ///< reasons printed
};

struct SuiteCommandOptions {
  std::string suite;  ///< "household", "grocery"; empty (list only): both
  std::uint64_t seed = 1;
  std::string out;    ///< folder the scenes are written to
};

/// `coactive dataset build`.
struct DatasetBuildCommandOptions {
  std::string suite;
  std::string out;
  std::uint64_t seed = 1;
  std::size_t candidates = 60;
  std::string labeller = "expert";  ///< a built-in simulated user (docs/expert.md)
  std::vector<std::string> tasks;   ///< only these tasks (empty: all)
  std::size_t threads = 0;
  bool quiet = false;
};

/// `coactive serve`.
struct ServeCommandOptions {
  std::string host = "127.0.0.1";
  int port = 8080;
  std::string db = "coactive.db";
  std::string web;            ///< static files at "/"; empty: web/dist of the source tree, else a built-in page
  std::size_t candidates = 60;
  std::string scene = "default";  ///< task of the session created when the database has none
  bool no_default_session = false;
  std::string synchronous = "full";
  std::size_t threads = 0;
  std::string token;  ///< access token of the API (empty: none)
  bool token_given = false;  ///< --token or COACTIVE_TOKEN was given (an empty one is refused)
  bool insecure = false;     ///< serve a non-loopback address without a token
  std::vector<std::string> allowed_hosts;
  std::vector<std::string> trusted_proxies;  ///< reverse proxies whose X-Forwarded-For is read
  std::vector<std::string> scene_directories;  ///< files a posted scene may name (--scene-dir)
  std::size_t max_connections = 64;
  std::size_t max_connections_per_client = 16;
  double request_deadline = 15.0;
  double requests_per_second = 100.0;
  std::size_t max_sessions = 10000;
  bool rebuild_at_start = false;  ///< --rebuild-at-start
  std::size_t max_loaded_sessions = 1000;
};

/// `coactive bench serve`.
struct BenchServeOptions {
  std::size_t candidates = 60;
  std::size_t feedbacks = 200;  ///< re-rank requests timed
  std::size_t sessions = 3;     ///< new tasks timed
  std::uint64_t seed = 1;
  std::string synchronous = "full";
  std::string db;  ///< a PostgreSQL URI to measure (empty: a scratch SQLite file)
};

/// Seconds since `start` on the steady clock (the benchmarks' timer).
inline double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

/// A fresh directory under the system's temporary directory, named `prefix` and the process
/// id, removed with everything in it when this goes out of scope (the benchmarks' scratch).
class ScratchDirectory {
 public:
  explicit ScratchDirectory(const std::string& prefix);
  ~ScratchDirectory();
  ScratchDirectory(const ScratchDirectory&) = delete;
  ScratchDirectory& operator=(const ScratchDirectory&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

/// `coactive bench restart`.
struct BenchRestartOptions {
  std::size_t events = 100000;  ///< re-rank events stored before the restart
  std::size_t sessions = 10;    ///< sessions they are spread over
  std::size_t candidates = 20;  ///< candidates per session
  std::size_t repeat = 3;       ///< restarts timed (the best is reported)
  std::uint64_t seed = 1;
};

struct BenchLoadOptions {
  std::size_t sessions = 1000;   ///< sessions created before the load
  std::size_t clients = 100;     ///< clients sending feedback at once
  std::size_t requests = 20000;  ///< re-rank requests the crowd sends
  std::size_t candidates = 20;   ///< candidates per session
  std::size_t processes = 1;     ///< server processes (several need PostgreSQL)
  std::string db;                ///< a postgresql:// location; empty: a scratch SQLite file
  std::string synchronous = "full";
  std::size_t kill_after = 0;  ///< SIGKILL the first server after this many requests (0: never)
  double think = 0.0;          ///< seconds a client waits between requests (0: at once)
  std::uint64_t seed = 1;
};

/// Each returns the process exit code; bad input throws InputError (exit 2, handled in main).
int run_main_job(const SceneCommandOptions& options, const CommonOptions& common);
int run_sample(const SampleCommandOptions& options, const CommonOptions& common);
int run_bench_sample(const BenchSampleOptions& options, const CommonOptions& common);
int run_features(const FeaturesCommandOptions& options, const CommonOptions& common);
int run_eval(const EvalCommandOptions& options, const CommonOptions& common);
int run_experiment_command(const ExperimentCommandOptions& options, const CommonOptions& common);
int run_report(const ExperimentCommandOptions& options, const CommonOptions& common);
/// Trains a TPP on a dataset and writes the model (`out`).
int run_train(const EvalCommandOptions& options, const std::string& out, const CommonOptions& common);
int run_rank(const RankCommandOptions& options, const CommonOptions& common);
int run_explain(const ExplainCommandOptions& options, const CommonOptions& common);
int run_dataset_featurize(const std::string& directory, const CommonOptions& common);
/// The feature table as text, JSON or the Markdown of docs/features.md.
int run_feature_table(bool markdown, const CommonOptions& common);
int run_scene_check(const SceneCommandOptions& options, const CommonOptions& common);
/// The tasks, categories, scenarios and splits of the benchmark suites.
int run_suite_list(const SuiteCommandOptions& options, const CommonOptions& common);
/// Samples, labels and writes a suite's dataset; exit 0 also when some scenario fell short
/// (reported on stderr and in the JSON), 3 when no task is left.
int run_dataset_build(const DatasetBuildCommandOptions& options, const CommonOptions& common);
/// Writes a suite's scenes and its suite.json skeleton to `out`.
int run_suite_scenes(const SuiteCommandOptions& options, const CommonOptions& common);
/// Runs the HTTP server until SIGINT or SIGTERM.
int run_serve(const ServeCommandOptions& options, const CommonOptions& common);
int run_bench_serve(const BenchServeOptions& options, const CommonOptions& common);
int run_bench_load(const BenchLoadOptions& options, const CommonOptions& common);
/// Adds `bench load` and its options under `bench`.
CLI::App* add_bench_load_command(CLI::App& bench, BenchLoadOptions& options);
int run_bench_restart(const BenchRestartOptions& options, const CommonOptions& common);
int run_robot_info(const RobotSelection& selection, const CommonOptions& common);
int run_fk(const RobotSelection& selection, const std::string& joint_values, const CommonOptions& common);

}  // namespace coactive::cli
