// One attempt of the diverse sampler (docs/planning.md): the attempt's diversity method
// (goal bias, random virtual obstacles, blocked waypoints of earlier candidates, level
// candidates), the planner call, smoothing, resampling and the final check.
#include "sampler_parts.h"

namespace coactive::sampler_detail {

namespace {

/// The landmark points (held object, tool, wrist, elbow) at the start and every goal
/// configuration, in that order; the first is the held object at the start.
std::vector<Eigen::Vector3d> endpoint_landmarks(const CollisionWorld& world, const Eigen::VectorXd& start,
                                                const std::vector<Eigen::VectorXd>& goals) {
  std::vector<Eigen::Vector3d> endpoint_points;
  const RobotModel& robot = world.robot();
  std::vector<Pose> frames;
  std::vector<const Eigen::VectorXd*> endpoints = {&start};
  for (const auto& g : goals) endpoints.push_back(&g);
  for (const Eigen::VectorXd* q : endpoints) {
    robot.forward_kinematics(*q, frames);
    endpoint_points.push_back(world.held_pose(frames.back()).translation());
    endpoint_points.push_back(frames.back().translation());
    endpoint_points.push_back(frames[robot.wrist_frame()].translation());
    endpoint_points.push_back(frames[robot.elbow_frame()].translation());
  }
  return endpoint_points;
}

/// Methods (b) and (c): the attempt's virtual spheres as they are placed. Spheres must leave
/// the start and every goal configuration valid: they keep 5 cm clear of the landmark points
/// at those configurations.
struct VirtualObstacles {
  Rng& rng;
  const DiversityOptions& div;
  std::vector<Eigen::Vector3d> endpoint_points;
  std::vector<VirtualSphere> spheres;

