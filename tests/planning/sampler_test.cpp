#include "coactive/planning/sampler.h"

#include <cmath>
#include <cstdio>
#include <map>

#include <gtest/gtest.h>

#include "coactive/collision/task_check.h"
#include "test_support.h"

namespace coactive {
namespace {

struct Task {
  explicit Task(Scene s) : scene(std::move(s)), robot(RobotModel::load(scene.robot, scene.source)), world(scene, robot) {}
  Scene scene;
  RobotModel robot;
  CollisionWorld world;
  Eigen::VectorXd start() const { return start_configuration(scene, robot); }
};

SamplerOptions fast_options(std::size_t count) {
  SamplerOptions options;
  options.count = count;
  options.seed = 7;
  return options;
}

/// Independent re-check: every waypoint and every segment sampled four times denser than the
/// sampler's own check (0.0025 rad, 0.5 mm), and certified at that resolution, plus
/// start and goal poses, against the collision world without any virtual obstacle.
void expect_valid_output(const Task& task, const std::vector<Trajectory>& trajectories, std::size_t waypoints) {
  const Eigen::VectorXd start = task.start();
  for (const Trajectory& t : trajectories) {
    ASSERT_EQ(t.waypoints.size(), waypoints) << t.id;
    std::string why;
    EXPECT_TRUE(trajectory_is_valid(task.world, t, SegmentResolution{0.0025, 0.0005, false}, &why)) << t.id << ": " << why;
    // And by the certified check at that resolution: stretches proven free, the rest sampled.
    EXPECT_TRUE(trajectory_is_valid(task.world, t, SegmentResolution{0.0025, 0.0005, true}, &why)) << t.id << ": " << why;
    EXPECT_LT((t.waypoints.front().q - start).norm(), 1e-12) << t.id;
    const Pose& end = t.waypoints.back().object;
    EXPECT_LE((end.translation() - task.scene.manipulated.goal.translation()).norm(), 1e-3) << t.id;
    EXPECT_LE(rotation_distance(end.linear(), task.scene.manipulated.goal.linear()), 0.01) << t.id;
    // Frames recorded with each waypoint agree with forward kinematics.
    const auto frames = task.robot.forward_kinematics(t.waypoints[waypoints / 2].q);
    EXPECT_LT((frames.back().translation() - t.waypoints[waypoints / 2].tool.translation()).norm(), 1e-12);
    EXPECT_LT((frames[task.robot.elbow_frame()].translation() - t.waypoints[waypoints / 2].elbow).norm(), 1e-12);
    // Time stamps increase, at constant joint-space speed.
    for (std::size_t i = 1; i < t.waypoints.size(); ++i) EXPECT_GE(t.waypoints[i].t, t.waypoints[i - 1].t);
    EXPECT_DOUBLE_EQ(t.duration, t.waypoints.back().t);
  }
}

TEST(Sampler, DiverseValidTrajectoriesOnTheDefaultScene) {
  const Task task(default_scene());
  const SamplerOptions options = fast_options(12);
  const SampleReport report = sample_trajectories(task.world, task.start(), options);
  ASSERT_EQ(report.status, SampleStatus::kComplete) << report.message;
  ASSERT_EQ(report.trajectories.size(), 12u);
  expect_valid_output(task, report.trajectories, options.waypoints);
  for (std::size_t i = 0; i < report.trajectories.size(); ++i)
    for (std::size_t j = i + 1; j < report.trajectories.size(); ++j)
      EXPECT_GE(object_path_distance(report.trajectories[i], report.trajectories[j]), options.diversity.min_separation);
}

TEST(Sampler, SampledSegmentsGiveValidDiverseTrajectories) {
  const Task task(builtin_scene("baxter-checkout"));
  SamplerOptions options = fast_options(8);
  options.segment_resolution.certified = false;
  const SampleReport report = sample_trajectories(task.world, task.start(), options);
  ASSERT_EQ(report.status, SampleStatus::kComplete) << report.message;
  expect_valid_output(task, report.trajectories, options.waypoints);
  // The default, certified check accepts them too.
  for (const Trajectory& t : report.trajectories) EXPECT_TRUE(trajectory_is_valid(task.world, t, SegmentResolution{}));
}

TEST(Sampler, BaxterAndRrtAndWaypointCount) {
  const Task task(builtin_scene("baxter-checkout"));
  SamplerOptions options = fast_options(6);
  options.planner = "rrt";
  options.waypoints = 30;
  const SampleReport report = sample_trajectories(task.world, task.start(), options);
  ASSERT_EQ(report.status, SampleStatus::kComplete) << report.message;
  expect_valid_output(task, report.trajectories, 30);
  for (const auto& t : report.trajectories) EXPECT_EQ(t.method, "rrt");
}

TEST(Sampler, SameSeedSameBytesWhateverTheThreadCount) {
  const Task task(default_scene());
  SamplerOptions options = fast_options(10);
  std::string reference;
  for (const std::size_t threads : {1, 2, 3}) {
    options.threads = threads;
    const SampleReport report = sample_trajectories(task.world, task.start(), options);
    ASSERT_EQ(report.status, SampleStatus::kComplete);
    const std::string bytes = trajectory_set_to_json(task.scene.name, task.robot, report.trajectories, {}).dump();
    if (reference.empty()) reference = bytes;
    EXPECT_EQ(bytes, reference) << threads << " threads";
  }
  options.seed = 8;
  const SampleReport other = sample_trajectories(task.world, task.start(), options);
  EXPECT_NE(trajectory_set_to_json(task.scene.name, task.robot, other.trajectories, {}).dump(), reference);
}

double mean_pairwise_distance(const std::vector<Trajectory>& set) {
  double sum = 0;
  std::size_t pairs = 0;
  for (std::size_t i = 0; i < set.size(); ++i)
    for (std::size_t j = i + 1; j < set.size(); ++j, ++pairs) sum += object_path_distance(set[i], set[j]);
  return pairs ? sum / static_cast<double>(pairs) : 0.0;
}

TEST(Sampler, DiversityMethodsSpreadTheCandidates) {
  // With every diversity method off, candidates crowd around the easiest paths. Methods (a) to
  // (c) spread them: without the near-duplicate filter, their 30 candidates lie farther apart;
  // with it, far fewer attempts are thrown away as near-duplicates. (d), level candidates,
  // restricts the paths and is off in both sets. Sums over six seeds, so no one seed decides.
  const Task task(default_scene());
  double spread_diverse = 0.0, spread_plain = 0.0;
  std::size_t duplicates_diverse = 0, duplicates_plain = 0;
  for (std::uint64_t seed = 1; seed <= 6; ++seed)
    for (const bool filter : {false, true}) {
      SamplerOptions diverse = fast_options(30);
      diverse.seed = seed;
      diverse.diversity.level = false;
      if (!filter) diverse.diversity.min_separation = 0.0;
      SamplerOptions plain = diverse;
      plain.diversity.random_goal_bias = plain.diversity.random_obstacles = plain.diversity.block_waypoints = false;
      const auto a = sample_trajectories(task.world, task.start(), diverse);
      const auto b = sample_trajectories(task.world, task.start(), plain);
      ASSERT_EQ(a.trajectories.size(), 30u);
      ASSERT_EQ(b.trajectories.size(), 30u);
      if (filter) {
        duplicates_diverse += a.duplicates;
        duplicates_plain += b.duplicates;
      } else {
        spread_diverse += mean_pairwise_distance(a.trajectories) / 6.0;
        spread_plain += mean_pairwise_distance(b.trajectories) / 6.0;
      }
    }
  std::printf("without the filter: mean pairwise distance %.4f m (diverse) vs %.4f m (plain); "
              "with it: %zu vs %zu near-duplicates\n",
              spread_diverse, spread_plain, duplicates_diverse, duplicates_plain);
  EXPECT_GT(spread_diverse, 1.2 * spread_plain);
  EXPECT_LT(2 * duplicates_diverse, duplicates_plain);
}

TEST(Sampler, StraightPathsAreBlockedOnceTaken) {
  // Smoothing ends on the straight joint-space path to a goal whenever an attempt's spheres
  // leave it open; once a trajectory near that path is accepted, attempts block it. Before they
  // did, 27-28% of the attempts on both built-in scenes (seeds 1 to 3) ended as near-duplicates,
  // almost all of the straight path; now about 4%.
  for (const std::string name : {"default", "baxter-checkout"}) {
    const Task task(builtin_scene(name));
    std::size_t attempts = 0, duplicates = 0, straight_blocks = 0;
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
      SamplerOptions options = fast_options(50);
      options.seed = seed;
      const SampleReport report = sample_trajectories(task.world, task.start(), options);
      ASSERT_EQ(report.status, SampleStatus::kComplete) << name << " seed " << seed << ": " << report.message;
      attempts += report.attempts;
      duplicates += report.duplicates;
      for (std::size_t i = 0; i < report.trajectories.size(); ++i) {
        const nlohmann::json& record = report.trajectories[i].diversity;
        if (!record.contains("blocked_waypoints")) continue;
        for (const nlohmann::json& block : record["blocked_waypoints"]) {
          if (!block.contains("straight_to_goal")) continue;
          ++straight_blocks;
          // The blocked straight path was taken by an earlier candidate.
          const std::string taken = block["trajectory"];
          bool earlier = false;
          for (std::size_t j = 0; j < i; ++j) earlier = earlier || report.trajectories[j].id == taken;
          EXPECT_TRUE(earlier) << name << " " << report.trajectories[i].id << " blocks " << taken;
          EXPECT_LT(block["straight_to_goal"].get<std::size_t>(), report.goal_configurations);
          EXPECT_LT(block["waypoint"].get<std::size_t>(), options.waypoints);
          EXPECT_GE(block["radius"].get<double>(), options.diversity.obstacle_radius_min);
          EXPECT_LE(block["radius"].get<double>(), options.diversity.obstacle_radius_max);
        }
      }
    }
    std::printf("%s: %zu near-duplicates in %zu attempts, %zu straight paths blocked\n", name.c_str(), duplicates,
                attempts, straight_blocks);
    EXPECT_GT(straight_blocks, 0u) << name;
    EXPECT_LT(10 * duplicates, attempts) << name;
  }
}

TEST(Sampler, GeometricBaselineIsTheShortest) {
  const Task task(default_scene());
  const SamplerOptions options = fast_options(8);
  const SampleReport geometric = geometric_trajectory(task.world, task.start(), options);
  ASSERT_EQ(geometric.status, SampleStatus::kComplete);
  ASSERT_EQ(geometric.trajectories.size(), 1u);
  EXPECT_EQ(geometric.trajectories[0].id, "geometric");
  expect_valid_output(task, geometric.trajectories, options.waypoints);
  const SampleReport diverse = sample_trajectories(task.world, task.start(), options);
  double mean = 0;
  for (const auto& t : diverse.trajectories) mean += t.joint_length / static_cast<double>(diverse.trajectories.size());
  EXPECT_LT(geometric.trajectories[0].joint_length, mean);
}

TEST(Sampler, UnreachableGoal) {
  Scene scene = default_scene();
  scene.manipulated.goal.translation() = Eigen::Vector3d(0.62, 0.12, 2.5);
  const Task task(scene);
  const SampleReport report = sample_trajectories(task.world, task.start(), fast_options(3));
  EXPECT_EQ(report.status, SampleStatus::kGoalUnreachable);
  EXPECT_TRUE(report.trajectories.empty());
  EXPECT_NE(report.message.find("no collision-free configuration reaches the goal"), std::string::npos);
}

TEST(Sampler, StartInCollision) {
  const Task task(default_scene());
  Eigen::VectorXd start = task.start();
  start[1] = 1.3;  // shoulder lifted: the arm goes down into the table
  auto ws = task.world.make_workspace();
  ASSERT_FALSE(task.world.is_valid(start, ws));
  const SampleReport report = sample_trajectories(task.world, start, fast_options(3));
  EXPECT_EQ(report.status, SampleStatus::kStartInvalid);
}

TEST(Sampler, NoPathWithinTheBudget) {
  // A time budget of a nanosecond per planner call ends every call before its first
  // iteration (the easy default scene is otherwise solved within one RRTConnect iteration).
  const Task task(default_scene());
  SamplerOptions options = fast_options(3);
  options.max_attempts = 4;
  options.time_per_trajectory = 1e-9;
  const SampleReport report = sample_trajectories(task.world, task.start(), options);
  EXPECT_EQ(report.status, SampleStatus::kNoPath);
  EXPECT_TRUE(report.trajectories.empty());
  EXPECT_EQ(report.planner_failures, 4u);
  EXPECT_TRUE(report.time_budget_hit);
  EXPECT_NE(report.message.find("found 0 of 3"), std::string::npos) << report.message;
}

TEST(Sampler, PartialWhenTooFewDistinctCandidatesExist) {
  // An absurd separation: after the first candidate every other one is a near-duplicate.
  const Task task(builtin_scene("baxter-checkout"));
  SamplerOptions options = fast_options(4);
  options.max_attempts = 12;
  options.diversity.min_separation = 5.0;
  const SampleReport report = sample_trajectories(task.world, task.start(), options);
  EXPECT_EQ(report.status, SampleStatus::kPartial);
  EXPECT_EQ(report.trajectories.size(), 1u);
  EXPECT_GT(report.duplicates, 0u);
}

/// The held object's largest tilt from its z axis at the goal along a trajectory, computed
/// from the recorded object poses at the waypoints and from forward kinematics at `between`
/// evenly spaced points inside every segment (joint-space linear interpolation).
double max_tilt_along(const Task& task, const Trajectory& t, int between) {
  const Eigen::Vector3d up = task.scene.manipulated.goal.linear().col(2);
  auto angle = [&](const Eigen::Matrix3d& r) { return std::acos(std::clamp(r.col(2).dot(up), -1.0, 1.0)); };
  double worst = 0.0;
  for (std::size_t i = 0; i < t.waypoints.size(); ++i) {
    worst = std::max(worst, angle(t.waypoints[i].object.linear()));
    if (i == 0) continue;
    for (int k = 1; k <= between; ++k) {
      const double s = static_cast<double>(k) / (between + 1);
      const Eigen::VectorXd q = (1 - s) * t.waypoints[i - 1].q + s * t.waypoints[i].q;
      const Pose object = task.robot.forward_kinematics(q).back() * task.scene.manipulated.grasp;
      worst = std::max(worst, angle(object.linear()));
    }
  }
  return worst;
}

/// A level attempt that planned in the band (a skipped one says why instead).
bool marked_level(const Trajectory& t) {
  return t.diversity.contains("level") && t.diversity["level"].contains("max_tilt") &&
         !t.diversity["level"].contains("skipped");
}

TEST(Sampler, LevelCandidatesKeepTheCupUpright) {
  const Task task(default_scene());
  const SamplerOptions options = fast_options(20);
  const SampleReport report = sample_trajectories(task.world, task.start(), options);
  ASSERT_EQ(report.status, SampleStatus::kComplete) << report.message;
  expect_valid_output(task, report.trajectories, options.waypoints);
  const double tolerance = options.diversity.level_tolerance;
  std::size_t level = 0, level_within = 0, other_within = 0;
  for (const Trajectory& t : report.trajectories) {
    // Recorded waypoint poses agree with forward kinematics (the check above looks at one).
    const Pose object = task.robot.forward_kinematics(t.waypoints[10].q).back() * task.scene.manipulated.grasp;
    EXPECT_LT(rotation_distance(object.linear(), t.waypoints[10].object.linear()), 1e-9);
    const double tilt = max_tilt_along(task, t, 20);
    if (marked_level(t)) {
      ++level;
      EXPECT_DOUBLE_EQ(t.diversity["level"]["tolerance"].get<double>(), tolerance) << t.id;
      // The recorded bound is an upper bound of the independently computed tilt.
      EXPECT_GE(t.diversity["level"]["max_tilt"].get<double>() + 1e-9, tilt) << t.id;
      EXPECT_LE(tilt, tolerance) << t.id;
      if (tilt <= tolerance) ++level_within;
    } else if (tilt <= tolerance) {
      ++other_within;
    }
  }
  EXPECT_GE(level_within, options.count / 4) << level << " level candidates";
  EXPECT_EQ(level_within, level);
  // Without the method, hardly any candidate is that careful.
  SamplerOptions off = options;
  off.diversity.level = false;
  const SampleReport plain = sample_trajectories(task.world, task.start(), off);
  ASSERT_EQ(plain.status, SampleStatus::kComplete) << plain.message;
  std::size_t plain_within = 0;
  for (const Trajectory& t : plain.trajectories) {
    EXPECT_FALSE(t.diversity.contains("level")) << t.id;
    if (max_tilt_along(task, t, 20) <= tolerance) ++plain_within;
  }
  EXPECT_LT(plain_within, level_within) << other_within << " unmarked level-enough candidates with the method on";
}

TEST(Sampler, LevelCandidatesOnBaxter) {
  const Task task(builtin_scene("baxter-checkout"));
  SamplerOptions options = fast_options(10);
  options.diversity.level_fraction = 0.5;
  const SampleReport report = sample_trajectories(task.world, task.start(), options);
  ASSERT_EQ(report.status, SampleStatus::kComplete) << report.message;
  expect_valid_output(task, report.trajectories, options.waypoints);
  std::size_t level = 0;
  for (const Trajectory& t : report.trajectories) {
    if (!marked_level(t)) continue;
    ++level;
    EXPECT_LE(max_tilt_along(task, t, 20), options.diversity.level_tolerance) << t.id;
  }
  EXPECT_GE(level, 3u);
}

TEST(Sampler, TiltedStartSkipsTheLevelMethod) {
  const Task task(default_scene());
  Eigen::VectorXd start = task.start();
  start[5] -= 0.6;  // wrist flex: the cup tilts by about 0.6 rad
  auto ws = task.world.make_workspace();
  ASSERT_TRUE(task.world.is_valid(start, ws));
  const Eigen::Vector3d up = task.scene.manipulated.goal.linear().col(2);
  const Pose object = task.robot.forward_kinematics(start).back() * task.scene.manipulated.grasp;
  const double start_tilt = std::acos(std::clamp(object.linear().col(2).dot(up), -1.0, 1.0));
  SamplerOptions options = fast_options(5);
  ASSERT_GT(start_tilt, options.diversity.level_tolerance);
  const SampleReport report = sample_trajectories(task.world, start, options);
  ASSERT_EQ(report.status, SampleStatus::kComplete) << report.message;
  std::size_t skipped = 0;
  for (const Trajectory& t : report.trajectories) {
    EXPECT_FALSE(marked_level(t)) << t.id;
    if (!t.diversity.contains("level")) continue;
    ++skipped;
    EXPECT_TRUE(t.diversity["level"].contains("skipped")) << t.id;
    EXPECT_NEAR(t.diversity["level"]["start_tilt"].get<double>(), start_tilt, 1e-9) << t.id;
  }
  EXPECT_GT(skipped, 0u);
}

double joint_length(const Trajectory& t) {
  double length = 0.0;
  for (std::size_t i = 1; i < t.waypoints.size(); ++i) length += (t.waypoints[i].q - t.waypoints[i - 1].q).norm();
  return length;
}

TEST(Sampler, FocusedSamplesOnlyChangeLevelAttempts) {
  const Task task(default_scene());
  SamplerOptions options = fast_options(20);
  // Without level attempts the focus setting changes nothing, byte for byte.
  options.diversity.level = false;
  const auto bytes = [&](const SamplerOptions& o) {
    const SampleReport report = sample_trajectories(task.world, task.start(), o);
    EXPECT_EQ(report.status, SampleStatus::kComplete) << report.message;
    return trajectory_set_to_json(task.scene.name, task.robot, report.trajectories, {}).dump();
  };
  SamplerOptions unfocused = options;
  unfocused.diversity.level_focus_fraction = 0.0;
  EXPECT_EQ(bytes(options), bytes(unfocused));
  // With them, every sample focused or none: valid level candidates either way, and the
  // focused ones nearer the straight paths, so shorter in joint space (over three seeds).
  double mean_length[2] = {0.0, 0.0};
  for (const int focused : {0, 1})
    for (const std::uint64_t seed : {7, 8, 9}) {
      SamplerOptions o = fast_options(20);
      o.seed = seed;
      o.diversity.level_fraction = 1.0;
      o.diversity.level_focus_fraction = focused;
      const SampleReport report = sample_trajectories(task.world, task.start(), o);
      ASSERT_EQ(report.status, SampleStatus::kComplete) << report.message;
      if (seed == 7) expect_valid_output(task, report.trajectories, o.waypoints);
      for (const Trajectory& t : report.trajectories) {
        ASSERT_TRUE(marked_level(t)) << t.id;
        EXPECT_LE(max_tilt_along(task, t, 20), o.diversity.level_tolerance) << t.id;
        mean_length[focused] += joint_length(t) / static_cast<double>(3 * report.trajectories.size());
      }
    }
  EXPECT_LT(mean_length[1], 0.95 * mean_length[0]) << mean_length[1] << " rad focused, " << mean_length[0] << " uniform";
}

TEST(Sampler, BadLevelOptionsNameTheOption) {
  const Task task(default_scene());
  SamplerOptions options = fast_options(2);
  options.diversity.level_fraction = 1.5;
  COACTIVE_EXPECT_INPUT_ERROR(sample_trajectories(task.world, task.start(), options), "level_fraction");
  options = fast_options(2);
  options.diversity.level_tolerance = 0.0;
  COACTIVE_EXPECT_INPUT_ERROR(sample_trajectories(task.world, task.start(), options), "level_tolerance");
  options.diversity.level_tolerance = 2.0;
  COACTIVE_EXPECT_INPUT_ERROR(sample_trajectories(task.world, task.start(), options), "level_tolerance");
  for (const double fraction : {-0.1, 1.5, std::nan("")}) {
    options = fast_options(2);
    options.diversity.level_focus_fraction = fraction;
    COACTIVE_EXPECT_INPUT_ERROR(sample_trajectories(task.world, task.start(), options), "--level-focus-fraction");
  }
  for (const double sigma : {0.0, -1.0, 11.0, std::nan("")}) {
    options = fast_options(2);
    options.diversity.level_focus_sigma = sigma;
    COACTIVE_EXPECT_INPUT_ERROR(sample_trajectories(task.world, task.start(), options), "--level-focus-sigma");
  }
}

TEST(WaypointCorrection, ReplansThroughTheMovedWaypoint) {
  const Task task(default_scene());
  const SampleReport report = sample_trajectories(task.world, task.start(), fast_options(4));
  ASSERT_EQ(report.status, SampleStatus::kComplete) << report.message;
  const Trajectory& base = report.trajectories[0];
  const Trajectory& other = report.trajectories[1];
  SamplerOptions options = fast_options(1);
  for (const std::size_t index : {std::size_t{1}, std::size_t{20}, std::size_t{48}}) {
    const Eigen::VectorXd via = other.waypoints[index].q;
    const CorrectionReport corrected = replan_through_waypoint(task.world, base, index, via, options);
    ASSERT_EQ(corrected.status, CorrectionStatus::kPlanned) << corrected.message;
    const Trajectory& t = corrected.trajectory;
    expect_valid_output(task, {t}, base.waypoints.size());
    EXPECT_LT((t.waypoints[corrected.via_index].q - via).norm(), 1e-12);
    EXPECT_EQ(t.diversity.at("via_index"), corrected.via_index);
    EXPECT_LT((t.waypoints.back().q - base.waypoints.back().q).norm(), 1e-12);
    EXPECT_EQ(t.method, "waypoint-correction");
    EXPECT_EQ(t.id, base.id + "+w" + std::to_string(index));
    // The same seed gives the same trajectory.
    const CorrectionReport again = replan_through_waypoint(task.world, base, index, via, options);
    ASSERT_EQ(again.status, CorrectionStatus::kPlanned);
    for (std::size_t i = 0; i < t.waypoints.size(); ++i) EXPECT_EQ(again.trajectory.waypoints[i].q, t.waypoints[i].q);
    // Only the waypoints near the moved one change.
    EXPECT_EQ(corrected.via_index, index);
    EXPECT_EQ(corrected.first_changed, index - std::min(index, kCorrectionWindow) + 1);
    EXPECT_EQ(corrected.last_changed, index + std::min(base.waypoints.size() - 1 - index, kCorrectionWindow) - 1);
    for (std::size_t i = 0; i < t.waypoints.size(); ++i)
      if (i < corrected.first_changed || i > corrected.last_changed) {
        EXPECT_EQ(t.waypoints[i].q, base.waypoints[i].q) << i;
      }
  }
  // A waypoint in collision is reported, not planned around.
  Rng rng(3);
  Eigen::VectorXd colliding = base.waypoints[10].q;
  CollisionWorkspace workspace = task.world.make_workspace();
  for (int tries = 0; tries < 1000 && task.world.is_valid(colliding, workspace); ++tries)
    for (std::size_t j = 0; j < task.robot.dof(); ++j) {
      const ChainJoint& joint = task.robot.joints()[j];
      colliding[static_cast<Eigen::Index>(j)] =
          joint.continuous() ? uniform(rng, -3.0, 3.0) : uniform(rng, joint.lower, joint.upper);
    }
  ASSERT_FALSE(task.world.is_valid(colliding, workspace));
  EXPECT_EQ(replan_through_waypoint(task.world, base, 10, colliding, options).status, CorrectionStatus::kWaypointInvalid);
  // Bad input names the field.
  COACTIVE_EXPECT_INPUT_ERROR(replan_through_waypoint(task.world, base, 0, base.waypoints[0].q, options),
                              "waypoint: waypoint 0 is not an interior waypoint \\(1 to 48\\)");
  COACTIVE_EXPECT_INPUT_ERROR(replan_through_waypoint(task.world, base, 49, base.waypoints[0].q, options), "waypoint");
  COACTIVE_EXPECT_INPUT_ERROR(replan_through_waypoint(task.world, base, 5, Eigen::VectorXd::Zero(3), options),
                              "q: expected 7 joint values, got 3");
  Eigen::VectorXd nan = base.waypoints[5].q;
  nan[0] = std::numeric_limits<double>::quiet_NaN();
  COACTIVE_EXPECT_INPUT_ERROR(replan_through_waypoint(task.world, base, 5, nan, options), "q: joint values must be finite");
}

TEST(WaypointCorrection, RandomDragsStayLocal) {
  // Many random drags of random waypoints of sampled trajectories, small (0.02 to 0.3 rad) and
  // large (to another candidate's waypoint): every planned correction leaves the tool where it
  // was at every waypoint kCorrectionWindow or more from the moved one (the interface's target:
  // under 2 cm there), and a small drag's bend moves no waypoint farther than the moved one.
  const Task task(default_scene());
  const SampleReport sampled = sample_trajectories(task.world, task.start(), fast_options(4));
  ASSERT_EQ(sampled.status, SampleStatus::kComplete) << sampled.message;
  SamplerOptions options = fast_options(1);
  std::map<std::string, int> outcomes;
  // The largest tool displacement inside the window over the moved waypoint's own.
  auto check = [&](const Trajectory& base, std::size_t index, const Eigen::VectorXd& via, std::uint64_t seed) {
    options.seed = seed;
    const CorrectionReport report = replan_through_waypoint(task.world, base, index, via, options);
    if (report.status != CorrectionStatus::kPlanned) {
      ++outcomes[correction_status_name(report.status)];
      return -1.0;
    }
    const Trajectory& t = report.trajectory;
    ++outcomes[t.diversity.at("local").get<std::string>()];
    EXPECT_EQ(t.waypoints.size(), base.waypoints.size());
    EXPECT_LT((t.waypoints[index].q - via).norm(), 1e-12);
    double inside = 0.0;
    for (std::size_t i = 0; i < base.waypoints.size(); ++i) {
      const double deviation = (t.waypoints[i].tool.translation() - base.waypoints[i].tool.translation()).norm();
      if ((i > index ? i - index : index - i) >= kCorrectionWindow) {
        EXPECT_EQ(t.waypoints[i].q, base.waypoints[i].q) << "waypoint " << i << " of a drag of " << index;
        EXPECT_LT(deviation, 1e-12);
      } else {
        inside = std::max(inside, deviation);
      }
    }
    const double moved = (t.waypoints[index].tool.translation() - base.waypoints[index].tool.translation()).norm();
    return t.diversity.at("local") == "deformed" ? inside / std::max(moved, 1e-3) : -1.0;
  };
  Rng rng(11);
  double worst_ratio = 0.0;
  for (int drag = 0; drag < 60; ++drag) {
    const Trajectory& base = sampled.trajectories[static_cast<std::size_t>(drag) % sampled.trajectories.size()];
    const std::size_t n = base.waypoints.size();
    const auto index = static_cast<std::size_t>(uniform(rng, 1.0, static_cast<double>(n - 1) - 1e-9));
    Eigen::VectorXd delta(static_cast<Eigen::Index>(task.robot.dof()));
    for (Eigen::Index j = 0; j < delta.size(); ++j) delta[j] = uniform(rng, -1.0, 1.0);
    delta *= uniform(rng, 0.02, 0.3) / delta.norm();
    const Eigen::VectorXd via = base.waypoints[index].q + delta;
    if (task.robot.within_limits(via)) worst_ratio = std::max(worst_ratio, check(base, index, via, static_cast<std::uint64_t>(drag)));
  }
  EXPECT_GT(worst_ratio, 0.0);
  EXPECT_LE(worst_ratio, 1.0 + 1e-9);
  for (std::size_t a = 0; a < sampled.trajectories.size(); ++a)
    for (std::size_t b = 0; b < sampled.trajectories.size(); ++b)
      for (std::size_t index = 3; a != b && index < 48; index += 4)
        check(sampled.trajectories[a], index, sampled.trajectories[b].waypoints[index].q, index);
  // Both ways of correcting were exercised.
  EXPECT_GT(outcomes["deformed"], 50);
  EXPECT_GT(outcomes["re-planned"], 10);
}

TEST(Trajectory, ResamplingIsEvenInJointSpace) {
  const Task task(default_scene());
  const Eigen::VectorXd a = task.start();
  Eigen::VectorXd b = a, c = a;
  b[0] += 0.3;
  c[0] += 0.3;
  c[1] += 0.1;
  const Trajectory t = make_trajectory(task.world, {a, b, c}, 5);
  ASSERT_EQ(t.waypoints.size(), 5u);
  EXPECT_NEAR(t.joint_length, 0.4, 1e-12);
  for (std::size_t i = 1; i < 5; ++i)
    EXPECT_NEAR((t.waypoints[i].q - t.waypoints[i - 1].q).norm(), 0.1, 1e-12);
  EXPECT_NEAR(t.waypoints[3].q[0], a[0] + 0.3, 1e-12);  // the corner at arc length 0.3
  // Timed from rest to rest: at most 0.5 rad/s along the path (PR2 joint velocities are >= 2
  // rad/s), so longer than the 0.8 s the length takes at that speed throughout.
  EXPECT_GT(t.duration, 0.4 / 0.5);
  EXPECT_EQ(t.waypoints.front().qd.norm(), 0.0);
  EXPECT_EQ(t.waypoints.back().qd.norm(), 0.0);
  const Trajectory u = make_trajectory(task.world, {a, b, c}, 5);
  EXPECT_NEAR(object_path_distance(t, u), 0.0, 1e-15);
}

}  // namespace
}  // namespace coactive
