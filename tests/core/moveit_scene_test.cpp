// MoveIt's .scene text format: both of its versions, every shape coactive holds, and the
// objects a scene JSON takes from it.

#include "coactive/core/moveit_scene.h"

#include <cmath>

#include <gtest/gtest.h>

#include "coactive/core/error.h"
#include "coactive/core/scene.h"
#include "test_support.h"

namespace coactive {
namespace {

// As MoveIt 1.1 and later save it: object pose, shapes with pose and colour, subframes.
constexpr const char* kWithObjectPoses = R"(kitchen
* table
0.6 0 0.35
0 0 0 1
1
box
0.8 1.2 0.7
0 0 0
0 0 0 1
0.5 0.5 0.5 1
0
* lamp post
0.5 0.4 0.7
0 0 0.7071067811865476 0.7071067811865476
2
cylinder
0.02 0.4
0 0 0.2
0 0 0 1
0 0 0 0
sphere
0.05
0.1 0 0.4
0 0 0 1
0 0 0 0
1
top
0 0 0.45
0 0 0 1
.
)";

// The older format: no object pose, no subframes.
constexpr const char* kOld = R"(old style
* shelf
1
box
0.3 0.6 0.02
0.7 -0.2 1.0
0 0 0 1
0 0 0 0
.
)";

TEST(MoveItScene, ReadsTheFormatWithObjectPoses) {
  const MoveItScene scene = parse_moveit_scene(kWithObjectPoses, "kitchen.scene");
  EXPECT_EQ(scene.name, "kitchen");
  ASSERT_EQ(scene.shapes.size(), 3u);
  EXPECT_EQ(scene.shapes[0].name, "table");
  EXPECT_TRUE(std::get<Box>(scene.shapes[0].shape).size.isApprox(Eigen::Vector3d(0.8, 1.2, 0.7)));
  EXPECT_TRUE(scene.shapes[0].pose.translation().isApprox(Eigen::Vector3d(0.6, 0, 0.35)));
  // An object of two shapes: "<id>/<k>", each at the object's pose times its own. The lamp is
  // turned 90 degrees about z, so the sphere's x offset of 0.1 points along world y.
  EXPECT_EQ(scene.shapes[1].name, "lamp post/0");
  EXPECT_EQ(scene.shapes[2].name, "lamp post/1");
  EXPECT_DOUBLE_EQ(std::get<Cylinder>(scene.shapes[1].shape).radius, 0.02);
  EXPECT_DOUBLE_EQ(std::get<Cylinder>(scene.shapes[1].shape).length, 0.4);
  EXPECT_TRUE(scene.shapes[1].pose.translation().isApprox(Eigen::Vector3d(0.5, 0.4, 0.9)));
  EXPECT_DOUBLE_EQ(std::get<Sphere>(scene.shapes[2].shape).radius, 0.05);
  EXPECT_LT((scene.shapes[2].pose.translation() - Eigen::Vector3d(0.5, 0.5, 1.1)).norm(), 1e-12);
}

TEST(MoveItScene, ReadsTheOlderFormat) {
  const MoveItScene scene = parse_moveit_scene(kOld, "old.scene");
  EXPECT_EQ(scene.name, "old style");
  ASSERT_EQ(scene.shapes.size(), 1u);
  EXPECT_EQ(scene.shapes[0].name, "shelf");
  EXPECT_TRUE(scene.shapes[0].pose.translation().isApprox(Eigen::Vector3d(0.7, -0.2, 1.0)));
}