  bool clear_of_endpoints(const Eigen::Vector3d& c, double r) const {
    for (const auto& p : endpoint_points)
      if ((c - p).norm() < r + 0.05) return false;
    return true;
  }
  // Method (c)'s sphere: on the held object's position at a random waypoint of the middle 60%
  // of `waypoints`, radius drawn, kept clear of the endpoints. Its waypoint and radius, or
  // nothing when it would come too close to them.
  std::optional<std::pair<std::size_t, double>> block_waypoint(const std::vector<Waypoint>& waypoints) {
    const std::size_t lo = waypoints.size() / 5, hi = std::max(lo + 1, 4 * waypoints.size() / 5);
    const std::size_t index = lo + static_cast<std::size_t>(rng() % (hi - lo));
    const Eigen::Vector3d c = waypoints[index].object.translation();
    const double r = uniform(rng, div.obstacle_radius_min, div.obstacle_radius_max);
    if (!clear_of_endpoints(c, r)) return std::nullopt;
    spheres.push_back({c, r});
    return std::pair{index, r};
  }
};

/// Method (b): random spheres in the box around the held object's start and goal positions
/// (0.25 m wider), clear of the endpoints and the scene objects' bounds.
void place_random_obstacles(VirtualObstacles& obstacles, const CollisionWorld& world, nlohmann::json& record) {
  Rng& rng = obstacles.rng;
  const DiversityOptions& div = obstacles.div;
  const Eigen::Vector3d start_object = obstacles.endpoint_points[0];
  const Eigen::Vector3d goal_object = world.scene().manipulated.goal.translation();
  Eigen::AlignedBox3d region(start_object.cwiseMin(goal_object), start_object.cwiseMax(goal_object));
  region.min() -= Eigen::Vector3d::Constant(0.25);
  region.max() += Eigen::Vector3d::Constant(0.25);
  const int wanted = 1 + static_cast<int>(rng() % static_cast<std::uint64_t>(div.random_obstacles_max));
  nlohmann::json placed = nlohmann::json::array();
  for (int tries = 0; tries < 20 * wanted && static_cast<int>(placed.size()) < wanted; ++tries) {
    const double r = uniform(rng, div.obstacle_radius_min, div.obstacle_radius_max);
    Eigen::Vector3d c;
    for (int k = 0; k < 3; ++k) c[k] = uniform(rng, region.min()[k], region.max()[k]);
    bool free = obstacles.clear_of_endpoints(c, r);
    for (std::size_t i = 0; free && i < world.scene().objects.size(); ++i)
      free = world.object_bounds(i).exteriorDistance(c) > r;
    if (!free) continue;
    obstacles.spheres.push_back({c, r});
    placed.push_back({c.x(), c.y(), c.z(), r});
  }
  if (!placed.empty()) record["random_obstacles"] = placed;
}

/// Method (c): spheres on waypoints of trajectories accepted in earlier rounds.
void block_accepted_waypoints(VirtualObstacles& obstacles, std::span<const Trajectory> accepted,
                              nlohmann::json& record) {
  Rng& rng = obstacles.rng;
  const int wanted = 1 + static_cast<int>(rng() % static_cast<std::uint64_t>(obstacles.div.blocked_waypoints_max));
  nlohmann::json blocked = nlohmann::json::array();
  for (int tries = 0; tries < 10 * wanted && static_cast<int>(blocked.size()) < wanted; ++tries) {
    const std::size_t which = static_cast<std::size_t>(rng() % accepted.size());
    if (const auto placed = obstacles.block_waypoint(accepted[which].waypoints))
      blocked.push_back({{"trajectory", accepted[which].id}, {"waypoint", placed->first}, {"radius", placed->second}});
  }
  if (!blocked.empty()) record["blocked_waypoints"] = blocked;
}

/// The goal configurations an attempt plans to: the first `count` of `order`.
struct GoalChoice {
  std::vector<std::size_t> order;
  std::size_t count = 0;
};

/// Goals: a random non-empty subset of the goal configurations adds diversity at the end.
GoalChoice choose_goals(std::size_t goal_total, const AttemptSpec& spec, Rng& rng) {
  GoalChoice choice;
  choice.order.resize(goal_total);
  for (std::size_t i = 0; i < goal_total; ++i) choice.order[i] = i;
  choice.count = goal_total;
  if (spec.only_goal) {
    choice.order = {*spec.only_goal % goal_total};
    choice.count = 1;
  } else if (spec.diversity) {
    for (std::size_t i = choice.order.size(); i > 1; --i) std::swap(choice.order[i - 1], choice.order[rng() % i]);
    choice.count = 1 + static_cast<std::size_t>(rng() % goal_total);
  }
  return choice;
}

/// The straight path to a goal is where smoothing ends whenever the attempt's spheres leave it
/// open: once a trajectory near it is accepted, block it (a sphere on its object position at
/// a waypoint in its middle 60%), or the attempt ends as that trajectory's near-duplicate.
void block_straight_paths(VirtualObstacles& obstacles, const RoundView& view, const GoalChoice& goals,
                          nlohmann::json& record) {
  nlohmann::json blocked = record.value("blocked_waypoints", nlohmann::json::array());
  for (std::size_t i = 0; i < goals.count; ++i) {
    const std::size_t g = goals.order[i];
    if (view.direct_taken[g] < 0) continue;
    const auto& waypoints = view.direct[g].waypoints;
    auto open = [&] {
      for (const Waypoint& w : waypoints) {
        const Eigen::Vector3d points[] = {w.object.translation(), w.tool.translation(), w.wrist, w.elbow};
        if (inside_any(obstacles.spheres, points)) return false;
      }
      return true;
    };
    for (int tries = 0; tries < 10 && open(); ++tries)
      if (const auto placed = obstacles.block_waypoint(waypoints))
        blocked.push_back({{"trajectory", view.accepted[static_cast<std::size_t>(view.direct_taken[g])].id},
                           {"straight_to_goal", g},
                           {"waypoint", placed->first},
                           {"radius", placed->second}});
  }
  if (!blocked.empty()) record["blocked_waypoints"] = blocked;
}

/// (d) level candidates: the band is the tolerance less a 10% margin for what the planner's
/// 0.08 rad checks miss between states (the output is checked against the full tolerance).
/// None when the start is tilted beyond the tolerance.
std::optional<LevelBand> level_band(const CollisionWorld& world, const Eigen::VectorXd& start,
                                    const DiversityOptions& div, nlohmann::json& record) {
  const Eigen::Vector3d up = world.scene().manipulated.goal.linear().col(2);
  const double start_tilt = held_tilt(world, world.robot().tool_pose(start), up);
  if (start_tilt > div.level_tolerance) {
    record["level"] = {{"skipped", "the start is tilted beyond the tolerance"},
                       {"start_tilt", start_tilt},
                       {"tolerance", div.level_tolerance}};
    return std::nullopt;
  }
  record["level"] = {{"tolerance", div.level_tolerance}};
  return LevelBand{up, std::max(start_tilt, 0.9 * div.level_tolerance)};
}

/// A level attempt draws most of its samples near the straight paths to its goals before
/// pulling them into the band (on the default scene this halves its validity checks,
/// docs/benchmarks.md).
std::shared_ptr<Focus> level_focus(const Eigen::VectorXd& start, const std::vector<Eigen::VectorXd>& goals,
                                   const GoalChoice& choice, const DiversityOptions& div) {
  auto focus = std::make_shared<Focus>();
  focus->start = start;
  for (std::size_t i = 0; i < choice.count; ++i) focus->goals.push_back(goals[choice.order[i]]);
  focus->fraction = div.level_focus_fraction;
  focus->sigma = div.level_focus_sigma;
  return focus;
}

/// The planning problem: from the start to any of the chosen goals.
std::shared_ptr<ob::ProblemDefinition> make_problem(const PlanningContext& context, const Eigen::VectorXd& start,
                                                    const std::vector<Eigen::VectorXd>& goals,
                                                    const GoalChoice& choice) {
  auto pdef = std::make_shared<ob::ProblemDefinition>(context.si);
  {
    ob::ScopedState<> state(context.space);
    to_state(start, state.get());
    pdef->addStartState(state);
  }
  auto goal = std::make_shared<ob::GoalStates>(context.si);
  for (std::size_t i = 0; i < choice.count; ++i) {
    ob::ScopedState<> state(context.space);
    to_state(goals[choice.order[i]], state.get());
    goal->addState(state);
  }
  pdef->setGoal(goal);
  return pdef;
}

/// The attempt's planner, seeded, with method (a)'s random goal bias (RRT) or range
/// (RRTConnect) when diversity asks for it.
ob::PlannerPtr make_planner(const PlanningContext& context, const std::shared_ptr<ob::ProblemDefinition>& pdef,
                            const AttemptSpec& spec, const DiversityOptions& div, Rng& rng, nlohmann::json& record) {
  const std::uint32_t planner_seed = seed32(rng);
  if (spec.planner == "rrt") {
    auto rrt = std::make_shared<SeededRRT>(context.si, planner_seed);
    rrt->setProblemDefinition(pdef);
    rrt->setup();
    if (spec.diversity && div.random_goal_bias) {
      const double bias = uniform(rng, div.goal_bias_min, div.goal_bias_max);
      rrt->setGoalBias(bias);
      record["goal_bias"] = bias;
    }
    return rrt;
  }
  auto connect = std::make_shared<SeededRRTConnect>(context.si, planner_seed);
  connect->setProblemDefinition(pdef);
  connect->setup();
  if (spec.diversity && div.random_goal_bias) {
    const double scale = uniform(rng, div.range_min, div.range_max);
    connect->setRange(connect->getRange() * scale);
    record["range_scale"] = scale;
  }
  return connect;
}

/// Runs the planner until it finds a path, its checks exceed the attempt's budget or the
/// deadline passes (`timed_out`).
///
/// Restarts: the cost of a planner call is heavy-tailed (on the PR2 scene a few level
/// attempts took 5,000 to 20,000 checks against a median of 500), and a fresh tree usually
/// solves the same problem much sooner than the stuck one. The trees are discarded after
/// `restart_checks` checks without a solution, then after twice as many, and so on, within
/// the attempt's budget; the planner's generator and the samplers' seeds continue, so the
/// outcome stays a function of the attempt's seed.
ob::PlannerStatus solve_with_restarts(ob::Planner& planner, ob::ProblemDefinition& pdef,
                                      const ArmValidityChecker& checker, const SamplerOptions& options,
                                      Clock::time_point deadline, bool& timed_out) {
  const std::size_t budget = options.max_checks_per_attempt;
  std::size_t allowance = options.restart_checks > 0 ? options.restart_checks : budget;
  std::size_t limit = std::min(budget, allowance);
  const ob::PlannerTerminationCondition ptc([&] {
    if (checker.checks > limit) return true;
    if (Clock::now() > deadline) {
      timed_out = true;
      return true;
    }
    return false;
  });
  ob::PlannerStatus status = planner.solve(ptc);
  while (status != ob::PlannerStatus::EXACT_SOLUTION && !timed_out && limit < budget) {
    planner.clear();
    pdef.clearSolutionPaths();
    allowance *= 2;
    limit = std::min(budget, checker.checks + allowance);
    status = planner.solve(ptc);
  }
  return status;
}

/// Smoothing: the geometric baseline shortcuts to convergence; the diverse sampler makes two
/// passes, and since the virtual spheres stay in the checker, smoothing keeps the detour that
/// made this candidate different.
void smooth(og::PathGeometric& path, SeededSimplifier& simplifier, const AttemptSpec& spec,
            const SamplerOptions& options) {
  if (spec.full_simplify) {
    for (int pass = 0; pass < 4; ++pass) {
      simplifier.reduceVertices(path);
      simplifier.shortcutPath(path);
    }
    simplifier.collapseCloseVertices(path);
    return;
  }
  for (int pass = 0; pass < 2; ++pass) {
    const auto steps = static_cast<unsigned int>(
        std::ceil(options.shortcut_fraction * static_cast<double>(std::max<std::size_t>(path.getStateCount(), 10))));
    simplifier.reduceVertices(path, steps);
    simplifier.shortcutPath(path, steps);
  }
}

/// The final judgement of a resampled trajectory: a near-duplicate of a trajectory accepted in
/// an earlier round (it needs no validation), too tilted for a level attempt (its bound is
/// recorded), or planned when it passes the full validity check.
Attempt::Outcome judge(const CollisionWorld& world, Trajectory& trajectory, std::span<const Trajectory> accepted,
                       const std::optional<LevelBand>& band, const SamplerOptions& options) {
  const DiversityOptions& div = options.diversity;
  for (const Trajectory& other : accepted)
    if (object_path_distance(trajectory, other) < div.min_separation) return Attempt::Outcome::kDuplicate;
  if (band) {
    const double bound = level_tilt_bound(world, trajectory, band->up, div.level_tolerance);
    trajectory.diversity["level"]["max_tilt"] = bound;
    if (bound > div.level_tolerance) return Attempt::Outcome::kInvalid;
  }
  return trajectory_is_valid(world, trajectory, options.segment_resolution) ? Attempt::Outcome::kPlanned
                                                                            : Attempt::Outcome::kInvalid;
}

}  // namespace

Attempt run_attempt(const CollisionWorld& world, const Eigen::VectorXd& start,
                    const std::vector<Eigen::VectorXd>& goals, const RoundView& view, const SamplerOptions& options,
                    const AttemptSpec& spec, Clock::time_point run_deadline) {
  const std::span<const Trajectory> accepted = view.accepted;
  Rng rng(spec.seed);
  const DiversityOptions& div = options.diversity;
  nlohmann::json record = nlohmann::json::object();

  // (b) and (c): virtual spheres.
  VirtualObstacles obstacles{rng, div, endpoint_landmarks(world, start, goals), {}};
  if (spec.diversity && div.random_obstacles && div.random_obstacles_max > 0 && uniform(rng, 0, 1) < 0.8)
    place_random_obstacles(obstacles, world, record);
  if (spec.diversity && div.block_waypoints && div.blocked_waypoints_max > 0 && !accepted.empty() &&
      uniform(rng, 0, 1) < 0.9)
    block_accepted_waypoints(obstacles, accepted, record);
  const GoalChoice goal_choice = choose_goals(goals.size(), spec, rng);
  if (spec.diversity && div.block_waypoints && !view.direct.empty())
    block_straight_paths(obstacles, view, goal_choice, record);

  // (d) level candidates, their samples focused near the straight paths.
  std::optional<LevelBand> band;
  if (spec.level) band = level_band(world, start, div, record);
  std::shared_ptr<Focus> focus;
  if (band && div.level_focus_fraction > 0.0) focus = level_focus(start, goals, goal_choice, div);

  PlanningContext context =
      make_context(world, start, obstacles.spheres, seed32(rng), options.planning_resolution, band, focus);
  const std::shared_ptr<ob::ProblemDefinition> pdef = make_problem(context, start, goals, goal_choice);
  const ob::PlannerPtr planner = make_planner(context, pdef, spec, div, rng, record);
  record["goals"] = goal_choice.count;

  Attempt attempt;
  const auto deadline =
      std::min(run_deadline, Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                                std::chrono::duration<double>(options.time_per_trajectory)));
  const ob::PlannerStatus status =
      solve_with_restarts(*planner, *pdef, *context.checker, options, deadline, attempt.timed_out);
  if (status != ob::PlannerStatus::EXACT_SOLUTION) return attempt;

  og::PathGeometric path = *pdef->getSolutionPath()->as<og::PathGeometric>();
  SeededSimplifier simplifier(context.si, seed32(rng));
  smooth(path, simplifier, spec, options);

  // Timed once accepted (time_candidates): most attempts end as duplicates.
  attempt.trajectory =
      untimed_trajectory(world, resample_path(to_configurations(path, world.robot().dof()), options.waypoints));
  attempt.trajectory.method = spec.planner;
  attempt.trajectory.diversity = record;
  attempt.outcome = judge(world, attempt.trajectory, accepted, band, options);
  return attempt;
}

}  // namespace coactive::sampler_detail
