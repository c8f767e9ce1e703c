#include "coactive/core/json_input.h"

#include <gtest/gtest.h>

#include "coactive/core/pose.h"
#include "test_support.h"

namespace coactive {
namespace {

TEST(JsonInput, SyntaxErrorNamesFileLineAndColumn) {
  COACTIVE_EXPECT_INPUT_ERROR(parse_json_text("{\n  \"a\": 1,\n  \"b\": ]\n}", "scene.json"),
                              "^scene\\.json: invalid JSON at line 3, column 8");
}

TEST(JsonInput, DuplicateKeysAreRejected) {
  COACTIVE_EXPECT_INPUT_ERROR(parse_json_text(R"({"objects": [1], "name": "a", "objects": []})", "f.json"),
                              "^f\\.json: objects: the key appears twice in the same object");
  // The same key in different objects is fine.
  EXPECT_NO_THROW(parse_json_text(R"({"a": {"x": 1}, "b": {"x": 2}, "c": [{"x": 3}, {"x": 4}]})", "f.json"));
}

TEST(JsonInput, MissingFileIsAnInputError) {
  COACTIVE_EXPECT_INPUT_ERROR(read_json_file("/nonexistent/dir/scene.json"), "scene\\.json: cannot open file");
  testing::TempDir dir;
  COACTIVE_EXPECT_INPUT_ERROR(read_json_file(dir.path()), "is a directory, not a JSON file");
}

TEST(JsonInput, NestingIsBounded) {
  // 256 levels parse; deeper is refused while parsing (a value nested 200,000 deep would
  // overflow the stack when it is copied or destroyed).
  EXPECT_NO_THROW(parse_json_text("{\"meta\": " + std::string(255, '[') + std::string(255, ']') + "}", "f.json"));
  const std::string deep = "{\"meta\": " + std::string(200000, '[') + std::string(200000, ']') + "}";
  COACTIVE_EXPECT_INPUT_ERROR(parse_json_text(deep, "f.json"), "^f\\.json: values nested more than 256 levels deep");
}

TEST(JsonInput, FieldPathsNameNestedFields) {
  const auto doc = nlohmann::json::parse(R"({"objects": [{"pose": {"position": [0, "x", 0]}}]})");
  const JsonField root(doc, "f.json");
  COACTIVE_EXPECT_INPUT_ERROR(root.at("objects").at(0).at("pose").at("position").as_vector3(),
                              "^f\\.json: objects\\[0\\]\\.pose\\.position\\[1\\]: expected a number, found string");
  COACTIVE_EXPECT_INPUT_ERROR(root.at("objects").at(0).at("shape"), "objects\\[0\\]\\.shape: required field is missing");
}

TEST(JsonInput, InfiniteNumbersAreRejected) {
  COACTIVE_EXPECT_INPUT_ERROR(parse_json_text(R"({"x": 1e999})", "f.json"), "f\\.json: invalid JSON: number overflow parsing '1e999'");
  const nlohmann::json doc = {{"x", std::numeric_limits<double>::infinity()}};
  COACTIVE_EXPECT_INPUT_ERROR(JsonField(doc, "f.json").at("x").as_number(), "f\\.json: x: number is not finite");
}

TEST(JsonInput, NanLiteralIsASyntaxError) {
  COACTIVE_EXPECT_INPUT_ERROR(parse_json_text(R"({"x": NaN})", "f.json"), "f\\.json: invalid JSON at line 1");
}

TEST(JsonInput, UnknownKeysAreRejected) {
  const auto doc = nlohmann::json::parse(R"({"position": [0,0,0], "orientaton": [0,0,0,1]})");
  COACTIVE_EXPECT_INPUT_ERROR(pose_from_json(JsonField(doc, "f.json", "goal")),
                              "goal\\.orientaton: unknown field \\(expected one of: position, orientation\\)");
}

TEST(Pose, ReadsQuaternionInXyzwOrder) {
  const auto doc = nlohmann::json::parse(R"({"position": [1, 2, 3], "orientation": [0, 0, 0.7071067811865476, 0.7071067811865476]})");
  const Pose pose = pose_from_json(JsonField(doc, "f.json"));
  EXPECT_NEAR((pose.translation() - Eigen::Vector3d(1, 2, 3)).norm(), 0.0, 1e-15);
  // 90 degrees about z: x axis maps to y.
  EXPECT_NEAR((pose.linear() * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY()).norm(), 0.0, 1e-12);
  const auto back = pose_to_json(pose);
  EXPECT_NEAR(back["orientation"][2].get<double>(), 0.7071067811865476, 1e-12);
  EXPECT_NEAR(back["orientation"][3].get<double>(), 0.7071067811865476, 1e-12);
}

TEST(Pose, NonUnitQuaternionIsRejected) {
  const auto doc = nlohmann::json::parse(R"({"position": [0, 0, 0], "orientation": [0, 0, 0, 2]})");
  COACTIVE_EXPECT_INPUT_ERROR(pose_from_json(JsonField(doc, "f.json", "goal")),
                              "goal\\.orientation: quaternion \\[qx, qy, qz, qw\\] must have unit norm, its norm is 2");
}

TEST(Pose, SlightlyOffUnitQuaternionIsNormalised) {
  const auto doc = nlohmann::json::parse(R"({"position": [0, 0, 0], "orientation": [0, 0, 0.7071, 0.7071]})");
  const Pose pose = pose_from_json(JsonField(doc, "f.json"));
  EXPECT_NEAR((pose.linear() * pose.linear().transpose() - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-12);
}

}  // namespace
}  // namespace coactive
