// The benchmark suites: task counts, splits, valid and solvable scenes, determinism, datasets.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <set>

#include "coactive/collision/task_check.h"
#include "coactive/core/error.h"
#include "coactive/eval/dataset.h"
#include "coactive/planning/sampler.h"
#include "coactive/robot/robot_model.h"
#include "coactive/suites/suite.h"
#include "test_support.h"

namespace coactive {
namespace {

const Suite& household() {
  static const Suite suite = make_suite("household", 1);
  return suite;
}
const Suite& grocery() {
  static const Suite suite = make_suite("grocery", 1);
  return suite;
}

const SuiteScenario& scenario_of(const Suite& suite, const std::string& task, const std::string& scenario) {
  for (const SuiteTask& t : suite.tasks)
    if (t.id == task)
      for (const SuiteScenario& s : t.scenarios)
        if (s.id == scenario) return s;
  throw std::runtime_error("no scenario " + task + "/" + scenario);
}

Eigen::AlignedBox3d bounds(const Shape& shape, const Pose& pose) {
  Eigen::Vector3d half;
  if (const auto* box = std::get_if<Box>(&shape)) half = box->size / 2;
  else if (const auto* cylinder = std::get_if<Cylinder>(&shape)) half << cylinder->radius, cylinder->radius, cylinder->length / 2;
  else half = Eigen::Vector3d::Constant(std::get<Sphere>(shape).radius);
  return {pose.translation() - half, pose.translation() + half};
}

TEST(Suites, HouseholdHas35TasksOnThePr2) {
  const Suite& suite = household();
  EXPECT_EQ(suite.name, "household");
  EXPECT_EQ(suite.robot, "pr2");
  ASSERT_EQ(suite.tasks.size(), 35u);
  std::map<std::string, int> categories, activities;
  std::set<std::string> ids, objects, environments;
  for (const SuiteTask& task : suite.tasks) {
    ++categories[task.category];
    ++activities[task.activity];
    EXPECT_TRUE(ids.insert(task.id).second) << task.id;
    for (const SuiteScenario& s : task.scenarios) {
      EXPECT_EQ(s.scene.robot.model, "pr2");
      objects.insert(s.object);
      environments.insert(s.environment);
    }
  }
  EXPECT_EQ(categories["manipulation"], 15);
  EXPECT_EQ(categories["environment"], 10);
  EXPECT_EQ(categories["human"], 10);
  EXPECT_EQ(categories.size(), 3u);
  EXPECT_GE(activities["pour"], 4);
  EXPECT_GE(activities["insert"], 4);
  EXPECT_GE(activities["pick-and-place"], 20);
  // The paper's household objects.
  for (const char* name : {"cup", "bowl", "bottle", "pen", "cereal_box", "flower_vase", "tomato", "egg_carton",
                           "metal_box", "kitchen_knife", "hot_coffee", "bowl_of_water"})
    EXPECT_TRUE(objects.count(name)) << name;
  EXPECT_GE(environments.size(), 6u);
  EXPECT_EQ(suite.scenario_count(), 35u * 5);
}

TEST(Suites, GroceryHas16TasksOnTheBaxter) {
  const Suite& suite = grocery();
  EXPECT_EQ(suite.robot, "baxter");
  ASSERT_EQ(suite.tasks.size(), 16u);
  std::map<std::string, int> categories;
  for (const SuiteTask& task : suite.tasks) {
    ++categories[task.category];
    EXPECT_EQ(task.activity, "pick-and-place");
    for (const SuiteScenario& s : task.scenarios) {
      EXPECT_EQ(s.scene.robot.model, "baxter");
      // A checkout: a conveyor or an item scale, a bagging area and a customer.
      int customers = 0;
      for (const SceneObject& object : s.scene.objects)
        if (object.name == "customer") ++customers;
      EXPECT_EQ(customers, 1) << s.scene.name;
    }
  }
  EXPECT_EQ(categories["manipulation"], 6);
  EXPECT_EQ(categories["environment"], 5);
  EXPECT_EQ(categories["human"], 5);
}

TEST(Suites, EveryTaskHasTheGeneralisationSplits) {
  for (const Suite* suite : {&household(), &grocery()}) {
    for (const SuiteTask& task : suite->tasks) {
      std::map<std::string, const SuiteScenario*> by_split;
      int train = 0, test = 0;
      for (const SuiteScenario& s : task.scenarios) {
        (s.role == "train" ? train : test)++;
        EXPECT_EQ(s.role == "train", s.split == "train") << task.id << "/" << s.id;
        by_split[s.split] = &s;
        EXPECT_EQ(s.scene.manipulated.name, s.object);
      }
      EXPECT_GE(train, 2) << task.id;
      EXPECT_GE(test, 3) << task.id;
      ASSERT_TRUE(by_split.count("train") && by_split.count("new-object") && by_split.count("new-environment") &&
                  by_split.count("new-both"))
          << task.id;
      const SuiteScenario& base = *by_split["train"];
      EXPECT_EQ(by_split["new-object"]->environment, base.environment) << task.id;
      EXPECT_NE(by_split["new-object"]->object, base.object) << task.id;
      EXPECT_NE(by_split["new-environment"]->environment, base.environment) << task.id;
      EXPECT_EQ(by_split["new-environment"]->object, base.object) << task.id;
      EXPECT_NE(by_split["new-both"]->environment, base.environment) << task.id;
      EXPECT_NE(by_split["new-both"]->object, base.object) << task.id;
    }
  }
}

/// Every object rests on the floor or on the top face of an object under it, and no two objects overlap (axis-aligned shapes: closed-form boxes).
void expect_resting_and_apart(const Scene& scene, double floor_z) {
  std::vector<Eigen::AlignedBox3d> boxes;
  for (const SceneObject& object : scene.objects) {
    EXPECT_TRUE(object.pose.linear().isIdentity(1e-12)) << scene.name << ": " << object.name;
    boxes.push_back(bounds(object.shape, object.pose));
  }
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    const Eigen::AlignedBox3d& box = boxes[i];
    bool supported = std::abs(box.min().z() - floor_z) < 1e-3;
    for (std::size_t j = 0; j < boxes.size() && !supported; ++j) {
      if (j == i || std::abs(box.min().z() - boxes[j].max().z()) > 1e-3) continue;
      // Footprints overlap (a shelf board spans two side panels).
      supported = box.min().x() < boxes[j].max().x() && boxes[j].min().x() < box.max().x() &&
                  box.min().y() < boxes[j].max().y() && boxes[j].min().y() < box.max().y();
    }
    EXPECT_TRUE(supported) << scene.name << ": " << scene.objects[i].name << " rests on nothing";
    for (std::size_t j = i + 1; j < boxes.size(); ++j) {
      const Eigen::AlignedBox3d overlap = box.intersection(boxes[j]);
      const double volume = overlap.isEmpty() ? 0.0 : overlap.volume();
      EXPECT_LT(volume, 1e-9) << scene.name << ": " << scene.objects[i].name << " and " << scene.objects[j].name;
    }
  }
}

TEST(Suites, ObjectsRestOnSurfacesAndDoNotOverlap) {
  for (const auto& [suite, floor_z] : {std::pair{&household(), 0.0}, std::pair{&grocery(), -0.95}}) {
    for (const SuiteTask& task : suite->tasks)
      for (const SuiteScenario& s : task.scenarios) {
        expect_resting_and_apart(s.scene, floor_z);
        EXPECT_GE(s.scene.objects.size(), 6u) << s.scene.name;  // furniture and clutter
        ASSERT_TRUE(s.scene.table.has_value());
        EXPECT_TRUE(s.scene.find_object(*s.scene.table).has_value());
      }
  }
}

/// check_task passes (no InputError) and the goal is reachable by a collision-free configuration.
void expect_valid_tasks(const Suite& suite) {
  std::map<std::string, RobotModel> robots;  // by environment: the locked joints differ
  for (const SuiteTask& task : suite.tasks)
    for (const SuiteScenario& s : task.scenarios) {
      const RobotModel robot = RobotModel::load(s.scene.robot, s.scene.source);
      const CollisionWorld world(s.scene, robot);
      try {
        const TaskCheck check = check_task(world);
        EXPECT_TRUE(check.goal.success) << s.scene.name << ": " << check.goal.reason;
        EXPECT_GT(check.start_clearance, 0.0) << s.scene.name;
      } catch (const InputError& e) {
        ADD_FAILURE() << e.what();
      }
    }
}

TEST(Suites, EveryHouseholdScenarioPassesTheTaskCheck) { expect_valid_tasks(household()); }
TEST(Suites, EveryGroceryScenarioPassesTheTaskCheck) { expect_valid_tasks(grocery()); }
TEST(Suites, AnotherSeedStillGivesValidTasks) {
  expect_valid_tasks(make_suite("grocery", 2));
  const Suite suite = make_suite("household", 3);
  for (const SuiteTask& task : suite.tasks)
    for (const SuiteScenario& s : task.scenarios) expect_resting_and_apart(s.scene, 0.0);
}

TEST(Suites, SameSeedSameBytesOtherSeedOtherPlacements) {
  for (const std::string name : {"household", "grocery"}) {
    const Suite a = make_suite(name, 5), b = make_suite(name, 5), c = make_suite(name, 6);
    ASSERT_EQ(a.tasks.size(), c.tasks.size());
    std::size_t differing = 0, scenes = 0;
    for (std::size_t t = 0; t < a.tasks.size(); ++t)
      for (std::size_t s = 0; s < a.tasks[t].scenarios.size(); ++s) {
        const std::string first = scene_to_json(a.tasks[t].scenarios[s].scene).dump();
        EXPECT_EQ(first, scene_to_json(b.tasks[t].scenarios[s].scene).dump());
        const Scene& other = c.tasks[t].scenarios[s].scene;
        const Scene& scene = a.tasks[t].scenarios[s].scene;
        ++scenes;
        if (!scene.manipulated.goal.translation().isApprox(other.manipulated.goal.translation(), 1e-9)) ++differing;
      }
    EXPECT_EQ(differing, scenes) << name << ": every goal moves with the seed";
  }
}

TEST(Suites, UnknownSuiteNamesTheOption) {
  try {
    (void)make_suite("warehouse", 1);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "--suite");
    EXPECT_NE(e.message().find("warehouse"), std::string::npos);
  }
}

