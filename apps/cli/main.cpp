// The coactive command-line tool. CLI11 is kept to this file (it is slow to compile).
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <sstream>

#include <CLI/CLI.hpp>

#include "coactive/core/error.h"
#include "commands.h"
#include "errors.h"

namespace {

std::vector<std::filesystem::path> environment_package_paths() {
  std::vector<std::filesystem::path> paths;
  if (const char* value = std::getenv("COACTIVE_PACKAGE_PATH")) {
    std::stringstream stream(value);
    std::string entry;
    while (std::getline(stream, entry, ':'))
      if (!entry.empty()) paths.emplace_back(entry);
  }
  return paths;
}

// A finite number above 0, or at least 0 with `zero_allowed` (CLI11's PositiveNumber lets
// "nan" through).
CLI::Validator finite_number(bool zero_allowed) {
  const std::string wanted = zero_allowed ? "a finite number >= 0" : "a finite positive number";
  return CLI::Validator(
      [zero_allowed, wanted](std::string& text) -> std::string {
        char* end = nullptr;
        const double value = std::strtod(text.c_str(), &end);
        if (end == text.c_str() || *end != '\0' || !std::isfinite(value) || value < 0.0 || (!zero_allowed && value == 0.0))
          return "expected " + wanted + ", got '" + text + "'";
        return "";
      },
      zero_allowed ? "NONNEGATIVE" : "POSITIVE");
}
const CLI::Validator kFinitePositive = finite_number(false);
const CLI::Validator kFiniteNonNegative = finite_number(true);

/// A seed: a whole number in [0, 2^64).
const CLI::Validator kSeed(
    [](std::string& text) -> std::string {
      if (text.empty() || text.find_first_not_of("0123456789") != std::string::npos)
        return "a seed is a whole number >= 0, got '" + text + "'";
      errno = 0;
      (void)std::strtoull(text.c_str(), nullptr, 10);
      if (errno == ERANGE) return "a seed must be below 2^64, got '" + text + "'";
      return "";
    },
    "SEED");

void add_robot_options(CLI::App& command, coactive::cli::RobotSelection& selection) {
  command.add_option("--robot", selection.robot, "Robot: pr2, baxter, panda (built-in models) or the path of a URDF file")
      ->capture_default_str();
  command.add_option("--arm", selection.arm, "Arm whose chain is used: right or left")
      ->check(CLI::IsMember({"right", "left"}))
      ->capture_default_str();
  command.add_option("--chain", selection.chain, "Arm chain as BASE:TIP link names (default: the robot's preset)");
  command.add_option("--srdf", selection.srdf, "The robot's SRDF (MoveIt semantic description): group, allowed pairs, states");
  command.add_option("--group", selection.group, "SRDF planning group used as the arm chain (default: its only arm group)");
}

/// The limits and sampling of the timed trajectory formats (docs/planning.md).
void add_timing_options(CLI::App& command, coactive::TimeParameterizationOptions& timing) {
  command.add_option("--max-acceleration", timing.acceleration,
                     "Every joint's acceleration limit for the timed formats (rad/s^2; URDF gives none)")
      ->capture_default_str();
  command.add_option("--default-velocity", timing.default_velocity, "Velocity limit (rad/s) of a joint the URDF gives none")
      ->capture_default_str();
  command.add_option("--velocity-scale", timing.velocity_scale, "Share of the velocity limits used, in (0, 1]")
      ->capture_default_str();
  command.add_option("--acceleration-scale", timing.acceleration_scale, "Share of the acceleration limits used, in (0, 1]")
      ->capture_default_str();
  command.add_option("--sample-period", timing.sample_period, "Seconds between the timed formats' points")
      ->capture_default_str();
}

/// `coactive bench restart` and its options.
CLI::App* add_bench_serve_command(CLI::App& parent, coactive::cli::BenchServeOptions& options) {
  CLI::App* command = parent.add_subcommand(
      "serve", "Server-side time of a feedback request and of a new task, against references in the same run");
  command->add_option("--candidates", options.candidates, "Candidates per task")->check(CLI::Range(2, 1000))->capture_default_str();
  command->add_option("--feedbacks", options.feedbacks, "Re-rank requests timed")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  command->add_option("--sessions", options.sessions, "New tasks timed")->check(CLI::Range(1, 100))->capture_default_str();
  command->add_option("--seed", options.seed, "Seed of the first session")->check(kSeed)->capture_default_str();
  command->add_option("--synchronous", options.synchronous, "Store durability: full or normal")
      ->check(CLI::IsMember({"full", "normal"}))
      ->capture_default_str();
  command->add_option("--db", options.db,
                      "A PostgreSQL database (connection URI) to measure instead of a scratch SQLite file; the "
                      "benchmark's sessions are deleted from it at the end");
  return command;
}

CLI::App* add_bench_restart_command(CLI::App& parent, coactive::cli::BenchRestartOptions& options) {
  CLI::App* bench_restart = parent.add_subcommand(
      "restart", "Time a server's restart on a store of many feedback events, against reading the events alone");
  bench_restart->add_option("--events", options.events, "Re-rank events stored first")
      ->check(CLI::Range(0, 10000000))
      ->capture_default_str();
  bench_restart->add_option("--sessions", options.sessions, "Sessions they are spread over")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  bench_restart->add_option("--candidates", options.candidates, "Candidates per session")
      ->check(CLI::Range(2, 200))
      ->capture_default_str();
  bench_restart->add_option("--repeat", options.repeat, "Restarts timed")
      ->check(CLI::Range(1, 100))
      ->capture_default_str();
  return bench_restart;
}

/// `coactive serve` and its options (docs/cli.md).
CLI::App* add_serve_command(CLI::App& parent, coactive::cli::ServeCommandOptions& options) {
  CLI::App* serve = parent.add_subcommand("serve", "HTTP server with the JSON API of docs/api.md (sessions, feedback, user study)");
  serve->add_option("--port", options.port, "TCP port (0: any free port)")->check(CLI::Range(0, 65535))->capture_default_str();
  serve->add_option("--host", options.host, "Address to listen on")->capture_default_str();
  serve->add_option("--db", options.db, "SQLite database file (created when missing)")->capture_default_str();
  serve->add_option("--web", options.web,
                    "Directory of static files served at / (default: web/dist of the source tree, else a built-in page)");
  serve->add_option("--candidates", options.candidates, "Candidates per task when a session does not say")
      ->check(CLI::Range(2, 200))
      ->capture_default_str();
  serve->add_option("--scene", options.scene,
                    "Scene (a built-in name or a scene file) of the session created when the database has none")
      ->capture_default_str();
  serve->add_flag("--no-default-session", options.no_default_session, "Do not create that session");
  serve->add_option("--synchronous", options.synchronous,
                    "Store durability: full (every commit synced to disk) or normal (survives a crash of the server)")
      ->check(CLI::IsMember({"full", "normal"}))
      ->capture_default_str();
  serve->add_option("--threads", options.threads, "Sampling and feature threads (0: all cores)")
      ->check(CLI::Range(0, 1024));
  serve->add_option("--token", options.token,
                    "Access token every API request must present (header 'Authorization: Bearer TOKEN' or ?token=TOKEN); "
                    "at least 8 letters, digits or - . _ ~")
      ->envname("COACTIVE_TOKEN");
  serve->add_flag("--insecure", options.insecure,
                  "Serve an address other machines reach without an access token (refused otherwise)");
  serve->add_option("--allow-host", options.allowed_hosts,
                    "A Host name the server answers besides its own address (repeatable; a guard against DNS rebinding)");
  serve->add_option("--scene-dir", options.scene_directories,
                    "A directory whose files (URDF, SRDF, meshes, .scene) a posted scene may name (repeatable; none by default)");
  serve->add_option("--max-connections", options.max_connections, "Connections served at once (503 beyond)")
      ->check(CLI::Range(1, 4096))
      ->capture_default_str();
  serve->add_option("--max-connections-per-client", options.max_connections_per_client,
                    "Connections one client address may hold (429 beyond)")
      ->check(CLI::Range(1, 4096))
      ->capture_default_str();
  serve->add_option("--requests-per-second", options.requests_per_second,
                    "API requests one client address may make per second on average (429 beyond; bursts of twice that)")
      ->check(kFinitePositive)
      ->capture_default_str();
  serve->add_option("--max-sessions", options.max_sessions, "Sessions the server holds (429 beyond)")
      ->check(CLI::Range(1, 10000000))
      ->capture_default_str();
  serve->add_option("--request-deadline", options.request_deadline,
                    "Seconds a connection may take to deliver a request before it is closed")
      ->check(kFinitePositive)
      ->capture_default_str();
  return serve;
}

CLI::App* add_sample_command(CLI::App& app, coactive::cli::SampleCommandOptions& options) {
  CLI::App* sample = app.add_subcommand("sample", "Sample diverse collision-free candidate trajectories of a scene");
  sample->add_option("--scene", options.scene_file,
                     "Scene file or built-in scene name (default: the built-in default scene)");
  sample->add_option("--count", options.count, "Trajectories wanted")->check(CLI::Range(1, 10000))->capture_default_str();
  sample->add_option("--seed", options.seed, "Seed of every random choice")->check(kSeed)->capture_default_str();
  sample->add_option("--planner", options.planner, "rrtconnect or rrt")
      ->check(CLI::IsMember({"rrtconnect", "rrt"}))
      ->capture_default_str();
  sample->add_option("--waypoints", options.waypoints, "Waypoints per trajectory")
      ->check(CLI::Range(2, 10000))
      ->capture_default_str();
  sample->add_option("--out", options.out, "Write the trajectory set here (default: stdout)");
  sample->add_flag("--geometric", options.geometric,
                   "The Geometric baseline: the shortest of several simplified RRTConnect paths");
  sample->add_flag("--quiet", options.quiet, "No progress bar");
  sample->add_flag("--partial", options.partial, "Write what was found when fewer than --count were found");
  sample->add_option("--threads", options.threads, "Worker threads (0: all cores)")
      ->check(CLI::Range(0, 1024))
      ->capture_default_str();
  sample->add_option("--time-per-trajectory", options.time_per_trajectory, "Wall-clock cap of one planner call (s)")
      ->capture_default_str();
  sample->add_option("--time-budget", options.time_budget, "Wall-clock cap of the whole run (s)")->capture_default_str();
  sample->add_option("--min-separation", options.min_separation,
                     "Smallest mean distance (m) between the object paths of two candidates")
      ->capture_default_str();
  sample->add_flag("--no-goal-bias", options.no_goal_bias, "Diversity off: randomised planner parameters");
  sample->add_flag("--no-random-obstacles", options.no_random_obstacles, "Diversity off: random virtual obstacles");
  sample->add_flag("--no-block-waypoints", options.no_block_waypoints,
                   "Diversity off: virtual obstacles on waypoints of earlier trajectories");
  sample->add_flag("--no-level", options.no_level,
                   "Diversity off: level candidates (held object's up axis kept near its goal direction)");
  sample->add_flag("--sampled-segments", options.sampled_segments,
                   "Final check samples every segment instead of proving stretches free (docs/planning.md)");
  sample->add_option("--level-focus-fraction", options.level_focus_fraction,
                     "Share of a level attempt's samples drawn near the straight paths to its goals (0: uniform)")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  sample->add_option("--level-focus-sigma", options.level_focus_sigma,
                     "Standard deviation per joint (rad) of those samples around their point on the path, in (0, 10]")
      ->capture_default_str();
  sample->add_option("--format", options.format,
                     "coactive (the trajectory set), joint-trajectory (ROS 2 JointTrajectory messages as JSON, timed "
                     "within the joint limits) or joint-trajectory-yaml (the same as YAML documents)")
      ->check(CLI::IsMember({"coactive", "joint-trajectory", "joint-trajectory-yaml"}))
      ->capture_default_str();
  add_timing_options(*sample, options.timing);
  return sample;
}

CLI::App* add_eval_command(CLI::App& app, coactive::cli::EvalCommandOptions& options) {
  CLI::App* eval = app.add_subcommand("eval", "Run the coactive loop on a labelled dataset; nDCG and regret per feedback");
  eval->add_option("--dataset", options.dataset, "Dataset directory (holding suite.json)")->required();
  eval->add_option("--learner", options.learner,
                   "tpp, tpp-averaged, bayes, bayes-blocks, bayes-active, mmp-online, oracle-svm, manual or geometric "
                   "(docs/learning.md)")
      ->check(CLI::IsMember({"tpp", "tpp-averaged", "bayes", "bayes-blocks", "bayes-active", "mmp-online", "oracle-svm",
                             "manual", "geometric"}))
      ->capture_default_str();
  eval->add_option("--feedback", options.feedback,
                   "click-one-to-replace-top, click-one-from-5, approximate-argmax, approximate-argmax-robot, "
                   "waypoint-correction or mixed")
      ->check(CLI::IsMember({"click-one-to-replace-top", "click-one-from-5", "approximate-argmax",
                             "approximate-argmax-robot", "waypoint-correction", "mixed"}))
      ->capture_default_str();
  eval->add_option("--setting", options.setting, "untrained or pretrained")
      ->check(CLI::IsMember({"untrained", "pretrained"}))
      ->capture_default_str();
  eval->add_option("--protocol", options.protocol,
                   "online: feedback and nDCG on each test scenario (one reading of the paper); held-out: feedback "
                   "on the training scenarios, nDCG on the test ones; fresh-pool: feedback on half of each test "
                   "scenario's candidates, nDCG on the other half")
      ->check(CLI::IsMember({"online", "held-out", "fresh-pool"}))
      ->capture_default_str();
  eval->add_option("--pretrain-on", options.pretraining,
                   "Pretrained setting: all-tasks or other-tasks (leave the evaluated task out); default: all-tasks "
                   "online, other-tasks held-out and fresh-pool")
      ->check(CLI::IsMember({"all-tasks", "other-tasks"}));
  eval->add_option("--features", options.features, "The features the learners see: paper or task-conditioned (docs/features.md)")
      ->check(CLI::IsMember({"paper", "task-conditioned"}))
      ->capture_default_str();
  eval->add_option("--target-ndcg1", options.target_ndcg1,
                   "Teaching effort: feedbacks given before a task's (held-out) or scenario's measured nDCG@1 reaches this")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  eval->add_flag("--shuffle-labels", options.shuffle_labels,
                 "The control: the user's judgement of each scenario's candidates shuffled among them (docs/protocol.md)");
  eval->add_option("--split", options.split,
                   "Only the test scenarios of this split: new-object, new-environment, new-both or same (default: all)")
      ->check(CLI::IsMember({"new-object", "new-environment", "new-both", "same"}));
  eval->add_option("--iterations", options.iterations,
                   "Feedback rounds per test scenario (online) or per task (held-out)")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  eval->add_option("--seed", options.seed, "Seed of every random choice")->check(kSeed)->capture_default_str();
  eval->add_option("--seeds", options.seeds, "Runs with seeds seed, seed+1, ...; results averaged")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  eval->add_option("--user", options.user,
                   "A simulated user as the judge instead of the labels: expert, h1, h2, g1..g5 (docs/expert.md), or linear "
                   "(Theorem 1's user, fitted to the labels, docs/protocol.md), or rules-N (a rule user drawn with seed N, not linear in "
                   "phi, docs/protocol.md)");
  eval->add_option("--population", options.population,
                   "A population prior: these users (names as --user, comma-separated) pre-train the learner in the "
                   "pretrained setting in place of the user (docs/protocol.md)")
      ->delimiter(',');
  eval->add_option("--user-command", options.user_command,
                   "An external program as the user (JSON lines on stdin/stdout, docs/protocol.md)");
  eval->add_option("--feedback-noise", options.feedback_noise,
                   "Standard deviation (Likert points) of the noise in the user's judgement when it chooses its "
                   "feedback, drawn afresh every round (docs/protocol.md)")
      ->check(kFiniteNonNegative)
      ->capture_default_str();
  eval->add_option("--feedback-margin", options.feedback_margin,
                   "The user's indifference (Likert points): it prefers a candidate to the top only when it "
                   "judges it better by more than this (docs/protocol.md)")
      ->check(kFiniteNonNegative)
      ->capture_default_str();
  eval->add_option("--user-timeout", options.user_timeout, "Seconds to wait for each answer of the user program")
      ->check(kFinitePositive)
      ->capture_default_str();
  eval->add_option("--mmp-c", options.mmp_c_grid, "MMP-online's grid of C values (picked in hindsight)")
      ->check(kFinitePositive)
      ->delimiter(',')
      ->capture_default_str();
  eval->add_option("--threads", options.threads, "Worker threads (0: all cores)")->check(CLI::Range(0, 1024));
  eval->add_flag("--quiet", options.quiet, "No progress bar");
  return eval;
}

}  // namespace

