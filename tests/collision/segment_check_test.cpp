// CollisionWorld::segment_is_valid: certified straight joint-space motions, against dense
// sampling and closed-form sphere geometry.
#include <cmath>
#include <numbers>
#include <string>

#include <gtest/gtest.h>

#include "coactive/collision/collision_world.h"
#include "test_support.h"

namespace coactive {
namespace {

using testing::at;

constexpr double kBallRadius = 0.03;
constexpr double kBallReach = 1.53;

/// A test arm from its URDF, its chain from `mount` to `tool`.
RobotModel arm(const char* urdf, const char* source) {
  RobotLoadOptions options;
  options.source = source;
  options.chain = ChainSpec{"mount", "tool"};
  return RobotModel::from_urdf(urdf, options);
}

/// One link turning about z (joint `turn`, -3 to 3 rad) on a mount 1 m above the floor, with
/// `collision` (URDF) and its tool frame at `tool` (xyz) in the link's frame.
RobotModel turning_arm(const std::string& collision, const std::string& tool) {
  const std::string urdf = R"(<?xml version="1.0"?>
<robot name="turning">
  <link name="root"/>
  <link name="mount"/>
  <link name="arm"><collision>)" + collision + R"(</collision></link>
  <link name="tool"/>
  <joint name="mount_joint" type="fixed"><parent link="root"/><child link="mount"/><origin xyz="0 0 1"/></joint>
  <joint name="turn" type="revolute"><parent link="mount"/><child link="arm"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="tool_joint" type="fixed"><parent link="arm"/><child link="tool"/><origin xyz=")" + tool + R"("/></joint>
</robot>)";
  return arm(urdf.c_str(), "turning.urdf");
}

// One link of 1.5 m; the held ball (radius 0.03) is 1.53 m from the axis, in the plane z = 1.
RobotModel sweep_robot() {
  return turning_arm(R"(<origin xyz="0.75 0 0"/><geometry><box size="1.4 0.04 0.04"/></geometry>)", "1.5 0 0");
}

/// A floor 0.5 m below the arm and, when `gap` is given, a sphere of radius 1 cm at angle 0.1234
/// rad in the ball's plane, `gap` (m) beyond the ball's circle (negative: it overlaps it).
Scene sweep_scene(std::optional<double> gap) {
  Scene scene;
  scene.name = "sweep";
  scene.source = "sweep.json";
  scene.manipulated.name = "ball";
  scene.manipulated.shape = Sphere{kBallRadius};
  scene.manipulated.grasp = at(0.03, 0, 0);
  SceneObject floor;
  floor.name = "floor";
  floor.shape = Box{Eigen::Vector3d(4, 4, 0.5)};
  floor.pose = at(0, 0, 0.25);
  scene.objects.push_back(floor);
  if (gap) {
    SceneObject bead;
    bead.name = "bead";
    bead.shape = Sphere{0.01};
    const double r = kBallReach + kBallRadius + 0.01 + *gap;
    bead.pose = at(r * std::cos(0.1234), r * std::sin(0.1234), 1.0);
    scene.objects.push_back(bead);
  }
  return scene;
}

Eigen::VectorXd turn(double angle) { return Eigen::VectorXd::Constant(1, angle); }

TEST(SegmentCheck, GrazingContactBetweenFreeEndsIsFound) {
  const RobotModel robot = sweep_robot();
  // The ball passes the bead 0.3 mm deep (the contact tolerance is 0.1 mm): in contact over
  // about 8 mm of its 1.2 m arc, between two ends 0.17 m clear of it.
  const CollisionWorld world(sweep_scene(-0.0003), robot);
  auto ws = world.make_workspace();
  ASSERT_TRUE(world.is_valid(turn(-0.3), ws));
  ASSERT_TRUE(world.is_valid(turn(0.5), ws));
  EXPECT_FALSE(world.is_valid(turn(0.1234), ws));
  EXPECT_FALSE(world.segment_is_valid(turn(-0.3), turn(0.5), 0.01, 0.002, ws));
  EXPECT_FALSE(world.segment_is_valid(turn(0.5), turn(-0.3), 0.01, 0.002, ws));
}

TEST(SegmentCheck, NearMissIsValidAndFreeMotionIsCertifiedWithFewConfigurations) {
  const RobotModel robot = sweep_robot();
  // 0.5 mm clear of the bead at the closest pass.
  const CollisionWorld world(sweep_scene(0.0005), robot);
  auto ws = world.make_workspace();
  EXPECT_TRUE(world.segment_is_valid(turn(-0.3), turn(0.5), 0.01, 0.002, ws));
  // With nothing near, a turn of 2 rad (the ball moves 3 m, 0.47 m above the floor) is
  // certified after a few halvings, where checks every 2 mm of motion would test 1,500.
  const CollisionWorld open(sweep_scene(std::nullopt), robot);
  auto open_ws = open.make_workspace();
  EXPECT_TRUE(open.segment_is_valid(turn(-1.0), turn(1.0), 0.01, 0.002, open_ws));
  const SegmentCheckCounters counters = open_ws.segment_counters();
  EXPECT_EQ(counters.segments, 1u);
  EXPECT_GE(counters.configurations, 3u);
  EXPECT_LE(counters.configurations, 40u);
  // The next segment starting where this one ended tests its first configuration once.
  EXPECT_TRUE(open.segment_is_valid(turn(1.0), turn(1.01), 0.01, 0.002, open_ws));
  EXPECT_EQ(open_ws.segment_counters().configurations, counters.configurations + 1);
}

TEST(SegmentCheck, AFoldedArmIsBoundedByItsReachAtTheEnds) {
  // Two links of 0.6 m turning about z on a mount 1 m up; the held ball (radius 3 cm) 0.63 m
  // out from the elbow. Folded at 2.8 rad, the ball circles the shoulder axis 0.211 m out. The
  // shoulder turns by 0.3 rad past a bead (radius 1 cm) 0.291 m out, at the ball's angle in
  // the middle of the turn: the ball is 4.8 cm clear at each end and 4 cm at the closest pass.
  // The shoulder's lever arm over all configurations (the arm stretched, 1.26 m to the ball's
  // far side) bounds the ball's motion by 0.38 m, more than the 9.6 cm of the two clearances;
  // at the ends the ball's bounding sphere reaches 0.241 m from the axis, and the elbow does not
  // move, so its motion is at most 7.2 cm: the segment is certified from its ends alone.
  const char* urdf = R"(<?xml version="1.0"?>
<robot name="folded">
  <link name="root"/>
  <link name="mount"/>
  <link name="upper"><collision><origin xyz="0.3 0 0"/><geometry><box size="0.5 0.04 0.04"/></geometry></collision></link>
  <link name="fore"><collision><origin xyz="0.3 0 0"/><geometry><box size="0.5 0.04 0.04"/></geometry></collision></link>
  <link name="tool"/>
  <joint name="mount_joint" type="fixed"><parent link="root"/><child link="mount"/><origin xyz="0 0 1"/></joint>
  <joint name="shoulder" type="revolute"><parent link="mount"/><child link="upper"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="elbow" type="revolute"><parent link="upper"/><child link="fore"/><origin xyz="0.6 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="tool_joint" type="fixed"><parent link="fore"/><child link="tool"/><origin xyz="0.6 0 0"/></joint>
</robot>)";
  const RobotModel robot = arm(urdf, "folded.urdf");
  Scene scene;
  scene.name = "folded";
  scene.source = "folded.json";
  scene.manipulated.name = "ball";
  scene.manipulated.shape = Sphere{kBallRadius};
  scene.manipulated.grasp = at(0.03, 0, 0);
  const double elbow = 2.8;
  const Eigen::Vector2d ball(0.6 + 0.63 * std::cos(elbow), 0.63 * std::sin(elbow));  // shoulder at 0
  const double ball_angle = std::atan2(ball.y(), ball.x());
  SceneObject bead;
  bead.name = "bead";
  bead.shape = Sphere{0.01};
  bead.pose = at(0.291 * std::cos(ball_angle), 0.291 * std::sin(ball_angle), 1.0);
  scene.objects.push_back(bead);
  const CollisionWorld world(scene, robot);
  auto ws = world.make_workspace();
  Eigen::VectorXd from(2), to(2);
  from << -0.15, elbow;
  to << 0.15, elbow;
  // The closed-form pass: 0.211 and 0.291 m from the axis, 0.15 rad apart at the ends.
  const double r = ball.norm();
  EXPECT_NEAR(r, 0.211, 5e-4);
  const double end_gap = std::sqrt(r * r + 0.291 * 0.291 - 2 * r * 0.291 * std::cos(0.15)) - kBallRadius - 0.01;
  EXPECT_NEAR(end_gap, 0.048, 5e-4);
  EXPECT_GT(2 * end_gap, 0.3 * (r + kBallRadius));
  EXPECT_TRUE(world.segment_is_valid(from, to, 0.01, 0.002, ws));
  EXPECT_EQ(ws.segment_counters().configurations, 2u);
  EXPECT_EQ(ws.segment_counters().distance_queries, 0u);
  for (int k = 0; k <= 300; ++k) EXPECT_TRUE(world.is_valid(from + (k / 300.0) * (to - from), ws)) << k;
  // Moved 4.5 cm closer, the bead is hit at the middle of the turn: found, not certified.
  scene.objects[0].pose = at(0.246 * std::cos(ball_angle), 0.246 * std::sin(ball_angle), 1.0);
  const CollisionWorld closer(scene, robot);
  auto closer_ws = closer.make_workspace();
  ASSERT_TRUE(closer.is_valid(from, closer_ws));
  ASSERT_TRUE(closer.is_valid(to, closer_ws));
  EXPECT_FALSE(closer.segment_is_valid(from, to, 0.01, 0.002, closer_ws));
}

