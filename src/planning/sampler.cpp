// The diverse sampler's rounds of attempts (sample_trajectories, docs/planning.md): options,
// the task's start and goals, attempts in parallel with deterministic acceptance, duplicates
// and diversity; the final validity check of a trajectory; the plain RRTConnect and Geometric
// baselines. One attempt is in sampler_attempt.cpp, corrections in waypoint_correction.cpp.
#include "sampler_parts.h"

namespace coactive {

using namespace sampler_detail;

namespace {

/// Start and goal checks shared by both entry points; returns false with the report filled in.
bool prepare(const CollisionWorld& world, const Eigen::VectorXd& start, const SamplerOptions& options,
             std::vector<Eigen::VectorXd>& goals, SampleReport& report) {
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  CollisionWorkspace workspace = world.make_workspace();
  if (!world.is_valid(start, workspace)) {
    report.status = SampleStatus::kStartInvalid;
    report.message = "the start configuration is in collision or outside the joint limits";
    return false;
  }
  IkSolver solver(world.robot());
  IkOptions ik;
  ik.seed = derive_seed(options.seed, 0x60a1);
  ik.initial_guess = start;
  ik.max_attempts = static_cast<int>(std::max<std::size_t>(60, 12 * options.goal_configurations));
  goals = solver.solve_many(world.goal_tool_pose(), std::max<std::size_t>(1, options.goal_configurations), 0.2, ik,
                            [&](const Eigen::VectorXd& q) { return world.is_valid(q, workspace); });
  // Continuous joints of each goal: the value nearest the start's (see make_context).
  for (Eigen::VectorXd& goal : goals)
    for (std::size_t j = 0; j < world.robot().dof(); ++j)
      if (world.robot().joints()[j].continuous()) {
        const auto i = static_cast<Eigen::Index>(j);
        double delta = std::remainder(goal[i] - start[i], 2 * std::numbers::pi);
        if (delta >= std::numbers::pi) delta -= 2 * std::numbers::pi;
        goal[i] = start[i] + delta;
      }
  // Distinct by at least 0.2 rad once unwrapped (solve_many compared wrapped angles).
  std::vector<Eigen::VectorXd> distinct;
  for (const Eigen::VectorXd& goal : goals) {
    bool far = true;
    for (const Eigen::VectorXd& other : distinct) far = far && (goal - other).cwiseAbs().maxCoeff() >= 0.2;
    if (far) distinct.push_back(goal);
  }
  goals = std::move(distinct);
  report.goal_configurations = goals.size();
  if (goals.empty()) {
    report.status = SampleStatus::kGoalUnreachable;
    report.message = "no collision-free configuration reaches the goal pose (" + std::to_string(ik.max_attempts) +
                     " IK attempts)";
    return false;
  }
  return true;
}

/// The start of every entry point: options checked, start and goals prepared, deadline set.
struct RunSetup {
  Clock::time_point started;
  Clock::time_point deadline;
  std::vector<Eigen::VectorXd> goals;
};

std::optional<RunSetup> begin_run(const CollisionWorld& world, const Eigen::VectorXd& start, const SamplerOptions& options,
                                  SampleReport& report) {
  check_options(options);
  check_timing_options(world.robot(), options.timing);
  RunSetup setup;
  setup.started = Clock::now();
  if (!prepare(world, start, options, setup.goals, report)) return std::nullopt;
  setup.deadline =
      setup.started + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(options.time_budget));
  return setup;
}

double seconds_since(Clock::time_point started) { return std::chrono::duration<double>(Clock::now() - started).count(); }

/// The accepted candidates timed (time_trajectory), in parallel: each alone, so the result does
/// not depend on the thread count.
void time_candidates(const CollisionWorld& world, const SamplerOptions& options, tbb::task_arena& arena,
                     std::vector<Trajectory>& trajectories) {
  arena.execute([&] {
    tbb::parallel_for(std::size_t{0}, trajectories.size(),
                      [&](std::size_t i) { time_trajectory(trajectories[i], world.robot(), options.timing); });
  });
}

/// Counts a finished attempt in the report; true when it produced a usable trajectory.
bool tally(SampleReport& report, const Attempt& attempt) {
  report.time_budget_hit = report.time_budget_hit || attempt.timed_out;
  switch (attempt.outcome) {
    case Attempt::Outcome::kNoPath: ++report.planner_failures; return false;
    case Attempt::Outcome::kInvalid: ++report.invalid; return false;
    case Attempt::Outcome::kDuplicate: ++report.duplicates; return false;
    case Attempt::Outcome::kPlanned: return true;
  }
  return false;
}

/// Method (d) takes the attempts where floor(i x fraction) steps up: exactly that fraction of
/// any run of attempts, spread evenly, whatever the round size and thread count.
bool is_level_attempt(std::size_t index, double fraction) {
  const auto i = static_cast<double>(index);
  return std::floor((i + 1.0) * fraction) > std::floor(i * fraction);
}

std::size_t thread_count(const SamplerOptions& options) {
  return options.threads > 0 ? options.threads : static_cast<std::size_t>(tbb::info::default_concurrency());
}

}  // namespace


