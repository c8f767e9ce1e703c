// SRDF reading and what it means for a robot: the planning group as the chain, disabled pairs,
// group states as named starts; and the built-in Panda against its published DH table.

#include "coactive/robot/srdf.h"

#include <cmath>
#include <numbers>
#include <sstream>

#include <gtest/gtest.h>

#include "coactive/collision/collision_world.h"
#include "coactive/collision/task_check.h"
#include "coactive/core/error.h"
#include "coactive/core/resources.h"
#include "coactive/robot/robot_model.h"
#include "test_support.h"

namespace coactive {
namespace {

constexpr double kHalfPi = std::numbers::pi / 2;

/// A 3-joint arm on a base, with a two-finger gripper (one finger mimics the other) and a
/// ball on the last link that reaches the base's post when the elbow folds.
constexpr const char* kArm = R"(<?xml version="1.0"?>
<robot name="toy">
  <link name="base"><collision><origin xyz="0.3 0 0.075"/><geometry><box size="0.1 0.1 0.15"/></geometry></collision></link>
  <link name="a"/>
  <link name="b"><collision><origin xyz="0.25 0 0"/><geometry><box size="0.3 0.04 0.04"/></geometry></collision></link>
  <link name="c"><collision><origin xyz="0.3 0 0"/><geometry><sphere radius="0.05"/></geometry></collision></link>
  <link name="flange"/>
  <link name="left"/>
  <link name="right"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="a"/><origin xyz="0 0 0.2"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="j3" type="revolute"><parent link="b"/><child link="c"/><origin xyz="0.5 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="j4" type="fixed"><parent link="c"/><child link="flange"/><origin xyz="0.4 0 0"/></joint>
  <joint name="f1" type="prismatic"><parent link="flange"/><child link="left"/><axis xyz="0 1 0"/>
    <limit lower="0" upper="0.04" effort="1" velocity="1"/></joint>
  <joint name="f2" type="prismatic"><parent link="flange"/><child link="right"/><axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.04" effort="1" velocity="1"/><mimic joint="f1"/></joint>
</robot>)";

constexpr const char* kArmSrdf = R"(<?xml version="1.0"?>
<robot name="toy">
  <group name="arm"><joint name="j1"/><joint name="j2"/><joint name="j3"/><joint name="j4"/></group>
  <group name="gripper"><link name="left"/><link name="right"/></group>
  <group name="everything"><group name="arm"/><group name="gripper"/></group>
  <group_state name="home" group="arm"><joint name="j1" value="0"/><joint name="j2" value="-0.5"/><joint name="j3" value="1"/></group_state>
  <group_state name="open" group="gripper"><joint name="f1" value="0.04"/></group_state>
  <end_effector name="hand" parent_link="flange" group="gripper"/>
  <virtual_joint name="fixed_base" type="fixed" parent_frame="world" child_link="base"/>
  <disable_collisions link1="base" link2="c" reason="User"/>
</robot>)";

RobotLoadOptions toy_options(const std::string& srdf = kArmSrdf) {
  RobotLoadOptions options;
  options.source = "toy.urdf";
  options.srdf = parse_srdf(srdf, "toy.srdf");
  return options;
}

TEST(Srdf, ReadsGroupsStatesAndPairs) {
  const SemanticRobotDescription srdf = parse_srdf(kArmSrdf, "toy.srdf");
  EXPECT_EQ(srdf.robot, "toy");
  ASSERT_EQ(srdf.groups.size(), 3u);
  EXPECT_EQ(srdf.groups[0].joints, (std::vector<std::string>{"j1", "j2", "j3", "j4"}));
  EXPECT_EQ(srdf.groups[1].links, (std::vector<std::string>{"left", "right"}));
  EXPECT_EQ(srdf.groups[2].subgroups, (std::vector<std::string>{"arm", "gripper"}));
  ASSERT_EQ(srdf.group_states.size(), 2u);
  EXPECT_EQ(srdf.group_states[0].name, "home");
  ASSERT_EQ(srdf.group_states[0].values.size(), 3u);
  EXPECT_EQ(srdf.group_states[0].values[1], (std::pair<std::string, double>{"j2", -0.5}));
  ASSERT_EQ(srdf.disabled_collisions.size(), 1u);
  EXPECT_EQ(srdf.disabled_collisions[0], (std::pair<std::string, std::string>{"base", "c"}));
}

