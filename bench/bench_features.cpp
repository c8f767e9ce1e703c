// Feature benchmarks: trajectories featurised per second (50 waypoints, 10 scene objects), and
// the distance queries alone on the same waypoints as the reference; the timing of a candidate
// beside them.
#include <benchmark/benchmark.h>

#include "coactive/features/features.h"
#include "coactive/planning/sampler.h"
#include "coactive/planning/time_parameterization.h"

namespace {

using namespace coactive;

/// The default scene with four more objects on the table: 10 objects.
Scene ten_object_scene() {
  Scene scene = default_scene();
  const char* names[] = {"mug", "plate", "knife", "kettle"};
  const double xs[] = {1.1, 0.95, 0.6, 1.15};
  const double ys[] = {0.0, -0.5, 0.45, 0.5};
  for (int i = 0; i < 4; ++i) {
    SceneObject object;
    object.name = names[i];
    object.shape = i % 2 ? Shape{Cylinder{0.1, 0.02}} : Shape{Box{Eigen::Vector3d(0.08, 0.08, 0.1)}};
    object.pose = Pose::Identity();
    object.pose.translation() = Eigen::Vector3d(xs[i], ys[i], 0.8);
    object.attributes = AttributeMask{1} << static_cast<unsigned>(i + 1);
    scene.objects.push_back(object);
  }
  return scene;
}

struct Setup {
  Setup() : scene(ten_object_scene()), robot(RobotModel::load(scene.robot, scene.source)), world(scene, robot) {
    SamplerOptions options;
    options.count = 8;
    options.seed = 1;
    trajectories = sample_trajectories(world, robot.default_start(), options).trajectories;
  }
  Scene scene;
  RobotModel robot;
  CollisionWorld world;
  std::vector<Trajectory> trajectories;
};

Setup& setup() {
  static Setup instance;
  return instance;
}

void BM_TrajectoryFeatures(benchmark::State& state) {
  Setup& s = setup();
  auto ws = s.world.make_workspace();
  std::size_t i = 0;
  for (auto _ : state)
    benchmark::DoNotOptimize(trajectory_features(s.world, s.trajectories[i++ % s.trajectories.size()], {}, ws));
  state.counters["objects"] = static_cast<double>(s.scene.objects.size());
  state.counters["waypoints"] = static_cast<double>(s.trajectories[0].waypoints.size());
  state.counters["trajectories_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

// Reference: only the distance queries the features make (waypoint_geometry at every waypoint).
void BM_DistanceQueriesOnly(benchmark::State& state) {
  Setup& s = setup();
  auto ws = s.world.make_workspace();

  std::size_t i = 0;
  for (auto _ : state) {
    const Trajectory& t = s.trajectories[i++ % s.trajectories.size()];
    for (const Waypoint& w : t.waypoints) benchmark::DoNotOptimize(waypoint_geometry(s.world, w.object, {}, ws));
  }
  state.counters["trajectories_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

void BM_CandidateSetFeatures(benchmark::State& state) {
  Setup& s = setup();
  for (auto _ : state) benchmark::DoNotOptimize(candidate_features(s.world, s.trajectories, {}, static_cast<std::size_t>(state.range(0))));
  state.counters["trajectories_per_s"] = benchmark::Counter(
      static_cast<double>(state.iterations() * static_cast<long>(s.trajectories.size())), benchmark::Counter::kIsRate);
}

// Timing one candidate (time_trajectory: the spline, the reachability analysis, the samples'
// check and the tool's deviation), beside the features of the same trajectories above.
void BM_TimeTrajectory(benchmark::State& state) {
  Setup& s = setup();
  std::size_t i = 0;
  for (auto _ : state) {
    Trajectory t = s.trajectories[i++ % s.trajectories.size()];
    time_trajectory(t, s.robot);
    benchmark::DoNotOptimize(t.duration);
  }
  state.counters["trajectories_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

BENCHMARK(BM_TrajectoryFeatures)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_TimeTrajectory)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_DistanceQueriesOnly)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_CandidateSetFeatures)->Arg(1)->Arg(2)->Unit(benchmark::kMicrosecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