const char* sample_status_name(SampleStatus status) {
  switch (status) {
    case SampleStatus::kComplete: return "complete";
    case SampleStatus::kPartial: return "partial";
    case SampleStatus::kStartInvalid: return "start-invalid";
    case SampleStatus::kGoalUnreachable: return "goal-unreachable";
    case SampleStatus::kNoPath: return "no-path";
  }
  return "?";
}

bool trajectory_is_valid(const CollisionWorld& world, const Trajectory& trajectory, const SegmentResolution& resolution,
                         std::string* why) {
  CollisionWorkspace workspace = world.make_workspace();
  const auto& w = trajectory.waypoints;
  auto waypoint_invalid = [&](std::size_t i) {
    if (world.is_valid(w[i].q, workspace)) return false;
    if (why) *why = "waypoint " + std::to_string(i) + " is in collision or outside the limits";
    return true;
  };
  // The farthest a point of the held object lies from its frame origin (sampled check).
  const Eigen::AlignedBox3d held = world_bounds(world.scene().manipulated.shape, Pose::Identity());
  const double held_radius = held.isEmpty() ? 0.0 : held.min().cwiseAbs().cwiseMax(held.max().cwiseAbs()).norm();
  constexpr double kHandMargin = 0.1;  // fingers and palm beyond the tool frame
  // Segment i-1 to i at the spacing of `resolution`, its ends already valid.
  auto sampled_segment_free = [&](std::size_t i) {
    const Eigen::VectorXd step = w[i].q - w[i - 1].q;
    // Motion between the segment's ends of the held object (its farthest point: translation
    // plus rotation times its radius), the hand (tool frame plus 10 cm) and the wrist and elbow.
    const Waypoint& a = w[i - 1];
    const Waypoint& b = w[i];
    const double object_turn = rotation_distance(a.object.linear(), b.object.linear());
    const double tool_turn = rotation_distance(a.tool.linear(), b.tool.linear());
    const double motion = std::max({(b.object.translation() - a.object.translation()).norm() + object_turn * held_radius,
                                    (b.tool.translation() - a.tool.translation()).norm() + tool_turn * kHandMargin,
                                    (b.wrist - a.wrist).norm(), (b.elbow - a.elbow).norm()});
    const int pieces = static_cast<int>(std::max(std::ceil(step.cwiseAbs().maxCoeff() / resolution.joint),
                                                 std::ceil(motion / resolution.cartesian)));
    for (int k = 1; k < pieces; ++k)
      if (!world.is_valid(w[i - 1].q + (static_cast<double>(k) / pieces) * step, workspace)) return false;
    return true;
  };
  // The certified check tests a segment's ends itself; the sampled one before its interior.
  if (!w.empty() && (w.size() == 1 || !resolution.certified) && waypoint_invalid(0)) return false;
  for (std::size_t i = 1; i < w.size(); ++i) {
    bool free = false;
    if (resolution.certified) {
      free = world.segment_is_valid(w[i - 1].q, w[i].q, resolution.joint, resolution.cartesian, workspace);
      if (!free && (waypoint_invalid(i - 1) || waypoint_invalid(i))) return false;
    } else {
      if (waypoint_invalid(i)) return false;
      free = sampled_segment_free(i);
    }
    if (!free) {
      if (why) *why = "segment " + std::to_string(i - 1) + "-" + std::to_string(i) + " is in collision";
      return false;
    }
  }
  return true;
}

