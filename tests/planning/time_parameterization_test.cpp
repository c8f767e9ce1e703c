#include "coactive/planning/time_parameterization.h"

#include <gtest/gtest.h>

#include <cmath>
#include <algorithm>
#include <numbers>

#include "coactive/collision/collision_world.h"
#include "coactive/collision/task_check.h"
#include "coactive/core/scene.h"
#include "coactive/planning/ros_formats.h"
#include "coactive/planning/sampler.h"
#include "test_support.h"

namespace coactive {
namespace {

/// The time-optimal rest-to-rest motion over a straight line of length d with speed limit v
/// and acceleration limit a: trapezoidal when d >= v^2 / a, else triangular.
double bang_bang_duration(double d, double v, double a) {
  return d >= v * v / a ? d / v + v / a : 2.0 * std::sqrt(d / a);
}

TimeParameterizationOptions fine() {
  TimeParameterizationOptions o;
  o.grid_per_segment = 400;
  o.sample_period = 0.001;
  return o;
}

/// The default scene's world and `count` candidates sampled from its start with `seed`.
struct DefaultTask {
  Scene scene = default_scene();
  RobotModel robot = RobotModel::load(scene.robot, scene.source);
  CollisionWorld world{scene, robot};
  std::vector<Trajectory> sample(std::size_t count, std::uint64_t seed) const {
    SamplerOptions options;
    options.count = count;
    options.seed = seed;
    return sample_trajectories(world, start_configuration(scene, robot), options).trajectories;
  }
};

TEST(TimeParameterization, StraightLineIsTheBangBangProfile) {
  JointLimits limits{Eigen::VectorXd::Constant(1, 0.5), Eigen::VectorXd::Constant(1, 2.0)};
  for (const double d : {2.0, 0.05}) {  // trapezoidal, then triangular
    const TimedTrajectory timed =
        time_parameterize({Eigen::VectorXd::Constant(1, 0.0), Eigen::VectorXd::Constant(1, d)}, limits, fine());
    EXPECT_NEAR(timed.duration, bang_bang_duration(d, 0.5, 2.0), 0.01 * bang_bang_duration(d, 0.5, 2.0)) << d;
    EXPECT_DOUBLE_EQ(timed.samples.front().position[0], 0.0);
    EXPECT_NEAR(timed.samples.back().position[0], d, 1e-9);
    EXPECT_EQ(timed.samples.front().velocity[0], 0.0);
    EXPECT_EQ(timed.samples.back().velocity[0], 0.0);
    // The peak speed is the limit (trapezoid) or sqrt(a d) (triangle).
    double peak = 0.0;
    for (const TimedSample& s : timed.samples) peak = std::max(peak, s.velocity[0]);
    EXPECT_NEAR(peak, std::min(0.5, std::sqrt(2.0 * d)), 0.01 * std::min(0.5, std::sqrt(2.0 * d))) << d;
  }
}

TEST(TimeParameterization, TheSlowestJointGovernsAStraightLine) {
  // Along direction (3, 4) / 5 over 1 rad: joint 2 moves 0.8 rad at most 0.4 rad/s and 1 rad/s^2,
  // joint 1 0.6 rad at most 1 rad/s and 0.5 rad/s^2: path speed <= min(1 / 0.6, 0.4 / 0.8) = 0.5,
  // path acceleration <= min(0.5 / 0.6, 1 / 0.8) = 0.833.
  JointLimits limits{Eigen::Vector2d(1.0, 0.4), Eigen::Vector2d(0.5, 1.0)};
  const TimedTrajectory timed = time_parameterize({Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(0.6, 0.8)}, limits, fine());
  EXPECT_NEAR(timed.duration, bang_bang_duration(1.0, 0.5, 0.5 / 0.6), 0.01 * timed.duration);
}

TEST(TimeParameterization, ContinuousJointsAreUnwrappedAndBadInputIsNamed) {
  JointLimits limits{Eigen::VectorXd::Constant(1, 1.0), Eigen::VectorXd::Constant(1, 1.0)};
  // From 3.1 to -3.1 rad the short way round is 0.083 rad, not 6.2.
  const TimedTrajectory timed = time_parameterize({Eigen::VectorXd::Constant(1, 3.1), Eigen::VectorXd::Constant(1, -3.1)},
                                                  limits, fine(), {true});
  EXPECT_NEAR(timed.samples.back().position[0], 2.0 * std::numbers::pi - 3.1, 1e-9);
  EXPECT_NEAR(timed.duration, bang_bang_duration(2.0 * std::numbers::pi - 6.2, 1.0, 1.0), 0.01);
  // One configuration: one sample at rest.
  EXPECT_EQ(time_parameterize({Eigen::VectorXd::Constant(1, 0.3)}, limits).samples.size(), 1u);
  COACTIVE_EXPECT_INPUT_ERROR(time_parameterize({}, limits), "waypoints: a path needs at least one configuration");
  COACTIVE_EXPECT_INPUT_ERROR(time_parameterize({Eigen::VectorXd::Constant(2, 0.0)}, limits), "waypoints: every configuration needs 1");
  const RobotModel robot = RobotModel::load("pr2");
  TimeParameterizationOptions bad;
  bad.velocity_scale = 1.5;
  COACTIVE_EXPECT_INPUT_ERROR(joint_limits(robot, bad), "--velocity-scale: must be at most 1");
  bad = {};
  bad.acceleration = 0.0;
  COACTIVE_EXPECT_INPUT_ERROR(joint_limits(robot, bad), "--max-acceleration: must be a positive number");
  // 1 rad at 1e-6 rad/s lasts about 10^6 s: beyond an hour, refused before it is sampled.
  const JointLimits crawl{Eigen::VectorXd::Constant(1, 1e-6), Eigen::VectorXd::Constant(1, 1.0)};
  COACTIVE_EXPECT_INPUT_ERROR(time_parameterize({Eigen::VectorXd::Constant(1, 0.0), Eigen::VectorXd::Constant(1, 1.0)}, crawl),
                              "--velocity-scale: timed within these limits the path lasts .* s, beyond 3600 s");
  TimeParameterizationOptions tiny = fine();
  tiny.sample_period = 1e-7;
  COACTIVE_EXPECT_INPUT_ERROR(time_parameterize({Eigen::VectorXd::Constant(1, 0.0), Eigen::VectorXd::Constant(1, 3.0)}, limits, tiny),
                              "--sample-period: more than 10 million samples");
}

TEST(TimeParameterization, SampledCandidatesRunWithinTheLimits) {
  const DefaultTask task;
  const RobotModel& robot = task.robot;
  const CollisionWorld& world = task.world;
  const std::vector<Trajectory> sampled = task.sample(4, 5);
  ASSERT_EQ(sampled.size(), 4u);
  TimeParameterizationOptions timing;
  const JointLimits limits = joint_limits(robot, timing);
  // The URDF's velocity limits are used.
  for (std::size_t j = 0; j < robot.dof(); ++j)
    if (robot.joints()[j].velocity > 0.0) {
      EXPECT_DOUBLE_EQ(limits.velocity[static_cast<Eigen::Index>(j)], robot.joints()[j].velocity);
    }
  CollisionWorkspace workspace = world.make_workspace();
  for (const Trajectory& t : sampled) {
    const TimedTrajectory timed = time_parameterize(t, robot, timing);
    ASSERT_GE(timed.samples.size(), 3u);
    // Rest to rest, from the first waypoint to the last.
    EXPECT_EQ(timed.samples.front().velocity.norm(), 0.0);
    EXPECT_EQ(timed.samples.back().velocity.norm(), 0.0);
    EXPECT_LT((timed.samples.front().position - t.waypoints.front().q).norm(), 1e-9);
    // (continuous joints compared modulo 2 pi)
    const Eigen::VectorXd end = timed.samples.back().position - t.waypoints.back().q;
    for (Eigen::Index j = 0; j < end.size(); ++j)
      EXPECT_NEAR(robot.joints()[static_cast<std::size_t>(j)].continuous() ? std::remainder(end[j], 2.0 * std::numbers::pi) : end[j], 0.0,
                  1e-9);
    // Re-checked here by finite differences of the positions: no joint over a limit.
    const auto& s = timed.samples;
    for (std::size_t k = 0; k + 1 < s.size(); ++k) {
      const double dt = s[k + 1].t - s[k].t;
      ASSERT_GT(dt, 0.0);
      const Eigen::VectorXd v = (s[k + 1].position - s[k].position) / dt;
      for (Eigen::Index j = 0; j < v.size(); ++j) EXPECT_LE(std::abs(v[j]), limits.velocity[j] * (1.0 + 1e-9)) << t.id << " " << k;
      if (k > 0) {
        const double h0 = s[k].t - s[k - 1].t;
        const Eigen::VectorXd a = 2.0 * (v - (s[k].position - s[k - 1].position) / h0) / (h0 + dt);
        for (Eigen::Index j = 0; j < a.size(); ++j) EXPECT_LE(std::abs(a[j]), limits.acceleration[j] * (1.0 + 1e-9)) << t.id << " " << k;
      }
      // Continuous velocity: consecutive samples differ by at most a_max dt (plus rounding).
      for (Eigen::Index j = 0; j < v.size(); ++j)
        EXPECT_LE(std::abs(s[k + 1].velocity[j] - s[k].velocity[j]), limits.acceleration[j] * dt * 1.05 + 1e-9) << t.id << " " << k;
    }
    // The tool stays within 1 mm of the planned (collision-checked) polyline.
    EXPECT_LE(timed.max_tool_deviation, 1e-3) << t.id;
    for (const TimedSample& sample : s) EXPECT_TRUE(world.is_valid(robot.wrap(sample.position), workspace)) << t.id << " " << sample.t;
  }
}

TEST(RosFormats, JointTrajectoryMessage) {
  JointLimits limits{Eigen::VectorXd::Constant(2, 1.0), Eigen::VectorXd::Constant(2, 1.0)};
  TimeParameterizationOptions o;
  o.sample_period = 0.25;
  const TimedTrajectory timed = time_parameterize({Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(1.0, 0.0)}, limits, o);
  const nlohmann::json message = joint_trajectory_to_json({"a", "b"}, timed, "base");
  EXPECT_EQ(message["joint_names"], (nlohmann::json{"a", "b"}));
  EXPECT_EQ(message["header"]["frame_id"], "base");
  ASSERT_EQ(message["points"].size(), timed.samples.size());
  EXPECT_EQ(message["points"][1]["time_from_start"], (nlohmann::json{{"sec", 0}, {"nanosec", 250000000}}));
  // 1 rad at 1 rad/s^2 from rest to rest: 2 s exactly in the closed form.
  const auto& last = message["points"].back();
  EXPECT_NEAR(last["time_from_start"]["sec"].get<double>() + last["time_from_start"]["nanosec"].get<double>() * 1e-9,
              timed.duration, 1e-9);
  EXPECT_NEAR(timed.duration, 2.0, 0.05);
  EXPECT_EQ(last["velocities"], (nlohmann::json{0.0, 0.0}));
  const std::string yaml = joint_trajectory_to_yaml({"a", "b"}, timed, "base");
  EXPECT_NE(yaml.find("joint_names:\n- \"a\"\n- \"b\"\npoints:\n- positions: [0, 0]\n  velocities: [0, 0]"), std::string::npos) << yaml;
  EXPECT_NE(yaml.find("  time_from_start:\n    sec: 0\n    nanosec: 250000000\n"), std::string::npos) << yaml;
}

TEST(RosFormats, CandidatesPlannedElsewhereReadAsTrajectories) {
  const DefaultTask task;
  const RobotModel& robot = task.robot;
  const CollisionWorld& world = task.world;
  const Trajectory planned = task.sample(1, 2).front();
  const TimedTrajectory timed = time_parameterize(planned, robot);
  nlohmann::json message = joint_trajectory_to_json(robot.joint_names(), timed);
  const std::vector<Trajectory> read = trajectories_from_json(JsonField(message, "msg.json"), world);
  ASSERT_EQ(read.size(), 1u);
  EXPECT_EQ(read[0].id, "jt00");
  EXPECT_EQ(read[0].method, "joint-trajectory");
  ASSERT_EQ(read[0].waypoints.size(), timed.samples.size());
  // The first point wrapped as the robot wraps configurations, the path unwrapped from there on.
  const Eigen::VectorXd shift = robot.wrap(timed.samples.front().position) - timed.samples.front().position;
  for (std::size_t k = 0; k < timed.samples.size(); ++k) {
    EXPECT_LT((read[0].waypoints[k].q - (timed.samples[k].position + shift)).norm(), 1e-9);
    EXPECT_NEAR(read[0].waypoints[k].t, timed.samples[k].t, 1e-9);
  }
  {
    // A continuous joint (the forearm roll) passing pi: read the short way, as it moved, not
    // wrapped point by point into a jump of 2 pi.
    const auto names = robot.joint_names();
    const auto roll = static_cast<std::size_t>(std::find(names.begin(), names.end(), "r_forearm_roll_joint") - names.begin());
    ASSERT_TRUE(robot.joints()[roll].continuous());
    nlohmann::json rolled = message;
    const std::size_t n = rolled["points"].size();
    for (std::size_t k = 0; k < n; ++k) rolled["points"][k]["positions"][roll] = 3.0 + 0.4 * static_cast<double>(k) / static_cast<double>(n - 1);
    const Trajectory through = trajectories_from_json(JsonField(rolled, "roll.json"), world).front();
    for (std::size_t k = 0; k < n; ++k)
      EXPECT_NEAR(through.waypoints[k].q[static_cast<Eigen::Index>(roll)], 3.0 + 0.4 * static_cast<double>(k) / static_cast<double>(n - 1), 1e-12);
  }
  // Frames by forward kinematics: the tool at the last point is the planned one's.
  EXPECT_LT((read[0].waypoints.back().tool.translation() - planned.waypoints.back().tool.translation()).norm(), 1e-9);
  // Joints in another order are matched by name; a RobotTrajectory and a list of them read alike.
  nlohmann::json reordered = message;
  std::reverse(reordered["joint_names"].begin(), reordered["joint_names"].end());
  for (auto& p : reordered["points"]) std::reverse(p["positions"].begin(), p["positions"].end());
  const nlohmann::json list = nlohmann::json::array({nlohmann::json{{"joint_trajectory", reordered}}, message});
  const std::vector<Trajectory> both = trajectories_from_json(JsonField(list, "list.json"), world);
  ASSERT_EQ(both.size(), 2u);
  EXPECT_EQ(both[1].id, "jt01");
  for (std::size_t k = 0; k < both[0].waypoints.size(); ++k) EXPECT_LT((both[0].waypoints[k].q - both[1].waypoints[k].q).norm(), 1e-12);
  // Bad input names the field.
  nlohmann::json bad = message;
  bad["joint_names"][0] = "l_elbow_flex_joint";
  COACTIVE_EXPECT_INPUT_ERROR(trajectories_from_json(JsonField(bad, "bad.json"), world),
                              "bad\\.json: joint_names: names joint 'l_elbow_flex_joint', which is not on the scene robot's chain");
  bad = message;
  bad["points"][3]["time_from_start"]["nanosec"] = 2e9;
  COACTIVE_EXPECT_INPUT_ERROR(trajectories_from_json(JsonField(bad, "bad.json"), world),
                              "bad\\.json: points\\[3\\]\\.time_from_start: expected whole sec and nanosec");
  bad = message;
  bad["points"][2]["positions"].erase(0);
  COACTIVE_EXPECT_INPUT_ERROR(trajectories_from_json(JsonField(bad, "bad.json"), world),
                              "bad\\.json: points\\[2\\]\\.positions: expected 7 positions");
  // Time stamps: within [0, 3600] s (one at 2^40 s took gigabytes to sample), and no jump to
  // another configuration in no time.
  bad = message;
  bad["points"].back()["time_from_start"] = {{"sec", 1099511627776.0}, {"nanosec", 0}};
  COACTIVE_EXPECT_INPUT_ERROR(trajectories_from_json(JsonField(bad, "bad.json"), world),
                              "time_from_start: a time stamp must lie in \\[0, 3600\\] s");
  bad = message;
  bad["points"][0]["time_from_start"] = {{"sec", -1}, {"nanosec", 0}};
  COACTIVE_EXPECT_INPUT_ERROR(trajectories_from_json(JsonField(bad, "bad.json"), world),
                              "points\\[0\\]\\.time_from_start: a time stamp must lie in \\[0, 3600\\] s, got -1");
  bad = message;
  bad["points"][2]["time_from_start"] = bad["points"][1]["time_from_start"];
  COACTIVE_EXPECT_INPUT_ERROR(trajectories_from_json(JsonField(bad, "bad.json"), world),
                              "points\\[2\\]\\.time_from_start: the same time stamp as the waypoint before, at another "
                              "configuration");
}

}  // namespace
}  // namespace coactive

