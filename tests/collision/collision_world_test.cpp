#include "coactive/collision/collision_world.h"

#include <set>
#include <string>

#include <gtest/gtest.h>

#include "coactive/collision/task_check.h"
#include "test_support.h"

namespace coactive {
namespace {

// Three links of 0.5 m in the x-y plane (axes along z), each a 0.4 x 0.04 x 0.04 box centred
// on its link, on a mount 1 m above the world origin. The tool frame is at the end of link 3.
constexpr const char* kFoldingArm = R"(<?xml version="1.0"?>
<robot name="folding">
  <link name="root"/>
  <link name="mount"><collision><geometry><box size="0.1 0.1 0.1"/></geometry></collision></link>
  <link name="link1"><collision><origin xyz="0.25 0 0"/><geometry><box size="0.4 0.04 0.04"/></geometry></collision></link>
  <link name="link2"><collision><origin xyz="0.25 0 0"/><geometry><box size="0.4 0.04 0.04"/></geometry></collision></link>
  <link name="link3"><collision><origin xyz="0.25 0 0"/><geometry><box size="0.4 0.04 0.04"/></geometry></collision></link>
  <link name="tool"/>
  <joint name="mount_joint" type="fixed"><parent link="root"/><child link="mount"/><origin xyz="0 0 1"/></joint>
  <joint name="j1" type="revolute"><parent link="mount"/><child link="link1"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="link1"/><child link="link2"/><origin xyz="0.5 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="j3" type="revolute"><parent link="link2"/><child link="link3"/><origin xyz="0.5 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="tool_joint" type="fixed"><parent link="link3"/><child link="tool"/><origin xyz="0.5 0 0"/></joint>
</robot>)";

using testing::at;

Scene folding_scene() {
  Scene scene;
  scene.name = "folding";
  scene.source = "folding.json";
  scene.manipulated.name = "ball";
  scene.manipulated.shape = Sphere{0.03};
  scene.manipulated.grasp = at(0.03, 0, 0);
  SceneObject table;
  table.name = "table";
  table.shape = Box{Eigen::Vector3d(2, 2, 0.5)};
  table.pose = at(0, 0, 0.25);
  table.surface = true;
  scene.objects.push_back(table);
  scene.table = "table";
  return scene;
}

RobotModel folding_robot() {
  RobotLoadOptions options;
  options.source = "folding.urdf";
  options.chain = ChainSpec{"mount", "tool"};
  return RobotModel::from_urdf(kFoldingArm, options);
}

TEST(CollisionWorld, StraightArmIsValid) {
  const RobotModel robot = folding_robot();
  const CollisionWorld world(folding_scene(), robot);
  auto ws = world.make_workspace();
  EXPECT_TRUE(world.is_valid(Eigen::Vector3d(0, 0, 0), ws));
  EXPECT_TRUE(world.contacts(Eigen::Vector3d(0, 0, 0), ws).empty());
}

TEST(CollisionWorld, NonAdjacentLinksCollideAdjacentOnesDoNot) {
  const RobotModel robot = folding_robot();
  const CollisionWorld world(folding_scene(), robot);
  auto ws = world.make_workspace();
  // Link 2 folded back over link 1: adjacent, not checked.
  EXPECT_TRUE(world.is_valid(Eigen::Vector3d(0, 2.6, 0), ws));
  // Link 3 folded down across link 1 (crossing it at x ~ 0.21): a self-collision.
  const Eigen::Vector3d crossing(0, 2.6, 2.6);
  EXPECT_FALSE(world.is_valid(crossing, ws));
  const auto contacts = world.contacts(crossing, ws);
  ASSERT_EQ(contacts.size(), 1u);
  EXPECT_EQ(contacts[0].first, "link1[0]");
  EXPECT_EQ(contacts[0].second, "link3[0]");
  EXPECT_GT(contacts[0].depth, 0.01);
}

TEST(CollisionWorld, AllowedCollisionsAreSkipped) {
  Scene scene = folding_scene();
  scene.robot.allowed_collisions = {{"link1", "link3"}};
  const RobotModel robot = folding_robot();
  const CollisionWorld world(scene, robot);
  auto ws = world.make_workspace();
  EXPECT_TRUE(world.is_valid(Eigen::Vector3d(0, 2.6, 2.6), ws));
  scene.robot.allowed_collisions = {{"link1", "link9"}};
  COACTIVE_EXPECT_INPUT_ERROR(CollisionWorld(scene, robot),
                              "folding\\.json: robot\\.allowed_collisions\\[0\\]: no robot link .* named 'link9'");
}

TEST(CollisionWorld, ArmAgainstSceneObjectsAndLimits) {
  Scene scene = folding_scene();
  SceneObject post;
  post.name = "post";
  post.shape = Cylinder{0.05, 1.0};
  post.pose = at(0.75, 0, 1.0);
  scene.objects.push_back(post);
  const RobotModel robot = folding_robot();
  const CollisionWorld world(scene, robot);
  auto ws = world.make_workspace();
  const auto contacts = world.contacts(Eigen::Vector3d(0, 0, 0), ws);
  ASSERT_EQ(contacts.size(), 1u);
  EXPECT_EQ(contacts[0].first, "link2[0]");
  EXPECT_EQ(contacts[0].second, "post");
  EXPECT_TRUE(world.is_valid(Eigen::Vector3d(1.0, 0, 0), ws));
  EXPECT_FALSE(world.is_valid(Eigen::Vector3d(3.5, 0, 0), ws));  // beyond the joint limit
}

TEST(CollisionWorld, HeldObjectRestingOnTableIsNotAContactButSinkingIsOne) {
  const RobotModel robot = folding_robot();
  const CollisionWorld world(folding_scene(), robot);
  auto ws = world.make_workspace();
  // Sphere of radius 0.03 touching the table top (z = 0.5).
  EXPECT_TRUE(world.held_object_contacts(at(0.3, 0.3, 0.53), ws).empty());
  const auto sunk = world.held_object_contacts(at(0.3, 0.3, 0.525), ws);
  ASSERT_EQ(sunk.size(), 1u);
  EXPECT_EQ(sunk[0].first, "ball");
  EXPECT_EQ(sunk[0].second, "table");
  EXPECT_NEAR(sunk[0].depth, 0.005, 1e-4);
}

TEST(CollisionWorld, HeldObjectAgainstTheArm) {
  Scene scene = folding_scene();
  // Hold the ball 0.6 m behind the tool: with the arm straight it sits inside link 2.
  scene.manipulated.grasp = at(-0.7, 0, 0);
  const RobotModel robot = folding_robot();
  const CollisionWorld world(scene, robot);
  auto ws = world.make_workspace();
  const auto contacts = world.contacts(Eigen::Vector3d(0, 0, 0), ws);
  ASSERT_FALSE(contacts.empty());
  EXPECT_EQ(contacts[0].first, "ball");
  EXPECT_EQ(contacts[0].second, "link2[0]");
  // The ball inside link 3 (the tool's own link) is not a contact: the hand holds it.
  scene.manipulated.grasp = at(-0.25, 0, 0);
  const CollisionWorld holding(scene, robot);
  auto ws2 = holding.make_workspace();
  EXPECT_TRUE(holding.is_valid(Eigen::Vector3d(0, 0, 0), ws2));
}

// The bounding-box and sphere tests before FCL must not change a verdict: every contact
// (pair and depth) matches FCL deciding every pair whose axis-aligned bounds overlap, at random
// configurations and at configurations along random motions (many of them near contact).
void expect_bounds_change_no_verdict(const Scene& scene, int motions = 150) {
  const RobotModel robot = RobotModel::load(scene.robot, scene.source);
  const CollisionWorld fast(scene, robot);
  CollisionOptions reference_options;
  reference_options.bounding_volume_tests = false;
  reference_options.certify_apart_pairs = false;
  const CollisionWorld reference(scene, robot, reference_options);
  auto fast_ws = fast.make_workspace();
  auto reference_ws = reference.make_workspace();
  Rng rng(11);
  int valid = 0, invalid = 0;
  for (int motion = 0; motion < motions; ++motion) {
    const Eigen::VectorXd a = robot.random_configuration(rng), b = robot.random_configuration(rng);
    for (int k = 0; k <= 20; ++k) {
      const Eigen::VectorXd q = a + (k / 20.0) * (b - a);
      const bool ok = fast.is_valid(q, fast_ws);
      ASSERT_EQ(ok, reference.is_valid(q, reference_ws)) << "motion " << motion << " step " << k;
      (ok ? valid : invalid) += 1;
      const auto found = fast.contacts(q, fast_ws);
      const auto expected = reference.contacts(q, reference_ws);
      ASSERT_EQ(found.size(), expected.size()) << "motion " << motion << " step " << k;
      for (std::size_t i = 0; i < found.size(); ++i) {
        EXPECT_EQ(found[i].first, expected[i].first);
        EXPECT_EQ(found[i].second, expected[i].second);
        EXPECT_DOUBLE_EQ(found[i].depth, expected[i].depth);
      }
    }
  }
  // Both verdicts occur often.
  EXPECT_GT(valid, 2 * motions);
  EXPECT_GT(invalid, 2 * motions);
}

TEST(CollisionWorld, BoundingVolumeTestsChangeNoVerdictPr2) { expect_bounds_change_no_verdict(default_scene()); }

TEST(CollisionWorld, BoundingVolumeTestsChangeNoVerdictBaxter) {
  expect_bounds_change_no_verdict(builtin_scene("baxter-checkout"));
}

TEST(CollisionWorld, BoundingVolumeTestsChangeNoVerdictVendorMeshes) {
  const auto dir = testing::vendor_robots_dir();
  if (!dir) GTEST_SKIP() << "vendor URDFs not found";
  Scene scene = default_scene();
  scene.robot.model = (*dir / "pr2" / "pr2.urdf").string();
  scene.robot.urdf_path = scene.robot.model;
  expect_bounds_change_no_verdict(scene, 40);
}

TEST(CollisionWorld, PairsApartWithinTheLimitsArePairsThatNeverTouch) {
  // The folding arm's first and last links touch once the arm folds (j2 and j3 turn them
  // relative to each other). With j2 and j3 within 0.5 rad of straight, every point of link3
  // lies more than 0.9 m from j1's axis and every point of link1 within 0.5 m of it: that pair
  // is proven apart, and the verdicts stay those of testing every pair.
  auto robot_with = [](double limit) {
    std::string urdf = kFoldingArm;
    for (const char* joint : {"j2", "j3"}) {
      const std::size_t at = urdf.find(std::string("name=\"") + joint + "\"");
      const std::size_t lower = urdf.find("lower=\"-3\" upper=\"3\"", at);
      urdf.replace(lower, 20, "lower=\"" + std::to_string(-limit) + "\" upper=\"" + std::to_string(limit) + "\"");
    }
    RobotLoadOptions options;
    options.source = "folding.urdf";
    options.chain = ChainSpec{"mount", "tool"};
    return RobotModel::from_urdf(urdf, options);
  };
  auto names = [](const CollisionWorld& world) {
    std::set<std::pair<std::string, std::string>> out(world.apart_within_limits_pairs().begin(),
                                                      world.apart_within_limits_pairs().end());
    return out;
  };
  const std::pair<std::string, std::string> first_last{"link1[0]", "link3[0]"};
  const Scene scene = folding_scene();
  EXPECT_EQ(names(CollisionWorld(scene, folding_robot())).count(first_last), 0u);
  // With the full limits the pair does touch: FCL alone finds it in some random configurations.
  {
    const RobotModel wide = folding_robot();
    CollisionOptions fcl_alone;
    fcl_alone.certify_apart_pairs = false;
    fcl_alone.bounding_volume_tests = false;
    const CollisionWorld all(scene, wide, fcl_alone);
    auto all_ws = all.make_workspace();
    Rng draws(3);
    int touching = 0;
    for (int k = 0; k < 2000; ++k)
      for (const Contact& contact : all.contacts(wide.random_configuration(draws), all_ws))
        touching += contact.first == first_last.first && contact.second == first_last.second ? 1 : 0;
    EXPECT_GT(touching, 0);
  }
  const RobotModel narrow = robot_with(0.5);
  const CollisionWorld world(scene, narrow);
  EXPECT_EQ(names(world).count(first_last), 1u);
  CollisionOptions every_pair;
  every_pair.certify_apart_pairs = false;
  const CollisionWorld reference(scene, narrow, every_pair);
  EXPECT_TRUE(reference.apart_within_limits_pairs().empty());
  auto ws = world.make_workspace();
  auto reference_ws = reference.make_workspace();
  Rng rng(5);
  for (int k = 0; k < 2000; ++k) {
    const Eigen::VectorXd q = narrow.random_configuration(rng);
    for (const Contact& contact : reference.contacts(q, reference_ws))
      EXPECT_FALSE(contact.first == first_last.first && contact.second == first_last.second) << k;
    ASSERT_EQ(world.is_valid(q, ws), reference.is_valid(q, reference_ws)) << k;
  }
}

TEST(CollisionWorld, Pr2ShoulderPairsAreProvenApart) {
  // The pan link's discs and the upper arm's roll ring and link stay apart whatever the lift
  // and roll joints do (docs/collision.md); the Baxter model has such pairs too.
  const Scene scene = default_scene();
  const RobotModel robot = RobotModel::load(scene.robot, scene.source);
  const CollisionWorld world(scene, robot);
  std::set<std::pair<std::string, std::string>> apart(world.apart_within_limits_pairs().begin(),
                                                      world.apart_within_limits_pairs().end());
  EXPECT_EQ(apart.count({"r_shoulder_pan_link[1]", "r_upper_arm_roll_link[0]"}), 1u);
  EXPECT_EQ(apart.count({"r_shoulder_pan_link[2]", "r_upper_arm_link[0]"}), 1u);
  const Scene baxter_scene = builtin_scene("baxter-checkout");
  const RobotModel baxter = RobotModel::load(baxter_scene.robot, baxter_scene.source);
  const CollisionWorld baxter_world(baxter_scene, baxter);
  EXPECT_FALSE(baxter_world.apart_within_limits_pairs().empty());
}

TEST(TaskCheck, StartInCollisionIsBadInput) {
  Scene scene = folding_scene();
  scene.robot.start = std::vector<double>{0, 2.6, 2.6};
  scene.manipulated.goal = at(1.0, 0.5, 1.0);
  const RobotModel robot = folding_robot();
  const CollisionWorld world(scene, robot);
  COACTIVE_EXPECT_INPUT_ERROR(check_task(world), "^folding\\.json: robot\\.start: the start configuration is in collision: link1\\[0\\] with link3\\[0\\]");
}

TEST(TaskCheck, GoalInsideAnObjectIsBadInput) {
  Scene scene = folding_scene();
  scene.robot.start = std::vector<double>{0, 0, 0};
  scene.manipulated.goal = at(0.5, 0.5, 0.45);
  const RobotModel robot = folding_robot();
  const CollisionWorld world(scene, robot);
  COACTIVE_EXPECT_INPUT_ERROR(check_task(world), "folding\\.json: manipulated\\.goal: the object at its goal pose intersects the scene: ball with table");
}

TEST(TaskCheck, ReachableGoalOfThePlanarArm) {
  Scene scene = folding_scene();
  scene.robot.start = std::vector<double>{0, 0, 0};
  // The ball 0.03 beyond the tool; reachable in the plane z = 1 (orientation: yaw 0.3).
  scene.manipulated.goal = at(0.9, 0.6, 1.0);
  scene.manipulated.goal.rotate(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()));
  const RobotModel robot = folding_robot();
  const CollisionWorld world(scene, robot);
  const TaskCheck check = check_task(world);
  ASSERT_TRUE(check.goal.success) << check.goal.reason;
  const Pose held = world.held_pose(robot.tool_pose(check.goal.q));
  EXPECT_LE((held.translation() - scene.manipulated.goal.translation()).norm(), 1e-6);
  EXPECT_LE(rotation_distance(held.linear(), scene.manipulated.goal.linear()), 1e-6);
  EXPECT_NEAR(check.goal_clearance.vertical, 1.0 - 0.03 - 0.5, 1e-9);
}