TEST(SegmentCheck, InvalidEndsAndLimits) {
  const RobotModel robot = sweep_robot();
  const CollisionWorld world(sweep_scene(-0.005), robot);
  auto ws = world.make_workspace();
  EXPECT_FALSE(world.segment_is_valid(turn(0.1234), turn(0.5), 0.01, 0.002, ws));  // starts in contact
  EXPECT_FALSE(world.segment_is_valid(turn(0.5), turn(0.1234), 0.01, 0.002, ws));  // ends in contact
  EXPECT_FALSE(world.segment_is_valid(turn(0.5), turn(3.2), 0.01, 0.002, ws));     // beyond the limit
  EXPECT_TRUE(world.segment_is_valid(turn(0.5), turn(0.5), 0.01, 0.002, ws));      // standing still
}

/// Random motions between valid configurations (every other one of up to 1 rad per joint;
/// every third starting where the last valid one ended, so that the workspace reuses that
/// configuration), many of them through or near contact: a motion is valid by
/// segment_is_valid exactly when none of `samples` evenly spaced configurations on it is in
/// contact (self-collisions, the body, the held object and the scene).
void expect_agreement_with_dense_sampling(const Scene& scene, const RobotModel& robot, int motions, int samples = 4000) {
  const CollisionWorld world(scene, robot);
  auto ws = world.make_workspace();
  auto reference_ws = world.make_workspace();
  Rng rng(5);
  std::uniform_real_distribution<double> step(-1.0, 1.0);
  int valid = 0, invalid = 0, tested = 0, continued = 0;
  std::optional<Eigen::VectorXd> last_end;
  while (tested < motions) {
    const bool from_last = last_end && tested % 3 == 0;
    const Eigen::VectorXd a = from_last ? *last_end : robot.random_configuration(rng);
    Eigen::VectorXd b = robot.random_configuration(rng);
    if (tested % 2 == 0)
      for (Eigen::Index j = 0; j < b.size(); ++j) b[j] = a[j] + step(rng);
    if (!world.is_valid(a, reference_ws) || !world.is_valid(b, reference_ws)) continue;
    ++tested;
    continued += from_last ? 1 : 0;
    bool dense = true;
    for (int k = 1; k < samples && dense; ++k) dense = world.is_valid(a + (k / double(samples)) * (b - a), reference_ws);
    const bool certified = world.segment_is_valid(a, b, 0.01, 0.002, ws);
    EXPECT_EQ(certified, dense) << "motion " << tested;
    (dense ? valid : invalid) += 1;
    if (certified) last_end = b;
  }
  // Both verdicts occur often.
  EXPECT_GT(valid, motions / 5);
  EXPECT_GT(invalid, motions / 10) << valid << " valid";
  EXPECT_GT(continued, motions / 10);
  // Far fewer configurations than the dense reference, with some stretches certified by FCL's
  // distances.
  EXPECT_LT(ws.segment_counters().configurations, static_cast<std::size_t>(motions) * 200);
  EXPECT_GT(ws.segment_counters().distance_queries, 0u);
}