TEST(MoveItScene, BadFilesNameTheLineAndObject) {
  auto message = [](const std::string& text) {
    try {
      parse_moveit_scene(text, "bad.scene");
    } catch (const InputError& error) {
      return std::string(error.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message("s\n* a\n1\nbox\n0.1 0.1\n"), "bad.scene: line 5 (object 'a' shape 0): the file ends where a box size was expected");
  EXPECT_EQ(message("s\n* a\n1\nbox\n0.1 -1 0.1\n0 0 0\n0 0 0 1\n0 0 0 0\n.\n"),
            "bad.scene: line 5 (object 'a' shape 0): a box size must be positive, got -1.000000");
  EXPECT_EQ(message("s\n* a\n1\ncone\n0.1 0.2\n0 0 0\n0 0 0 1\n0 0 0 0\n.\n"),
            "bad.scene: line 4 (object 'a' shape 0): a cone shape cannot be read (boxes, spheres and cylinders can; give "
            "a mesh as a file in a scene JSON's objects)");
  EXPECT_EQ(message("s\n* a\n1\nsphere\n0.1\n0 0 x\n0 0 0 1\n0 0 0 0\n.\n"),
            "bad.scene: line 6 (object 'a' shape 0): expected a position coordinate (a finite number), got 'x'");
  EXPECT_EQ(message("s\n* a\n1\nsphere\n0.1\n0 0 0\n0 0 0 0\n0 0 0 0\n.\n"),
            "bad.scene: line 7 (object 'a' shape 0): the orientation quaternion (x y z w) must have unit norm, its norm is 0");
  // The bounds of a scene's JSON: unit quaternions, sizes to 1000 m, coordinates to 10 km.
  EXPECT_EQ(message("s\n* a\n1\nsphere\n0.1\n0 0 0\n0 0 0 7\n0 0 0 0\n.\n"),
            "bad.scene: line 7 (object 'a' shape 0): the orientation quaternion (x y z w) must have unit norm, its norm is 7");
  EXPECT_EQ(message("s\n* a\n1\nbox\n1e300 1 1\n0 0 0\n0 0 0 1\n0 0 0 0\n.\n"),
            "bad.scene: line 5 (object 'a' shape 0): a box size: sizes beyond 1000 m are not objects a robot handles");
  EXPECT_EQ(message("s\n* a\n1\nsphere\n0.1\n1e300 0 0\n0 0 0 1\n0 0 0 0\n.\n"),
            "bad.scene: line 6 (object 'a' shape 0): coordinates beyond 10000 m are not a place in a robot's workspace");
  EXPECT_EQ(message("s\n* a\n0.5 0 0.7071068\n0 0 0.7071068 0.7071068\n1\nsphere\n0.1\n0 0 0\n0 0 0 1\n0 0 0 0\n0\n.\n"),
            "no error");  // a quaternion to the digits a file writes
  EXPECT_EQ(message("s\n* a\n0\n* a\n0\n.\n"), "bad.scene: line 4 (object 'a'): an earlier object has the same id");
  EXPECT_EQ(message("s\n* a\n0\n"), "bad.scene: line 3: the file ends where an object marker '*' or the closing '.' was expected");
  EXPECT_EQ(message("s\n+ a\n.\n"), "bad.scene: line 2: unknown marker '+' (expected '*' before an object or '.' at the end)");
  EXPECT_EQ(message("s\n* a\n1.5\n.\n"), "bad.scene: line 3 (object 'a'): expected the number of shapes (a whole number >= 0), got '1.5'");
  EXPECT_EQ(message("s\n.\nmore\n"), "bad.scene: line 3: text after the closing '.'");
}

TEST(MoveItScene, AScenesObjectsFromAMoveItFile) {
  testing::TempDir dir;
  dir.write("kitchen.scene", kWithObjectPoses);
  nlohmann::json doc = testing::minimal_scene();
  doc["objects"] = nlohmann::json::array();
  doc["moveit_scene"] = {{"file", "kitchen.scene"},
                         {"attributes", {{"lamp post", {"hot"}}, {"lamp post/1", {"fragile"}}}},
                         {"surfaces", {"table"}}};
  doc["table"] = "table";
  doc["robot"]["base_pose"] = {{"position", {0, 0, 0.1}}, {"orientation", {0, 0, 0, 1}}};
  const Scene scene = parse_scene(doc, "s.json", dir.path());
  ASSERT_EQ(scene.objects.size(), 3u);
  EXPECT_EQ(scene.objects[0].name, "table");
  EXPECT_TRUE(scene.objects[0].surface);
  // In the world: the robot's base pose times the .scene's pose (the robot's planning frame).
  EXPECT_TRUE(scene.objects[0].pose.translation().isApprox(Eigen::Vector3d(0.6, 0, 0.45)));
  EXPECT_EQ(scene.vocabulary.names_of(scene.objects[1].attributes), (std::vector<std::string>{"hot"}));
  EXPECT_EQ(scene.vocabulary.names_of(scene.objects[2].attributes), (std::vector<std::string>{"fragile", "hot"}));
  EXPECT_FALSE(scene.objects[1].surface);
  // Written back, the objects are ordinary objects: the document reads without the .scene file.
  std::filesystem::remove(dir.path() / "kitchen.scene");
  const Scene again = parse_scene(scene_to_json(scene), "again.json", dir.path());
  ASSERT_EQ(again.objects.size(), 3u);
  EXPECT_TRUE(again.objects[2].pose.isApprox(scene.objects[2].pose));
  EXPECT_EQ(again.table, "table");

  dir.write("kitchen.scene", kWithObjectPoses);
  doc["moveit_scene"]["attributes"] = {{"lamp", {"hot"}}};
  COACTIVE_EXPECT_INPUT_ERROR(parse_scene(doc, "s.json", dir.path()),
                              "s\\.json: moveit_scene\\.attributes\\.lamp: no object of .*kitchen\\.scene has the id 'lamp'");
  doc["moveit_scene"]["attributes"] = {{"table", {"sticky"}}};
  COACTIVE_EXPECT_INPUT_ERROR(parse_scene(doc, "s.json", dir.path()), "moveit_scene\\.attributes\\.table\\[0\\]");
  doc["moveit_scene"].erase("attributes");
  doc["objects"] = {{{"name", "table"}, {"shape", {{"type", "sphere"}, {"radius", 0.1}}},
                     {"pose", {{"position", {1, 1, 1}}, {"orientation", {0, 0, 0, 1}}}}}};
  COACTIVE_EXPECT_INPUT_ERROR(parse_scene(doc, "s.json", dir.path()),
                              "moveit_scene\\.file: the object 'table' of .* has the name of another object");
  doc["moveit_scene"]["file"] = "missing.scene";
  COACTIVE_EXPECT_INPUT_ERROR(parse_scene(doc, "s.json", dir.path()),
                              "moveit_scene\\.file: expected the path of a MoveIt \\.scene file; .*missing\\.scene' does not exist");
}

}  // namespace
}  // namespace coactive