namespace coactive {
namespace {

TEST(TimeParameterization, EachJointKeepsItsOwnAccelerationLimit) {
  // The built-in Panda's published limits differ per joint (7.5 to 20 rad/s^2): the timed
  // candidates use them, each joint within its own, re-checked by finite differences.
  const Scene scene = builtin_scene("panda-kitchen");
  const RobotModel robot = RobotModel::load(scene.robot, scene.source);
  const CollisionWorld world(scene, robot);
  SamplerOptions options;
  options.count = 2;
  options.seed = 3;
  const SampleReport report = sample_trajectories(world, start_configuration(scene, robot), options);
  const std::vector<Trajectory>& sampled = report.trajectories;
  ASSERT_EQ(sampled.size(), 2u) << report.message;
  const TimeParameterizationOptions timing;
  const JointLimits limits = joint_limits(robot, timing);
  EXPECT_DOUBLE_EQ(limits.acceleration[1], 7.5);
  EXPECT_DOUBLE_EQ(limits.acceleration[6], 20.0);
  double above_default = 0.0;  // the largest acceleration beyond the uniform 1.5 rad/s^2 of robots without limits
  for (const Trajectory& t : sampled) {
    const TimedTrajectory timed = time_parameterize(t, robot, timing);
    const auto& s = timed.samples;
    for (std::size_t k = 1; k + 1 < s.size(); ++k) {
      const double h0 = s[k].t - s[k - 1].t, h1 = s[k + 1].t - s[k].t;
      const Eigen::VectorXd a =
          2.0 * ((s[k + 1].position - s[k].position) / h1 - (s[k].position - s[k - 1].position) / h0) / (h0 + h1);
      for (Eigen::Index j = 0; j < a.size(); ++j) {
        EXPECT_LE(std::abs(a[j]), limits.acceleration[j] * (1.0 + 1e-9)) << t.id << " joint " << j << " sample " << k;
        above_default = std::max(above_default, std::abs(a[j]));
      }
    }
    const LimitCheck check = check_limits(timed, limits);
    EXPECT_LE(check.acceleration_ratio, 1.0 + 1e-9);
    EXPECT_LE(check.velocity_ratio, 1.0 + 1e-9);
  }
  EXPECT_GT(above_default, 1.5);  // the per-joint limits are what bounds the motion
}

}  // namespace
}  // namespace coactive

