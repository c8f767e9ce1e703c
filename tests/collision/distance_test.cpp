// Distances and clearances of the held object against closed-form geometry.
#include <cmath>

#include <gtest/gtest.h>

#include "coactive/collision/collision_world.h"
#include "coactive/collision/geometry.h"
#include "test_support.h"

namespace coactive {
namespace {

using testing::at;

SceneObject object(const std::string& name, Shape shape, Pose pose, bool surface = false) {
  SceneObject o;
  o.name = name;
  o.shape = std::move(shape);
  o.pose = pose;
  o.surface = surface;
  return o;
}

/// A scene whose robot stands far away, so only the held object and the objects matter.
Scene scene_with(Shape held, std::vector<SceneObject> objects) {
  Scene scene;
  scene.name = "distance";
  scene.source = "distance-test";
  scene.robot.base_pose = at(-50, 0, 0);
  scene.objects = std::move(objects);
  scene.manipulated.name = "held";
  scene.manipulated.shape = std::move(held);
  return scene;
}

struct Fixture {
  explicit Fixture(Scene s) : scene(std::move(s)), robot(RobotModel::load(scene.robot, scene.source)), world(scene, robot), ws(world.make_workspace()) {}
  Scene scene;
  RobotModel robot;
  CollisionWorld world;
  CollisionWorkspace ws;
};

TEST(Distance, SphereToSphere) {
  Fixture f(scene_with(Sphere{0.1}, {object("ball", Sphere{0.2}, at(1, 0, 0))}));
  const auto d = f.world.object_distances(at(0, 0, 0), f.ws);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_NEAR(d[0].distance, 0.7, 1e-9);
  EXPECT_NEAR((d[0].on_held - Eigen::Vector3d(0.1, 0, 0)).norm(), 0, 1e-6);
  EXPECT_NEAR((d[0].on_object - Eigen::Vector3d(0.8, 0, 0)).norm(), 0, 1e-6);
  EXPECT_NEAR((d[0].vector() - Eigen::Vector3d(0.7, 0, 0)).norm(), 0, 1e-6);
}

TEST(Distance, PenetratingSpheresGiveNegativeDepth) {
  Fixture f(scene_with(Sphere{0.1}, {object("ball", Sphere{0.2}, at(0.25, 0, 0))}));
  const auto d = f.world.object_distances(at(0, 0, 0), f.ws);
  EXPECT_NEAR(d[0].distance, -0.05, 1e-6);
}

TEST(Distance, BoxToBoxAlongEachAxis) {
  const Eigen::Vector3d size(0.2, 0.4, 0.6);
  for (int axis = 0; axis < 3; ++axis) {
    Eigen::Vector3d offset = Eigen::Vector3d::Zero();
    offset[axis] = size[axis] + 0.15;  // half + half of the same box, plus a gap of 0.15
    Fixture f(scene_with(Box{size}, {object("crate", Box{size}, at(offset.x(), offset.y(), offset.z()))}));
    const auto d = f.world.object_distances(at(0, 0, 0), f.ws);
    EXPECT_NEAR(d[0].distance, 0.15, 1e-6) << "axis " << axis;
    EXPECT_NEAR(std::abs(d[0].vector()[axis]), 0.15, 1e-6);
    EXPECT_NEAR(d[0].vector().norm(), 0.15, 1e-6);
  }
}

TEST(Distance, RotatedBoxCorner) {
  // A unit cube turned 45 degrees about z presents an edge at x = sqrt(2)/2 towards a sphere.
  Pose turned = at(0, 0, 0);
  turned.rotate(Eigen::AngleAxisd(M_PI / 4, Eigen::Vector3d::UnitZ()));
  Fixture f(scene_with(Sphere{0.1}, {object("cube", Box{Eigen::Vector3d(1, 1, 1)}, turned)}));
  const auto d = f.world.object_distances(at(1.5, 0, 0), f.ws);
  EXPECT_NEAR(d[0].distance, 1.5 - std::sqrt(0.5) - 0.1, 1e-6);
}

TEST(Distance, CylinderAboveBoxAndBeside) {
  // Vertical cylinder (r 0.04, l 0.1) with its bottom 0.03 above a box top.
  Fixture f(scene_with(Cylinder{0.04, 0.1}, {object("table", Box{Eigen::Vector3d(1, 1, 0.5)}, at(0, 0, 0.25), true)}));
  auto d = f.world.object_distances(at(0.1, 0.2, 0.5 + 0.05 + 0.03), f.ws);
  EXPECT_NEAR(d[0].distance, 0.03, 1e-6);
  EXPECT_NEAR(d[0].vector().z(), -0.03, 1e-6);
  EXPECT_TRUE(d[0].below);
  // Beside the box at mid height: horizontal gap of 0.2 between the side and the curved wall.
  d = f.world.object_distances(at(0.5 + 0.04 + 0.2, 0, 0.25), f.ws);
  EXPECT_NEAR(d[0].distance, 0.2, 1e-6);
  EXPECT_FALSE(d[0].below);
}

TEST(Distance, TiltedCylinderToPlaneBox) {
  // A cylinder tilted by angle a about x has its lowest point at z - (l/2) cos a - r sin a.
  const double r = 0.05, l = 0.3, a = 0.6, z = 1.0;
  Pose tilted = at(0, 0, z);
  tilted.rotate(Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()));
  Fixture f(scene_with(Cylinder{r, l}, {object("floor", Box{Eigen::Vector3d(4, 4, 0.2)}, at(0, 0, -0.1), true)}));
  const auto d = f.world.object_distances(tilted, f.ws);
  EXPECT_NEAR(d[0].distance, z - 0.5 * l * std::cos(a) - r * std::sin(a), 1e-6);
  const auto bounds = world_bounds(Cylinder{r, l}, tilted);
  EXPECT_NEAR(bounds.min().z(), z - 0.5 * l * std::cos(a) - r * std::sin(a), 1e-12);
  EXPECT_NEAR(bounds.max().x(), r, 1e-12);
}

TEST(Distance, ObjectsRestingExactlyOnATable) {
  // Touching shapes used to reach assertions inside FCL's signed distance: every query on a
  // grid of resting poses, across the table's edge, must answer with a distance of about 0.
  Scene scene = scene_with(Cylinder{0.04, 0.12}, {object("table", Box{Eigen::Vector3d(0.8, 1.4, 0.75)}, at(0.85, 0, 0.375), true)});
  scene.table = "table";
  Fixture cup(scene);
  scene.manipulated.shape = Box{Eigen::Vector3d(0.1, 0.1, 0.1)};
  Fixture box(scene);
  // Table footprint: x >= 0.45, y >= -0.7. Both shapes stand on the plane of its top, so
  // the distance is the horizontal gap from the footprint.
  for (double x = 0.40; x <= 0.52; x += 0.01)
    for (double y = -0.74; y <= -0.62; y += 0.02) {
      const double cup_gap = std::max(0.0, std::hypot(std::max(0.0, 0.45 - x), std::max(0.0, -0.7 - y)) - 0.04);
      const auto c = cup.world.object_distances(at(x, y, 0.75 + 0.06), cup.ws);
      EXPECT_NEAR(c[0].distance, cup_gap, 1e-4) << x << " " << y;
      EXPECT_TRUE(std::isfinite(cup.world.clearance(at(x, y, 0.81), cup.ws).table));
      const double box_gap = std::hypot(std::max(0.0, 0.45 - x - 0.05), std::max(0.0, -0.7 - y - 0.05));
      const auto b = box.world.object_distances(at(x, y, 0.75 + 0.05), box.ws);
      EXPECT_NEAR(b[0].distance, box_gap, 1e-4) << x << " " << y;
    }
}

TEST(Clearance, VerticalHorizontalAndTable) {
  // A table (top at 0.75) and a wall beside it; the held box (0.1 cube) 0.2 above the table.
  Scene scene = scene_with(Box{Eigen::Vector3d(0.1, 0.1, 0.1)},
                           {object("table", Box{Eigen::Vector3d(1, 1, 0.75)}, at(0, 0, 0.375), true),
                            object("wall", Box{Eigen::Vector3d(1, 0.05, 2)}, at(0, 0.6, 1), true),
                            object("mug", Cylinder{0.04, 0.1}, at(0.3, 0, 0.8))});
  scene.table = "table";
  Fixture f(scene);
  const Pose held = at(0, 0.2, 0.75 + 0.05 + 0.2);
  const Clearance c = f.world.clearance(held, f.ws);
  EXPECT_NEAR(c.vertical, 0.2, 1e-12);
  ASSERT_TRUE(c.vertical_surface.has_value());
  EXPECT_EQ(*c.vertical_surface, 0u);
  // Wall face at y = 0.575, box side at y = 0.25.
  EXPECT_NEAR(c.horizontal, 0.325, 1e-6);
  EXPECT_EQ(c.horizontal_surface.value(), 1u);
  EXPECT_NEAR(c.table, 0.2, 1e-6);
  // The mug is not a surface: it never counts as a clearance.
  const auto d = f.world.object_distances(held, f.ws);
  EXPECT_TRUE(d[0].below);
  EXPECT_FALSE(d[1].below);
  EXPECT_FALSE(d[2].below);  // the mug is lower but off to the side (no overlap in x-y)
}

TEST(Clearance, NoSurfacesLeavesInfinity) {
  Fixture f(scene_with(Sphere{0.1}, {object("ball", Sphere{0.1}, at(1, 0, 0))}));
  const Clearance c = f.world.clearance(at(0, 0, 1), f.ws);
  EXPECT_TRUE(std::isinf(c.vertical));
  EXPECT_TRUE(std::isinf(c.horizontal));
  EXPECT_TRUE(std::isinf(c.table));
  EXPECT_FALSE(c.vertical_surface.has_value());
}

}  // namespace
}  // namespace coactive
