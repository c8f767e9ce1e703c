#include "coactive/robot/robot_model.h"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>
#include <kdl/chainfksolverpos_recursive.hpp>

#include "coactive/robot/kinematics.h"
#include "test_support.h"

namespace coactive {
namespace {

// A planar arm in the x-z plane: shoulder pitch at height 1, links of 0.5 and 0.3, a prismatic
// wrist, a continuous tool roll and a fixed tool frame 0.1 further along x.
constexpr const char* kPlanarArm = R"(<?xml version="1.0"?>
<robot name="planar">
  <link name="world_base"/>
  <link name="mount"><collision><geometry><box size="0.1 0.1 0.1"/></geometry></collision></link>
  <link name="upper"><collision><origin xyz="0.25 0 0"/><geometry><box size="0.5 0.05 0.05"/></geometry></collision></link>
  <link name="lower"/>
  <link name="slider"/>
  <link name="roll"/>
  <link name="tool"/>
  <link name="side"><collision><geometry><sphere radius="0.02"/></geometry></collision></link>
  <joint name="mount_joint" type="fixed"><parent link="world_base"/><child link="mount"/><origin xyz="0 0 1"/></joint>
  <joint name="shoulder" type="revolute"><parent link="mount"/><child link="upper"/><axis xyz="0 -1 0"/>
    <limit lower="-1.5" upper="1.5" effort="1" velocity="1"/></joint>
  <joint name="elbow" type="revolute"><parent link="upper"/><child link="lower"/><origin xyz="0.5 0 0"/><axis xyz="0 -1 0"/>
    <limit lower="-2" upper="2" effort="1" velocity="2"/></joint>
  <joint name="extend" type="prismatic"><parent link="lower"/><child link="slider"/><origin xyz="0.3 0 0"/><axis xyz="1 0 0"/>
    <limit lower="0" upper="0.2" effort="1" velocity="0.1"/></joint>
  <joint name="spin" type="continuous"><parent link="slider"/><child link="roll"/><axis xyz="1 0 0"/></joint>
  <joint name="tool_joint" type="fixed"><parent link="roll"/><child link="tool"/><origin xyz="0.1 0 0"/></joint>
  <joint name="side_joint" type="fixed"><parent link="upper"/><child link="side"/><origin xyz="0.2 0.1 0"/></joint>
</robot>)";

RobotLoadOptions planar_options() {
  RobotLoadOptions options;
  options.source = "planar.urdf";
  options.chain = ChainSpec{"mount", "tool"};
  return options;
}

TEST(RobotModel, PlanarArmMatchesClosedForm) {
  const RobotModel robot = RobotModel::from_urdf(kPlanarArm, planar_options());
  ASSERT_EQ(robot.dof(), 4u);
  EXPECT_EQ(robot.joint_names(), (std::vector<std::string>{"shoulder", "elbow", "extend", "spin"}));
  EXPECT_TRUE(robot.joints()[3].continuous());
  Rng rng(3);
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::VectorXd q = robot.random_configuration(rng);
    const auto frames = robot.forward_kinematics(q);
    // Axis -y: a positive angle lifts the arm (rotation about -y turns +x towards +z).
    const double a = q[0], b = q[0] + q[1];
    const double reach = 0.3 + q[2] + 0.1;
    const Eigen::Vector3d elbow(0.5 * std::cos(a), 0, 1 + 0.5 * std::sin(a));
    const Eigen::Vector3d tool = elbow + Eigen::Vector3d(reach * std::cos(b), 0, reach * std::sin(b));
    ASSERT_EQ(frames.size(), 6u);  // mount, upper, lower, slider, roll, tool
    EXPECT_NEAR((frames[2].translation() - elbow).norm(), 0.0, 1e-12);
    EXPECT_NEAR((frames.back().translation() - tool).norm(), 0.0, 1e-12);
    // The tool's x axis points along the forearm, rolled about itself by `spin`.
    const Eigen::Vector3d along(std::cos(b), 0, std::sin(b));
    EXPECT_NEAR((frames.back().linear().col(0) - along).norm(), 0.0, 1e-12);
    const Eigen::Vector3d y_rolled = std::cos(q[3]) * Eigen::Vector3d::UnitY() +
                                     std::sin(q[3]) * along.cross(Eigen::Vector3d::UnitY());
    EXPECT_NEAR((frames.back().linear().col(1) - y_rolled).norm(), 0.0, 1e-12);
  }
}

