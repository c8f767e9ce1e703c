// The command line's registration (command_line.h): every command and its options, with
// CLI11's validators for them. It touches only CLI11 and the option structs of commands.h; the
// commands run in the files of their families, from main.cpp.
#include "command_line.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>

#include <CLI/CLI.hpp>

namespace coactive::cli {
namespace {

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

void add_robot_options(CLI::App& command, RobotSelection& selection) {
  command.add_option("--robot", selection.robot, "Robot: pr2, baxter, panda (built-in models) or the path of a URDF file")
      ->capture_default_str();
  command.add_option("--arm", selection.arm, "Arm whose chain is used: right or left")
      ->check(CLI::IsMember({"right", "left"}))
      ->capture_default_str();
  command.add_option("--chain", selection.chain, "Arm chain as BASE:TIP link names (default: the robot's preset)");
  command.add_option("--srdf", selection.srdf, "The robot's SRDF (MoveIt semantic description): group, allowed pairs, states");
  command.add_option("--group", selection.group, "SRDF planning group used as the arm chain (default: its only arm group)");
}

/// The timing of the candidates and the sampling of the timed formats (docs/planning.md).
void add_timing_options(CLI::App& command, TimeParameterizationOptions& timing) {
  command.add_option("--max-acceleration", timing.acceleration,
                     "Acceleration limit of the joints whose robot gives none (rad/s^2; a URDF cannot, a joint_limits.yaml can)")
      ->capture_default_str();
  command.add_option("--default-velocity", timing.default_velocity, "Velocity limit (rad/s) of a joint the URDF gives none")
      ->capture_default_str();
  command.add_option("--joint-speed", timing.joint_speed,
                     "Largest joint-space speed of the candidates (rad/s, norm of the joint velocities)")
      ->capture_default_str();
  command.add_option("--velocity-scale", timing.velocity_scale, "Share of the velocity limits used, in (0, 1]")
      ->capture_default_str();
  command.add_option("--acceleration-scale", timing.acceleration_scale, "Share of the acceleration limits used, in (0, 1]")
      ->capture_default_str();
  command.add_option("--sample-period", timing.sample_period, "Seconds between the timed formats' points")
      ->capture_default_str();
}

/// `coactive bench serve` and its options.
CLI::App* add_bench_serve_command(CLI::App& parent, BenchServeOptions& options) {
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

/// `coactive bench restart` and its options.
CLI::App* add_bench_restart_command(CLI::App& parent, BenchRestartOptions& options) {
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
CLI::App* add_serve_command(CLI::App& parent, ServeCommandOptions& options) {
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
  serve->add_option("--trusted-proxy", options.trusted_proxies,
                    "Address or range (10.0.0.0/8) of a reverse proxy in front of the server: its X-Forwarded-For "
                    "names the client that rate limits count, its X-Forwarded-Host the host (repeatable)");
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
  serve->add_option("--max-loaded-sessions", options.max_loaded_sessions,
                    "Sessions kept rebuilt in memory (beyond, the least recently used idle one is rebuilt on its next request)")
      ->check(CLI::Range(1, 10000000))
      ->capture_default_str();
  serve->add_flag("--rebuild-at-start", options.rebuild_at_start,
                  "Rebuild every stored session before serving (reports those that cannot be rebuilt at once); "
                  "by default each is rebuilt on its first request");
  serve->add_option("--request-deadline", options.request_deadline,
                    "Seconds a connection may take to deliver a request before it is closed")
      ->check(kFinitePositive)
      ->capture_default_str();
  return serve;
}

/// `coactive sample` and its options.
CLI::App* add_sample_command(CLI::App& app, SampleCommandOptions& options) {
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

/// `coactive eval` and its options.
CLI::App* add_eval_command(CLI::App& app, EvalCommandOptions& options) {
  CLI::App* eval = app.add_subcommand("eval", "Run the coactive loop on a labelled dataset; nDCG and regret per feedback");
  eval->add_option("--dataset", options.dataset, "Dataset directory (holding suite.json)")->required();
  eval->add_option("--learner", options.learner,
                   "tpp, tpp-averaged, bayes, bayes-blocks, bayes-active, bayes-kernel, mmp-online, oracle-svm, oracle-forest, "
                   "manual or geometric (docs/learning.md)")
      ->check(CLI::IsMember({"tpp", "tpp-averaged", "bayes", "bayes-blocks", "bayes-active", "bayes-kernel", "mmp-online",
                             "oracle-svm", "oracle-forest", "manual", "geometric"}))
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

/// `coactive run`, the main job, and its options.
CLI::App* add_run_command(CLI::App& app, SceneCommandOptions& options) {
  CLI::App* run = app.add_subcommand("run", "The main job: robot, scene, reachable goal and its clearances");
  run->add_option("--scene", options.scene_file,
                  "Scene file or built-in scene name (default: the built-in default scene)");
  run->add_option("--seed", options.seed, "Seed of every random choice")->check(kSeed)->capture_default_str();

  run->add_option("--count", options.count, "Candidate trajectories to sample")
      ->check(CLI::Range(1, 10000))
      ->capture_default_str();
  run->add_option("--model", options.model, "Rank the candidates with this model (default: the Manual ranking)");
  return run;
}

/// `coactive bench sample` and its options.
CLI::App* add_bench_sample_command(CLI::App& parent, BenchSampleOptions& options) {
  CLI::App* bench_sample = parent.add_subcommand(
      "sample", "Plain RRTConnect against the diverse sampler: trajectories per second and their ratio");
  bench_sample->add_option("--scene", options.scenes, "Scenes (files or built-in names; repeatable)")
      ->capture_default_str();
  bench_sample->add_option("--count", options.count, "Trajectories per run")
      ->check(CLI::Range(1, 10000))
      ->capture_default_str();
  bench_sample->add_option("--repeat", options.repeat, "Runs per scene (the median is reported)")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  bench_sample->add_option("--seed", options.seed, "Seed of the first run")->check(kSeed)->capture_default_str();
  bench_sample->add_flag("--sampled-segments", options.sampled_segments,
                         "Both samplers' final check samples every segment instead of proving stretches free");
  bench_sample->add_flag("--no-level", options.no_level,
                         "The diverse sampler without level candidates (method (d)), to measure their cost");
  bench_sample
      ->add_option("--level-focus-fraction", options.level_focus_fraction,
                   "The level attempts' share of focused samples (0: uniform, to measure their effect)")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  return bench_sample;
}

/// `coactive features` with its options, and `coactive features table` (`feature_table`).
CLI::App* add_features_command(CLI::App& app, FeaturesCommandOptions& options, bool& table_markdown,
                               CLI::App*& feature_table) {
  CLI::App* features = app.add_subcommand("features", "Trajectory features phi = [phi_O; phi_E] of a trajectory set");
  features->add_option("--scene", options.scene_file, "Scene file or built-in scene name");
  features->add_option("--trajectories", options.trajectories_file, "Trajectory set (as written by sample)");
  features->add_option("--scaling", options.scaling_file, "Apply this saved scaling (default: fit one on this set)");
  features->add_flag("--raw", options.raw, "Values before scaling");
  features->add_option("--out", options.out, "Write the JSON here (default: stdout)");
  features->add_option("--threads", options.threads, "Worker threads (0: all cores)")
      ->check(CLI::Range(0, 1024))
      ->capture_default_str();
  features
      ->add_option("--edge-distance", options.edge_distance,
                   "Join a waypoint to an object closer than this (m) in phi_O")
      ->check(kFinitePositive)
      ->check(CLI::Range(0.0, 100.0))
      ->capture_default_str();
  features->add_option("--distance-cap", options.distance_cap, "Cap of the clearances (m)")
      ->check(kFinitePositive)
      ->check(CLI::Range(0.0, 100.0))
      ->capture_default_str();
  feature_table = features->add_subcommand("table", "One row per feature dimension");
  feature_table->add_flag("--markdown", table_markdown, "The table of docs/features.md");
  features->require_subcommand(0, 1);
  return features;
}

/// `coactive train` and its options: the model file `out` and MMP-online's C, `mmp_c`.
CLI::App* add_train_command(CLI::App& app, EvalCommandOptions& options, std::string& out, double& mmp_c) {
  CLI::App* train = app.add_subcommand(
      "train",
      "Train a model (any learner with weights) on a dataset's training scenarios, as eval's pretrained setting");
  train->add_option("--dataset", options.dataset, "Dataset directory (holding suite.json)")->required();
  train
      ->add_option("--learner", options.learner,
                   "tpp, tpp-averaged, bayes, bayes-blocks, bayes-active, bayes-kernel, mmp-online, oracle-svm or oracle-forest")
      ->check(CLI::IsMember({"tpp", "tpp-averaged", "bayes", "bayes-blocks", "bayes-active", "bayes-kernel", "mmp-online",
                             "oracle-svm", "oracle-forest"}))
      ->capture_default_str();
  train->add_option("--mmp-c", mmp_c, "MMP-online's regularisation C")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  train
      ->add_option("--feedback", options.feedback,
                   "click-one-to-replace-top, click-one-from-5, approximate-argmax, approximate-argmax-robot, "
                   "waypoint-correction or mixed")
      ->check(CLI::IsMember({"click-one-to-replace-top", "click-one-from-5", "approximate-argmax",
                             "approximate-argmax-robot", "waypoint-correction", "mixed"}))
      ->capture_default_str();
  train
      ->add_option("--features", options.features,
                   "The features the model uses: paper or task-conditioned (docs/features.md)")
      ->check(CLI::IsMember({"paper", "task-conditioned"}))
      ->capture_default_str();
  train->add_option("--iterations", options.iterations, "Feedback rounds per task")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  train->add_option("--seed", options.seed, "Seed of every random choice")->check(kSeed)->capture_default_str();
  train->add_option("--out", out, "Model file to write")->required();
  return train;
}

/// `coactive rank` and its options.
CLI::App* add_rank_command(CLI::App& app, RankCommandOptions& options) {
  CLI::App* rank = app.add_subcommand("rank", "Rank a scene's candidate trajectories with a saved model or a baseline");
  rank->add_option("--scene", options.scene_file, "Scene file or built-in scene name")->required();
  rank->add_option("--trajectories", options.trajectories_file, "Trajectory set (as written by sample)")->required();
  CLI::Option* rank_model =
      rank->add_option("--model", options.model_file, "A model written by train or exported by the server");
  rank->add_option("--learner", options.learner, "Without --model: manual or geometric")
      ->check(CLI::IsMember({"manual", "geometric"}))
      ->excludes(rank_model)
      ->capture_default_str();
  rank->add_option("--seed", options.seed, "Seed of the tie-breaking")->check(kSeed)->capture_default_str();
  rank->add_option("--format", options.format,
                   "ranking (ids and scores), or joint-trajectory / joint-trajectory-yaml: the candidates best first, "
                   "timed within the joint limits as ROS 2 JointTrajectory messages")
      ->check(CLI::IsMember({"ranking", "joint-trajectory", "joint-trajectory-yaml"}))
      ->capture_default_str();
  rank->add_option("--out", options.out, "File for the timed formats (default: stdout)");
  add_timing_options(*rank, options.timing);
  return rank;
}

/// `coactive explain` and its options.
CLI::App* add_explain_command(CLI::App& app, ExplainCommandOptions& options) {
  CLI::App* explain =
      app.add_subcommand("explain", "Why a saved model ranks one candidate above another, by feature group");
  explain->add_option("--scene", options.scene_file, "Scene file or built-in scene name")->required();
  explain->add_option("--trajectories", options.trajectories_file, "Trajectory set (as written by sample)")->required();
  explain->add_option("--model", options.model_file, "A model written by train or exported by the server")->required();
  explain->add_option("--a", options.a, "Id of the first trajectory")->required();
  explain->add_option("--b", options.b, "Id of the second trajectory")->required();
  explain->add_option("--groups", options.groups, "Reasons to print, strongest first")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  return explain;
}

/// The paper's experiments: the eval options plus where the results go.
void add_experiment_options(CLI::App& command, ExperimentCommandOptions& o) {
  command.add_option("--dataset", o.datasets, "Dataset directory (holding suite.json); report: repeatable")->required();
  command
      .add_option("--protocol", o.eval.protocol,
                  "online (one reading of the paper's), held-out or fresh-pool (docs/protocol.md)")
      ->check(CLI::IsMember({"online", "held-out", "fresh-pool"}))
      ->capture_default_str();
  command
      .add_option("--iterations", o.eval.iterations,
                  "Feedback rounds per test scenario (online) or per task (held-out)")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  command.add_option("--seed", o.eval.seed, "Seed of every random choice")->check(kSeed)->capture_default_str();
  command.add_option("--seeds", o.eval.seeds, "Runs with seeds seed, seed+1, ...; results averaged")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  command.add_option(
      "--user", o.eval.user,
      "A simulated user as the judge instead of the labels: expert, h1, h2, g1..g5 (docs/expert.md), linear "
      "or rules-N (docs/protocol.md)");
  command.add_option("--user-command", o.eval.user_command, "An external program as the user (docs/protocol.md)");
  command
      .add_option("--feedback-noise", o.eval.feedback_noise,
                  "Noise (Likert points) in the user's judgement when it chooses its feedback (docs/protocol.md)")
      ->check(kFiniteNonNegative)
      ->capture_default_str();
  command
      .add_option("--feedback-margin", o.eval.feedback_margin,
                  "The user's indifference (Likert points) when it compares a candidate with the top")
      ->check(kFiniteNonNegative)
      ->capture_default_str();
  command.add_option("--mmp-c", o.eval.mmp_c_grid, "MMP-online's grid of C values (picked in hindsight)")
      ->check(kFinitePositive)
      ->delimiter(',')
      ->capture_default_str();
  command.add_option("--threads", o.eval.threads, "Worker threads (0: all cores)")->check(CLI::Range(0, 1024));
  command.add_flag("--quiet", o.eval.quiet, "No progress bar");
}

/// `coactive experiment NAME` and its options.
CLI::App* add_experiment_command(CLI::App& app, ExperimentCommandOptions& options) {
  CLI::App* experiment =
      app.add_subcommand("experiment", "One of the paper's experiments: JSON, SVG figures and Markdown");
  experiment
      ->add_option("name", options.name,
                   "carry-over, algorithms, generalization, feedback, oracle, regret, waypoint or noise")
      ->required()
      ->check(CLI::IsMember(
          {"carry-over", "algorithms", "generalization", "feedback", "oracle", "regret", "waypoint", "noise"}));
  add_experiment_options(*experiment, options);
  experiment->add_option("--out", options.out, "Directory for <name>.json and the figures")->required();
  return experiment;
}

/// `coactive report` and its options.
CLI::App* add_report_command(CLI::App& app, ExperimentCommandOptions& options) {
  CLI::App* report = app.add_subcommand("report", "Every experiment on every dataset, as one Markdown document");
  add_experiment_options(*report, options);
  report->add_option("--out", options.out, "Markdown file to write (e.g. docs/results.md)")->required();
  report->add_option("--figures", options.figures,
                     "Directory of the JSON and SVG files (default: results/ beside --out)");
  report
      ->add_option("--carry-over-seeds", options.carry_over_seeds,
                   "Seeds of the carry-over experiment (the others take --seeds)")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  report->add_option("--discussion", options.discussion,
                     "A Markdown file appended after the tables (scripts/results.sh: docs/discussion.md)");
  return report;
}

/// `coactive dataset build` and `coactive dataset featurize` with their options.
void add_dataset_commands(CLI::App& app, CommandLine& line) {
  CLI::App* dataset = app.add_subcommand("dataset", "Labelled datasets");
  dataset->require_subcommand(1);
  DatasetBuildCommandOptions& options = line.dataset_options;
  CLI::App* build = dataset->add_subcommand(
      "build", "Sample candidates for every scenario of a suite, label them, write the dataset");
  build->add_option("--suite", options.suite, "household or grocery")->required();
  build->add_option("--out", options.out, "Dataset directory to write")->required();
  build->add_option("--seed", options.seed, "Seed of the scenes, the sampler and the labels")
      ->check(kSeed)
      ->capture_default_str();
  build->add_option("--candidates", options.candidates, "Candidates per scenario")
      ->check(CLI::Range(1, 10000))
      ->capture_default_str();
  build->add_option("--labeller", options.labeller, "The simulated user who labels (docs/expert.md)")
      ->capture_default_str();
  build->add_option("--tasks", options.tasks, "Only these task ids (comma separated)")->delimiter(',');
  build->add_option("--threads", options.threads, "Worker threads (0: all cores)")->check(CLI::Range(0, 1024));
  build->add_flag("--quiet", options.quiet, "No progress bar");
  line.dataset_build = build;
  line.dataset_featurize = dataset->add_subcommand(
      "featurize", "Compute the features of every candidate of a dataset and keep them beside it (NumPy .npy)");
  line.dataset_featurize->add_option("--dataset", line.featurize_directory, "Dataset directory (holding suite.json)")
      ->required();
}

/// `coactive scene check`, `coactive suite list` and `coactive suite scenes` with their options.
void add_scene_and_suite_commands(CLI::App& app, CommandLine& line) {
  CLI::App* scene = app.add_subcommand("scene", "Scene files");
  scene->require_subcommand(1);
  line.check = scene->add_subcommand("check", "Validate a scene; report goal reachability and clearances");
  line.check->add_option("file", line.check_options.scene_file, "Scene file")->required();
  line.check->add_option("--seed", line.check_options.seed, "Seed of the IK restarts")
      ->check(kSeed)
      ->capture_default_str();

  CLI::App* suite = app.add_subcommand("suite", "The benchmark suites (household, grocery): tasks and scenes");
  suite->require_subcommand(1);
  line.suite_list = suite->add_subcommand("list", "Tasks, categories, scenarios and splits of the suites");
  line.suite_list->add_option("--suite", line.suite_list_options.suite, "household or grocery (default: both)");
  line.suite_list->add_option("--seed", line.suite_list_options.seed, "Seed of the scene generation")
      ->check(kSeed)
      ->capture_default_str();
  line.suite_scenes =
      suite->add_subcommand("scenes", "Write every scene of a suite and its suite.json skeleton to a folder");
  line.suite_scenes->add_option("--suite", line.suite_scenes_options.suite, "household or grocery")->required();
  line.suite_scenes->add_option("--out", line.suite_scenes_options.out, "Folder to write to (created when missing)")
      ->required();
  line.suite_scenes->add_option("--seed", line.suite_scenes_options.seed, "Seed of the scene generation")
      ->check(kSeed)
      ->capture_default_str();
}

/// `coactive robot info` and `coactive fk` with their options.
void add_robot_commands(CLI::App& app, CommandLine& line) {
  CLI::App* robot = app.add_subcommand("robot", "Robot models");
  robot->require_subcommand(1);
  line.info = robot->add_subcommand("info", "Chain, joints, limits and tool frame of a robot arm");
  add_robot_options(*line.info, line.info_selection);

  line.fk = app.add_subcommand("fk", "Forward kinematics: the pose of every chain link");
  add_robot_options(*line.fk, line.fk_selection);
  line.fk->add_option("--q", line.joint_values, "Joint values, comma separated, one per chain joint (rad or m)")
      ->required();
}

}  // namespace

void add_commands(CLI::App& app, CommandLine& line) {
  app.add_flag("--json", line.common.json, "Machine-readable JSON output on stdout");
  app.add_option("--package-path", line.package_paths,
                 "Directory searched for package:// URIs of URDF meshes (repeatable; also COACTIVE_PACKAGE_PATH)");
  line.run = add_run_command(app, line.run_options);
  line.sample = add_sample_command(app, line.sample_options);
  CLI::App* bench = app.add_subcommand("bench", "Speed measurements");
  bench->require_subcommand(1);
  line.bench_sample = add_bench_sample_command(*bench, line.bench_sample_options);
  line.bench_restart = add_bench_restart_command(*bench, line.bench_restart_options);
  line.bench_serve = add_bench_serve_command(*bench, line.bench_serve_options);
  line.bench_load = add_bench_load_command(*bench, line.bench_load_options);
  line.serve = add_serve_command(app, line.serve_options);
  line.features = add_features_command(app, line.features_options, line.table_markdown, line.feature_table);
  line.eval = add_eval_command(app, line.eval_options);
  line.train = add_train_command(app, line.train_options, line.train_out, line.train_mmp_c);
  line.rank = add_rank_command(app, line.rank_options);
  line.explain = add_explain_command(app, line.explain_options);
  line.experiment = add_experiment_command(app, line.experiment_options);
  line.report = add_report_command(app, line.report_options);
  add_dataset_commands(app, line);
  add_scene_and_suite_commands(app, line);
  add_robot_commands(app, line);

  // Every command also takes the common options.
  for (CLI::App* command : {line.run,
                            line.sample,
                            line.bench_sample,
                            line.bench_serve,
                            line.bench_load,
                            line.bench_restart,
                            line.serve,
                            line.features,
                            line.feature_table,
                            line.eval,
                            line.train,
                            line.rank,
                            line.explain,
                            line.experiment,
                            line.report,
                            line.dataset_build,
                            line.dataset_featurize,
                            line.check,
                            line.suite_list,
                            line.suite_scenes,
                            line.info,
                            line.fk}) {
    command->add_flag("--json", line.common.json, "Machine-readable JSON output on stdout");
    command->add_option("--package-path", line.package_paths, "Directory searched for package:// URIs (repeatable)");
  }
}

}  // namespace coactive::cli