void expect_agreement_with_dense_sampling(const Scene& scene, int motions, int samples = 4000) {
  expect_agreement_with_dense_sampling(scene, RobotModel::load(scene.robot, scene.source), motions, samples);
}

// A turning arm with a slide (prismatic, 0 to 0.6 m) and a wrist after it, among posts: the
// slide's travel counts in the lever arm of the turn.
constexpr const char* kSlideArm = R"(<?xml version="1.0"?>
<robot name="slide">
  <link name="root"/>
  <link name="mount"><collision><geometry><box size="0.2 0.2 0.2"/></geometry></collision></link>
  <link name="arm"><collision><origin xyz="0.3 0 0"/><geometry><box size="0.5 0.06 0.06"/></geometry></collision></link>
  <link name="slider"><collision><origin xyz="0.3 0 0"/><geometry><box size="0.5 0.04 0.04"/></geometry></collision></link>
  <link name="hand"><collision><origin xyz="0.1 0 0"/><geometry><cylinder radius="0.03" length="0.2"/></geometry></collision></link>
  <link name="tool"/>
  <joint name="mount_joint" type="fixed"><parent link="root"/><child link="mount"/><origin xyz="0 0 1"/></joint>
  <joint name="turn" type="revolute"><parent link="mount"/><child link="arm"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="slide" type="prismatic"><parent link="arm"/><child link="slider"/><origin xyz="0.3 0 0"/><axis xyz="1 0 0"/>
    <limit lower="0" upper="0.6" effort="1" velocity="1"/></joint>
  <joint name="wrist" type="revolute"><parent link="slider"/><child link="hand"/><origin xyz="0.6 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
  <joint name="tool_joint" type="fixed"><parent link="hand"/><child link="tool"/><origin xyz="0.2 0 0"/></joint>