TEST(RobotModel, FixedSideBranchesFollowTheirChainLink) {
  const RobotModel robot = RobotModel::from_urdf(kPlanarArm, planar_options());
  const LinkCollision* side = nullptr;
  for (const auto& c : robot.collisions())
    if (c.link == "side") side = &c;
  ASSERT_NE(side, nullptr);
  EXPECT_EQ(side->frame, 1);  // attached to "upper"
  EXPECT_EQ(side->group, 1);
  EXPECT_NEAR((side->offset.translation() - Eigen::Vector3d(0.2, 0.1, 0)).norm(), 0.0, 1e-15);
}

TEST(RobotModel, BasePoseMovesEveryFrame) {
  RobotLoadOptions options = planar_options();
  options.base_pose = Pose::Identity();
  options.base_pose.translation() = Eigen::Vector3d(1, 2, 3);
  options.base_pose.rotate(Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()));
  const RobotModel moved = RobotModel::from_urdf(kPlanarArm, options);
  const RobotModel plain = RobotModel::from_urdf(kPlanarArm, planar_options());
  const Eigen::VectorXd q = Eigen::Vector4d(0.3, -0.2, 0.1, 1.0);
  const auto a = moved.forward_kinematics(q), b = plain.forward_kinematics(q);
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_TRUE(a[i].isApprox(options.base_pose * b[i], 1e-12));
}

TEST(RobotModel, ContinuousJointsWrap) {
  const RobotModel robot = RobotModel::from_urdf(kPlanarArm, planar_options());
  const Eigen::VectorXd q = robot.checked_configuration({0, 0, 0, 3 * std::numbers::pi + 0.5}, "s.json", "robot.start");
  EXPECT_NEAR(q[3], -std::numbers::pi + 0.5, 1e-12);
}

/// Every chain frame at `trials` random configurations against KDL's forward kinematics of
/// the same chain (1e-12), and each rotation orthonormal.
void expect_frames_match_kdl(const RobotModel& robot, std::uint64_t seed, int trials, const std::string& what) {
  const KDL::Chain chain = to_kdl_chain(robot);
  ASSERT_EQ(chain.getNrOfJoints(), robot.dof());
  KDL::ChainFkSolverPos_recursive fk(chain);
  Rng rng(seed);
  for (int trial = 0; trial < trials; ++trial) {
    const Eigen::VectorXd q = robot.random_configuration(rng);
    KDL::JntArray joints(static_cast<unsigned int>(robot.dof()));
    for (unsigned int j = 0; j < robot.dof(); ++j) joints(j) = q[j];
    const auto frames = robot.forward_kinematics(q);
    for (std::size_t i = 1; i < frames.size(); ++i) {
      KDL::Frame segment;
      ASSERT_GE(fk.JntToCart(joints, segment, static_cast<int>(i)), 0);
      const Pose reference = robot.chain_base_pose() * to_pose(segment);
      EXPECT_LT((reference.translation() - frames[i].translation()).norm(), 1e-12) << what << " frame " << i;
      EXPECT_LT((reference.linear() - frames[i].linear()).norm(), 1e-12) << what << " frame " << i;
      EXPECT_LT((frames[i].linear().transpose() * frames[i].linear() - Eigen::Matrix3d::Identity()).norm(), 1e-12)
          << what << " frame " << i;
    }
  }
}

TEST(RobotModel, KdlChainGivesTheSameFrames) {
  for (const std::string name : {"pr2", "baxter"})
    for (const std::string arm : {"right", "left"}) expect_frames_match_kdl(RobotModel::load(name, arm), 11, 100, name + " " + arm);
}

