// `coactive bench sample`: the sampler against the plain planner on the built-in scenes.
#include "command_support.h"

namespace coactive::cli {

int run_bench_sample(const BenchSampleOptions& options, const CommonOptions& common) {
  using Clock = std::chrono::steady_clock;
  if (options.repeat == 0) throw InputError("", "--repeat", "must be at least 1");
  if (options.count == 0) throw InputError("", "--count", "must be at least 1");
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0.0 : v[v.size() / 2];
  };
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  nlohmann::json rows = nlohmann::json::array();
  if (!common.json)
    std::cout << "bench sample: " << options.count << " trajectories per run, median of " << options.repeat
              << " runs, " << cores << " hardware threads\n"
              << std::left << std::setw(26) << "scene" << std::right << std::setw(14) << "plain traj/s" << std::setw(15)
              << "diverse traj/s" << std::setw(8) << "ratio" << std::setw(16) << "diverse wall s" << std::setw(10)
              << "threads" << std::setw(14) << "plain ms/traj" << std::setw(16) << "plain distinct" << std::setw(16) << "ratio/distinct" << "\n";
  for (const std::string& name : options.scenes) {
    const LoadedTask task(read_scene(name), common);
    const Scene& scene = task.scene;
    const CollisionWorld& world = task.world;
    const Eigen::VectorXd start = validate_task(world);
    std::vector<double> plain_per, diverse_per, wall, plain_distinct;
    for (std::size_t r = 0; r < options.repeat; ++r) {
      SamplerOptions sampler;
      sampler.count = options.count;
      sampler.seed = options.seed + r;
      sampler.segment_resolution.certified = !options.sampled_segments;
      sampler.diversity.level = !options.no_level;
      sampler.diversity.level_focus_fraction = options.level_focus_fraction;
      sampler.threads = 1;
      const SampleReport plain = plain_rrtconnect_trajectories(world, start, sampler, options.count);
      const SampleReport one = sample_trajectories(world, start, sampler);
      sampler.threads = 0;
      const auto t0 = Clock::now();
      const SampleReport all = sample_trajectories(world, start, sampler);
      const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
      if (plain.trajectories.empty() || one.trajectories.empty() || all.trajectories.empty()) {
        const std::string reason = !one.message.empty() ? one.message : !plain.message.empty() ? plain.message : all.message;
        return report_error(common.json, ExitCode::kInfeasible, scene.source, "", "bench sample found no trajectory: " + reason);
      }
      plain_per.push_back(plain.seconds / static_cast<double>(plain.trajectories.size()));
      // How many of the plain trajectories are distinct by the sampler's own criterion.
      std::vector<const Trajectory*> distinct;
      for (const Trajectory& t : plain.trajectories) {
        bool far = true;
        for (const Trajectory* other : distinct) far = far && object_path_distance(t, *other) >= sampler.diversity.min_separation;
        if (far) distinct.push_back(&t);
      }
      plain_distinct.push_back(static_cast<double>(distinct.size()));
      diverse_per.push_back(one.seconds / static_cast<double>(one.trajectories.size()));
      wall.push_back(seconds);
    }
    const double p = median(plain_per), d = median(diverse_per), w = median(wall), k = median(plain_distinct);
    rows.push_back({{"scene", scene.name},
                    {"plain_trajectories_per_second", 1.0 / p},
                    {"diverse_trajectories_per_second_one_thread", 1.0 / d},
                    {"ratio_diverse_to_plain_time_per_trajectory", d / p},
                    {"diverse_wall_seconds_all_threads", w},
                    {"plain_distinct_of_count", k},
                    {"ratio_per_distinct_trajectory", d / (p * static_cast<double>(options.count) / k)},
                    {"threads", cores},
                    {"count", options.count}});
    if (!common.json)
      std::cout << std::left << std::setw(26) << scene.name << std::right << std::setw(14) << fixed(1.0 / p, 1)
                << std::setw(15) << fixed(1.0 / d, 1) << std::setw(8) << fixed(d / p, 2) << std::setw(16) << fixed(w, 3)
                << std::setw(10) << cores << std::setw(14) << fixed(1000 * p, 2) << std::setw(16) << fixed(k, 0)
                << std::setw(16) << fixed(d / (p * static_cast<double>(options.count) / k), 2) << "\n";
  }
  if (common.json) std::cout << nlohmann::json{{"bench", "sample"}, {"results", rows}}.dump(2) << "\n";
  return 0;
}

}  // namespace coactive::cli
