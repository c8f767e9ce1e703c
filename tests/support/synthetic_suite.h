#pragma once

#include <gtest/gtest.h>

#include <algorithm>

#include "coactive/collision/task_check.h"
#include "coactive/planning/sampler.h"
#include "test_support.h"

namespace coactive::testing {

/// A small synthetic suite: two tasks on the default kitchen scene, each with a training and
/// a test scenario (the laptop moved), 10 candidates each, labelled so that lower paths of the
/// cup are better (5 for the lowest fifth, 1 for the highest).
inline void write_synthetic_suite(const TempDir& dir) {
  nlohmann::json tasks = nlohmann::json::array();
  for (int t = 0; t < 2; ++t) {
    nlohmann::json scenarios = nlohmann::json::array();
    for (int s = 0; s < 2; ++s) {
      Scene scene = default_scene();
      scene.objects[1].pose.translation().y() -= 0.04 * (2 * t + s);  // the laptop
      scene.objects[2].pose.translation().y() -= 0.04 * (2 * t + s);  // and its screen
      const std::string id = "t" + std::to_string(t) + "s" + std::to_string(s);
      dir.write(id + "/scene.json", scene_to_json(scene).dump());
      const RobotModel robot = RobotModel::load(scene.robot, scene.source);
      const CollisionWorld world(scene, robot);
      SamplerOptions options;
      options.count = 10;
      options.seed = static_cast<std::uint64_t>(10 + 2 * t + s);
      const SampleReport report = sample_trajectories(world, start_configuration(scene, robot), options);
      EXPECT_EQ(report.status, SampleStatus::kComplete);
      dir.write(id + "/trajectories.json",
                trajectory_set_to_json(scene.name, robot, report.trajectories, nlohmann::json::object()).dump());
      std::vector<std::pair<double, std::string>> heights;
      for (const auto& trajectory : report.trajectories) {
        double h = 0;
        for (const auto& w : trajectory.waypoints) h = std::max(h, w.object.translation().z());
        heights.emplace_back(h, trajectory.id);
      }
      std::sort(heights.begin(), heights.end());
      nlohmann::json labels = nlohmann::json::object();
      for (std::size_t i = 0; i < heights.size(); ++i)
        labels[heights[i].second] = 5 - static_cast<int>(i * 5 / heights.size());
      dir.write(id + "/labels.json", nlohmann::json{{"labels", labels}}.dump());
      scenarios.push_back({{"id", id},
                           {"role", s == 0 ? "train" : "test"},
                           {"environment", "kitchen"},
                           {"object", "cup"},
                           {"scene", id + "/scene.json"},
                           {"trajectories", id + "/trajectories.json"},
                           {"labels", id + "/labels.json"}});
    }
    tasks.push_back({{"id", "task" + std::to_string(t)},
                     {"category", t == 0 ? "manipulation" : "environment"},
                     {"scenarios", scenarios}});
  }
  dir.write("suite.json", nlohmann::json{{"name", "synthetic"},
                                         {"attributes", AttributeVocabulary::default_vocabulary().names()},
                                         {"tasks", tasks}}
                              .dump());
}

}  // namespace coactive::testing