// Joint axes off the coordinate axes (one of them 1e-9 rad off y, which normalises to y = 1.0
// exactly), negative ones and tilted joint origins, against KDL's own forward kinematics of the
// same chain.
constexpr const char* kSkewArm = R"(<?xml version="1.0"?>
<robot name="skew">
  <link name="base"/><link name="a"/><link name="b"/><link name="c"/><link name="d"/><link name="e"/><link name="f"/>
  <link name="tip"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="a"/><origin xyz="0 0 0.3" rpy="0.1 0.2 0.3"/>
    <axis xyz="0.3 -0.5 0.8"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="a"/><child link="b"/><origin xyz="0.2 0 0.1"/>
    <axis xyz="0 0 -1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="j3" type="revolute"><parent link="b"/><child link="c"/><origin xyz="0.1 0.1 0" rpy="-0.4 0 1.2"/>
    <axis xyz="-1 0 0"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="j4" type="prismatic"><parent link="c"/><child link="d"/><origin xyz="0 0.2 0"/>
    <axis xyz="0.6 0.8 0"/><limit lower="-0.2" upper="0.2" effort="1" velocity="1"/></joint>
  <joint name="j5" type="continuous"><parent link="d"/><child link="e"/><origin xyz="0 0 0.15" rpy="0 -0.7 0"/>
    <axis xyz="0 1 0"/></joint>
  <joint name="j6" type="revolute"><parent link="e"/><child link="f"/><origin xyz="0.05 0 0"/>
    <axis xyz="2 0 0"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="j7" type="revolute"><parent link="f"/><child link="tip"/><origin xyz="0 0 0.05"/>
    <axis xyz="0 1 1e-9"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
</robot>)";

TEST(RobotModel, SkewAxesMatchKdl) {
  RobotLoadOptions options;
  options.source = "skew.urdf";
  options.chain = ChainSpec{"base", "tip"};
  const RobotModel robot = RobotModel::from_urdf(kSkewArm, options);
  ASSERT_EQ(robot.dof(), 7u);
  expect_frames_match_kdl(robot, 5, 200, "skew");
  // j2 turns about -z: +90 degrees takes the next frame's x axis to -y of frame a.
  Eigen::VectorXd q = Eigen::VectorXd::Zero(7);
  q[1] = std::numbers::pi / 2;
  const auto frames = robot.forward_kinematics(q);
  const Eigen::Vector3d x_in_a = frames[1].linear().transpose() * frames[2].linear().col(0);
  EXPECT_NEAR((x_in_a - Eigen::Vector3d(0, -1, 0)).norm(), 0, 1e-12);
}

TEST(RobotModel, BuiltInFramesAreTheVendors) {
  const RobotModel pr2 = RobotModel::load("pr2", "right");
  EXPECT_EQ(pr2.frames().front().link, "torso_lift_link");
  EXPECT_EQ(pr2.frames().back().link, "r_gripper_tool_frame");
  EXPECT_EQ(pr2.dof(), 7u);
  EXPECT_EQ(pr2.locked_joints().at("torso_lift_joint"), 0.2);
  // torso_lift_link sits at base_footprint + (−0.05, 0, 0.051 + 0.739675 + torso height).
  EXPECT_NEAR((pr2.chain_base_pose().translation() - Eigen::Vector3d(-0.05, 0, 0.051 + 0.739675 + 0.2)).norm(), 0, 1e-12);
  const RobotModel baxter = RobotModel::load("baxter", "left");
  EXPECT_EQ(baxter.frames().front().link, "left_arm_mount");
  EXPECT_EQ(baxter.frames().back().link, "left_gripper");
  EXPECT_EQ(baxter.joint_names().front(), "left_s0");
  EXPECT_EQ(baxter.frames()[baxter.elbow_frame()].link, "left_lower_elbow");
}

TEST(RobotModel, ExplicitPresetChainKeepsTheReadyPose) {
  RobotSpec spec;
  spec.model = "pr2";
  spec.chain = ChainSpec{"torso_lift_link", "r_gripper_tool_frame"};
  EXPECT_EQ(RobotModel::load(spec, "s.json").default_start(), RobotModel::load("pr2").default_start());
}

TEST(RobotModel, DefaultStartIsWithinLimits) {
  for (const std::string name : {"pr2", "baxter"})
    for (const std::string arm : {"right", "left"}) {
      const RobotModel robot = RobotModel::load(name, arm);
      EXPECT_TRUE(robot.within_limits(robot.default_start())) << name << " " << arm;
    }
}

TEST(RobotModel, LockedTorsoHeightMovesTheShoulders) {
  RobotSpec spec;
  spec.model = "pr2";
  spec.locked_joints["torso_lift_joint"] = 0.3;
  const RobotModel high = RobotModel::load(spec, "s.json");
  const RobotModel low = RobotModel::load("pr2");
  EXPECT_NEAR(high.chain_base_pose().translation().z() - low.chain_base_pose().translation().z(), 0.1, 1e-12);
}

