#include "coactive/core/scene.h"

#include <gtest/gtest.h>

#include "test_support.h"

namespace coactive {
namespace {

using testing::minimal_scene;

Scene parse(const nlohmann::json& doc) { return parse_scene(doc, "scene.json", std::filesystem::current_path()); }

TEST(Scene, ReadsEveryRequiredField) {
  const Scene scene = parse(minimal_scene());
  EXPECT_EQ(scene.name, "test-scene");
  EXPECT_EQ(scene.robot.model, "pr2");
  EXPECT_EQ(scene.robot.arm, "right");
  ASSERT_EQ(scene.objects.size(), 2u);
  EXPECT_EQ(scene.objects[1].name, "laptop");
  EXPECT_EQ(scene.vocabulary.names_of(scene.objects[1].attributes), std::vector<std::string>{"electronic"});
  EXPECT_TRUE(scene.objects[0].surface);
  EXPECT_FALSE(scene.objects[1].surface);
  EXPECT_EQ(scene.manipulated.name, "cup");
  const auto* cylinder = std::get_if<Cylinder>(&scene.manipulated.shape);
  ASSERT_NE(cylinder, nullptr);
  EXPECT_DOUBLE_EQ(cylinder->radius, 0.04);
  EXPECT_DOUBLE_EQ(scene.manipulated.goal.translation().z(), 0.811);
  EXPECT_DOUBLE_EQ(scene.manipulated.grasp.translation().z(), -0.03);
  EXPECT_TRUE(scene.manipulated.grasp.linear().isApprox(Eigen::Matrix3d::Identity()));
  ASSERT_TRUE(scene.table.has_value());
  EXPECT_EQ(*scene.table, "table");
}

TEST(Scene, DefaultVocabularyHasSevenAttributesInPaperOrder) {
  const auto vocabulary = AttributeVocabulary::default_vocabulary();
  EXPECT_EQ(vocabulary.names(),
            (std::vector<std::string>{"heavy", "fragile", "sharp", "hot", "liquid", "electronic", "human"}));
}

TEST(Scene, RoundTripsThroughJson) {
  auto doc = minimal_scene();
  doc["robot"]["start"] = {0.1, 0.2, 0.3, -0.4, 0.5, -0.6, 0.7};
  doc["robot"]["locked_joints"] = {{"torso_lift_joint", 0.1}};
  doc["robot"]["base_pose"] = {{"position", {0.1, 0.2, 0.0}}, {"orientation", {0, 0, 0.3826834323650898, 0.9238795325112867}}};
  const Scene scene = parse(doc);
  const Scene again = parse(scene_to_json(scene));
  auto a = scene_to_json(again), b = scene_to_json(scene);
  a["robot"].erase("base_pose");  // compared below to rounding, as a transform
  b["robot"].erase("base_pose");
  EXPECT_EQ(a, b);
  EXPECT_EQ(again.robot.locked_joints.at("torso_lift_joint"), 0.1);
  EXPECT_TRUE(again.robot.base_pose.isApprox(scene.robot.base_pose, 1e-15));
}

TEST(Scene, CustomVocabularyIsHonoured) {
  auto doc = minimal_scene();
  doc["attribute_vocabulary"] = {"electronic", "liquid", "dusty"};
  doc["objects"][1]["attributes"] = {"electronic", "dusty"};
  const Scene scene = parse(doc);
  EXPECT_EQ(scene.vocabulary.size(), 3u);
  EXPECT_EQ(scene.objects[1].attributes, 0b101u);
}

TEST(Scene, DefaultSceneIsValid) {
  const Scene scene = default_scene();
  EXPECT_FALSE(scene.objects.empty());
  EXPECT_TRUE(scene.table.has_value());
}

// Bad input: each case names the file and the field.
TEST(SceneBadInput, UnknownShapeType) {
  auto doc = minimal_scene();
  doc["objects"][1]["shape"] = {{"type", "cone"}, {"radius", 0.1}};
  COACTIVE_EXPECT_INPUT_ERROR(parse(doc), "^scene\\.json: objects\\[1\\]\\.shape\\.type: unknown shape type 'cone'");
}

TEST(SceneBadInput, NegativeSize) {
  auto doc = minimal_scene();
  doc["objects"][0]["shape"]["size"] = {0.8, -1.4, 0.75};
  COACTIVE_EXPECT_INPUT_ERROR(parse(doc), "scene\\.json: objects\\[0\\]\\.shape\\.size\\[1\\]: must be positive, got -1\\.4");
}

TEST(SceneBadInput, ZeroRadius) {
  auto doc = minimal_scene();
  doc["manipulated"]["shape"]["radius"] = 0;
  COACTIVE_EXPECT_INPUT_ERROR(parse(doc), "manipulated\\.shape\\.radius: must be positive, got 0");
}

TEST(SceneBadInput, NonUnitQuaternion) {
  auto doc = minimal_scene();
  doc["objects"][1]["pose"]["orientation"] = {0, 0, 0.5, 0.5};
  COACTIVE_EXPECT_INPUT_ERROR(parse(doc), "objects\\[1\\]\\.pose\\.orientation: quaternion .* must have unit norm");
}

TEST(SceneBadInput, InfiniteNumber) {
  auto doc = minimal_scene();
  doc["manipulated"]["goal"]["position"][0] = std::numeric_limits<double>::infinity();
  COACTIVE_EXPECT_INPUT_ERROR(parse(doc), "scene\\.json: manipulated\\.goal\\.position\\[0\\]: number is not finite");
  // Written as text, a number too large for a double fails when the file is read.
  std::string text = minimal_scene().dump();
  text.replace(text.find("0.811"), 5, "1e999");
  COACTIVE_EXPECT_INPUT_ERROR(parse_json_text(text, "scene.json"), "scene\\.json: invalid JSON: number overflow");
}

TEST(SceneBadInput, ImplausibleMagnitudes) {
  auto doc = minimal_scene();
  doc["objects"][1]["pose"]["position"] = {1e300, 0, 0};
  COACTIVE_EXPECT_INPUT_ERROR(parse(doc), "objects\\[1\\]\\.pose\\.position: coordinates beyond 10000 m");
  doc = minimal_scene();
  doc["objects"][0]["shape"]["size"] = {0.8, 1e100, 0.75};
  COACTIVE_EXPECT_INPUT_ERROR(parse(doc), "objects\\[0\\]\\.shape\\.size\\[1\\]: sizes and scales beyond 1000");
}

TEST(SceneBadInput, UnknownAttribute) {
  auto doc = minimal_scene();
  doc["objects"][1]["attributes"] = {"electronic", "explosive"};
  COACTIVE_EXPECT_INPUT_ERROR(parse(doc), "objects\\[1\\]\\.attributes\\[1\\]: unknown attribute 'explosive'");
}

TEST(SceneBadInput, DuplicateObjectName) {
  auto doc = minimal_scene();
  doc["objects"][1]["name"] = "table";
  COACTIVE_EXPECT_INPUT_ERROR(parse(doc), "objects\\[1\\]\\.name: the name 'table' is used by another object");
}

TEST(SceneBadInput, TableNamesNoObject) {
  auto doc = minimal_scene();
  doc["table"] = "desk";
  COACTIVE_EXPECT_INPUT_ERROR(parse(doc), "scene\\.json: table: no object is named 'desk'");
}

TEST(SceneBadInput, UnknownTopLevelField) {
  auto doc = minimal_scene();
  doc["objcts"] = nlohmann::json::array();
  COACTIVE_EXPECT_INPUT_ERROR(parse(doc), "scene\\.json: objcts: unknown field");
}

TEST(SceneBadInput, MissingGoal) {
  auto doc = minimal_scene();
  doc["manipulated"].erase("goal");
  COACTIVE_EXPECT_INPUT_ERROR(parse(doc), "manipulated\\.goal: required field is missing");
}

TEST(SceneBadInput, WrongArm) {
  auto doc = minimal_scene();
  doc["robot"]["arm"] = "middle";
  COACTIVE_EXPECT_INPUT_ERROR(parse(doc), "robot\\.arm: expected \"right\" or \"left\"");
}

TEST(SceneBadInput, MissingUrdfFile) {
  auto doc = minimal_scene();
  doc["robot"]["model"] = "robots/nothing-here.urdf";
  COACTIVE_EXPECT_INPUT_ERROR(parse(doc), "robot\\.model: expected \"pr2\", \"baxter\", \"panda\" or the path of a URDF file");
}

TEST(SceneBadInput, MissingMeshFile) {
  auto doc = minimal_scene();
  doc["objects"][1]["shape"] = {{"type", "mesh"}, {"file", "meshes/laptop.stl"}};
  COACTIVE_EXPECT_INPUT_ERROR(parse(doc), "objects\\[1\\]\\.shape\\.file: mesh file '.*laptop\\.stl' does not exist");
}

TEST(SceneBadInput, WrongTypeForSurface) {
  auto doc = minimal_scene();
  doc["objects"][0]["surface"] = "yes";
  COACTIVE_EXPECT_INPUT_ERROR(parse(doc), "objects\\[0\\]\\.surface: expected true or false, found string");
}

}  // namespace
}  // namespace coactive
