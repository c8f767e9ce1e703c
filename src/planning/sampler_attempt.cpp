// One attempt of the diverse sampler (docs/planning.md): the attempt's diversity method
// (goal bias, random virtual obstacles, blocked waypoints of earlier candidates, level
// candidates), the planner call, smoothing, resampling and the final check.
#include "sampler_parts.h"

namespace coactive::sampler_detail {

Attempt run_attempt(const CollisionWorld& world, const Eigen::VectorXd& start, const std::vector<Eigen::VectorXd>& goals,
                    const RoundView& view, const SamplerOptions& options, const AttemptSpec& spec,
                    Clock::time_point run_deadline) {
  const std::span<const Trajectory> accepted = view.accepted;
  Rng rng(spec.seed);
  const DiversityOptions& div = options.diversity;
  nlohmann::json record = nlohmann::json::object();

  // (b) and (c): virtual spheres.
  std::vector<VirtualSphere> spheres;
  // Spheres must leave the start and every goal configuration valid: keep them 5 cm clear of
  // the landmark points (held object, tool, wrist, elbow) at those configurations.
  std::vector<Eigen::Vector3d> endpoint_points;
  {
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
  }
  const Eigen::Vector3d start_object = endpoint_points[0];
  const Eigen::Vector3d goal_object = world.scene().manipulated.goal.translation();
  auto clear_of_endpoints = [&](const Eigen::Vector3d& c, double r) {
    for (const auto& p : endpoint_points)
      if ((c - p).norm() < r + 0.05) return false;
    return true;
  };
  // Method (c)'s sphere: on the held object's position at a random waypoint of the middle 60%
  // of `waypoints`, radius drawn, kept clear of the endpoints. Its waypoint and radius, or
  // nothing when it would come too close to them.
  auto block_waypoint = [&](const std::vector<Waypoint>& waypoints) -> std::optional<std::pair<std::size_t, double>> {
    const std::size_t lo = waypoints.size() / 5, hi = std::max(lo + 1, 4 * waypoints.size() / 5);
    const std::size_t index = lo + static_cast<std::size_t>(rng() % (hi - lo));
    const Eigen::Vector3d c = waypoints[index].object.translation();
    const double r = uniform(rng, div.obstacle_radius_min, div.obstacle_radius_max);
    if (!clear_of_endpoints(c, r)) return std::nullopt;
    spheres.push_back({c, r});
    return std::pair{index, r};
  };
  if (spec.diversity && div.random_obstacles && div.random_obstacles_max > 0 && uniform(rng, 0, 1) < 0.8) {
    Eigen::AlignedBox3d region(start_object.cwiseMin(goal_object), start_object.cwiseMax(goal_object));
    region.min() -= Eigen::Vector3d::Constant(0.25);
    region.max() += Eigen::Vector3d::Constant(0.25);
    const int wanted = 1 + static_cast<int>(rng() % static_cast<std::uint64_t>(div.random_obstacles_max));
    nlohmann::json placed = nlohmann::json::array();
    for (int tries = 0; tries < 20 * wanted && static_cast<int>(placed.size()) < wanted; ++tries) {
      const double r = uniform(rng, div.obstacle_radius_min, div.obstacle_radius_max);
      Eigen::Vector3d c;
      for (int k = 0; k < 3; ++k) c[k] = uniform(rng, region.min()[k], region.max()[k]);
      bool free = clear_of_endpoints(c, r);
      for (std::size_t i = 0; free && i < world.scene().objects.size(); ++i)
        free = world.object_bounds(i).exteriorDistance(c) > r;
      if (!free) continue;
      spheres.push_back({c, r});
      placed.push_back({c.x(), c.y(), c.z(), r});
    }
    if (!placed.empty()) record["random_obstacles"] = placed;
  }
  if (spec.diversity && div.block_waypoints && div.blocked_waypoints_max > 0 && !accepted.empty() &&
      uniform(rng, 0, 1) < 0.9) {
    const int wanted = 1 + static_cast<int>(rng() % static_cast<std::uint64_t>(div.blocked_waypoints_max));
    nlohmann::json blocked = nlohmann::json::array();
    for (int tries = 0; tries < 10 * wanted && static_cast<int>(blocked.size()) < wanted; ++tries) {
      const std::size_t which = static_cast<std::size_t>(rng() % accepted.size());
      if (const auto placed = block_waypoint(accepted[which].waypoints))
        blocked.push_back({{"trajectory", accepted[which].id}, {"waypoint", placed->first}, {"radius", placed->second}});
    }
    if (!blocked.empty()) record["blocked_waypoints"] = blocked;
  }

  // Goals: a random non-empty subset of the goal configurations adds diversity at the end.
  std::vector<std::size_t> goal_order(goals.size());
  for (std::size_t i = 0; i < goals.size(); ++i) goal_order[i] = i;
  std::size_t goal_count = goals.size();
  if (spec.only_goal) {
    goal_order = {*spec.only_goal % goals.size()};
    goal_count = 1;
  } else if (spec.diversity) {
    for (std::size_t i = goal_order.size(); i > 1; --i) std::swap(goal_order[i - 1], goal_order[rng() % i]);
    goal_count = 1 + static_cast<std::size_t>(rng() % goals.size());
  }

  // The straight path to a goal is where smoothing ends whenever the attempt's spheres leave it
  // open: once a trajectory near it is accepted, block it (a sphere on its object position at
  // a waypoint in its middle 60%), or the attempt ends as that trajectory's near-duplicate.
  if (spec.diversity && div.block_waypoints && !view.direct.empty()) {
    nlohmann::json blocked = record.value("blocked_waypoints", nlohmann::json::array());
    for (std::size_t i = 0; i < goal_count; ++i) {
      const std::size_t g = goal_order[i];
      if (view.direct_taken[g] < 0) continue;
      const auto& waypoints = view.direct[g].waypoints;
      auto open = [&] {
        for (const Waypoint& w : waypoints) {
          const Eigen::Vector3d points[] = {w.object.translation(), w.tool.translation(), w.wrist, w.elbow};
          if (inside_any(spheres, points)) return false;
        }
        return true;
      };
      for (int tries = 0; tries < 10 && open(); ++tries)
        if (const auto placed = block_waypoint(waypoints))
          blocked.push_back({{"trajectory", accepted[static_cast<std::size_t>(view.direct_taken[g])].id},
                             {"straight_to_goal", g},
                             {"waypoint", placed->first},
                             {"radius", placed->second}});
    }
    if (!blocked.empty()) record["blocked_waypoints"] = blocked;
  }

  // (d) level candidates: the band is the tolerance less a 10% margin for what the planner's
  // 0.08 rad checks miss between states (the output is checked against the full tolerance).
  std::optional<LevelBand> band;
  if (spec.level) {
    const Eigen::Vector3d up = world.scene().manipulated.goal.linear().col(2);
    const double start_tilt = held_tilt(world, world.robot().tool_pose(start), up);
    if (start_tilt > div.level_tolerance) {
      record["level"] = {{"skipped", "the start is tilted beyond the tolerance"},
                         {"start_tilt", start_tilt},
                         {"tolerance", div.level_tolerance}};
    } else {
      band = LevelBand{up, std::max(start_tilt, 0.9 * div.level_tolerance)};
      record["level"] = {{"tolerance", div.level_tolerance}};
    }
  }

  // A level attempt draws most of its samples near the straight paths to its goals before
  // pulling them into the band (on the default scene this halves its validity checks,
  // docs/benchmarks.md).
  std::shared_ptr<Focus> focus;
  if (band && div.level_focus_fraction > 0.0) {
    focus = std::make_shared<Focus>();
    focus->start = start;
    for (std::size_t i = 0; i < goal_count; ++i) focus->goals.push_back(goals[goal_order[i]]);
    focus->fraction = div.level_focus_fraction;
    focus->sigma = div.level_focus_sigma;
  }
  PlanningContext context = make_context(world, start, spheres, seed32(rng), options.planning_resolution, band, focus);
  auto pdef = std::make_shared<ob::ProblemDefinition>(context.si);
  {
    ob::ScopedState<> state(context.space);
    to_state(start, state.get());
    pdef->addStartState(state);
  }
  auto goal = std::make_shared<ob::GoalStates>(context.si);
  for (std::size_t i = 0; i < goal_count; ++i) {
    ob::ScopedState<> state(context.space);
    to_state(goals[goal_order[i]], state.get());
    goal->addState(state);
  }
  pdef->setGoal(goal);

  ob::PlannerPtr planner;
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
    planner = rrt;
  } else {
    auto connect = std::make_shared<SeededRRTConnect>(context.si, planner_seed);
    connect->setProblemDefinition(pdef);
    connect->setup();
    if (spec.diversity && div.random_goal_bias) {
      const double scale = uniform(rng, div.range_min, div.range_max);
      connect->setRange(connect->getRange() * scale);
      record["range_scale"] = scale;
    }
    planner = connect;
  }
  record["goals"] = goal_count;