// Longer than 100 lines: every command is registered here, its options' struct and subcommand
// kept in scope for the dispatch below. CLI11 is kept to this file (slow to compile), and the
// file has no room under 650 lines for a registration function per command.
int main(int argc, char** argv) {
  using namespace coactive;
  CLI::App app{
      "coactive: teach a robot arm how you like objects moved, by coactive feedback.\n"
      "Without a command it runs the main job on the built-in default scene."};
  app.set_version_flag("--version", "coactive 0.1.0");
  app.require_subcommand(0, 1);

  cli::CommonOptions common;
  app.add_flag("--json", common.json, "Machine-readable JSON output on stdout");
  std::vector<std::string> package_paths;
  app.add_option("--package-path", package_paths,
                 "Directory searched for package:// URIs of URDF meshes (repeatable; also COACTIVE_PACKAGE_PATH)");

  cli::SceneCommandOptions run_options;
  CLI::App* run = app.add_subcommand("run", "The main job: robot, scene, reachable goal and its clearances");
  run->add_option("--scene", run_options.scene_file,
                   "Scene file or built-in scene name (default: the built-in default scene)");
  run->add_option("--seed", run_options.seed, "Seed of every random choice")->check(kSeed)->capture_default_str();

  run->add_option("--count", run_options.count, "Candidate trajectories to sample")
      ->check(CLI::Range(1, 10000))
      ->capture_default_str();

  cli::SampleCommandOptions sample_options;
  CLI::App* sample = add_sample_command(app, sample_options);

  CLI::App* bench = app.add_subcommand("bench", "Speed measurements");
  bench->require_subcommand(1);
  cli::BenchSampleOptions bench_sample_options;
  CLI::App* bench_sample = bench->add_subcommand(
      "sample", "Plain RRTConnect against the diverse sampler: trajectories per second and their ratio");
  bench_sample->add_option("--scene", bench_sample_options.scenes, "Scenes (files or built-in names; repeatable)")
      ->capture_default_str();
  bench_sample->add_option("--count", bench_sample_options.count, "Trajectories per run")
      ->check(CLI::Range(1, 10000))
      ->capture_default_str();
  bench_sample->add_option("--repeat", bench_sample_options.repeat, "Runs per scene (the median is reported)")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  bench_sample->add_option("--seed", bench_sample_options.seed, "Seed of the first run")->check(kSeed)->capture_default_str();
  bench_sample->add_flag("--sampled-segments", bench_sample_options.sampled_segments,
                         "Both samplers' final check samples every segment instead of proving stretches free");
  bench_sample->add_flag("--no-level", bench_sample_options.no_level,
                         "The diverse sampler without level candidates (method (d)), to measure their cost");
  bench_sample->add_option("--level-focus-fraction", bench_sample_options.level_focus_fraction,
                           "The level attempts' share of focused samples (0: uniform, to measure their effect)")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();

  cli::BenchRestartOptions bench_restart_options;
  CLI::App* bench_restart = add_bench_restart_command(*bench, bench_restart_options);

  cli::BenchServeOptions bench_serve_options;
  CLI::App* bench_serve = add_bench_serve_command(*bench, bench_serve_options);

  cli::ServeCommandOptions serve_options;
  CLI::App* serve = add_serve_command(app, serve_options);

  cli::FeaturesCommandOptions features_options;
  CLI::App* features = app.add_subcommand("features", "Trajectory features phi = [phi_O; phi_E] of a trajectory set");
  features->add_option("--scene", features_options.scene_file, "Scene file or built-in scene name");
  features->add_option("--trajectories", features_options.trajectories_file, "Trajectory set (as written by sample)");
  features->add_option("--scaling", features_options.scaling_file,
                       "Apply this saved scaling (default: fit one on this set)");
  features->add_flag("--raw", features_options.raw, "Values before scaling");
  features->add_option("--out", features_options.out, "Write the JSON here (default: stdout)");
  features->add_option("--threads", features_options.threads, "Worker threads (0: all cores)")
      ->check(CLI::Range(0, 1024))
      ->capture_default_str();
  features->add_option("--edge-distance", features_options.edge_distance,
                       "Join a waypoint to an object closer than this (m) in phi_O")
      ->check(kFinitePositive)
      ->check(CLI::Range(0.0, 100.0))
      ->capture_default_str();
  features->add_option("--distance-cap", features_options.distance_cap, "Cap of the clearances (m)")
      ->check(kFinitePositive)
      ->check(CLI::Range(0.0, 100.0))
      ->capture_default_str();
  bool table_markdown = false;
  CLI::App* feature_table = features->add_subcommand("table", "One row per feature dimension");
  feature_table->add_flag("--markdown", table_markdown, "The table of docs/features.md");
  features->require_subcommand(0, 1);

  cli::EvalCommandOptions eval_options;
  CLI::App* eval = add_eval_command(app, eval_options);

  cli::EvalCommandOptions train_options;
  std::string train_out;
  double train_mmp_c = 1.0;
  CLI::App* train = app.add_subcommand(
      "train", "Train a model (any learner with weights) on a dataset's training scenarios, as eval's pretrained setting");
  train->add_option("--dataset", train_options.dataset, "Dataset directory (holding suite.json)")->required();
  train->add_option("--learner", train_options.learner,
                    "tpp, tpp-averaged, bayes, bayes-blocks, bayes-active, mmp-online or oracle-svm")
      ->check(CLI::IsMember({"tpp", "tpp-averaged", "bayes", "bayes-blocks", "bayes-active", "mmp-online", "oracle-svm"}))
      ->capture_default_str();
  train->add_option("--mmp-c", train_mmp_c, "MMP-online's regularisation C")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  train->add_option("--feedback", train_options.feedback,
                    "click-one-to-replace-top, click-one-from-5, approximate-argmax, approximate-argmax-robot, "
                    "waypoint-correction or mixed")
      ->check(CLI::IsMember({"click-one-to-replace-top", "click-one-from-5", "approximate-argmax",
                             "approximate-argmax-robot", "waypoint-correction", "mixed"}))
      ->capture_default_str();
  train->add_option("--features", train_options.features, "The features the model uses: paper or task-conditioned (docs/features.md)")
      ->check(CLI::IsMember({"paper", "task-conditioned"}))
      ->capture_default_str();
  train->add_option("--iterations", train_options.iterations, "Feedback rounds per task")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  train->add_option("--seed", train_options.seed, "Seed of every random choice")->check(kSeed)->capture_default_str();
  train->add_option("--out", train_out, "Model file to write")->required();

  cli::RankCommandOptions rank_options;
  CLI::App* rank = app.add_subcommand("rank", "Rank a scene's candidate trajectories with a saved model or a baseline");
  rank->add_option("--scene", rank_options.scene_file, "Scene file or built-in scene name")->required();
  rank->add_option("--trajectories", rank_options.trajectories_file, "Trajectory set (as written by sample)")->required();
  CLI::Option* rank_model =
      rank->add_option("--model", rank_options.model_file, "A model written by train or exported by the server");
  rank->add_option("--learner", rank_options.learner, "Without --model: manual or geometric")
      ->check(CLI::IsMember({"manual", "geometric"}))
      ->excludes(rank_model)
      ->capture_default_str();
  rank->add_option("--seed", rank_options.seed, "Seed of the tie-breaking")->check(kSeed)->capture_default_str();
  rank->add_option("--format", rank_options.format,
                   "ranking (ids and scores), or joint-trajectory / joint-trajectory-yaml: the candidates best first, "
                   "timed within the joint limits as ROS 2 JointTrajectory messages")
      ->check(CLI::IsMember({"ranking", "joint-trajectory", "joint-trajectory-yaml"}))
      ->capture_default_str();
  rank->add_option("--out", rank_options.out, "File for the timed formats (default: stdout)");
  add_timing_options(*rank, rank_options.timing);
  run->add_option("--model", run_options.model, "Rank the candidates with this model (default: the Manual ranking)");

  cli::ExplainCommandOptions explain_options;
  CLI::App* explain = app.add_subcommand("explain", "Why a saved model ranks one candidate above another, by feature group");
  explain->add_option("--scene", explain_options.scene_file, "Scene file or built-in scene name")->required();
  explain->add_option("--trajectories", explain_options.trajectories_file, "Trajectory set (as written by sample)")->required();
  explain->add_option("--model", explain_options.model_file, "A model written by train or exported by the server")->required();
  explain->add_option("--a", explain_options.a, "Id of the first trajectory")->required();
  explain->add_option("--b", explain_options.b, "Id of the second trajectory")->required();
  explain->add_option("--groups", explain_options.groups, "Reasons to print, strongest first")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();

  // The paper's experiments: the eval options plus where the results go.
  auto add_experiment_options = [&](CLI::App& command, cli::ExperimentCommandOptions& o) {
    command.add_option("--dataset", o.datasets, "Dataset directory (holding suite.json); report: repeatable")->required();
    command.add_option("--protocol", o.eval.protocol, "online (one reading of the paper's), held-out or fresh-pool (docs/protocol.md)")
        ->check(CLI::IsMember({"online", "held-out", "fresh-pool"}))
        ->capture_default_str();
    command.add_option("--iterations", o.eval.iterations,
                       "Feedback rounds per test scenario (online) or per task (held-out)")
        ->check(CLI::Range(1, 100000))
        ->capture_default_str();
    command.add_option("--seed", o.eval.seed, "Seed of every random choice")->check(kSeed)->capture_default_str();
    command.add_option("--seeds", o.eval.seeds, "Runs with seeds seed, seed+1, ...; results averaged")
        ->check(CLI::Range(1, 1000))
        ->capture_default_str();
    command.add_option("--user", o.eval.user,
                       "A simulated user as the judge instead of the labels: expert, h1, h2, g1..g5 (docs/expert.md), linear "
                       "or rules-N (docs/protocol.md)");
    command.add_option("--user-command", o.eval.user_command, "An external program as the user (docs/protocol.md)");
    command.add_option("--feedback-noise", o.eval.feedback_noise,
                       "Noise (Likert points) in the user's judgement when it chooses its feedback (docs/protocol.md)")
        ->check(kFiniteNonNegative)
        ->capture_default_str();
    command.add_option("--feedback-margin", o.eval.feedback_margin,
                       "The user's indifference (Likert points) when it compares a candidate with the top")
        ->check(kFiniteNonNegative)
        ->capture_default_str();
    command.add_option("--mmp-c", o.eval.mmp_c_grid, "MMP-online's grid of C values (picked in hindsight)")
        ->check(kFinitePositive)
        ->delimiter(',')
        ->capture_default_str();
    command.add_option("--threads", o.eval.threads, "Worker threads (0: all cores)")->check(CLI::Range(0, 1024));
    command.add_flag("--quiet", o.eval.quiet, "No progress bar");
  };
  cli::ExperimentCommandOptions experiment_options;
  CLI::App* experiment = app.add_subcommand("experiment", "One of the paper's experiments: JSON, SVG figures and Markdown");
  experiment->add_option("name", experiment_options.name, "carry-over, algorithms, generalization, feedback, oracle, regret, waypoint or noise")
      ->required()
      ->check(CLI::IsMember({"carry-over", "algorithms", "generalization", "feedback", "oracle", "regret", "waypoint", "noise"}));
  add_experiment_options(*experiment, experiment_options);
  experiment->add_option("--out", experiment_options.out, "Directory for <name>.json and the figures")->required();
  cli::ExperimentCommandOptions report_options;
  CLI::App* report = app.add_subcommand("report", "Every experiment on every dataset, as one Markdown document");
  add_experiment_options(*report, report_options);
  report->add_option("--out", report_options.out, "Markdown file to write (e.g. docs/results.md)")->required();
  report->add_option("--figures", report_options.figures, "Directory of the JSON and SVG files (default: results/ beside --out)");
  report->add_option("--carry-over-seeds", report_options.carry_over_seeds,
                     "Seeds of the carry-over experiment (the others take --seeds)")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  report->add_option("--discussion", report_options.discussion,
                     "A Markdown file appended after the tables (scripts/results.sh: docs/discussion.md)");

  cli::DatasetBuildCommandOptions dataset_options;
  CLI::App* dataset = app.add_subcommand("dataset", "Labelled datasets");
  dataset->require_subcommand(1);
  CLI::App* dataset_build =
      dataset->add_subcommand("build", "Sample candidates for every scenario of a suite, label them, write the dataset");
  dataset_build->add_option("--suite", dataset_options.suite, "household or grocery")->required();
  dataset_build->add_option("--out", dataset_options.out, "Dataset directory to write")->required();
  dataset_build->add_option("--seed", dataset_options.seed, "Seed of the scenes, the sampler and the labels")
      ->check(kSeed)
      ->capture_default_str();
  dataset_build->add_option("--candidates", dataset_options.candidates, "Candidates per scenario")
      ->check(CLI::Range(1, 10000))
      ->capture_default_str();
  dataset_build->add_option("--labeller", dataset_options.labeller, "The simulated user who labels (docs/expert.md)")
      ->capture_default_str();
  dataset_build->add_option("--tasks", dataset_options.tasks, "Only these task ids (comma separated)")->delimiter(',');
  dataset_build->add_option("--threads", dataset_options.threads, "Worker threads (0: all cores)")->check(CLI::Range(0, 1024));
  dataset_build->add_flag("--quiet", dataset_options.quiet, "No progress bar");
  std::string featurize_directory;
  CLI::App* dataset_featurize = dataset->add_subcommand(
      "featurize", "Compute the features of every candidate of a dataset and keep them beside it (NumPy .npy)");
  dataset_featurize->add_option("--dataset", featurize_directory, "Dataset directory (holding suite.json)")->required();

  CLI::App* scene = app.add_subcommand("scene", "Scene files");
  scene->require_subcommand(1);
  cli::SceneCommandOptions check_options;
  CLI::App* check = scene->add_subcommand("check", "Validate a scene; report goal reachability and clearances");
  check->add_option("file", check_options.scene_file, "Scene file")->required();
  check->add_option("--seed", check_options.seed, "Seed of the IK restarts")->check(kSeed)->capture_default_str();

  CLI::App* suite = app.add_subcommand("suite", "The benchmark suites (household, grocery): tasks and scenes");
  suite->require_subcommand(1);
  cli::SuiteCommandOptions suite_list_options;
  CLI::App* suite_list = suite->add_subcommand("list", "Tasks, categories, scenarios and splits of the suites");
  suite_list->add_option("--suite", suite_list_options.suite, "household or grocery (default: both)");
  suite_list->add_option("--seed", suite_list_options.seed, "Seed of the scene generation")
      ->check(kSeed)
      ->capture_default_str();
  cli::SuiteCommandOptions suite_scenes_options;
  CLI::App* suite_scenes =
      suite->add_subcommand("scenes", "Write every scene of a suite and its suite.json skeleton to a folder");
  suite_scenes->add_option("--suite", suite_scenes_options.suite, "household or grocery")->required();
  suite_scenes->add_option("--out", suite_scenes_options.out, "Folder to write to (created when missing)")->required();
  suite_scenes->add_option("--seed", suite_scenes_options.seed, "Seed of the scene generation")
      ->check(kSeed)
      ->capture_default_str();

  CLI::App* robot = app.add_subcommand("robot", "Robot models");
  robot->require_subcommand(1);
  cli::RobotSelection info_selection;
  CLI::App* info = robot->add_subcommand("info", "Chain, joints, limits and tool frame of a robot arm");
  add_robot_options(*info, info_selection);

  cli::RobotSelection fk_selection;
  std::string joint_values;
  CLI::App* fk = app.add_subcommand("fk", "Forward kinematics: the pose of every chain link");
  add_robot_options(*fk, fk_selection);
  fk->add_option("--q", joint_values, "Joint values, comma separated, one per chain joint (rad or m)")->required();

  for (CLI::App* command :
       {run, sample, bench_sample, bench_serve, bench_restart, serve, features, feature_table, eval, train, rank, explain, experiment, report,
        dataset_build, dataset_featurize, check,
        suite_list, suite_scenes, info, fk}) {
    command->add_flag("--json", common.json, "Machine-readable JSON output on stdout");
    command->add_option("--package-path", package_paths, "Directory searched for package:// URIs (repeatable)");
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // --json may be given and the parse still fail (on another argument): honour it.
    for (int i = 1; i < argc; ++i)
      if (std::string(argv[i]) == "--json") return cli::report_error(true, ExitCode::kBadInput, "", "", e.what());
    app.exit(e);
    return static_cast<int>(ExitCode::kBadInput);
  }
  // An empty --token or COACTIVE_TOKEN would read as "no token": serve knows it was given.
  serve_options.token_given = serve->count("--token") > 0 || std::getenv("COACTIVE_TOKEN") != nullptr;
  for (const auto& path : package_paths) common.package_paths.emplace_back(path);
  for (const auto& path : environment_package_paths()) common.package_paths.push_back(path);

  const auto dispatch = [&]() -> int {
    try {
      if (*check) return cli::run_scene_check(check_options, common);
      if (*sample) return cli::run_sample(sample_options, common);
      if (*bench_sample) return cli::run_bench_sample(bench_sample_options, common);
      if (*bench_serve) return cli::run_bench_serve(bench_serve_options, common);
      if (*bench_restart) return cli::run_bench_restart(bench_restart_options, common);
      if (*serve) return cli::run_serve(serve_options, common);
      if (*feature_table) return cli::run_feature_table(table_markdown, common);
      if (*eval) return cli::run_eval(eval_options, common);
      if (*experiment) {
        return cli::run_experiment_command(experiment_options, common);
      }
      if (*report) return cli::run_report(report_options, common);
      if (*dataset_build) return cli::run_dataset_build(dataset_options, common);
      if (*dataset_featurize) return cli::run_dataset_featurize(featurize_directory, common);
      if (*train) {
        train_options.mmp_c_grid = {train_mmp_c};
        return cli::run_train(train_options, train_out, common);
      }
      if (*rank) return cli::run_rank(rank_options, common);
      if (*explain) return cli::run_explain(explain_options, common);
      if (*features) {
        if (features_options.trajectories_file.empty())
          throw InputError("", "--trajectories", "features needs a trajectory set (and its scene, unless the set names a built-in one)");
        return cli::run_features(features_options, common);
      }
      if (*suite_list) return cli::run_suite_list(suite_list_options, common);
      if (*suite_scenes) return cli::run_suite_scenes(suite_scenes_options, common);
      if (*info) return cli::run_robot_info(info_selection, common);
      if (*fk) return cli::run_fk(fk_selection, joint_values, common);
      return cli::run_main_job(run_options, common);
    } catch (const InputError& e) {
      return cli::report_input_error(common.json, e);
    } catch (const std::exception& e) {
      return cli::report_error(common.json, ExitCode::kInternal, "", "", e.what());
    }
  };
  const int code = dispatch();
  // Output that could not be written (a full disk, a closed pipe) is a failure, not a success.
  std::cout.flush();
  if (!std::cout) {
    cli::report_error(common.json, ExitCode::kInternal, "", "", "cannot write the standard output");
    return code == 0 ? static_cast<int>(ExitCode::kInternal) : code;
  }
  return code;
}