namespace coactive {
namespace {

TEST(TimeParameterization, JointSpeedBoundsTheNormOfTheVelocities) {
  // A diagonal line of two joints, each joint's own limits far away: the joint-space speed bound
  // (0.5 rad/s) and the acceleration limits (2 rad/s^2 per joint, so 2 sqrt 2 along the
  // diagonal) make a bang-bang profile along the path.
  JointLimits limits{Eigen::VectorXd::Constant(2, 10.0), Eigen::VectorXd::Constant(2, 2.0), 0.5};
  const double d = std::sqrt(2.0);
  const TimedTrajectory timed = time_parameterize({Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(1.0, 1.0)}, limits, fine());
  EXPECT_NEAR(timed.duration, bang_bang_duration(d, 0.5, 2.0 * std::sqrt(2.0)), 0.01 * timed.duration);
  double fastest = 0.0;
  for (const TimedSample& s : timed.samples) fastest = std::max(fastest, s.velocity.norm());
  EXPECT_LE(fastest, 0.5 * (1.0 + 1e-9));
  EXPECT_GT(fastest, 0.49);
  EXPECT_LE(check_limits(timed, limits).joint_speed_ratio, 1.0 + 1e-9);
  // The states at the two waypoints: at rest, at the start and at the duration.
  ASSERT_EQ(timed.waypoints.size(), 2u);
  EXPECT_EQ(timed.waypoints.front().t, 0.0);
  EXPECT_EQ(timed.waypoints.front().velocity.norm(), 0.0);
  EXPECT_DOUBLE_EQ(timed.waypoints.back().t, timed.duration);
  EXPECT_EQ(timed.waypoints.back().velocity.norm(), 0.0);
  TimeParameterizationOptions bad;
  bad.joint_speed = 0.0;
  COACTIVE_EXPECT_INPUT_ERROR(joint_limits(RobotModel::load(default_scene().robot, ""), bad), "--joint-speed: must be a positive number");
}

/// Position and velocity of the timed samples at time t (linear between samples).
std::pair<Eigen::VectorXd, Eigen::VectorXd> sampled_state(const TimedTrajectory& timed, double t) {
  const auto& s = timed.samples;
  std::size_t k = 0;
  while (k + 2 < s.size() && s[k + 1].t < t) ++k;
  const double f = std::clamp((t - s[k].t) / (s[k + 1].t - s[k].t), 0.0, 1.0);
  return {(1 - f) * s[k].position + f * s[k + 1].position, (1 - f) * s[k].velocity + f * s[k + 1].velocity};
}

TEST(TimeParameterization, CandidatesCarryTheirTiming) {
  const DefaultTask task;
  const RobotModel& robot = task.robot;
  const std::vector<Trajectory> sampled = task.sample(3, 7);
  ASSERT_EQ(sampled.size(), 3u);
  const SamplerOptions options;  // the timing the candidates were sampled with
  const JointLimits limits = joint_limits(robot, options.timing);
  for (const Trajectory& t : sampled) {
    SCOPED_TRACE(t.id);
    const TimedTrajectory timed = time_parameterize(t, robot, options.timing);
    EXPECT_DOUBLE_EQ(t.duration, timed.duration);
    EXPECT_DOUBLE_EQ(t.waypoints.back().t, t.duration);
    EXPECT_EQ(t.waypoints.front().t, 0.0);
    EXPECT_EQ(t.waypoints.front().qd.norm(), 0.0);
    EXPECT_EQ(t.waypoints.back().qd.norm(), 0.0);
    for (std::size_t i = 0; i < t.waypoints.size(); ++i) {
      const Waypoint& w = t.waypoints[i];
      ASSERT_EQ(w.qd.size(), 7);
      ASSERT_EQ(w.qdd.size(), 7);
      if (i > 0) {
        EXPECT_GT(w.t, t.waypoints[i - 1].t) << i;
      }
      EXPECT_LE(w.qd.norm(), limits.joint_speed * (1.0 + 1e-9)) << i;
      for (Eigen::Index j = 0; j < 7; ++j) {
        EXPECT_LE(std::abs(w.qd[j]), limits.velocity[j] * (1.0 + 1e-9)) << i;
        EXPECT_LE(std::abs(w.qdd[j]), limits.acceleration[j] * (1.0 + 1e-6)) << i;
      }
      // The timed samples (every 10 ms, computed along another path of the code) pass the
      // waypoint at its time, moving at its velocity: at most 1.5 rad/s^2 x 10 ms apart.
      const auto [q, qd] = sampled_state(timed, w.t);
      EXPECT_LT((q - w.q).cwiseAbs().maxCoeff(), 1e-3) << i;
      EXPECT_LT((qd - w.qd).cwiseAbs().maxCoeff(), 0.02) << i;
    }
  }
  // A trajectory set keeps them: written and read back, the same times, velocities and
  // accelerations.
  const nlohmann::json set = trajectory_set_to_json(task.scene.name, robot, sampled, nlohmann::json::object());
  const std::vector<Trajectory> read = trajectories_from_json(JsonField(set, "set.json"), task.world);
  ASSERT_EQ(read.size(), 3u);
  for (std::size_t k = 0; k < read.size(); ++k)
    for (std::size_t i = 0; i < read[k].waypoints.size(); ++i) {
      EXPECT_EQ(read[k].waypoints[i].t, sampled[k].waypoints[i].t);
      EXPECT_EQ(read[k].waypoints[i].qd, sampled[k].waypoints[i].qd);
      EXPECT_EQ(read[k].waypoints[i].qdd, sampled[k].waypoints[i].qdd);
    }
  nlohmann::json half = set;
  half["trajectories"][0]["waypoints"][4].erase("qdd");
  COACTIVE_EXPECT_INPUT_ERROR(trajectories_from_json(JsonField(half, "set.json"), task.world),
                              "set\\.json: trajectories\\[0\\]\\.waypoints\\[4\\]\\.qdd: ");
}

TEST(RosFormats, AMessageWithoutVelocitiesIsTimedHere) {
  const DefaultTask task;
  const RobotModel& robot = task.robot;
  const CollisionWorld& world = task.world;
  const Trajectory planned = task.sample(1, 2).front();
  // Positions every waypoint, one second apart, no velocities: a path with times, not a motion.
  nlohmann::json message = {{"joint_names", robot.joint_names()}, {"points", nlohmann::json::array()}};
  for (std::size_t i = 0; i < planned.waypoints.size(); ++i) {
    const Eigen::VectorXd& q = planned.waypoints[i].q;
    message["points"].push_back({{"positions", std::vector<double>(q.data(), q.data() + q.size())},
                                 {"time_from_start", {{"sec", i}, {"nanosec", 0}}}});
  }
  // Timed as the sampler times its own: the same path, so the same times and velocities; the
  // same with the empty lists a message leaves unset fields as.
  nlohmann::json unset = message;
  for (auto& p : unset["points"]) p["velocities"] = p["accelerations"] = nlohmann::json::array();
  for (const nlohmann::json& m : {message, unset}) {
    const Trajectory read = trajectories_from_json(JsonField(m, "msg.json"), world).front();
    ASSERT_EQ(read.waypoints.size(), planned.waypoints.size());
    EXPECT_NEAR(read.duration, planned.duration, 1e-9);
    for (std::size_t i = 0; i < read.waypoints.size(); ++i) {
      EXPECT_NEAR(read.waypoints[i].t, planned.waypoints[i].t, 1e-9) << i;
      EXPECT_LT((read.waypoints[i].qd - planned.waypoints[i].qd).norm(), 1e-9) << i;
    }
  }
  // With velocities and accelerations at every point the message's own timing is kept.
  for (auto& p : message["points"]) {
    p["velocities"] = std::vector<double>(7, 0.0);
    p["accelerations"] = std::vector<double>(7, 0.0);
  }
  const Trajectory kept = trajectories_from_json(JsonField(message, "msg.json"), world).front();
  EXPECT_EQ(kept.waypoints[3].t, 3.0);
  EXPECT_EQ(kept.duration, static_cast<double>(planned.waypoints.size() - 1));
  message["points"][2]["velocities"].erase(0);
  COACTIVE_EXPECT_INPUT_ERROR(trajectories_from_json(JsonField(message, "msg.json"), world),
                              "msg\\.json: points\\[2\\]\\.velocities: expected 7 velocities");
}

}  // namespace
}  // namespace coactive