TEST(RobotModel, DeepLinkTreeOffTheChainIsPlaced) {
  // A tail of 60,000 links hanging from the chain's base by fixed joints, each 1 mm below the
  // last, the deepest with a box: deeper than a recursive walk of the tree could go.
  constexpr int kDepth = 60000;
  std::string urdf = R"(<?xml version="1.0"?><robot name="deep"><link name="root"/><link name="a"/><link name="tool"/>
    <joint name="j1" type="revolute"><parent link="root"/><child link="a"/><axis xyz="0 0 1"/>
      <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
    <joint name="j2" type="fixed"><parent link="a"/><child link="tool"/><origin xyz="0.5 0 0"/></joint>
    <link name="t0"/><joint name="t0_joint" type="fixed"><parent link="root"/><child link="t0"/><origin xyz="0 0 -0.001"/></joint>)";
  for (int k = 1; k <= kDepth; ++k) {
    urdf += "<link name=\"t" + std::to_string(k) + "\"";
    urdf += k == kDepth ? "><collision><geometry><box size=\"0.1 0.1 0.1\"/></geometry></collision></link>" : "/>";
    urdf += "<joint name=\"t" + std::to_string(k) + "_joint\" type=\"fixed\"><parent link=\"t" + std::to_string(k - 1) +
            "\"/><child link=\"t" + std::to_string(k) + "\"/><origin xyz=\"0 0 -0.001\"/></joint>";
  }
  urdf += "</robot>";
  RobotLoadOptions options;
  options.source = "deep.urdf";
  options.chain = ChainSpec{"root", "tool"};
  const RobotModel robot = RobotModel::from_urdf(urdf, options);
  ASSERT_EQ(robot.collisions().size(), 1u);
  EXPECT_EQ(robot.collisions()[0].frame, -1);
  EXPECT_NEAR(robot.collisions()[0].offset.translation().z(), -0.001 * (kDepth + 1), 1e-9);
}

// Bad input.
TEST(RobotBadInput, UrdfSyntaxError) {
  RobotLoadOptions options = planar_options();
  COACTIVE_EXPECT_INPUT_ERROR(RobotModel::from_urdf("<robot name='x'><link name='a'></robot", options),
                              "^planar\\.urdf: not a valid URDF");
}

TEST(RobotBadInput, XacroIsRefusedWithWhatToDo) {
  RobotLoadOptions options = planar_options();
  COACTIVE_EXPECT_INPUT_ERROR(
      RobotModel::from_urdf("<robot name='x' xmlns:xacro='http://www.ros.org/wiki/xacro'><xacro:include filename='$(find "
                            "arm)/arm.xacro'/></robot>",
                            options),
      "^planar\\.urdf: is a xacro file, not a URDF: expand it first \\(xacro FILE\\.urdf\\.xacro > FILE\\.urdf");
}

TEST(MeshUris, OneResolverSearchesThePackagePathsThenBesideTheUrdf) {
  testing::TempDir dir;
  dir.write("pkgs/arm_description/meshes/a.stl", "solid a\nendsolid a\n");
  dir.write("robot/urdf/arm.urdf", "<robot name='r'/>");
  dir.write("robot/meshes/b.stl", "solid b\nendsolid b\n");
  const auto urdf_dir = dir.path() / "robot" / "urdf";
  const std::vector<std::filesystem::path> packages = {dir.path() / "pkgs"};
  const auto candidates = mesh_uri_candidates("package://arm_description/meshes/a.stl", packages, urdf_dir);
  ASSERT_EQ(candidates.size(), 6u);
  EXPECT_EQ(candidates[0], dir.path() / "pkgs" / "arm_description" / "meshes/a.stl");
  EXPECT_EQ(candidates[2], urdf_dir / "arm_description" / "meshes/a.stl");
  EXPECT_EQ(candidates[5], urdf_dir.parent_path() / "meshes/a.stl");
  EXPECT_EQ(resolve_mesh_uri("package://arm_description/meshes/a.stl", packages, urdf_dir),
            std::filesystem::absolute(dir.path() / "pkgs/arm_description/meshes/a.stl").lexically_normal());
  // Beside the URDF: the package's root is the URDF directory's parent.
  EXPECT_EQ(resolve_mesh_uri("package://robot_description/meshes/b.stl", {}, urdf_dir),
            std::filesystem::absolute(dir.path() / "robot/meshes/b.stl").lexically_normal());
  EXPECT_EQ(resolve_mesh_uri("../meshes/b.stl", {}, urdf_dir)->filename(), "b.stl");
  EXPECT_FALSE(resolve_mesh_uri("package://nothing/here.stl", packages, urdf_dir).has_value());
}