TEST(TaskCheck, UnreachableGoalIsReportedNotThrown) {
  Scene scene = folding_scene();
  scene.robot.start = std::vector<double>{0, 0, 0};
  scene.manipulated.goal = at(0.9, 0.6, 1.4);  // out of the arm's plane
  const RobotModel robot = folding_robot();
  const CollisionWorld world(scene, robot);
  IkOptions options;
  options.max_attempts = 8;
  const TaskCheck check = check_task(world, options);
  EXPECT_FALSE(check.goal.success);
  EXPECT_FALSE(check.goal.reason.empty());
}

TEST(TaskCheck, DefaultSceneWithTheVendorsUrdfs) {
  // The vendor models' meshes overlap at several joints; the zero-configuration and
  // always-colliding filters must leave the default task feasible.
  const auto dir = testing::vendor_robots_dir();
  if (!dir) GTEST_SKIP() << "vendor URDFs not found";
  Scene scene = default_scene();
  scene.robot.model = (*dir / "pr2" / "pr2.urdf").string();
  scene.robot.urdf_path = scene.robot.model;
  const RobotModel robot = RobotModel::load(scene.robot, scene.source);
  const CollisionWorld world(scene, robot);
  const TaskCheck check = check_task(world);
  EXPECT_TRUE(check.goal.success) << check.goal.reason;
  EXPECT_FALSE(world.always_colliding_pairs().empty());
}

TEST(TaskCheck, DefaultSceneGoalIsReachableAndCollisionFree) {
  const Scene scene = default_scene();
  const RobotModel robot = RobotModel::load(scene.robot, scene.source);
  const CollisionWorld world(scene, robot);
  const TaskCheck check = check_task(world);
  ASSERT_TRUE(check.goal.success) << check.goal.reason;
  auto ws = world.make_workspace();
  EXPECT_TRUE(world.is_valid(check.goal.q, ws));
  const Pose held = world.held_pose(robot.tool_pose(check.goal.q));
  EXPECT_LE((held.translation() - scene.manipulated.goal.translation()).norm(), 1e-6);
  EXPECT_GT(check.start_clearance, 0.0);
  // The cup stands 1 mm above the table at its goal.
  EXPECT_NEAR(check.goal_clearance.vertical, 0.001, 1e-9);
}

}  // namespace
}  // namespace coactive