  Attempt attempt;
  const auto deadline = std::min(run_deadline, Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                                                  std::chrono::duration<double>(options.time_per_trajectory)));
  const std::size_t budget = options.max_checks_per_attempt;
  ArmValidityChecker& checker = *context.checker;
  bool timed_out = false;
  // Restarts: the cost of a planner call is heavy-tailed (on the PR2 scene a few level
  // attempts took 5,000 to 20,000 checks against a median of 500), and a fresh tree usually
  // solves the same problem much sooner than the stuck one. The trees are discarded after
  // `restart_checks` checks without a solution, then after twice as many, and so on, within
  // the attempt's budget; the planner's generator and the samplers' seeds continue, so the
  // outcome stays a function of the attempt's seed.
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
  ob::PlannerStatus status = planner->solve(ptc);
  while (status != ob::PlannerStatus::EXACT_SOLUTION && !timed_out && limit < budget) {
    planner->clear();
    pdef->clearSolutionPaths();
    allowance *= 2;
    limit = std::min(budget, checker.checks + allowance);
    status = planner->solve(ptc);
  }
  attempt.timed_out = timed_out;
  if (status != ob::PlannerStatus::EXACT_SOLUTION) return attempt;

  og::PathGeometric path = *pdef->getSolutionPath()->as<og::PathGeometric>();
  SeededSimplifier simplifier(context.si, seed32(rng));
  if (spec.full_simplify) {
    for (int pass = 0; pass < 4; ++pass) {
      simplifier.reduceVertices(path);
      simplifier.shortcutPath(path);
    }
    simplifier.collapseCloseVertices(path);
  } else {
    // Two passes; the virtual spheres stay in the checker, so smoothing keeps the detour
    // that made this candidate different.
    for (int pass = 0; pass < 2; ++pass) {
      const auto steps = static_cast<unsigned int>(
          std::ceil(options.shortcut_fraction * static_cast<double>(std::max<std::size_t>(path.getStateCount(), 10))));
      simplifier.reduceVertices(path, steps);
      simplifier.shortcutPath(path, steps);
    }
  }

  attempt.trajectory = make_trajectory(world, to_configurations(path, world.robot().dof()), options.waypoints, options.timing);
  attempt.trajectory.method = spec.planner;
  attempt.trajectory.diversity = record;
  // A near-duplicate of a trajectory accepted in an earlier round needs no validation.
  for (const Trajectory& other : accepted)
    if (object_path_distance(attempt.trajectory, other) < div.min_separation) {
      attempt.outcome = Attempt::Outcome::kDuplicate;
      return attempt;
    }
  if (band) {
    const double bound = level_tilt_bound(world, attempt.trajectory, band->up, div.level_tolerance);
    attempt.trajectory.diversity["level"]["max_tilt"] = bound;
    if (bound > div.level_tolerance) {
      attempt.outcome = Attempt::Outcome::kInvalid;
      return attempt;
    }
  }
  attempt.outcome = trajectory_is_valid(world, attempt.trajectory, options.segment_resolution) ? Attempt::Outcome::kPlanned
                                                                                              : Attempt::Outcome::kInvalid;
  return attempt;
}

}  // namespace coactive::sampler_detail