TEST(RobotBadInput, KinematicLoopIsRefusedNotWalkedForever) {
  // A root link, and a loop of three joints hanging off nothing: urdfdom accepts it.
  const char* loop = R"(<robot name="loop">
  <link name="base"/><link name="l1"/><link name="l2"/><link name="tool"/>
  <joint name="j1" type="revolute"><parent link="tool"/><child link="l1"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
  <joint name="j3" type="revolute"><parent link="l2"/><child link="tool"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
</robot>)";
  RobotLoadOptions options = planar_options();
  for (const ChainSpec& chain : {ChainSpec{"base", "tool"}, ChainSpec{"l1", "tool"}}) {
    options.chain = chain;
    COACTIVE_EXPECT_INPUT_ERROR(RobotModel::from_urdf(loop, options),
                                "^planar\\.urdf: joint 'j[123]': closes a kinematic loop through link 'l?[12a-z]+'");
  }
}

TEST(RobotBadInput, MissingChainLink) {
  RobotLoadOptions options = planar_options();
  options.spec_source = "scene.json";
  options.chain = ChainSpec{"mount", "gripper"};
  COACTIVE_EXPECT_INPUT_ERROR(RobotModel::from_urdf(kPlanarArm, options),
                              "^scene\\.json: robot\\.chain\\.tip: no link named 'gripper' in planar\\.urdf");
}

TEST(RobotBadInput, TipNotBelowBase) {
  RobotLoadOptions options = planar_options();
  options.spec_source = "scene.json";
  options.chain = ChainSpec{"tool", "mount"};
  COACTIVE_EXPECT_INPUT_ERROR(RobotModel::from_urdf(kPlanarArm, options), "robot\\.chain: link 'mount' is not below link 'tool'");
}

TEST(RobotBadInput, UnknownRobotWithoutChain) {
  RobotLoadOptions options = planar_options();
  options.spec_source = "scene.json";
  options.chain.reset();
  COACTIVE_EXPECT_INPUT_ERROR(RobotModel::from_urdf(kPlanarArm, options), "robot\\.chain: the robot 'planar' .* has no built-in arm chain");
}

TEST(RobotBadInput, NanInJointOrigin) {
  std::string urdf = kPlanarArm;
  urdf.replace(urdf.find("xyz=\"0.5 0 0\"/><axis"), 13, "xyz=\"nan 0 0\"");
  RobotLoadOptions options = planar_options();
  try {
    RobotModel::from_urdf(urdf, options);
    FAIL() << "a NaN origin was accepted";
  } catch (const InputError& error) {
    // urdfdom itself may reject the number; either way the URDF file is named.
    EXPECT_NE(std::string(error.what()).find("planar.urdf"), std::string::npos) << error.what();
  }
}

TEST(RobotBadInput, UnparsableCollisionElement) {
  // urdfdom drops such an element and returns a model; coactive refuses the file.
  std::string urdf = kPlanarArm;
  urdf.replace(urdf.find("<sphere radius=\"0.02\"/>"), 23, "<capsule radius=\"0.02\" length=\"0.1\"/>");
  COACTIVE_EXPECT_INPUT_ERROR(RobotModel::from_urdf(urdf, planar_options()),
                              "^planar\\.urdf: not a valid URDF: .*Could not parse collision element for Link \\[side\\]");
}

TEST(RobotBadInput, MimicOfAFixedJoint) {
  std::string urdf = kPlanarArm;
  urdf.replace(urdf.find("</robot>"), 8, R"(<link name="finger"/>
  <joint name="finger_joint" type="revolute"><parent link="world_base"/><child link="finger"/><axis xyz="0 0 1"/>
    <limit lower="0" upper="1" effort="1" velocity="1"/><mimic joint="mount_joint"/></joint>
</robot>)");
  COACTIVE_EXPECT_INPUT_ERROR(RobotModel::from_urdf(urdf, planar_options()),
                              "planar\\.urdf: joint 'finger_joint' mimic: mimics 'mount_joint', which is missing, fixed");
}