TEST(Suites, SamplerFindsCandidatesOnChosenScenarios) {
  const std::vector<std::pair<const Suite*, std::pair<std::string, std::string>>> chosen = {
      {&household(), {"place-cup", "train-1"}},
      {&household(), {"pour-bottle-into-cup", "new-both"}},
      {&household(), {"knife-into-holder", "new-environment"}},
      {&grocery(), {"eggs", "train-1"}},
      {&grocery(), {"hot-soup", "new-both"}},
  };
  for (const auto& [suite, which] : chosen) {
    const SuiteScenario& s = scenario_of(*suite, which.first, which.second);
    const RobotModel robot = RobotModel::load(s.scene.robot, s.scene.source);
    const CollisionWorld world(s.scene, robot);
    SamplerOptions options;
    options.count = 20;
    options.seed = 3;
    const SampleReport report = sample_trajectories(world, start_configuration(s.scene, robot), options);
    EXPECT_GE(report.trajectories.size(), 20u) << s.scene.name << ": " << report.message;
  }
}

TEST(Suites, WrittenScenesReadBack) {
  testing::TempDir dir;
  write_suite_scenes(grocery(), dir.path());
  const auto document = nlohmann::json::parse(testing::read_text(dir.path() / "suite.json"));
  EXPECT_EQ(document["name"], "grocery");
  EXPECT_EQ(document["robot"], "baxter");
  ASSERT_EQ(document["tasks"].size(), 16u);
  const auto& entry = document["tasks"][3]["scenarios"][4];
  EXPECT_EQ(entry["split"], "new-both");
  const Scene scene = read_scene_file(dir.path() / entry["scene"].get<std::string>());
  const Scene& expected = grocery().tasks[3].scenarios[4].scene;
  EXPECT_EQ(scene_to_json(scene).dump(), scene_to_json(expected).dump());
}