</robot>)";

RobotModel slide_robot() { return arm(kSlideArm, "slide.urdf"); }

Scene slide_scene() {
  Scene scene = sweep_scene(std::nullopt);
  scene.manipulated.shape = Box{Eigen::Vector3d(0.06, 0.06, 0.1)};
  scene.manipulated.grasp = at(0.05, 0, 0);
  return scene;
}

TEST(SegmentCheck, SweepAtFullExtensionOfAPrismaticJoint) {
  // Slide out (0.6 m) and wrist straight, the held box's centre is 1.75 m from the turn's
  // axis; a bead on that circle at 0.1234 rad lies in its path when turning from -0.5 to 0.5.
  // The ends are 0.6 to 1 m clear of it: only a lever arm that counts the slide's travel keeps
  // the stretch from being certified.
  const RobotModel robot = slide_robot();
  Scene scene = slide_scene();
  SceneObject bead;
  bead.name = "bead";
  bead.shape = Sphere{0.01};
  bead.pose = at(1.75 * std::cos(0.1234), 1.75 * std::sin(0.1234), 1.0);
  scene.objects.push_back(bead);
  const CollisionWorld world(scene, robot);
  auto ws = world.make_workspace();
  const Eigen::Vector3d from(-0.5, 0.6, 0.0), to(0.5, 0.6, 0.0);
  ASSERT_TRUE(world.is_valid(from, ws));
  ASSERT_TRUE(world.is_valid(to, ws));
  EXPECT_FALSE(world.is_valid(Eigen::Vector3d(0.1234, 0.6, 0.0), ws));
  EXPECT_FALSE(world.segment_is_valid(from, to, 0.01, 0.002, ws));
  // Slid in, the box passes 0.6 m inside the bead.
  EXPECT_TRUE(world.segment_is_valid(Eigen::Vector3d(-0.5, 0.0, 0.0), Eigen::Vector3d(0.5, 0.0, 0.0), 0.01, 0.002, ws));
}

// A turning mount carrying a disc (radius 0.2 m, 2 cm thick, its axis the axis of joint
// `spin`), then `spin`, then `tilt` (about x), carrying a paddle 1.5 cm off the disc's face.
constexpr const char* kDiscArm = R"(<?xml version="1.0"?>
<robot name="disc">
  <link name="root"/>
  <link name="mount"/>
  <link name="a"><collision><origin rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.2" length="0.02"/></geometry></collision></link>
  <link name="b"/>
  <link name="c"><collision><origin xyz="0.1 0.03 0"/><geometry><box size="0.1 0.01 0.02"/></geometry></collision></link>
  <link name="tool"/>
  <joint name="mount_joint" type="fixed"><parent link="root"/><child link="mount"/><origin xyz="0 0 1"/></joint>
  <joint name="turn" type="revolute"><parent link="mount"/><child link="a"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="spin" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="tilt" type="revolute"><parent link="b"/><child link="c"/><axis xyz="1 0 0"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="tool_joint" type="fixed"><parent link="c"/><child link="tool"/><origin xyz="0.3 0 0"/></joint>
