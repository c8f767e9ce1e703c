// A trajectory corrected at one waypoint (replan_through_waypoint, docs/planning.md): the
// path bent near the moved waypoint, else re-planned between the waypoints kCorrectionWindow
// away on either side; the rest of the path is kept as it was.
#include "sampler_parts.h"

#include <array>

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
                                         const Eigen::VectorXd& via, const SamplerOptions& options,
                                         bool replan_window) {
  check_options(options);
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  const RobotModel& robot = world.robot();
  check_timing_options(robot, options.timing);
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
  std::string why;
  auto finish = [&](std::vector<Eigen::VectorXd> samples, std::size_t from, std::size_t to, const char* how,
                    std::size_t attempt) -> bool {
    Trajectory trajectory = untimed_trajectory(world, samples);
    if (!trajectory_is_valid(world, trajectory, options.segment_resolution, &why)) return false;
    time_trajectory(trajectory, robot, options.timing);
    trajectory.id = base.id + "+w" + std::to_string(index);
    trajectory.method = "waypoint-correction";
    trajectory.diversity = {{"corrected_from", base.id}, {"waypoint", index},          {"via_index", index},
                            {"changed", {from, to}},    {"local", how},               {"attempt", attempt}};
    report.via_index = index;
    report.first_changed = from;
    report.last_changed = to;
    report.status = CorrectionStatus::kPlanned;
    report.trajectory = std::move(trajectory);
    return true;
  };
  std::vector<Eigen::VectorXd> original;
  original.reserve(count);
  for (const Waypoint& w : base.waypoints) original.push_back(w.q);
  const Eigen::VectorXd delta = target - original[index];

  // 1. Deform the path near the waypoint: waypoint i moves by delta times a raised cosine of
  //    its distance to `index`, 1 there and 0 at `width` waypoints away, so the path keeps its
  //    shape, bends smoothly and everything `width` or more waypoints away stays as it was.
  //    Widest first (the gentlest bend), then narrower when the bend collides.
  constexpr std::array<std::size_t, 3> kBendWidths{kCorrectionWindow, 3, 2};
  for (const std::size_t width : kBendWidths) {
    ++report.attempts;
    const std::size_t left = std::min(width, index), right = std::min(width, count - 1 - index);
    std::vector<Eigen::VectorXd> samples = original;
    bool inside = true;
    for (std::size_t i = index - left + 1; i < index + right; ++i) {
      const double side = static_cast<double>(i < index ? left : right);
      const double distance = std::abs(static_cast<double>(i) - static_cast<double>(index)) / side;
      samples[i] = original[i] + 0.5 * (1.0 + std::cos(std::numbers::pi * distance)) * delta;
      inside = inside && robot.within_limits(samples[i], 1e-9);
    }
    samples[index] = target;
    if (inside && finish(std::move(samples), index - left + 1, index + right - 1, "deformed", report.attempts - 1))
      return report;
  }

  // 2. Re-plan only the window: from waypoint index - w to `via` and from `via` to waypoint
  //    index + w (w = kCorrectionWindow), each side resampled to its waypoint count.
  const std::size_t left = std::min(kCorrectionWindow, index), right = std::min(kCorrectionWindow, count - 1 - index);
  report.first_changed = index - left + 1;  // what re-planning may change
  report.last_changed = index + right - 1;
  if (!replan_window) {
    report.status = CorrectionStatus::kNoPath;
    report.message = "every bend through the corrected waypoint " + std::to_string(index) + " is invalid" +
                     (why.empty() ? "" : ": " + why);
    return report;
  }
  const Eigen::VectorXd& from = original[index - left];
  const Eigen::VectorXd& to = original[index + right];
  constexpr std::size_t kAttempts = 4;
  std::size_t no_path = 0, invalid = 0;
  for (std::size_t attempt = 0; attempt < kAttempts; ++attempt) {
    ++report.attempts;
    const std::uint64_t seed = derive_seed(options.seed ^ 0xc022ec7ULL, attempt);
    const auto first = plan_segment(world, from, target, options, derive_seed(seed, 0));
    const auto second = first ? plan_segment(world, target, to, options, derive_seed(seed, 1)) : std::nullopt;
    if (!first || !second) {
      ++no_path;
      continue;
    }
    std::vector<Eigen::VectorXd> samples(original.begin(), original.begin() + static_cast<std::ptrdiff_t>(index - left));
    const std::vector<Eigen::VectorXd> before = resample_path(*first, left + 1);
    const std::vector<Eigen::VectorXd> after = resample_path(*second, right + 1);
    samples.insert(samples.end(), before.begin(), before.end());
    samples.insert(samples.end(), after.begin() + 1, after.end());
    samples.insert(samples.end(), original.begin() + static_cast<std::ptrdiff_t>(index + right + 1), original.end());
    samples[index] = target;  // exactly, not a resampled copy
    if (finish(std::move(samples), index - left + 1, index + right - 1, "re-planned", report.attempts - 1))
      return report;
    ++invalid;
  }
  report.status = CorrectionStatus::kNoPath;
  report.message = "no valid path through the corrected waypoint " + std::to_string(index) + " within " +
                   std::to_string(kCorrectionWindow) + " waypoints of it (" + std::to_string(kBendWidths.size()) +
                   " bends invalid or beyond the joint limits; " + std::to_string(kAttempts) + " re-planning attempts: " +
                   std::to_string(no_path) + " without a path, " + std::to_string(invalid) + " invalid" +
                   (why.empty() ? "" : "; last: " + why) + ")";
  return report;
}

}  // namespace coactive