TEST(Suites, BuildDatasetWritesWhatReadDatasetReads) {
  testing::TempDir dir;
  DatasetBuildOptions options;
  options.candidates = 8;
  options.seed = 4;
  options.tasks = {"eggs"};
  std::size_t progress_calls = 0;
  // Lower highest points of the egg carton are better.
  const Labeller by_height = [](const Scene&, const CollisionWorld&, const std::vector<Trajectory>& trajectories) {
    std::vector<int> labels;
    for (const Trajectory& trajectory : trajectories) {
      double top = -1e9;
      for (const Waypoint& w : trajectory.waypoints) top = std::max(top, w.object.translation().z());
      labels.push_back(top < 0.15 ? 5 : top < 0.25 ? 3 : 1);
    }
    return labels;
  };
  const DatasetBuildReport report = build_dataset(grocery(), options, by_height, dir.path(),
                                                  [&](std::size_t done, std::size_t total, const ScenarioBuildResult&) {
                                                    ++progress_calls;
                                                    EXPECT_EQ(total, 5u);
                                                    EXPECT_EQ(done, progress_calls);
                                                  });
  EXPECT_EQ(progress_calls, 5u);
  ASSERT_EQ(report.scenarios.size(), 5u);
  EXPECT_TRUE(report.complete());
  EXPECT_EQ(report.trajectories, 40u);
  const Dataset dataset = read_dataset(dir.path());
  EXPECT_EQ(dataset.name, "grocery");
  ASSERT_EQ(dataset.tasks.size(), 1u);
  EXPECT_EQ(dataset.tasks[0].id, "eggs");
  EXPECT_EQ(dataset.tasks[0].category, "environment");
  ASSERT_EQ(dataset.tasks[0].scenarios.size(), 5u);
  for (const Scenario& scenario : dataset.tasks[0].scenarios) {
    EXPECT_EQ(scenario.trajectories.size(), 8u);
    ASSERT_EQ(scenario.labels.size(), 8u);
    for (const double label : scenario.labels) EXPECT_TRUE(label == 1 || label == 3 || label == 5);
  }
  const auto document = nlohmann::json::parse(testing::read_text(dir.path() / "suite.json"));
  EXPECT_EQ(document["tasks"][0]["scenarios"][0]["candidates_found"], 8);
  EXPECT_TRUE(document["shortfalls"].empty());

  // The same seed samples the same candidates.
  testing::TempDir again;
  options.tasks = {"eggs"};
  (void)build_dataset(grocery(), options, by_height, again.path());
  EXPECT_EQ(testing::read_text(dir.path() / "eggs" / "train-1" / "labels.json"),
            testing::read_text(again.path() / "eggs" / "train-1" / "labels.json"));
}

