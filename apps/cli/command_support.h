#pragma once

// What the command files share: loading a scene and its robot, the JSON and text forms of a
// robot, a task check and a sampling report, number formatting, and ranking candidates by a
// saved model or a baseline (command_support.cpp). Used by apps/cli only.

#include "commands.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <thread>
#include <iomanip>
#include <iostream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "coactive/collision/collision_world.h"
#include "coactive/collision/task_check.h"
#include "coactive/eval/evaluation.h"
#include "coactive/eval/feature_arrays.h"
#include "coactive/eval/linear_user.h"
#include "coactive/eval/rule_user.h"
#include "coactive/eval/experiments.h"
#include "coactive/features/feature_sets.h"
#include "coactive/features/features.h"
#include "coactive/learning/baselines.h"
#include "coactive/learning/scaling.h"
#include "coactive/learning/learner.h"
#include "coactive/learning/metrics.h"
#include "coactive/learning/explain.h"
#include "coactive/learning/mmp.h"
#include "coactive/learning/preference_learners.h"
#include "coactive/planning/ros_formats.h"
#include "coactive/planning/sampler.h"
#include "coactive/planning/time_parameterization.h"
#include "coactive/core/error.h"
#include "coactive/core/files.h"
#include "coactive/core/scene.h"
#include "coactive/robot/robot_model.h"
#include "coactive/suites/expert.h"
#include "coactive/suites/expert_user.h"
#include "coactive/suites/suite.h"
#include "errors.h"
#include "progress.h"

namespace coactive::cli {

/// A scene with its robot and collision world, as every scene command needs them.
struct LoadedTask {
  LoadedTask(Scene s, const CommonOptions& common)
      : scene(std::move(s)), robot(RobotModel::load(scene.robot, scene.source, common.package_paths)), world(scene, robot) {}
  Scene scene;
  RobotModel robot;
  CollisionWorld world;
};

/// Scores of a candidate set by a saved model (`model_file`, any learner train writes) or, without
/// one, by the baseline `learner` (manual or geometric); `used` names the ranker
/// (model_commands.cpp).
Eigen::VectorXd rank_scores(const Scene& scene, const CollisionWorld& world, const std::vector<Trajectory>& trajectories,
                            const std::string& model_file, const std::string& learner, std::string& used);

/// Writes a JSON document to the file named by --out, whole or not at all: a path that cannot
/// be opened is bad input (exit 2), a failed write an environment failure (exit 1).
void write_json_file(const std::string& path, const nlohmann::json& document);

std::optional<ChainSpec> parse_chain(const std::string& text);

RobotModel load_selected(const RobotSelection& selection, const CommonOptions& common);

/// Finite numbers as numbers; infinity (no such surface) as null.
nlohmann::json metres(double value);

std::string fixed(double value, int digits = 3);

/// "0.123 m", or "none" when there is no such surface.
std::string metres_text(double value);

/// "0.123 m (a to b)", or "none (no objects)".
std::string closest_text(double value, const Contact& pair);

std::string vector_text(const Eigen::VectorXd& q, int digits = 4);

std::vector<double> to_std(const Eigen::VectorXd& q);

const char* joint_type_name(JointType type);

nlohmann::json robot_json(const RobotModel& robot);

void print_robot(const RobotModel& robot);

nlohmann::json task_json(const Scene& scene, const RobotModel& robot, const TaskCheck& check);

void print_task(const Scene& scene, const TaskCheck& check);

Scene load_scene(const SceneCommandOptions& options);

/// The task check of a loaded scene, IK seeded by the command's seed.
TaskCheck checked(const LoadedTask& task, const SceneCommandOptions& options);

int check_scene(const SceneCommandOptions& options, const CommonOptions& common);

SamplerOptions sampler_options(const SampleCommandOptions& options);

nlohmann::json report_json(const SampleReport& report, const SamplerOptions& options);

/// Smallest distance between the arm or held object and the scene along a trajectory.
double trajectory_clearance(const CollisionWorld& world, const Trajectory& trajectory, CollisionWorkspace& workspace);

void print_candidates(const CollisionWorld& world, const SampleReport& report, const std::vector<std::size_t>& order,
                      const Eigen::VectorXd& scores, const std::string& ranker);

/// The dataset's features, from the arrays beside it when they still hold; says on stderr
/// when they were there but stale (and were not used).
void featurize(Dataset& dataset);

}  // namespace coactive::cli
