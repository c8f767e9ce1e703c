#pragma once

#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "coactive/collision/collision_world.h"
#include "coactive/core/scene.h"
#include "coactive/planning/trajectory.h"

namespace coactive {

/// One scenario of a task: a scene, its candidate trajectories and their Likert labels.
struct Scenario {
  std::string id;
  std::string role;  ///< "train" or "test"
  std::string environment;
  std::string object;
  /// How a test scenario generalises from the task's training scenarios: "new-object" (same
  /// environment, another object), "new-environment", "new-both" or "same"; "train" for
  /// training scenarios. Read from suite.json's optional "split", else derived from the
  /// `environment` and `object` fields.
  std::string split;
  Scene scene;
  std::shared_ptr<const RobotModel> robot;
  std::shared_ptr<const CollisionWorld> world;
  std::vector<Trajectory> trajectories;
  std::vector<double> labels;  ///< 1..5, one per trajectory, in trajectory order
  Eigen::MatrixXd raw_features;  ///< filled by featurize_dataset
};

struct Task {
  std::string id;
  std::string category;  ///< "manipulation", "environment" or "human"
  std::vector<Scenario> scenarios;
};

/// A labelled benchmark suite (docs/protocol.md).
struct Dataset {
  std::string name;
  std::filesystem::path directory;
  AttributeVocabulary vocabulary = AttributeVocabulary::default_vocabulary();
  std::vector<Task> tasks;
};

/// Reads DIR/suite.json and every scene, trajectory set and labels file it names.
/// @throws InputError naming the file and the entry: missing files, labels outside 1..5,
///         trajectories without a label, empty candidate sets, joint names that differ from
///         the scene robot's, unknown categories or roles
Dataset read_dataset(const std::filesystem::path& directory,
                     const std::vector<std::filesystem::path>& package_paths = {});

/// Computes the raw features of every scenario's candidates (all cores).
void featurize_dataset(Dataset& dataset);

}  // namespace coactive