TEST(Srdf, BadDocumentsAreNamedErrors) {
  auto message = [](const std::string& xml) {
    try {
      parse_srdf(xml, "bad.srdf");
    } catch (const InputError& error) {
      return std::string(error.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("<robot name='r'><group").find("not a valid SRDF"), std::string::npos);
  EXPECT_NE(message("<notrobot/>").find("root element must be <robot>"), std::string::npos);
  EXPECT_NE(message("<robot/>").find("robot: has no 'name'"), std::string::npos);
  EXPECT_NE(message("<robot name='r'><group><chain base_link='a' tip_link='b'/></group></robot>").find("group[0]: has no 'name'"),
            std::string::npos);
  EXPECT_NE(message("<robot name='r'><group name='g'><chain base_link='a'/></group></robot>")
                .find("group[0] 'g'.chain: has no 'tip_link'"),
            std::string::npos);
  EXPECT_NE(message("<robot name='r'><group name='g'><group name='h'/></group></robot>").find("names group 'h'"),
            std::string::npos);
  EXPECT_NE(message("<robot name='r'><group name='g'/><group name='g'/></robot>").find("defined earlier"), std::string::npos);
  EXPECT_NE(message("<robot name='r'><group name='g'/><group_state name='s' group='g'><joint name='j' value='1x'/>"
                    "</group_state></robot>")
                .find("group_state[0] 's'.joint 'j'.value: expected a finite number, got '1x'"),
            std::string::npos);
  EXPECT_NE(message("<robot name='r'><group_state name='s' group='nope'/></robot>").find("group 'nope'"), std::string::npos);
  EXPECT_NE(message("<robot name='r'><disable_collisions link1='a'/></robot>")
                .find("disable_collisions[0]: has no 'link2'"),
            std::string::npos);
}

TEST(Srdf, TheOnlySerialGroupIsTheChain) {
  // "arm" is given by its joints (the fixed j4 makes the flange its tip); "gripper" branches and
  // "everything" contains it, so neither is an arm.
  const RobotModel robot = RobotModel::from_urdf(kArm, toy_options());
  EXPECT_EQ(robot.group(), "arm");
  EXPECT_EQ(robot.frames().front().link, "base");
  EXPECT_EQ(robot.frames().back().link, "flange");
  EXPECT_EQ(robot.joint_names(), (std::vector<std::string>{"j1", "j2", "j3"}));
  EXPECT_EQ(robot.srdf_source(), "toy.srdf");
  // The gripper's joints are locked (at 0, the mimic with it).
  EXPECT_EQ(robot.locked_joints().at("f1"), 0.0);
  EXPECT_EQ(robot.locked_joints().at("f2"), 0.0);
  // Only "home" covers the chain; "open" is the gripper's.
  ASSERT_EQ(robot.named_states().size(), 1u);
  EXPECT_EQ(robot.named_states()[0].first, "home");
  EXPECT_TRUE(robot.named_state("home")->isApprox(Eigen::Vector3d(0, -0.5, 1)));
  EXPECT_FALSE(robot.named_state("open"));
  ASSERT_EQ(robot.allowed_collisions().size(), 1u);
  EXPECT_EQ(robot.allowed_collisions()[0], (std::pair<std::string, std::string>{"base", "c"}));
}

TEST(Srdf, AGroupNamedIsUsedOrRefusedWithTheReason) {
  RobotLoadOptions options = toy_options();
  options.spec_source = "scene.json";
  options.spec_field = "robot";
  auto message = [&](const std::string& group) {
    options.group = group;
    try {
      RobotModel::from_urdf(kArm, options);
    } catch (const InputError& error) {
      return std::string(error.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message("arm"), "no error");
  EXPECT_EQ(message("hand"), "scene.json: robot.group: the SRDF toy.srdf has no group 'hand' (it has: arm, gripper, everything)");
  EXPECT_NE(message("gripper").find("robot.group: group 'gripper' of toy.srdf is not one serial chain of the URDF: joints"),
            std::string::npos);
  // A group that skips a movable joint between its joints is not a chain either.
  options.srdf = parse_srdf(R"(<robot name="toy"><group name="gap"><joint name="j1"/><joint name="j3"/></group></robot>)",
                            "gap.srdf");
  EXPECT_NE(message("gap").find("movable joint 'j2' lies between its joints but is not in the group"), std::string::npos);
  // Two arm groups: one must be named.
  options.srdf = parse_srdf(R"(<robot name="toy"><group name="long"><chain base_link="base" tip_link="flange"/></group>
                               <group name="short"><chain base_link="base" tip_link="c"/></group></robot>)",
                            "two.srdf");
  EXPECT_EQ(message(""), "scene.json: robot.group: the SRDF two.srdf has several arm groups (long, short); name one");
  options.group = "short";
  EXPECT_EQ(RobotModel::from_urdf(kArm, options).frames().back().link, "c");
  // A chain and a group together are ambiguous; an SRDF of another robot is refused.
  options.chain = ChainSpec{"base", "c"};
  EXPECT_NE(message("short").find("give either a chain or an SRDF group, not both"), std::string::npos);
  options.chain.reset();
  options.srdf = parse_srdf(R"(<robot name="other"><group name="g"><chain base_link="base" tip_link="c"/></group></robot>)",
                            "other.srdf");
  EXPECT_EQ(message(""), "other.srdf: robot: describes the robot 'other', but the URDF toy.urdf is of 'toy'");
  options.srdf = parse_srdf(R"(<robot name="toy"><disable_collisions link1="base" link2="hand"/></robot>)", "pairs.srdf");
  options.chain = ChainSpec{"base", "flange"};
  EXPECT_EQ(message(""), "pairs.srdf: disable_collisions[0]: names link 'hand', which the URDF 'toy' does not have");
  options.srdf = parse_srdf(R"(<robot name="toy"><group_state name="up" group="g"><joint name="j1" value="0"/>
    <joint name="j2" value="9"/><joint name="j3" value="0"/></group_state><group name="g"><joint name="j1"/></group></robot>)",
                            "states.srdf");
  EXPECT_NE(message("").find("states.srdf: group_state[0] 'up'[1]: value 9 of joint 'j2' is outside its limits"),
            std::string::npos);
}

TEST(Srdf, AnyGroupNamingWhatTheUrdfLacksIsRefused) {
  // Whether or not the group is the arm: an inverted chain (the tip above the base), a link or
  // joint the URDF lacks, a group containing itself.
  RobotLoadOptions options = toy_options();
  auto message = [&](const std::string& srdf) {
    options.srdf = parse_srdf(srdf, "groups.srdf");
    try {
      RobotModel::from_urdf(kArm, options);
    } catch (const InputError& error) {
      return std::string(error.what());
    }
    return std::string("no error");
  };
  const std::string arm = R"(<group name="arm"><chain base_link="base" tip_link="flange"/></group>)";
  EXPECT_EQ(message("<robot name='toy'>" + arm + R"(<group name="bad"><chain base_link="c" tip_link="a"/><joint name="j1"/></group></robot>)"),
            "groups.srdf: group[1] 'bad': its chain's link 'a' is not below link 'c'");
  EXPECT_EQ(message("<robot name='toy'>" + arm + R"(<group name="bad"><chain base_link="c" tip_link="base"/></group></robot>)"),
            "groups.srdf: group[1] 'bad': its chain's link 'base' is not below link 'c'");
  EXPECT_EQ(message("<robot name='toy'>" + arm + R"(<group name="hand"><link name="palm"/></group></robot>)"),
            "groups.srdf: group[1] 'hand': it names link 'palm', which the URDF does not have");
  EXPECT_EQ(message("<robot name='toy'>" + arm + R"(<group name="hand"><joint name="j9"/></group></robot>)"),
            "groups.srdf: group[1] 'hand': it names joint 'j9', which the URDF does not have");
  EXPECT_EQ(message("<robot name='toy'>" + arm + R"(<group name="x"><group name="y"/></group><group name="y"><group name="x"/></group></robot>)"),
            "groups.srdf: group[1] 'x': it contains itself through its subgroups");
  // Groups naming a subgroup twice, 40 levels deep: each group's joints are found once (2^40
  // walks otherwise).
  std::ostringstream deep;
  deep << "<robot name='toy'>" << arm;
  for (int i = 0; i < 40; ++i) {
    std::ostringstream inner;
    if (i == 39) inner << "arm";
    else inner << "d" << i + 1;
    deep << "<group name='d" << i << "'><group name='" << inner.str() << "'/><group name='" << inner.str() << "'/></group>";
  }
  deep << "</robot>";
  options.group = "d0";
  EXPECT_EQ(message(deep.str()), "no error");
  EXPECT_EQ(RobotModel::from_urdf(kArm, options).frames().back().link, "flange");
}

/// A scene of the toy arm whose folded start puts the ball on link c against the base's post.
Scene toy_scene(const std::string& start_state) {
  nlohmann::json scene = testing::minimal_scene();
  scene["robot"] = {{"model", "pr2"}};
  Scene parsed = parse_scene(scene, "toy-scene.json", std::filesystem::current_path());
  parsed.robot.start_state = start_state;
  parsed.objects.clear();
  parsed.table.reset();
  return parsed;
}

/// True when base's post and the ball of link c are among the contacts at `q`.
bool post_touches_ball(const CollisionWorld& world, const Eigen::VectorXd& q) {
  CollisionWorkspace workspace = world.make_workspace();
  for (const Contact& contact : world.contacts(q, workspace))
    if ((contact.first == "base[0]" && contact.second == "c[0]") || (contact.first == "c[0]" && contact.second == "base[0]"))
      return true;
  return false;
}

TEST(Srdf, DisabledPairsMayTouchAndStatesAreStarts) {
  // Folded at j3 = 2.9 the ball of link c (radius 0.05, 0.3 back along c) has its centre at
  // x = 0.5 - 0.3 cos(0.24) = 0.209, z = 0.2 - 0.3 sin(0.24) = 0.128: 9 mm into the post
  // (x from 0.25, z up to 0.15).
  const Eigen::Vector3d folded(0, 0, 2.9);
  RobotLoadOptions without = toy_options(R"(<robot name="toy"><group name="arm"><chain base_link="base" tip_link="flange"/></group></robot>)");
  const RobotModel strict = RobotModel::from_urdf(kArm, without);
  const RobotModel lenient = RobotModel::from_urdf(kArm, toy_options());
  const Eigen::Vector3d ball = strict.forward_kinematics(folded)[3] * Eigen::Vector3d(0.3, 0, 0);
  EXPECT_NEAR(ball.x(), 0.5 - 0.3 * std::cos(std::numbers::pi - 2.9), 1e-12);
  EXPECT_NEAR(ball.z(), 0.2 - 0.3 * std::sin(std::numbers::pi - 2.9), 1e-12);
  const Scene scene = toy_scene("home");
  const CollisionWorld strict_world(scene, strict);
  const CollisionWorld lenient_world(scene, lenient);
  EXPECT_TRUE(post_touches_ball(strict_world, folded));
  EXPECT_FALSE(post_touches_ball(lenient_world, folded));
  EXPECT_FALSE(post_touches_ball(strict_world, Eigen::Vector3d(0, 0, 1.0)));
  // "start": "home" is the SRDF's state; a name it lacks is refused with the names it has.
  EXPECT_TRUE(start_configuration(scene, lenient).isApprox(Eigen::Vector3d(0, -0.5, 1)));
  try {
    start_configuration(toy_scene("open"), lenient);
    ADD_FAILURE() << "no error";
  } catch (const InputError& error) {
    EXPECT_EQ(std::string(error.what()),
              "toy-scene.json: robot.start: no group state 'open' of toy.srdf covers the chain's joints (states that do: home)");
  }
  try {
    start_configuration(toy_scene("home"), strict);
    ADD_FAILURE() << "no error";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("(states that do: none)"), std::string::npos);
  }
}

/// The Panda's flange by its published modified Denavit-Hartenberg parameters (Craig's
/// convention: T_i = Rx(alpha_{i-1}) Tx(a_{i-1}) Rz(theta_i) Tz(d_i)), written from the table
/// independently of the URDF.
Pose panda_dh_flange(const Eigen::VectorXd& q) {
  const double a[7] = {0, 0, 0, 0.0825, -0.0825, 0, 0.088};
  const double d[7] = {0.333, 0, 0.316, 0, 0.384, 0, 0};
  const double alpha[7] = {0, -kHalfPi, kHalfPi, kHalfPi, -kHalfPi, kHalfPi, kHalfPi};
  Pose t = Pose::Identity();
  for (int i = 0; i < 7; ++i) {
    t = t * Eigen::AngleAxisd(alpha[i], Eigen::Vector3d::UnitX());
    t.translate(Eigen::Vector3d(a[i], 0, 0));
    t = t * Eigen::AngleAxisd(q[i], Eigen::Vector3d::UnitZ());
    t.translate(Eigen::Vector3d(0, 0, d[i]));
  }
  t.translate(Eigen::Vector3d(0, 0, 0.107));
  return t;
}

TEST(Panda, BuiltInModelMatchesThePublishedDhTable) {
  const RobotModel panda = RobotModel::load("panda");
  EXPECT_EQ(panda.group(), "panda_arm");
  ASSERT_EQ(panda.dof(), 7u);
  EXPECT_EQ(panda.frames().back().link, "panda_link8");
  Rng rng(7);
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::VectorXd q = panda.random_configuration(rng);
    const Pose ours = panda.tool_pose(q);
    const Pose dh = panda_dh_flange(q);
    ASSERT_LT((ours.translation() - dh.translation()).norm(), 1e-12) << trial;
    ASSERT_LT((ours.linear() - dh.linear()).norm(), 1e-12) << trial;
  }
  // The vendor's "ready" pose: the flange 0.307 m ahead, 0.590 m up, pointing down.
  const Pose ready = panda.tool_pose(*panda.named_state("ready"));
  EXPECT_NEAR(ready.translation().x(), 0.3069, 5e-4);
  EXPECT_NEAR(ready.translation().y(), 0.0, 1e-9);
  EXPECT_NEAR(ready.translation().z(), 0.5903, 5e-4);
  EXPECT_NEAR(ready.linear().col(2).z(), -1.0, 1e-6);
}