</robot>)";

TEST(SegmentCheck, JointsAboutASymmetryAxisDoNotMoveAPair) {
  const RobotModel robot = arm(kDiscArm, "disc.urdf");
  const CollisionWorld world(sweep_scene(std::nullopt), robot);
  // Spinning the paddle by 2 rad about the disc's axis keeps it 1.5 cm off the disc's face: no
  // configuration between the ends is needed (the floor and the held ball are far enough).
  auto ws = world.make_workspace();
  EXPECT_TRUE(world.segment_is_valid(Eigen::Vector3d(0, -1, 0), Eigen::Vector3d(0, 1, 0), 0.01, 0.002, ws));
  EXPECT_EQ(ws.segment_counters().configurations, 2u);
  // Tilting it over (0 to 3 rad) takes it through the disc to the other face, clear at both
  // ends; spinning at the same time does not hide that.
  EXPECT_TRUE(world.is_valid(Eigen::Vector3d(0, 0, 3.0), ws));
  EXPECT_FALSE(world.is_valid(Eigen::Vector3d(0, 0, 1.5), ws));
  EXPECT_FALSE(world.segment_is_valid(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0, 0, 3.0), 0.01, 0.002, ws));
  EXPECT_FALSE(world.segment_is_valid(Eigen::Vector3d(0, -1, 0), Eigen::Vector3d(0, 1, 3.0), 0.01, 0.002, ws));
}

