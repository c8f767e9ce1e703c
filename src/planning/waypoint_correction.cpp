// A trajectory re-planned through a corrected waypoint (replan_through_waypoint,
// docs/planning.md): the straight segments to and from the corrected configuration when they
// are free, else shortcut RRTConnect paths, resampled to the trajectory's waypoint count.
#include "sampler_parts.h"

namespace coactive {

using namespace sampler_detail;

namespace {

/// A valid joint-space path from `from` to `to`: the straight segment when it is free, else a
/// shortcut RRTConnect path; nothing when the planner's budget runs out.
std::optional<std::vector<Eigen::VectorXd>> plan_segment(const CollisionWorld& world, const Eigen::VectorXd& from,
                                                         const Eigen::VectorXd& to, const SamplerOptions& options,
                                                         std::uint64_t seed) {
  Rng rng(seed);
  // The window of continuous joints is centred between the two ends, so both lie inside it.
  // Motions are checked at the output check's joint resolution: a correction is one path,
  // and a path that passes the final check at the first try is worth the finer checks.
  const Eigen::VectorXd centre = 0.5 * (from + to);
  PlanningContext context = make_context(world, centre, {}, seed32(rng),
                                         std::min(options.planning_resolution, options.segment_resolution.joint));
  ob::ScopedState<> a(context.space), b(context.space);
  to_state(from, a.get());
  to_state(to, b.get());
  if (context.si->checkMotion(a.get(), b.get())) return std::vector<Eigen::VectorXd>{from, to};
  auto pdef = std::make_shared<ob::ProblemDefinition>(context.si);
  pdef->setStartAndGoalStates(a.get(), b.get());
  auto planner = std::make_shared<SeededRRTConnect>(context.si, seed32(rng));
  planner->setProblemDefinition(pdef);
  planner->setup();
  ArmValidityChecker& checker = *context.checker;
  const std::size_t budget = options.max_checks_per_attempt;
  const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                           std::chrono::duration<double>(options.time_per_trajectory));
  const ob::PlannerTerminationCondition ptc([&] { return checker.checks > budget || Clock::now() > deadline; });
  if (planner->solve(ptc) != ob::PlannerStatus::EXACT_SOLUTION) return std::nullopt;
  og::PathGeometric path = *pdef->getSolutionPath()->as<og::PathGeometric>();
  SeededSimplifier simplifier(context.si, seed32(rng));
  for (int pass = 0; pass < 2; ++pass) {
    simplifier.reduceVertices(path);
    simplifier.shortcutPath(path);
  }
  return to_configurations(path, world.robot().dof());
}

}  // namespace

const char* correction_status_name(CorrectionStatus status) {
  switch (status) {
    case CorrectionStatus::kPlanned: return "planned";
    case CorrectionStatus::kWaypointInvalid: return "waypoint-invalid";
    case CorrectionStatus::kNoPath: return "no-path";
  }
  return "?";
}

CorrectionReport replan_through_waypoint(const CollisionWorld& world, const Trajectory& base, std::size_t index,
                                         const Eigen::VectorXd& via, const SamplerOptions& options) {
  check_options(options);
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  const RobotModel& robot = world.robot();
  const std::size_t count = base.waypoints.size();
  if (count < 3 || index == 0 || index + 1 >= count)
    throw InputError("", "waypoint",
                     "waypoint " + std::to_string(index) + " is not an interior waypoint (1 to " +
                         std::to_string(count < 3 ? 0 : count - 2) + ")");
  if (static_cast<std::size_t>(via.size()) != robot.dof())
    throw InputError("", "q", "expected " + std::to_string(robot.dof()) + " joint values, got " + std::to_string(via.size()));
  if (!via.allFinite()) throw InputError("", "q", "joint values must be finite numbers");
  Eigen::VectorXd target = via;
  for (std::size_t j = 0; j < robot.dof(); ++j)
    if (robot.joints()[j].continuous()) {
      const auto i = static_cast<Eigen::Index>(j);
      target[i] = base.waypoints[index].q[i] + std::remainder(target[i] - base.waypoints[index].q[i], 2 * std::numbers::pi);
    }
  if (!robot.within_limits(target, 1e-9)) throw InputError("", "q", "a joint value is outside its limits");

  CorrectionReport report;
  CollisionWorkspace workspace = world.make_workspace();
  if (!world.is_valid(target, workspace)) {
    report.status = CorrectionStatus::kWaypointInvalid;
    report.message = "the corrected waypoint " + std::to_string(index) + " is in collision";
    return report;
  }
  const Eigen::VectorXd& start = base.waypoints.front().q;
  const Eigen::VectorXd& goal = base.waypoints.back().q;
  constexpr std::size_t kAttempts = 4;
  std::size_t no_path = 0, invalid = 0;
  std::string why;
  for (std::size_t attempt = 0; attempt < kAttempts; ++attempt) {
    ++report.attempts;
    const std::uint64_t seed = derive_seed(options.seed ^ 0xc022ec7ULL, attempt);
    const auto first = plan_segment(world, start, target, options, derive_seed(seed, 0));
    const auto second = first ? plan_segment(world, target, goal, options, derive_seed(seed, 1)) : std::nullopt;
    if (!first || !second) {
      ++no_path;
      continue;
    }
    // Waypoints shared between the two sides in proportion to their joint-space lengths, so
    // the spacing stays even and `via` is one of them.
    const double l1 = joint_path_length(*first), l2 = joint_path_length(*second);
    const double share = l1 + l2 > 0.0 ? l1 / (l1 + l2) : 0.5;
    const auto via_index = std::clamp<std::size_t>(
        static_cast<std::size_t>(std::lround(share * static_cast<double>(count - 1))), 1, count - 2);
    std::vector<Eigen::VectorXd> samples = resample_path(*first, via_index + 1);
    const std::vector<Eigen::VectorXd> rest = resample_path(*second, count - via_index);
    samples.insert(samples.end(), rest.begin() + 1, rest.end());
    Trajectory trajectory = trajectory_from_waypoints(world, samples, options.timing);
    if (!trajectory_is_valid(world, trajectory, options.segment_resolution, &why)) {
      ++invalid;
      continue;
    }
    trajectory.id = base.id + "+w" + std::to_string(index);
    trajectory.method = "waypoint-correction";
    trajectory.diversity = {
        {"corrected_from", base.id}, {"waypoint", index}, {"via_index", via_index}, {"attempt", attempt}};
    report.via_index = via_index;
    report.status = CorrectionStatus::kPlanned;
    report.trajectory = std::move(trajectory);
    return report;
  }
  report.status = CorrectionStatus::kNoPath;
  report.message = "no valid path through the corrected waypoint " + std::to_string(index) + " in " +
                   std::to_string(kAttempts) + " attempts (" + std::to_string(no_path) + " without a path, " +
                   std::to_string(invalid) + " invalid once resampled" + (why.empty() ? "" : ": " + why) + ")";
  return report;
}

}  // namespace coactive