SampleReport sample_trajectories(const CollisionWorld& world, const Eigen::VectorXd& start, const SamplerOptions& options,
                                 const SampleProgress& progress) {
  SampleReport report;
  const auto setup = begin_run(world, start, options, report);
  if (!setup) return report;
  const auto& goals = setup->goals;
  const auto run_deadline = setup->deadline;
  const std::size_t max_attempts = options.max_attempts > 0 ? options.max_attempts : 8 * options.count;
  const std::size_t round_size = std::max<std::size_t>(1, options.round_size);
  const std::size_t threads = thread_count(options);
  tbb::global_control parallelism(tbb::global_control::max_allowed_parallelism, threads);
  tbb::task_arena arena(static_cast<int>(threads));
  std::vector<Trajectory> accepted;
  accepted.reserve(options.count);
  std::vector<Trajectory> direct;  // per goal configuration: the straight path from the start (method (c))
  if (options.diversity.block_waypoints)
    for (const Eigen::VectorXd& goal : goals)
      direct.push_back(untimed_trajectory(world, resample_path({start, goal}, options.waypoints)));
  if (progress) progress(0, options.count);
  while (accepted.size() < options.count && report.attempts < max_attempts) {
    if (Clock::now() > run_deadline) {
      report.time_budget_hit = true;
      break;
    }
    const std::size_t first = report.attempts;
    const std::size_t n = std::min(round_size, max_attempts - first);
    // Every attempt of the round sees the trajectories accepted before the round. The round
    // runs in waves of at most as many attempts as are still wanted, so that the attempts
    // after the count is reached are not run; a wave's results are the same as in a whole
    // round (the waves depend on the count alone, not on the thread count).
    const std::size_t visible = accepted.size();
    std::vector<int> round_taken(direct.size(), -1);
    for (std::size_t g = 0; g < direct.size(); ++g)
      for (std::size_t i = 0; i < visible && round_taken[g] < 0; ++i)
        if (object_path_distance(direct[g], accepted[i]) < options.diversity.min_separation)
          round_taken[g] = static_cast<int>(i);
    std::size_t next = 0;
    while (next < n && accepted.size() < options.count) {
      const std::size_t wave = std::min(n - next, options.count - accepted.size());
      std::vector<Attempt> results(wave);
      const RoundView view{std::span<const Trajectory>(accepted.data(), visible), direct, round_taken};
      arena.execute([&] {
        tbb::parallel_for(std::size_t{0}, wave, [&](std::size_t k) {
          const std::size_t index = first + next + k;
          AttemptSpec spec;
          spec.seed = derive_seed(options.seed, index);
          spec.planner = options.planner;
          spec.level = options.diversity.level && is_level_attempt(index, options.diversity.level_fraction);
          results[k] = run_attempt(world, start, goals, view, options, spec, run_deadline);
        });
      });
      next += wave;
      report.attempts += wave;
      for (std::size_t k = 0; k < wave; ++k) {
        Attempt& attempt = results[k];
        if (!tally(report, attempt)) continue;
        // The attempt has been compared with the trajectories its round saw; the rest are the
        // round's own.
        bool distinct = true;
        for (std::size_t i = visible; i < accepted.size() && distinct; ++i)
          distinct = object_path_distance(attempt.trajectory, accepted[i]) >= options.diversity.min_separation;
        if (!distinct) {
          ++report.duplicates;
          continue;
        }
        std::ostringstream id;
        id << "c" << (accepted.size() < 10 ? "0" : "") << accepted.size();
        attempt.trajectory.id = id.str();
        accepted.push_back(std::move(attempt.trajectory));
        if (progress) progress(accepted.size(), options.count);
      }
    }
  }
  report.trajectories = std::move(accepted);
  time_candidates(world, options, arena, report.trajectories);
  report.seconds = seconds_since(setup->started);
  if (report.trajectories.size() == options.count) {
    report.status = SampleStatus::kComplete;
  } else {
    report.status = report.trajectories.empty() ? SampleStatus::kNoPath : SampleStatus::kPartial;
    std::ostringstream message;
    message << "found " << report.trajectories.size() << " of " << options.count << " distinct trajectories in "
            << report.attempts << " attempts (" << report.planner_failures << " without a path, " << report.duplicates
            << " near-duplicates, " << report.invalid << " invalid after smoothing"
            << (report.time_budget_hit ? ", a time cap was reached" : "") << ")";
    report.message = message.str();
  }
  return report;
}