TEST(Panda, ItsNeverPairsDoNotTouchWithinTheLimits) {
  // The SRDF says the base and the column below the shoulder never touch the arm up to the
  // elbow: checked here with those pairs enabled, at random configurations within the limits.
  const RobotModel with_pairs = RobotModel::load("panda");
  RobotLoadOptions options;
  options.source = "panda.urdf";
  options.chain = ChainSpec{"panda_link0", "panda_link8"};
  const RobotModel without_pairs = RobotModel::from_urdf(std::string(*embedded_resource("robots/panda.urdf")), options);
  EXPECT_TRUE(without_pairs.allowed_collisions().empty());
  Scene scene = toy_scene("");
  scene.robot.model = "panda";
  const CollisionWorld world(scene, without_pairs);
  CollisionWorkspace workspace = world.make_workspace();
  Rng rng(11);
  std::size_t lower_arm_contacts = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    const Eigen::VectorXd q = without_pairs.random_configuration(rng);
    for (const auto& [a, b, depth] : world.contacts(q, workspace)) {
      const bool low_a = a.rfind("panda_link0", 0) == 0 || a.rfind("panda_link1", 0) == 0;
      const bool low_b = b.rfind("panda_link0", 0) == 0 || b.rfind("panda_link1", 0) == 0;
      const bool upper_a = a.rfind("panda_link2", 0) == 0 || a.rfind("panda_link3", 0) == 0 || a.rfind("panda_link4", 0) == 0;
      const bool upper_b = b.rfind("panda_link2", 0) == 0 || b.rfind("panda_link3", 0) == 0 || b.rfind("panda_link4", 0) == 0;
      if ((low_a && upper_b) || (low_b && upper_a)) ++lower_arm_contacts;
    }
  }
  EXPECT_EQ(lower_arm_contacts, 0u);
  EXPECT_EQ(with_pairs.allowed_collisions().size(), 16u);
}

}  // namespace
}  // namespace coactive