TEST(Suites, BuildDatasetRejectsBadRequests) {
  testing::TempDir dir;
  const Labeller ones = [](const Scene&, const CollisionWorld&, const std::vector<Trajectory>& t) {
    return std::vector<int>(t.size(), 1);
  };
  DatasetBuildOptions options;
  options.tasks = {"no-such-task"};
  EXPECT_THROW(build_dataset(grocery(), options, ones, dir.path()), InputError);
  options.tasks = {};
  options.candidates = 0;
  EXPECT_THROW(build_dataset(grocery(), options, ones, dir.path()), InputError);
  options.candidates = 2;
  options.tasks = {"eggs"};
  const Labeller wrong = [](const Scene&, const CollisionWorld&, const std::vector<Trajectory>&) {
    return std::vector<int>{7};
  };
  EXPECT_THROW(build_dataset(grocery(), options, wrong, dir.path()), std::runtime_error);
}

TEST(Suites, AFailedBuildLeavesTheOldDatasetAsItWas) {
  testing::TempDir dir;
  const auto out = dir.path() / "data";
  DatasetBuildOptions options;
  options.candidates = 2;
  options.tasks = {"eggs"};
  const Labeller ones = [](const Scene&, const CollisionWorld&, const std::vector<Trajectory>& t) {
    return std::vector<int>(t.size(), 1);
  };
  (void)build_dataset(grocery(), options, ones, out);
  const std::string suite_before = testing::read_text(out / "suite.json");
  std::size_t files_before = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::recursive_directory_iterator(out)) ++files_before;
  // A second build that fails on its third scenario: nothing of it reaches `out`, and nothing
  // is left beside it.
  int calls = 0;
  const Labeller fails_late = [&calls](const Scene&, const CollisionWorld&, const std::vector<Trajectory>& t) {
    if (++calls == 3) return std::vector<int>{7};
    return std::vector<int>(t.size(), 5);
  };
  EXPECT_THROW(build_dataset(grocery(), options, fails_late, out), std::runtime_error);
  EXPECT_EQ(testing::read_text(out / "suite.json"), suite_before);
  std::size_t files_after = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::recursive_directory_iterator(out)) ++files_after;
  EXPECT_EQ(files_after, files_before);
  std::size_t beside = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir.path())) ++beside;
  EXPECT_EQ(beside, 1u) << "no staging directory is left beside the dataset";
  // The labels of the first build are still there (all 1, not the failed build's 5).
  for (const auto& e : std::filesystem::recursive_directory_iterator(out))
    if (e.path().filename() == "labels.json") {
      for (const auto& [id, label] : nlohmann::json::parse(testing::read_text(e.path()))["labels"].items())
        EXPECT_EQ(label, 1) << e.path() << " " << id;
    }
}

}  // namespace
}  // namespace coactive
