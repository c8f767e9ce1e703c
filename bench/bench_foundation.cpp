// Foundation benchmarks: forward kinematics of every chain frame, against KDL's recursive FK
// solver on the same chain as the reference, and held-object distance queries.
#include <benchmark/benchmark.h>
#include <kdl/chainfksolverpos_recursive.hpp>

#include <fcl/narrowphase/collision_object.h>
#include <fcl/narrowphase/distance.h>

#include "coactive/collision/collision_world.h"
#include "coactive/collision/geometry.h"
#include "coactive/collision/task_check.h"
#include "coactive/planning/sampler.h"
#include "coactive/robot/ik.h"
#include "coactive/robot/kinematics.h"

namespace {

using namespace coactive;

std::vector<Eigen::VectorXd> configurations(const RobotModel& robot, std::size_t n) {
  Rng rng(1);
  std::vector<Eigen::VectorXd> out;
  for (std::size_t i = 0; i < n; ++i) out.push_back(robot.random_configuration(rng));
  return out;
}

void BM_FkAllFrames(benchmark::State& state, const char* name) {
  const RobotModel robot = RobotModel::load(name);
  const auto qs = configurations(robot, 256);
  std::vector<Pose> frames;
  std::size_t i = 0;
  for (auto _ : state) {
    robot.forward_kinematics(qs[i++ & 255], frames);
    benchmark::DoNotOptimize(frames.data());
  }
  state.counters["frames"] = static_cast<double>(robot.frames().size());
}

void BM_KdlFkAllFrames(benchmark::State& state, const char* name) {
  const RobotModel robot = RobotModel::load(name);
  const KDL::Chain chain = to_kdl_chain(robot);
  KDL::ChainFkSolverPos_recursive solver(chain);
  const auto qs = configurations(robot, 256);
  std::vector<KDL::JntArray> joints;
  for (const auto& q : qs) {
    KDL::JntArray j(static_cast<unsigned int>(q.size()));
    for (unsigned int k = 0; k < q.size(); ++k) j(k) = q[k];
    joints.push_back(j);
  }
  std::vector<KDL::Frame> frames(chain.getNrOfSegments());
  std::size_t i = 0;
  for (auto _ : state) {
    solver.JntToCart(joints[i++ & 255], frames);
    benchmark::DoNotOptimize(frames.data());
  }
}

Scene benchmark_scene() { return default_scene(); }

void BM_HeldObjectDistances(benchmark::State& state) {
  const Scene scene = benchmark_scene();
  const RobotModel robot = RobotModel::load(scene.robot, scene.source);
  const CollisionWorld world(scene, robot);
  auto ws = world.make_workspace();
  const auto qs = configurations(robot, 256);
  std::vector<Pose> poses;
  for (const auto& q : qs) poses.push_back(world.held_pose(robot.tool_pose(q)));
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(world.object_distances(poses[i++ & 255], ws));
  state.counters["objects"] = static_cast<double>(scene.objects.size());
}

// Reference: the same held-object distances as plain FCL calls (libccd GJK, nearest points,
// one solver per pair), without the project's wrapper.
void BM_RawFclDistances(benchmark::State& state) {
  const Scene scene = benchmark_scene();
  const RobotModel robot = RobotModel::load(scene.robot, scene.source);
  const CollisionWorld world(scene, robot);
  const auto qs = configurations(robot, 256);
  std::vector<fcl::Transform3d> poses;
  for (const auto& q : qs) {
    const Pose p = world.held_pose(robot.tool_pose(q));
    fcl::Transform3d t = fcl::Transform3d::Identity();
    t.linear() = p.linear();
    t.translation() = p.translation();
    poses.push_back(t);
  }
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> objects;
  for (const auto& object : scene.objects) {
    fcl::Transform3d t = fcl::Transform3d::Identity();
    t.linear() = object.pose.linear();
    t.translation() = object.pose.translation();
    objects.push_back(std::make_unique<fcl::CollisionObjectd>(make_fcl_geometry(object.shape), t));
  }
  fcl::CollisionObjectd held(make_fcl_geometry(scene.manipulated.shape));
  const fcl::DistanceRequestd request(true, true, 0.0, 0.0, 1e-8, fcl::GST_LIBCCD);
  std::size_t i = 0;
  for (auto _ : state) {
    held.setTransform(poses[i++ & 255]);
    for (const auto& object : objects) {
      fcl::DistanceResultd result;
      fcl::distance(&held, object.get(), request, result);
      benchmark::DoNotOptimize(result.min_distance);
    }
  }
}

void BM_HeldObjectClearance(benchmark::State& state) {
  const Scene scene = benchmark_scene();
  const RobotModel robot = RobotModel::load(scene.robot, scene.source);
  const CollisionWorld world(scene, robot);
  auto ws = world.make_workspace();
  const auto qs = configurations(robot, 256);
  std::vector<Pose> poses;
  for (const auto& q : qs) poses.push_back(world.held_pose(robot.tool_pose(q)));
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(world.clearance(poses[i++ & 255], ws));
}

void BM_ConfigurationValidity(benchmark::State& state) {
  const Scene scene = benchmark_scene();
  const RobotModel robot = RobotModel::load(scene.robot, scene.source);
  const CollisionWorld world(scene, robot);
  auto ws = world.make_workspace();
  const auto qs = configurations(robot, 256);
  std::size_t i = 0, valid = 0;
  for (auto _ : state) valid += world.is_valid(qs[i++ & 255], ws) ? 1 : 0;
  state.counters["valid_fraction"] = static_cast<double>(valid) / static_cast<double>(state.iterations());
}

void BM_IkGoal(benchmark::State& state) {
  const Scene scene = benchmark_scene();
  const RobotModel robot = RobotModel::load(scene.robot, scene.source);
  const CollisionWorld world(scene, robot);
  auto ws = world.make_workspace();
  IkSolver solver(robot);
  std::uint64_t seed = 0;
  for (auto _ : state) {
    IkOptions options;
    options.seed = ++seed;
    benchmark::DoNotOptimize(solver.solve(world.goal_tool_pose(), options,
                                          [&](const Eigen::VectorXd& q) { return world.is_valid(q, ws); }));
  }
}

/// The final check of sampled trajectories (seed 1, 50 waypoints): `which` = "diverse" (the
/// sampler's 20 candidates) or "plain" (20 plain RRTConnect solves), sampled or certified.
void BM_TrajectoryCheck(benchmark::State& state, const char* scene_name, const char* which, bool certified) {
  const Scene scene = builtin_scene(scene_name);
  const RobotModel robot = RobotModel::load(scene.robot, scene.source);
  const CollisionWorld world(scene, robot);
  SamplerOptions options;
  options.count = 20;
  options.threads = 1;
  const Eigen::VectorXd start = start_configuration(scene, robot);
  const SampleReport report = std::string(which) == "plain" ? plain_rrtconnect_trajectories(world, start, options, 20)
                                                             : sample_trajectories(world, start, options);
  SegmentResolution resolution;
  resolution.certified = certified;
  std::size_t valid = 0;
  for (auto _ : state)
    for (const Trajectory& t : report.trajectories) valid += trajectory_is_valid(world, t, resolution) ? 1 : 0;
  state.counters["trajectories"] = static_cast<double>(report.trajectories.size());
  state.counters["valid_fraction"] =
      static_cast<double>(valid) / static_cast<double>(state.iterations() * report.trajectories.size());
}

BENCHMARK_CAPTURE(BM_FkAllFrames, pr2, "pr2");
BENCHMARK_CAPTURE(BM_KdlFkAllFrames, pr2, "pr2");
BENCHMARK_CAPTURE(BM_FkAllFrames, baxter, "baxter");
BENCHMARK_CAPTURE(BM_KdlFkAllFrames, baxter, "baxter");
BENCHMARK(BM_HeldObjectDistances);
BENCHMARK(BM_RawFclDistances);
BENCHMARK(BM_HeldObjectClearance);
BENCHMARK(BM_ConfigurationValidity);
BENCHMARK(BM_IkGoal)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_TrajectoryCheck, pr2_plain_sampled, "default", "plain", false)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_TrajectoryCheck, pr2_plain_certified, "default", "plain", true)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_TrajectoryCheck, pr2_diverse_sampled, "default", "diverse", false)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_TrajectoryCheck, pr2_diverse_certified, "default", "diverse", true)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_TrajectoryCheck, baxter_diverse_sampled, "baxter-checkout", "diverse", false)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_TrajectoryCheck, baxter_diverse_certified, "baxter-checkout", "diverse", true)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