TEST(RobotBadInput, HugeLimitsAndAxes) {
  std::string urdf = kPlanarArm;
  urdf.replace(urdf.find("lower=\"-2\" upper=\"2\""), 21, "lower=\"-1e300\" upper=\"1e300\"");
  COACTIVE_EXPECT_INPUT_ERROR(RobotModel::from_urdf(urdf, planar_options()), "joint 'elbow' limit: bounds beyond 1e6");
  urdf = kPlanarArm;
  urdf.replace(urdf.find("<axis xyz=\"1 0 0\"/>"), 20, "<axis xyz=\"1e308 1e308 0\"/>");
  COACTIVE_EXPECT_INPUT_ERROR(RobotModel::from_urdf(urdf, planar_options()), "joint 'extend' axis: must be a finite");
}

TEST(RobotBadInput, InvertedLimits) {
  std::string urdf = kPlanarArm;
  urdf.replace(urdf.find("lower=\"-2\" upper=\"2\""), 21, "lower=\"2\" upper=\"-2\"");
  COACTIVE_EXPECT_INPUT_ERROR(RobotModel::from_urdf(urdf, planar_options()),
                              "planar\\.urdf: joint 'elbow' limit: lower 2 exceeds upper -2");
}

TEST(RobotBadInput, NegativeGeometry) {
  std::string urdf = kPlanarArm;
  urdf.replace(urdf.find("sphere radius=\"0.02\""), 20, "sphere radius=\"-0.02\"");
  try {
    RobotModel::from_urdf(urdf, planar_options());
    FAIL() << "a negative radius was accepted";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("planar.urdf"), std::string::npos) << error.what();
  }
}

TEST(RobotBadInput, MissingMesh) {
  std::string urdf = kPlanarArm;
  urdf.replace(urdf.find("<sphere radius=\"0.02\"/>"), 23, "<mesh filename=\"package://planar_description/meshes/side.stl\"/>");
  COACTIVE_EXPECT_INPUT_ERROR(RobotModel::from_urdf(urdf, planar_options()),
                              "planar\\.urdf: link 'side' collision 0: mesh 'package://planar_description/meshes/side\\.stl' not found");
}

TEST(RobotBadInput, WrongJointCount) {
  const RobotModel robot = RobotModel::from_urdf(kPlanarArm, planar_options());
  COACTIVE_EXPECT_INPUT_ERROR(robot.checked_configuration({0.1, 0.2}, "scene.json", "robot.start"),
                              "^scene\\.json: robot\\.start: expected 4 joint values \\(shoulder, elbow, extend, spin\\), got 2");
}

TEST(RobotBadInput, ValueOutsideLimits) {
  const RobotModel robot = RobotModel::from_urdf(kPlanarArm, planar_options());
  COACTIVE_EXPECT_INPUT_ERROR(robot.checked_configuration({0.1, 2.5, 0, 0}, "scene.json", "robot.start"),
                              "robot\\.start\\[1\\]: value 2\\.5 of joint 'elbow' is outside its limits \\[-2, 2\\]");
}

TEST(RobotBadInput, LockedJointErrors) {
  RobotSpec spec;
  spec.model = "pr2";
  spec.locked_joints["torso_lift_joint"] = 0.5;
  COACTIVE_EXPECT_INPUT_ERROR(RobotModel::load(spec, "s.json"), "s\\.json: robot\\.locked_joints\\.torso_lift_joint: value 0\\.5 is outside");
  spec.locked_joints = {{"r_elbow_flex_joint", -1.0}};
  COACTIVE_EXPECT_INPUT_ERROR(RobotModel::load(spec, "s.json"), "is on the arm chain");
  spec.locked_joints = {{"no_such_joint", 0.0}};
  COACTIVE_EXPECT_INPUT_ERROR(RobotModel::load(spec, "s.json"), "no joint named 'no_such_joint'");
}

TEST(RobotBadInput, UnknownLandmark) {
  RobotSpec spec;
  spec.model = "baxter";
  spec.landmarks.elbow = "left_lower_elbow";  // the right arm is the chain
  COACTIVE_EXPECT_INPUT_ERROR(RobotModel::load(spec, "s.json"), "robot\\.landmarks\\.elbow: link 'left_lower_elbow' is not on the chain");
}

}  // namespace
}  // namespace coactive