/// A disc (radius 0.125 m, 4 cm thick, its axis along y) centred at (0.5, y, 1), and a held ball
/// of 1 cm far from it.
Scene disc_scene(double y) {
  Scene scene = sweep_scene(std::nullopt);
  scene.manipulated.shape = Sphere{0.01};
  scene.manipulated.grasp = at(0, 0, 0);
  SceneObject disc;
  disc.name = "disc";
  disc.shape = Cylinder{0.125, 0.04};
  disc.pose = at(0.5, y, 1.0);
  disc.pose.linear() = Eigen::AngleAxisd(std::numbers::pi / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  scene.objects.push_back(disc);
  return scene;
}

/// The verdict at turn 0 is `expected`, with the bounding-volume tests and with FCL alone.
void expect_verdict(const RobotModel& robot, const Scene& scene, bool expected) {
  CollisionOptions reference_options;
  reference_options.bounding_volume_tests = false;
  const CollisionWorld fast(scene, robot), reference(scene, robot, reference_options);
  auto fast_ws = fast.make_workspace();
  auto reference_ws = reference.make_workspace();
  EXPECT_EQ(fast.is_valid(turn(0.0), fast_ws), expected);
  EXPECT_EQ(reference.is_valid(turn(0.0), reference_ws), expected);
}

TEST(SegmentCheck, ExactExtentsOfRoundShapes) {
  // A ring (radius 0.072 m, 2.5 cm thick, its axis vertical) turned by 45 degrees about its own
  // axis, 0.5 m from the turn's axis: the PR2's upper-arm roll ring next to its shoulder disc.
  // It spans y in [-0.072, 0.072]; its box reaches 0.102 m at 45 degrees.
  const RobotModel ring = turning_arm(
      R"(<origin xyz="0.5 0 0" rpy="0 0 0.7853981633974483"/><geometry><cylinder radius="0.072" length="0.025"/></geometry>)",
      "0.5 0 -0.2");
  // 13 mm clear, as on the PR2: the ring's box reaches past the disc's face, and the shapes'
  // bounding spheres and capsules overlap; the exact projections of the two cylinders on the
  // disc's axis are 13 mm apart. A turn of 0.005 rad moves the ring's centre by 2.5 mm (its far
  // rim by 2.9 mm): certified from the two ends alone, without an FCL distance query.
  const CollisionWorld world(disc_scene(0.072 + 0.013 + 0.02), ring);
  auto ws = world.make_workspace();
  EXPECT_TRUE(world.segment_is_valid(turn(0.0), turn(0.005), 0.01, 0.002, ws));
  EXPECT_EQ(ws.segment_counters().configurations, 2u);
  EXPECT_EQ(ws.segment_counters().distance_queries, 0u);
  // Contact 0.5 mm deep, and 0.5 mm clear.
  expect_verdict(ring, disc_scene(0.072 - 0.0005 + 0.02), false);
  expect_verdict(ring, disc_scene(0.072 + 0.0005 + 0.02), true);
  // A ball (radius 5 cm) whose own z axis lies along the disc's: its projection on every axis,
  // that one included, is its radius.
  const RobotModel ball = turning_arm(
      R"(<origin xyz="0.5 0 0" rpy="1.5707963267948966 0 0"/><geometry><sphere radius="0.05"/></geometry>)", "0.5 0 -0.2");
  expect_verdict(ball, disc_scene(0.05 - 0.0005 + 0.02), false);
  expect_verdict(ball, disc_scene(0.05 + 0.0005 + 0.02), true);
}

/// A 10 cm cube turned by 45 degrees about z at (0.5, y + 0.05 sqrt 2, 1): one of its vertical
/// edges lies on the line x = 0.5 at `y`, facing the ring's side.
Scene edge_scene(double y) {
  Scene scene = disc_scene(1.0);
  scene.objects.pop_back();
  SceneObject cube;
  cube.name = "cube";
  cube.shape = Box{Eigen::Vector3d(0.1, 0.1, 0.1)};
  cube.pose = at(0.5, y + 0.05 * std::sqrt(2.0), 1.0);
  cube.pose.linear() = Eigen::AngleAxisd(std::numbers::pi / 4, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  scene.objects.push_back(cube);
  return scene;
}

TEST(SegmentCheck, ExactExtentOfACylinderOnTheLineBetweenCentres) {
  // The ring (as above) and a cube's edge: no axis of the two boxes separates them when the
  // edge is 13 mm from the ring (the ring's box reaches 0.102 m along y), and neither does the
  // ring's axis; the line between the centres (along y, also its component across the ring's
  // axis) does.
  const RobotModel ring = turning_arm(
      R"(<origin xyz="0.5 0 0" rpy="0 0 0.7853981633974483"/><geometry><cylinder radius="0.072" length="0.025"/></geometry>)",
      "0.5 0 -0.2");
  const CollisionWorld world(edge_scene(0.072 + 0.013), ring);
  auto ws = world.make_workspace();
  EXPECT_TRUE(world.segment_is_valid(turn(0.0), turn(0.005), 0.01, 0.002, ws));
  EXPECT_EQ(ws.segment_counters().configurations, 2u);
  EXPECT_EQ(ws.segment_counters().distance_queries, 0u);
  expect_verdict(ring, edge_scene(0.072 - 0.0005), false);
  expect_verdict(ring, edge_scene(0.072 + 0.0005), true);
}

TEST(SegmentCheck, AgreesWithDenseSamplingWithAPrismaticJoint) {
  const RobotModel robot = slide_robot();
  Scene scene = slide_scene();
  Rng rng(3);
  std::uniform_real_distribution<double> angle(-3.14, 3.14), radius(0.5, 1.7), height(0.7, 1.3);
  for (int k = 0; k < 8; ++k) {
    SceneObject post;
    post.name = "post" + std::to_string(k);
    post.shape = k % 2 ? Shape{Cylinder{0.04, 0.3}} : Shape{Box{Eigen::Vector3d(0.08, 0.08, 0.3)}};
    const double a = angle(rng), r = radius(rng);
    post.pose = at(r * std::cos(a), r * std::sin(a), height(rng));
    scene.objects.push_back(post);
  }
  expect_agreement_with_dense_sampling(scene, robot, 150);
}

TEST(SegmentCheck, AgreesWithDenseSamplingPr2) { expect_agreement_with_dense_sampling(default_scene(), 150); }

TEST(SegmentCheck, AgreesWithDenseSamplingBaxter) {
  expect_agreement_with_dense_sampling(builtin_scene("baxter-checkout"), 150);
}

TEST(SegmentCheck, AgreesWithDenseSamplingVendorMeshes) {
  const auto dir = testing::vendor_robots_dir();
  if (!dir) GTEST_SKIP() << "vendor URDFs not found";
  Scene scene = default_scene();
  scene.robot.model = (*dir / "pr2" / "pr2.urdf").string();
  scene.robot.urdf_path = scene.robot.model;
  expect_agreement_with_dense_sampling(scene, 24, 1000);
}

}  // namespace
}  // namespace coactive
