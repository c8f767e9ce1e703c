// The collision worlds a server's sessions share (SharedWorlds, src/server/service_parts.h):
// one world per scene, a new one for a changed scene or an edited file it reads.

#include <fstream>
#include <memory>
#include <string>

#include <gtest/gtest.h>

#include "coactive/core/scene.h"
#include "test_support.h"
#include "../../src/server/service_parts.h"

namespace coactive {
namespace {

using server_detail::shared_worlds;
using server_detail::world_key;

TEST(SharedWorlds, SessionsOfOneSceneShareOneWorld) {
  const Scene scene = default_scene();
  const auto a = shared_worlds().get(scene, {});
  const auto b = shared_worlds().get(default_scene(), {});
  EXPECT_EQ(a.get(), b.get());
  EXPECT_EQ(&a->robot(), &b->robot());
  // Another scene (an object moved by 1 cm) or other package directories: another world.
  Scene moved = scene;
  moved.objects.front().pose.translation().x() += 0.01;
  const auto c = shared_worlds().get(moved, {});
  EXPECT_NE(c.get(), a.get());
  EXPECT_NE(world_key(scene, {}), world_key(scene, {"/nonexistent/packages"}));
  // The world answers as one built for the scene alone would.
  const CollisionWorld alone(scene, RobotModel::load(scene.robot, scene.source, {}));
  auto scratch_shared = a->make_workspace();
  auto scratch_alone = alone.make_workspace();
  const Eigen::VectorXd q = alone.robot().middle_configuration();
  EXPECT_EQ(a->is_valid(q, scratch_shared), alone.is_valid(q, scratch_alone));
}

TEST(SharedWorlds, AnEditedFileGivesANewKey) {
  testing::TempDir dir;
  const auto file = dir.path() / "bowl.stl";
  std::ofstream(file) << "solid a\nendsolid a\n";
  Scene scene = default_scene();
  Mesh mesh;
  mesh.file = "bowl.stl";
  mesh.resolved_path = file.string();
  scene.objects.front().shape = mesh;
  const std::string before = world_key(scene, {});
  EXPECT_EQ(world_key(scene, {}), before);
  std::ofstream(file) << "solid longer name\nendsolid longer name\n";
  EXPECT_NE(world_key(scene, {}), before);
}

}  // namespace
}  // namespace coactive