SampleReport plain_rrtconnect_trajectories(const CollisionWorld& world, const Eigen::VectorXd& start,
                                          const SamplerOptions& options, std::size_t solves) {
  SampleReport report;
  const auto setup = begin_run(world, start, options, report);
  if (!setup) return report;
  for (std::size_t k = 0; k < solves; ++k) {
    AttemptSpec spec;
    spec.seed = derive_seed(options.seed ^ 0x91a1dULL, k);
    spec.planner = "rrtconnect";
    spec.diversity = false;
    Attempt attempt = run_attempt(world, start, setup->goals, {}, options, spec, setup->deadline);
    ++report.attempts;
    if (!tally(report, attempt)) continue;
    attempt.trajectory.id = "p" + std::to_string(k);
    report.trajectories.push_back(std::move(attempt.trajectory));
  }
  for (Trajectory& trajectory : report.trajectories) time_trajectory(trajectory, world.robot(), options.timing);
  report.seconds = seconds_since(setup->started);
  report.status = report.trajectories.size() == solves ? SampleStatus::kComplete
                  : report.trajectories.empty()        ? SampleStatus::kNoPath
                                                       : SampleStatus::kPartial;
  return report;
}

SampleReport geometric_trajectory(const CollisionWorld& world, const Eigen::VectorXd& start, const SamplerOptions& options) {
  SampleReport report;
  const auto setup = begin_run(world, start, options, report);
  if (!setup) return report;
  constexpr std::size_t kSolves = 8;
  std::vector<Attempt> results(kSolves);
  const std::size_t threads = thread_count(options);
  tbb::global_control parallelism(tbb::global_control::max_allowed_parallelism, threads);
  tbb::task_arena arena(static_cast<int>(threads));
  arena.execute([&] {
    tbb::parallel_for(std::size_t{0}, kSolves, [&](std::size_t k) {
      AttemptSpec spec;
      spec.seed = derive_seed(options.seed ^ 0x9e0e7a1cULL, k);
      spec.planner = "rrtconnect";
      spec.diversity = false;
      spec.full_simplify = true;
      spec.only_goal = k;  // the solves cycle through the goal configurations
      results[k] = run_attempt(world, start, setup->goals, {}, options, spec, setup->deadline);
    });
  });
  report.attempts = kSolves;
  std::optional<std::size_t> best;
  for (std::size_t k = 0; k < kSolves; ++k) {
    if (!tally(report, results[k])) continue;
    if (!best || results[k].trajectory.joint_length < results[*best].trajectory.joint_length) best = k;
  }
  report.seconds = seconds_since(setup->started);
  if (!best) {
    report.status = SampleStatus::kNoPath;
    report.message = "no RRTConnect solve found a path in " + std::to_string(kSolves) + " attempts";
    return report;
  }
  Trajectory trajectory = std::move(results[*best].trajectory);
  trajectory.id = "geometric";
  trajectory.method = "geometric";
  trajectory.diversity = {{"solves", kSolves}, {"chosen", *best}};
  time_trajectory(trajectory, world.robot(), options.timing);
  report.trajectories.push_back(std::move(trajectory));
  report.status = SampleStatus::kComplete;
  return report;
}

}  // namespace coactive
