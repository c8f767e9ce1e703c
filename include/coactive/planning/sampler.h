#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "coactive/collision/collision_world.h"
#include "coactive/planning/trajectory.h"

namespace coactive {

/// How a segment between two waypoints is checked (docs/planning.md, *Final check*).
/// Certified (default): CollisionWorld::segment_is_valid, which proves stretches free from
/// clearances and samples only the others, at most `joint` apart (rad, max-norm over the
/// joints) and at most `cartesian` (m) of relative motion of every pair not proven apart.
/// Sampled: configurations at most `joint` apart and at most `cartesian` of motion of the held
/// object, the hand, the wrist or the elbow, measured between the segment's ends.
struct SegmentResolution {
  double joint = 0.01;
  double cartesian = 0.002;
  bool certified = true;
};

/// Which diversity methods of the paper (section 5.3) the sampler uses.
struct DiversityOptions {
  /// (a) randomised planner parameters: RRT's goal bias drawn from [goal_bias_min, goal_bias_max];
  /// RRTConnect's step range drawn from [range_min, range_max] times its default.
  bool random_goal_bias = true;
  double goal_bias_min = 0.02, goal_bias_max = 0.3;
  double range_min = 0.5, range_max = 1.5;
  /// (b) virtual spheres placed at random in free space between start and goal.
  bool random_obstacles = true;
  int random_obstacles_max = 3;
  double obstacle_radius_min = 0.05, obstacle_radius_max = 0.12;  ///< m
  /// (c) virtual spheres on waypoints of trajectories already sampled.
  bool block_waypoints = true;
  int blocked_waypoints_max = 3;
  /// (d) level candidates: a fraction `level_fraction` (in [0, 1]) of the attempts keeps the
  /// held object's z axis within `level_tolerance` (rad, in (0, pi/2)) of its z axis at the goal
  /// pose at every point of the path. Skipped, and recorded as such, when the start is already
  /// tilted beyond the tolerance.
  bool level = true;
  double level_fraction = 0.4;
  double level_tolerance = 0.25;  ///< rad
  /// Focused samples of level attempts (docs/planning.md): this share (in [0, 1]) of a level
  /// attempt's random samples is drawn near the straight joint-space paths from the start to
  /// the attempt's goal configurations before being pulled into the band; the rest are
  /// uniform. 0: uniform samples alone.
  double level_focus_fraction = 0.9;
  /// Standard deviation (rad, m for a prismatic joint; in (0, 10]) of a focused sample's
  /// offset from its point on the path, per joint.
  double level_focus_sigma = 1.0;
  /// Two candidates are near-duplicates when object_path_distance < this (m).
  double min_separation = 0.02;
};

/// Options of the candidate sampler (docs/planning.md).
struct SamplerOptions {
  std::size_t count = 20;                ///< trajectories wanted
  std::string planner = "rrtconnect";    ///< "rrtconnect" or "rrt"
  std::size_t waypoints = 50;
  std::uint64_t seed = 1;
  std::size_t threads = 0;               ///< 0: all hardware threads
  double time_per_trajectory = 1.0;      ///< s, wall-clock cap of one planner call
  double time_budget = 30.0;             ///< s, wall-clock cap of the whole run
  std::size_t max_checks_per_attempt = 20000;  ///< deterministic planner budget (validity checks)
  /// Restarts within an attempt's budget: after this many validity checks without an exact
  /// solution the planner's trees are discarded and it starts again, the allowance doubling at
  /// each restart (docs/planning.md). 0: a single planner call.
  std::size_t restart_checks = 500;
  std::size_t max_attempts = 0;          ///< 0: 8 x count
  std::size_t round_size = 8;            ///< attempts planned in parallel between acceptances
  std::size_t goal_configurations = 8;   ///< distinct IK solutions of the goal
  SegmentResolution segment_resolution;  ///< spacing of the checks when validating an output segment
  double planning_resolution = 0.08;     ///< rad (joint-space distance) between checks inside the planner
  double shortcut_fraction = 1.0;        ///< shortcut iterations as a fraction of OMPL's default
  DiversityOptions diversity;
  /// How candidates are timed (docs/planning.md, *Time stamps*).
  TimeParameterizationOptions timing;
};

/// Why sampling stopped.
enum class SampleStatus { kComplete, kPartial, kStartInvalid, kGoalUnreachable, kNoPath };

struct SampleReport {
  SampleStatus status = SampleStatus::kNoPath;
  std::vector<Trajectory> trajectories;
  std::size_t attempts = 0;
  std::size_t planner_failures = 0;  ///< attempts where the planner found no path
  std::size_t invalid = 0;           ///< post-processed paths rejected by the final check
  std::size_t duplicates = 0;        ///< rejected as near-duplicates
  std::size_t goal_configurations = 0;
  bool time_budget_hit = false;      ///< a wall-clock cap ended some planner call or the run
  std::string message;               ///< for the user when not complete
  double seconds = 0.0;
};

/// Progress: (trajectories accepted, trajectories wanted).
using SampleProgress = std::function<void(std::size_t, std::size_t)>;

/// Samples diverse, collision-free candidate trajectories moving the held object from the
/// start configuration to its goal pose. Deterministic by seed whatever the thread count as
/// long as no wall-clock cap is hit (the report says when one was).
/// @throws InputError for bad options (unknown planner, zero waypoints)
SampleReport sample_trajectories(const CollisionWorld& world, const Eigen::VectorXd& start,
                                 const SamplerOptions& options, const SampleProgress& progress = {});

/// The paper's Geometric baseline: the shortest of several simplified RRTConnect paths,
/// independent of the task's preferences.
SampleReport geometric_trajectory(const CollisionWorld& world, const Eigen::VectorXd& start,
                                  const SamplerOptions& options);

/// The reference for the sampler's speed: `solves` plain RRTConnect solves (default
/// parameters, all goal configurations, no diversity method, no duplicate removal) with the
/// same smoothing, resampling and validation, one after the other on the calling thread.
SampleReport plain_rrtconnect_trajectories(const CollisionWorld& world, const Eigen::VectorXd& start,
                                          const SamplerOptions& options, std::size_t solves);

/// True when every waypoint is valid and every segment between consecutive waypoints is
/// valid at `resolution`: the independent re-check of an output trajectory.
bool trajectory_is_valid(const CollisionWorld& world, const Trajectory& trajectory, const SegmentResolution& resolution,
                         std::string* why = nullptr);

const char* sample_status_name(SampleStatus status);

/// Why a waypoint correction did or did not give a trajectory.
enum class CorrectionStatus { kPlanned, kWaypointInvalid, kNoPath };

/// How far a waypoint correction may reach: waypoints this many or more away from the moved one
/// keep their configuration.
inline constexpr std::size_t kCorrectionWindow = 5;

struct CorrectionReport {
  CorrectionStatus status = CorrectionStatus::kNoPath;
  Trajectory trajectory;  ///< the corrected trajectory, when planned
  std::size_t via_index = 0;  ///< the waypoint of `trajectory` that is the corrected configuration (the moved one)
  /// The waypoints that may differ from base's, first to last: those the correction changed when
  /// planned, those re-planning would change when no bend was free (no-path)
  std::size_t first_changed = 0;
  std::size_t last_changed = 0;
  std::size_t attempts = 0;
  std::string message;    ///< for the user when not planned
};

/// The paper's zero-G and interactive waypoint feedback: the user moved waypoint `index` of
/// `base` to the configuration `via`; the robot changes the trajectory near that waypoint only.
/// First it bends the path: waypoint i moves by (via - q_index) times a raised cosine of
/// |i - index| / w, tried with w = kCorrectionWindow, 3, 2; when every bend collides it
/// re-plans from waypoint index - kCorrectionWindow to `via` and from `via` to waypoint
/// index + kCorrectionWindow (straight when free, else RRTConnect with shortcutting, up to 4
/// attempts with seeds derived from options.seed). Waypoints kCorrectionWindow or more away
/// from `index` keep base's configurations; the result has base's waypoint count, waypoint
/// `index` equals `via` (continuous joints unwrapped to the value nearest base's), it is
/// time-stamped like the sampler's output and passes trajectory_is_valid at
/// options.segment_resolution. Deterministic by seed. With `replan_window` false only the bends
/// are tried (a fast preview): when they all fail the status is no-path.
/// @throws InputError naming "waypoint" when index is not an interior waypoint of base, and
///         "q" when via has the wrong size, a non-finite value or a value outside the limits
CorrectionReport replan_through_waypoint(const CollisionWorld& world, const Trajectory& base, std::size_t index,
                                         const Eigen::VectorXd& via, const SamplerOptions& options,
                                         bool replan_window = true);

const char* correction_status_name(CorrectionStatus status);

}  // namespace coactive
