// Joint velocity and acceleration limits beyond the URDF: the built-in Panda's published
// values, a MoveIt joint_limits.yaml named by a scene, the scene's own values, and bad input.

#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "coactive/core/error.h"
#include "coactive/core/scene.h"
#include "coactive/planning/time_parameterization.h"
#include "coactive/robot/robot_model.h"
#include "test_support.h"

namespace coactive {
namespace {

std::vector<double> accelerations(const RobotModel& robot) {
  std::vector<double> out;
  for (const ChainJoint& joint : robot.joints()) out.push_back(joint.acceleration);
  return out;
}

TEST(JointLimits, TheBuiltInPandaHasFrankasPublishedAccelerations) {
  const RobotModel panda = RobotModel::load("panda");
  EXPECT_EQ(accelerations(panda), (std::vector<double>{15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0}));
  EXPECT_DOUBLE_EQ(panda.joints()[0].velocity, 2.175);  // as the URDF
  EXPECT_DOUBLE_EQ(panda.joints()[6].velocity, 2.61);
  const JointLimits limits = joint_limits(panda, TimeParameterizationOptions{});
  EXPECT_DOUBLE_EQ(limits.acceleration[1], 7.5);
  // A robot without joint limits of its own takes the option's acceleration.
  const RobotModel pr2 = RobotModel::load("pr2");
  for (const double a : accelerations(pr2)) EXPECT_EQ(a, 0.0);
  TimeParameterizationOptions slow;
  slow.acceleration = 0.8;
  slow.acceleration_scale = 0.5;
  const JointLimits pr2_limits = joint_limits(pr2, slow);
  for (Eigen::Index j = 0; j < pr2_limits.acceleration.size(); ++j) EXPECT_DOUBLE_EQ(pr2_limits.acceleration[j], 0.4);
}

TEST(JointLimits, AMoveItFileThenTheScenesOwnValues) {
  testing::TempDir dir;
  const auto file = dir.path() / "joint_limits.yaml";
  std::ofstream(file) << "default_velocity_scaling_factor: 0.1\n"
                         "joint_limits:\n"
                         "  panda_joint1: {has_velocity_limits: true, max_velocity: 2.0, has_acceleration_limits: true, max_acceleration: 3.75}\n"
                         "  panda_joint2:\n    has_acceleration_limits: false\n    max_acceleration: 0\n"
                         "  panda_joint3:\n    max_velocity: 1\n"
                         "  panda_finger_joint1: {has_velocity_limits: true, max_velocity: 0.1, max_acceleration: 9}\n";
  const nlohmann::json document = {
      {"name", "limits"},
      {"robot",
       {{"model", "panda"},
        {"joint_limits_file", "joint_limits.yaml"},
        {"joint_limits", {{"panda_joint1", {{"max_velocity", 1.5}}}, {"panda_joint4", {{"max_acceleration", 2.0}}}}}}},
      {"objects", nlohmann::json::array()},
      {"manipulated", {{"name", "cup"}, {"shape", {{"type", "sphere"}, {"radius", 0.03}}}, {"goal", {{"position", {0.5, 0, 0.5}}}}}}};
  const Scene scene = parse_scene(document, "limits.json", dir.path());
  EXPECT_EQ(scene.robot.joint_limits_path, std::filesystem::absolute(file).lexically_normal().string());
  // The scene writes them back.
  const Scene again = parse_scene(scene_to_json(scene), "again.json", dir.path());
  EXPECT_EQ(again.robot.joint_limits_path, scene.robot.joint_limits_path);
  ASSERT_EQ(again.robot.joint_limits.size(), 2u);
  EXPECT_EQ(again.robot.joint_limits.at("panda_joint4").max_acceleration, 2.0);
  EXPECT_FALSE(again.robot.joint_limits.at("panda_joint4").max_velocity);

  const RobotModel robot = RobotModel::load(scene.robot, scene.source);
  // The file replaces the built-in limits; the scene's values win over the file's.
  EXPECT_EQ(accelerations(robot), (std::vector<double>{3.75, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0}));
  EXPECT_DOUBLE_EQ(robot.joints()[0].velocity, 1.5);
  EXPECT_DOUBLE_EQ(robot.joints()[2].velocity, 1.0);
  EXPECT_DOUBLE_EQ(robot.joints()[1].velocity, 2.175);  // the URDF's
  const JointLimits limits = joint_limits(robot, TimeParameterizationOptions{});
  EXPECT_DOUBLE_EQ(limits.acceleration[0], 3.75);
  EXPECT_DOUBLE_EQ(limits.acceleration[1], 1.5);  // none known: the option's default
  EXPECT_DOUBLE_EQ(limits.acceleration[3], 2.0);
  EXPECT_DOUBLE_EQ(limits.velocity[2], 1.0);
}

TEST(JointLimits, BadInputIsNamed) {
  testing::TempDir dir;
  const auto file = dir.path() / "limits.yaml";
  auto load_with = [&](const std::string& text) {
    std::ofstream(file) << text;
    RobotSpec spec;
    spec.model = "panda";
    spec.joint_limits_path = file.string();
    return RobotModel::load(spec, "scene.json");
  };
  COACTIVE_EXPECT_INPUT_ERROR(load_with("joint_limits: [1, 2"), "not valid YAML");
  COACTIVE_EXPECT_INPUT_ERROR(load_with("speed: 3\n"), "joint_limits: expected a map of joints");
  COACTIVE_EXPECT_INPUT_ERROR(load_with("joint_limits:\n  panda_joint2: {max_velocity: -1}\n"),
                              "joint_limits.panda_joint2.max_velocity: expected a positive number");
  COACTIVE_EXPECT_INPUT_ERROR(load_with("joint_limits:\n  panda_joint2: {max_acceleration: fast}\n"),
                              "joint_limits.panda_joint2.max_acceleration: expected a number");
  RobotSpec spec;
  spec.model = "panda";
  spec.joint_limits["panda_joint9"].max_acceleration = 1.0;
  COACTIVE_EXPECT_INPUT_ERROR(RobotModel::load(spec, "scene.json"),
                              "robot.joint_limits.panda_joint9: 'panda_joint9' is not a joint of the chain");
  nlohmann::json document = {{"name", "bad"},
                             {"robot", {{"model", "panda"}, {"joint_limits", {{"panda_joint1", {{"max_acceleration", 0}}}}}}},
                             {"objects", nlohmann::json::array()},
                             {"manipulated", {{"name", "cup"}, {"shape", {{"type", "sphere"}, {"radius", 0.03}}}, {"goal", {{"position", {0.5, 0, 0.5}}}}}}};
  COACTIVE_EXPECT_INPUT_ERROR(parse_scene(document, "bad.json", dir.path()), "max_acceleration: expected a positive number");
  document["robot"]["joint_limits"] = {{"panda_joint1", {{"max_jerk", 1}}}};
  COACTIVE_EXPECT_INPUT_ERROR(parse_scene(document, "bad.json", dir.path()), "max_jerk");
  document["robot"].erase("joint_limits");
  document["robot"]["joint_limits_file"] = "missing.yaml";
  COACTIVE_EXPECT_INPUT_ERROR(parse_scene(document, "bad.json", dir.path()), "joint_limits_file: expected the path of a MoveIt joint_limits.yaml");
}

}  // namespace
}  // namespace coactive
