// The simulated expert against closed-form answers on hand-built trajectories, and its labels
// on sampled candidate sets.
#include "coactive/suites/expert.h"

#include <cmath>
#include <numbers>
#include <set>

#include <Eigen/QR>
#include <gtest/gtest.h>

#include "coactive/collision/task_check.h"
#include "coactive/features/features.h"
#include "coactive/learning/scaling.h"
#include "coactive/planning/sampler.h"
#include "test_support.h"

namespace coactive {
namespace {

using testing::at;

constexpr double kDeg = std::numbers::pi / 180.0;

AttributeMask attribute(const Scene& scene, const char* name) {
  return AttributeMask{1} << *scene.vocabulary.index_of(name);
}

SceneObject box_object(const std::string& name, const Eigen::Vector3d& size, const Pose& pose, AttributeMask attributes) {
  SceneObject o;
  o.name = name;
  o.shape = Box{size};
  o.pose = pose;
  o.attributes = attributes;
  return o;
}

/// A table (2 x 2 m, top at z = 0.75) and whatever objects a test adds; a PR2 far away (the
/// trajectories carry their own frames). The held object is set per test.
struct Fixture {
  explicit Fixture(Scene s) : scene(std::move(s)), robot(RobotModel::load(scene.robot, scene.source)), world(scene, robot) {}

  static Scene base(const std::string& held_name, Shape held_shape, std::vector<const char*> held_attributes,
                    std::vector<SceneObject> extra = {}) {
    Scene scene;
    scene.name = "expert";
    scene.source = "expert-test";
    scene.robot.base_pose = at(-50, 0, 0);
    SceneObject table = box_object("table", Eigen::Vector3d(2, 2, 0.75), at(0, 0, 0.375), 0);
    table.surface = true;
    scene.objects = {table};
    for (auto& o : extra) scene.objects.push_back(o);
    scene.table = "table";
    scene.manipulated.name = held_name;
    scene.manipulated.shape = std::move(held_shape);
    for (const char* a : held_attributes) scene.manipulated.attributes |= attribute(scene, a);
    scene.manipulated.goal = at(0.5, 0.6, 1.0);
    return scene;
  }

  /// Waypoints at the given object poses, t = dt * i, the arm in its middle configuration and
  /// a neutral posture (forearm in line with the hand, elbow below the shoulder).
  Trajectory trajectory(const std::vector<Pose>& objects, double dt = 0.1) const {
    Trajectory t;
    for (std::size_t i = 0; i < objects.size(); ++i) {
      Waypoint w;
      w.t = dt * static_cast<double>(i);
      w.q = robot.middle_configuration();
      w.object = objects[i];
      w.tool = objects[i];
      w.wrist = objects[i].translation() - Eigen::Vector3d(0.2, 0, 0);
      w.elbow = w.wrist - Eigen::Vector3d(0.25, 0, 0);
      w.shoulder = w.elbow + Eigen::Vector3d(0, 0, 0.3);
      t.waypoints.push_back(w);
    }
    t.duration = t.waypoints.back().t;
    return t;
  }
  TrajectoryAssessment assess(const Trajectory& t, const SimulatedExpert& expert = SimulatedExpert()) const {
    return expert.assess(scene, world, t);
  }
  double score(const Trajectory& t, const SimulatedExpert& expert = SimulatedExpert()) const {
    return expert.score(scene, world, t);
  }

  Scene scene;
  RobotModel robot;
  CollisionWorld world;
};

std::vector<Pose> straight(double x0, double x1, double y, double z, std::size_t n) {
  std::vector<Pose> poses;
  for (std::size_t i = 0; i < n; ++i)
    poses.push_back(at(x0 + (x1 - x0) * static_cast<double>(i) / static_cast<double>(n - 1), y, z));
  return poses;
}

Shape cup() { return Cylinder{0.04, 0.12}; }

TEST(ExpertMeasures, CupUprightAndTiltedBy45Degrees) {
  const Fixture f(Fixture::base("cup", cup(), {"liquid"}));
  auto poses = straight(-0.5, 0.5, 0.6, 1.0, 31);
  const auto upright = f.assess(f.trajectory(poses));
  EXPECT_TRUE(upright.relevant(Preference::kUpright));
  EXPECT_NEAR(upright.value(Preference::kUpright), 0.0, 1e-12);
  for (std::size_t i = 12; i < 17; ++i) poses[i].rotate(Eigen::AngleAxisd(45 * kDeg, Eigen::Vector3d::UnitY()));
  const auto tilted = f.assess(f.trajectory(poses));
  EXPECT_NEAR(tilted.value(Preference::kUpright), 45 * kDeg, 1e-6);
  // Nothing else is wrong with either path: utility 5 upright; tilted, the upright penalty
  // alone, 0.9 x (45 - 15) / (70 - 15) of the scale.
  const SimulatedExpert expert;
  EXPECT_DOUBLE_EQ(expert.utility(upright), 5.0);
  EXPECT_NEAR(expert.utility(tilted), 1.0 + 4.0 * (1.0 - 0.9 * 30.0 / 55.0), 1e-6);
  // Beyond the severe level (70 degrees) the cap of 1.5 binds.
  for (std::size_t i = 12; i < 17; ++i) poses[i].rotate(Eigen::AngleAxisd(40 * kDeg, Eigen::Vector3d::UnitY()));
  EXPECT_NEAR(f.assess(f.trajectory(poses)).value(Preference::kUpright), 85 * kDeg, 1e-6);
  EXPECT_LE(f.score(f.trajectory(poses)), 1.5);
}

TEST(ExpertMeasures, TiltIsMeasuredFromTheGoalsUpAxis) {
  // The goal lays the cup on its side: its local x axis is up there, so carrying it on its
  // side is upright, and standing it on its base is 90 degrees off.
  Scene scene = Fixture::base("cup", cup(), {"liquid"});
  scene.manipulated.goal.linear() = Eigen::AngleAxisd(-90 * kDeg, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Fixture f(scene);
  auto poses = straight(-0.5, 0.5, 0.6, 1.0, 11);
  EXPECT_NEAR(f.assess(f.trajectory(poses)).value(Preference::kUpright), 90 * kDeg, 1e-9);
  for (auto& p : poses) p.linear() = scene.manipulated.goal.linear();
  EXPECT_NEAR(f.assess(f.trajectory(poses)).value(Preference::kUpright), 0.0, 1e-9);
}

TEST(ExpertMeasures, TiltedPenIsFine) {
  const Fixture f(Fixture::base("pen", Cylinder{0.005, 0.14}, {}));
  auto poses = straight(-0.5, 0.5, 0.6, 1.0, 31);
  const double upright_score = f.score(f.trajectory(poses));
  for (std::size_t i = 5; i < 25; ++i) poses[i].rotate(Eigen::AngleAxisd(80 * kDeg, Eigen::Vector3d::UnitX()));
  const auto tilted = f.assess(f.trajectory(poses));
  EXPECT_FALSE(tilted.relevant(Preference::kUpright));
  EXPECT_EQ(tilted.value(Preference::kUpright), 0.0);
  EXPECT_DOUBLE_EQ(SimulatedExpert().utility(tilted), upright_score);
  EXPECT_DOUBLE_EQ(upright_score, 5.0);
}

TEST(ExpertMeasures, FlowersStandUprightByName) {
  const Fixture f(Fixture::base("Flower_Vase", Cylinder{0.05, 0.25}, {"fragile"}));
  auto poses = straight(-0.5, 0.5, 0.6, 1.0, 11);
  poses[5].rotate(Eigen::AngleAxisd(30 * kDeg, Eigen::Vector3d::UnitX()));
  const auto a = f.assess(f.trajectory(poses));
  EXPECT_TRUE(a.relevant(Preference::kUpright));
  EXPECT_NEAR(a.value(Preference::kUpright), 30 * kDeg, 1e-9);
}

/// A person: a cylinder of radius 0.25 m, 1.7 m tall, standing on the floor at (0, y).
SceneObject person(const Scene& scene, double y) {
  SceneObject o;
  o.name = "person";
  o.shape = Cylinder{0.25, 1.7};
  o.pose = at(0, y, 0.85);
  o.attributes = attribute(scene, "human");
  return o;
}

/// A knife (a 25 x 3 x 2 cm box, blade along x) carried along x at y = 0, z = 1.0, past a
/// person whose axis is at y = `person_y`.
Fixture knife_past_person(double person_y) {
  Scene scene = Fixture::base("knife", Box{Eigen::Vector3d(0.25, 0.03, 0.02)}, {"sharp"});
  scene.objects.push_back(person(scene, person_y));
  scene.manipulated.goal = at(0.5, 0, 1.0);
  return Fixture(scene);
}

TEST(ExpertMeasures, KnifeClosestApproachToAPerson) {
  // Closest at x = 0 (waypoint 15 of 31): person_y - 0.25 (radius) - 0.015 (half the knife's width).
  for (const double gap : {0.2, 1.0}) {
    const Fixture f = knife_past_person(gap + 0.25 + 0.015);
    const auto a = f.assess(f.trajectory(straight(-0.5, 0.5, 0, 1.0, 31)));
    EXPECT_TRUE(a.relevant(Preference::kSharpNearHuman));
    EXPECT_FALSE(a.relevant(Preference::kHotNearHuman));
    EXPECT_NEAR(a.value(Preference::kSharpNearHuman), gap, 1e-6) << gap;
    EXPECT_EQ(a.value(Preference::kOverHuman), 0.0);
    if (gap > 0.5) {
      EXPECT_EQ(a.value(Preference::kSharpPointing), 0.0);  // never within the pointing range
    }
  }
  const Fixture near = knife_past_person(0.2 + 0.265), far = knife_past_person(1.0 + 0.265);
  const double near_score = near.score(near.trajectory(straight(-0.5, 0.5, 0, 1.0, 31)));
  const double far_score = far.score(far.trajectory(straight(-0.5, 0.5, 0, 1.0, 31)));
  EXPECT_DOUBLE_EQ(far_score, 5.0);
  EXPECT_LE(near_score, 1.5);  // closer than 0.25 m: the cap of a severe violation
}

TEST(ExpertMeasures, KnifePointingAtAPerson) {
  // Both pass with their nearest face 0.4 m from the person; one holds the blade along the
  // path, the other points it at the person (rotated 90 degrees about z: half-length 0.125 m).
  const Fixture along = knife_past_person(0.4 + 0.25 + 0.015);
  const Fixture pointing = knife_past_person(0.4 + 0.25 + 0.125);
  auto poses = straight(-0.5, 0.5, 0, 1.0, 31);
  const auto a = along.assess(along.trajectory(poses));
  for (auto& p : poses) p.rotate(Eigen::AngleAxisd(90 * kDeg, Eigen::Vector3d::UnitZ()));
  const auto b = pointing.assess(pointing.trajectory(poses));
  EXPECT_NEAR(a.value(Preference::kSharpNearHuman), 0.4, 1e-6);
  EXPECT_NEAR(b.value(Preference::kSharpNearHuman), 0.4, 1e-6);
  // At x = 0 the direction to the person's nearest point is +y, the blade's axis.
  EXPECT_NEAR(b.value(Preference::kSharpPointing), 1.0, 1e-4);  // FCL nearest points on a cylinder: ~1e-3 rad
  EXPECT_LT(a.value(Preference::kSharpPointing), b.value(Preference::kSharpPointing) - 0.1);
  EXPECT_GT(SimulatedExpert().utility(a), SimulatedExpert().utility(b));
}

TEST(ExpertMeasures, EggCartonCarriedLowOrLiftedOverALaptop) {
  Scene scene = Fixture::base("egg_carton", Box{Eigen::Vector3d(0.3, 0.1, 0.07)}, {"fragile"});
  scene.objects.push_back(box_object("laptop", Eigen::Vector3d(0.3, 0.2, 0.02), at(0, 0.6, 0.76), attribute(scene, "electronic")));
  const Fixture f(scene);
  const double low = 0.75 + 0.035 + 0.05;  // bottom 5 cm above the table
  auto poses = straight(-0.5, 0.5, 0.6, low, 31);
  const auto flat = f.assess(f.trajectory(poses));
  EXPECT_NEAR(flat.value(Preference::kFragileLift), 0.0, 1e-9);
  EXPECT_NEAR(flat.value(Preference::kFragileSpeed), 1.0 / 3.0, 1e-9);  // 1 m in 3 s
  EXPECT_NEAR(flat.value(Preference::kFragileAcceleration), 0.0, 1e-9);
  EXPECT_FALSE(flat.relevant(Preference::kLiquidOverElectronics));  // eggs do not spill
  EXPECT_FALSE(flat.relevant(Preference::kHeavyOverFragile));
  // Lifted in a triangle to 40 cm above the start and goal height at the middle.
  for (std::size_t i = 0; i < poses.size(); ++i)
    poses[i].translation().z() = low + 0.40 * (1.0 - std::abs(static_cast<double>(i) - 15.0) / 15.0);
  const auto lifted = f.assess(f.trajectory(poses));
  EXPECT_NEAR(lifted.value(Preference::kFragileLift), 0.40, 1e-6);
  EXPECT_GT(f.score(f.trajectory(straight(-0.5, 0.5, 0.6, low, 31))), f.score(f.trajectory(poses)) + 1.0);
}

TEST(ExpertMeasures, HeavyBoxOverAGlassObject) {
  Scene scene = Fixture::base("tool_box", Box{Eigen::Vector3d(0.2, 0.2, 0.2)}, {"heavy"});
  scene.objects.push_back(box_object("glass", Eigen::Vector3d(0.2, 0.2, 0.2), at(0, 0, 0.85), attribute(scene, "fragile")));
  scene.manipulated.goal = at(0.5, 0, 1.2);
  const Fixture f(scene);
  // Over the glass while |x| < 0.2 (the two footprints overlap): x = -0.5 + i / 19 for
  // i = 6 .. 13, 8 of 20 waypoints.
  const auto over = f.assess(f.trajectory(straight(-0.5, 0.5, 0, 1.2, 20)));
  EXPECT_TRUE(over.relevant(Preference::kHeavyOverFragile));
  EXPECT_NEAR(over.value(Preference::kHeavyOverFragile), 8.0 / 20.0, 1e-12);
  const auto beside = f.assess(f.trajectory(straight(-0.5, 0.5, 0.5, 1.2, 20)));
  EXPECT_EQ(beside.value(Preference::kHeavyOverFragile), 0.0);
  const SimulatedExpert expert;
  EXPECT_LE(expert.utility(over), 1.5);
  EXPECT_GT(expert.utility(beside), 4.0);
}

TEST(ExpertMeasures, WaterOverALaptop) {
  Scene scene = Fixture::base("cup", cup(), {"liquid"});
  scene.objects.push_back(box_object("laptop", Eigen::Vector3d(0.3, 0.2, 0.02), at(0, 0, 0.76), attribute(scene, "electronic")));
  scene.manipulated.goal = at(0.5, 0, 0.9);
  const Fixture f(scene);
  auto poses = straight(-0.5, 0.5, 0, 0.9, 20);
  const auto upright = f.assess(f.trajectory(poses));
  // Over the laptop while |x| < 0.15 + 0.04: i = 6 .. 13 of 20.
  EXPECT_NEAR(upright.value(Preference::kLiquidOverElectronics), 8.0 / 20.0, 1e-12);
  // Cup bottom at 0.9 - 0.06, laptop top at 0.77.
  EXPECT_NEAR(upright.value(Preference::kLiquidNearElectronics), 0.9 - 0.06 - 0.77, 1e-6);
  EXPECT_NEAR(upright.value(Preference::kSpillOverElectronics), 0.0, 1e-12);
  // The same 30 degree tilt away from the laptop (waypoints 1, 2) and over it (9, 10).
  auto tilt = [&](std::vector<std::size_t> at_waypoints) {
    auto p = poses;
    for (std::size_t i : at_waypoints) p[i].rotate(Eigen::AngleAxisd(30 * kDeg, Eigen::Vector3d::UnitX()));
    return f.assess(f.trajectory(p));
  };
  const auto away = tilt({1, 2}), over = tilt({9, 10});
  EXPECT_NEAR(away.value(Preference::kUpright), 30 * kDeg, 1e-9);
  EXPECT_NEAR(away.value(Preference::kSpillOverElectronics), 0.0, 1e-12);
  EXPECT_NEAR(over.value(Preference::kSpillOverElectronics), 30 * kDeg, 1e-9);
  const SimulatedExpert expert;
  EXPECT_GT(expert.utility(upright), expert.utility(away));
  EXPECT_GT(expert.utility(away), expert.utility(over) + 0.5);
}

TEST(ExpertMeasures, JerkyAndSmoothTimeProfiles) {
  const Fixture f(Fixture::base("cup", cup(), {"liquid"}));
  // The same 0.6 m straight path in 3 s: at constant speed, or at 0.1 m/s for 1.5 s and then
  // 0.3 m/s. Seen every 0.1 s the step in speed is an acceleration of 0.2 / 0.1 = 2 m/s^2 and
  // a jerk of 2 / 0.1 = 20 m/s^3.
  std::vector<Pose> smooth, jerky;
  for (int i = 0; i <= 30; ++i) {
    const double t = 0.1 * i;
    smooth.push_back(at(-0.3 + 0.2 * t, 0.6, 1.0));
    jerky.push_back(at(-0.3 + (t <= 1.5 ? 0.1 * t : 0.15 + 0.3 * (t - 1.5)), 0.6, 1.0));
  }
  const auto a = f.assess(f.trajectory(smooth)), b = f.assess(f.trajectory(jerky));
  EXPECT_NEAR(a.peak_speed, 0.2, 1e-9);
  EXPECT_NEAR(a.peak_acceleration, 0.0, 1e-9);
  EXPECT_NEAR(a.value(Preference::kJerk), 0.0, 1e-8);
  EXPECT_NEAR(b.peak_speed, 0.3, 1e-9);
  EXPECT_NEAR(b.peak_acceleration, 2.0, 1e-8);
  EXPECT_NEAR(b.value(Preference::kJerk), 20.0, 1e-6);
  EXPECT_NEAR(a.object_length, b.object_length, 1e-12);
  EXPECT_GT(SimulatedExpert().utility(a), SimulatedExpert().utility(b) + 0.5);
}

TEST(ExpertMeasures, UpsAndDowns) {
  const Fixture f(Fixture::base("cup", cup(), {"liquid"}));
  auto wave = [&](double cycles) {
    std::vector<Pose> poses;
    for (int i = 0; i <= 120; ++i) {
      const double s = i / 120.0;
      poses.push_back(at(-0.5 + s, 0.6, 1.0 + 0.1 * std::sin(2 * std::numbers::pi * cycles * s)));
    }
    return f.assess(f.trajectory(poses));
  };
  // Half a cycle: up then down, one reversal, the natural lift-and-place.
  EXPECT_EQ(wave(0.5).vertical_reversals, 1u);
  EXPECT_EQ(wave(0.5).value(Preference::kUpsAndDowns), 0.0);
  // Two cycles: four extrema, four reversals, three beyond the first.
  EXPECT_EQ(wave(2.0).vertical_reversals, 4u);
  EXPECT_EQ(wave(2.0).value(Preference::kUpsAndDowns), 3.0);
}

TEST(ExpertMeasures, DetourAgainstTheStraightLineAndTheSetsShortest) {
  const Fixture f(Fixture::base("pen", Cylinder{0.005, 0.14}, {}));
  // From (-0.3, 0.6) to (0.3, 0.6) via (0, 1.0): two legs of 0.5 m, against 0.6 m straight.
  std::vector<Pose> bent;
  for (int i = 0; i <= 20; ++i) {
    const double s = i / 20.0;
    bent.push_back(at(-0.3 + 0.6 * s, 0.6 + 0.4 * (1.0 - std::abs(2 * s - 1)), 1.0));
  }
  const Trajectory bent_t = f.trajectory(bent), straight_t = f.trajectory(straight(-0.3, 0.3, 0.6, 1.0, 21));
  const auto a = f.assess(bent_t);
  EXPECT_NEAR(a.object_length, 1.0, 1e-12);
  EXPECT_NEAR(a.straight_line, 0.6, 1e-12);
  EXPECT_NEAR(a.value(Preference::kDetour), 1.0 / 0.6 - 1.0, 1e-12);
  const SimulatedExpert expert;
  // Among themselves, the bent path is 1 / 0.6 - 1 longer than the straight one.
  const auto set = expert.assess_candidates(f.scene, f.world, {bent_t, straight_t});
  EXPECT_NEAR(set[0].value(Preference::kDetour), 1.0 / 0.6 - 1.0, 1e-12);
  EXPECT_NEAR(set[1].value(Preference::kDetour), 0.0, 1e-12);
  // A set of the bent path alone: it is the shortest offered, no detour.
  EXPECT_NEAR(expert.assess_candidates(f.scene, f.world, {bent_t})[0].value(Preference::kDetour), 0.0, 1e-12);
}

TEST(ExpertMeasures, JointLimitMarginAndGrazing) {
  const Fixture f(Fixture::base("pen", Cylinder{0.005, 0.14}, {}));
  // The pen's bottom 1 cm above the table in the middle of the path, 20 cm elsewhere.
  auto poses = straight(-0.5, 0.5, 0.6, 0.75 + 0.07 + 0.2, 21);
  for (std::size_t i = 9; i <= 11; ++i) poses[i].translation().z() = 0.75 + 0.07 + 0.01;
  Trajectory t = f.trajectory(poses);
  const ChainJoint& shoulder = f.robot.joints()[0];
  ASSERT_FALSE(shoulder.continuous());
  t.waypoints[10].q[0] = shoulder.lower + 0.02 * (shoulder.upper - shoulder.lower);
  const auto a = f.assess(t);
  EXPECT_NEAR(a.value(Preference::kJointLimits), 0.02, 1e-12);
  EXPECT_NEAR(a.value(Preference::kGrazing), 0.01, 1e-6);
  const auto clear = f.assess(f.trajectory(straight(-0.5, 0.5, 0.6, 0.75 + 0.07 + 0.2, 21)));
  EXPECT_NEAR(clear.value(Preference::kJointLimits), 0.5, 1e-12);  // the middle configuration
  EXPECT_NEAR(clear.value(Preference::kGrazing), 0.2, 1e-6);
  EXPECT_GT(SimulatedExpert().utility(clear), SimulatedExpert().utility(a) + 0.5);
}

TEST(ExpertMeasures, StricterUsersToleratesLess) {
  const Fixture f(Fixture::base("cup", cup(), {"liquid"}));
  auto poses = straight(-0.5, 0.5, 0.6, 1.0, 31);
  poses[15].rotate(Eigen::AngleAxisd(25 * kDeg, Eigen::Vector3d::UnitY()));
  const Trajectory t = f.trajectory(poses);
  // 25 degrees: g2 (strictness 0.75) tolerates up to 20, g5 (1.3) up to 11.5.
  const double lenient = f.score(t, SimulatedExpert(builtin_user("g2")));
  const double reference = f.score(t, SimulatedExpert(builtin_user("expert")));
  const double strict = f.score(t, SimulatedExpert(builtin_user("g5")));
  EXPECT_NEAR(lenient, 1.0 + 4.0 * (1.0 - 0.9 * (25.0 - 15.0 / 0.75) / (70.0 / 0.75 - 15.0 / 0.75)), 1e-6);
  EXPECT_GT(lenient, reference);
  EXPECT_GT(reference, strict);
}

TEST(ExpertProfiles, BuiltinUsersRoundTripThroughJson) {
  const auto names = builtin_user_names();
  EXPECT_EQ(names.size(), 8u);  // the expert and the study's 2 household and 5 grocery users
  std::set<std::string> descriptions;
  for (const auto& name : names) {
    const ExpertProfile p = builtin_user(name);
    EXPECT_EQ(p.name, name);
    descriptions.insert(p.description);
    const nlohmann::json j = p.to_json();
    EXPECT_EQ(ExpertProfile::from_json(JsonField(j, "profile")).to_json(), j) << name;
  }
  EXPECT_EQ(descriptions.size(), names.size());
  COACTIVE_EXPECT_INPUT_ERROR(builtin_user("h3"), "--user.*unknown user \"h3\"");
  COACTIVE_EXPECT_INPUT_ERROR(builtin_user("x", "suite.users[2]"), "suite.users\\[2\\]");
}

TEST(ExpertProfiles, BadProfilesNameTheField) {
  auto read = [](const char* text) { return ExpertProfile::from_json(JsonField(nlohmann::json::parse(text), "p.json")); };
  COACTIVE_EXPECT_INPUT_ERROR(read(R"({"strictness": 0})"), "p.json: strictness");
  COACTIVE_EXPECT_INPUT_ERROR(read(R"({"noise_sigma": -1})"), "noise_sigma");
  COACTIVE_EXPECT_INPUT_ERROR(read(R"({"slip_probability": 1.5})"), "slip_probability");
  COACTIVE_EXPECT_INPUT_ERROR(read(R"({"colour": 1})"), "colour");
  COACTIVE_EXPECT_INPUT_ERROR(read(R"({"preferences": {"tilt": {}}})"), "preferences.tilt.*unknown preference");
  COACTIVE_EXPECT_INPUT_ERROR(read(R"({"preferences": {"upright": {"severe": 0.1}}})"),
                              "preferences.upright.*severe must be larger");
  COACTIVE_EXPECT_INPUT_ERROR(read(R"({"preferences": {"sharp_near_human": {"severe": 0.9}}})"),
                              "preferences.sharp_near_human.*severe must be smaller");
  COACTIVE_EXPECT_INPUT_ERROR(read(R"({"preferences": {"jerk": {"weight": 2}}})"), "preferences.jerk.weight");
  COACTIVE_EXPECT_INPUT_ERROR(read(R"({"preferences": {"jerk": {"cap": 0.5}}})"), "preferences.jerk.cap");
  const ExpertProfile p = read(R"({"name": "mine", "preferences": {"jerk": {"tolerance": 2, "severe": 10}}})");
  EXPECT_EQ(p.name, "mine");
  EXPECT_EQ(p.threshold(Preference::kJerk).tolerance, 2.0);
  EXPECT_EQ(p.threshold(Preference::kJerk).weight, default_thresholds()[static_cast<std::size_t>(Preference::kJerk)].weight);
}

TEST(ExpertNoise, LabelsRoundTheUtilityWithoutNoise) {
  ExpertProfile p;
  p.noise_sigma = 0.0;
  p.slip_probability = 0.0;
  const SimulatedExpert expert(p);
  Rng rng(5);
  for (double u : {1.0, 1.49, 1.5, 2.2, 3.7, 4.5, 5.0}) EXPECT_EQ(expert.noisy_label(u, rng), std::lround(u)) << u;
  // Slips always happen with probability 1, inward at the ends.
  p.slip_probability = 1.0;
  const SimulatedExpert slipping(p);
  EXPECT_EQ(slipping.noisy_label(1.0, rng), 2);
  EXPECT_EQ(slipping.noisy_label(5.0, rng), 4);
  EXPECT_EQ(std::abs(slipping.noisy_label(3.0, rng) - 3), 1);
}

TEST(ExpertNoise, StandardNormalMoments) {
  Rng rng(11);
  double sum = 0.0, squares = 0.0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double z = standard_normal(rng);
    sum += z;
    squares += z * z;
  }
  // Standard errors: 1 / sqrt(n) = 0.0022 for the mean, sqrt(2 / n) = 0.0032 for the variance.
  EXPECT_NEAR(sum / n, 0.0, 0.01);
  EXPECT_NEAR(squares / n - (sum / n) * (sum / n), 1.0, 0.015);
}

/// A sampled task: the scene, its robot and collision world and candidate sets.
struct SampledTask {
  explicit SampledTask(const std::string& name)
      : scene(builtin_scene(name)), robot(RobotModel::load(scene.robot, scene.source)), world(scene, robot) {}
  std::vector<Trajectory> sample(std::size_t count, std::uint64_t seed, bool level = true) const {
    SamplerOptions options;
    options.count = count;
    options.seed = seed;
    options.diversity.level = level;
    const SampleReport report = sample_trajectories(world, start_configuration(scene, robot), options);
    EXPECT_EQ(report.status, SampleStatus::kComplete) << report.message;
    return report.trajectories;
  }
  Scene scene;
  RobotModel robot;
  CollisionWorld world;
};

/// Kendall's tau-a of two label vectors (ties count as neither concordant nor discordant).
double kendall_tau(const std::vector<int>& a, const std::vector<int>& b) {
  double sum = 0.0, pairs = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i)
    for (std::size_t j = i + 1; j < a.size(); ++j) {
      const int da = (a[i] > a[j]) - (a[i] < a[j]), db = (b[i] > b[j]) - (b[i] < b[j]);
      sum += da * db;
      pairs += 1.0;
    }
  return sum / pairs;
}

TEST(ExpertLabels, DefaultSceneLabelsAreDeterministic) {
  const SampledTask task("default");
  const auto candidates = task.sample(20, 1);
  const SimulatedExpert expert;
  Rng a(42), b(42), c(43);
  const auto labels = expert.label(task.scene, task.world, candidates, a);
  EXPECT_EQ(labels, expert.label(task.scene, task.world, candidates, b));
  const SimulatedExpert noisy(builtin_user("g4"));
  Rng d(42);
  EXPECT_NE(noisy.label(task.scene, task.world, candidates, d), noisy.label(task.scene, task.world, candidates, c));
  // Most of the default scene's candidates tilt the cup of water past 45 degrees, over the
  // laptop for many (docs/expert.md): they are 1s, and only the few upright ones rate higher.
  const std::set<int> levels(labels.begin(), labels.end());
  EXPECT_GE(levels.size(), 2u);
  EXPECT_EQ(*levels.begin(), 1);
  // Without noise the labels are the rounded utilities.
  ExpertProfile quiet;
  quiet.noise_sigma = 0.0;
  quiet.slip_probability = 0.0;
  const SimulatedExpert exact(quiet);
  const auto utilities = exact.scores(task.scene, task.world, candidates);
  const auto exact_labels = exact.label(task.scene, task.world, candidates, a);
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    EXPECT_EQ(exact_labels[i], std::lround(utilities[i]));
    EXPECT_GE(utilities[i], 1.0);
    EXPECT_LE(utilities[i], 5.0);
  }
}

TEST(ExpertLabels, CheckoutSceneLabelsSpreadOverTheScale) {
  const SampledTask task("baxter-checkout");
  const auto candidates = task.sample(20, 1);
  Rng rng(42);
  const auto labels = SimulatedExpert().label(task.scene, task.world, candidates, rng);
  const std::set<int> levels(labels.begin(), labels.end());
  EXPECT_GE(levels.size(), 3u) << "labels use too little of the scale";
}

TEST(ExpertLabels, StudyUsersDisagreeButCorrelate) {
  const SampledTask task("baxter-checkout");
  const auto candidates = task.sample(40, 3);
  Rng rng(7);
  const auto reference = SimulatedExpert().label(task.scene, task.world, candidates, rng);
  const auto names = builtin_user_names();
  for (std::size_t k = 0; k < names.size(); ++k) {
    const std::string& name = names[k];
    if (name == "expert") continue;
    Rng user_rng(derive_seed(7, k));
    const auto labels = SimulatedExpert(builtin_user(name)).label(task.scene, task.world, candidates, user_rng);
    EXPECT_NE(labels, reference) << name;
    EXPECT_GT(kendall_tau(labels, reference), 0.3) << name;
  }
}

/// Fraction of the variance of `y` on the rows `test` that a least-squares fit of y on [1, X]
/// over the rows `train` explains (R^2 on held-out rows).
double held_out_r2(const Eigen::MatrixXd& x, const Eigen::VectorXd& y, const std::vector<Eigen::Index>& train,
                   const std::vector<Eigen::Index>& test) {
  const Eigen::Index p = x.cols() + 1;
  Eigen::MatrixXd a(static_cast<Eigen::Index>(train.size()), p);
  Eigen::VectorXd b(static_cast<Eigen::Index>(train.size()));
  for (std::size_t i = 0; i < train.size(); ++i) {
    a(static_cast<Eigen::Index>(i), 0) = 1.0;
    a.row(static_cast<Eigen::Index>(i)).tail(x.cols()) = x.row(train[i]);
    b[static_cast<Eigen::Index>(i)] = y[train[i]];
  }
  const Eigen::VectorXd w = a.completeOrthogonalDecomposition().solve(b);
  double mean = 0.0;
  for (Eigen::Index i : test) mean += y[i] / static_cast<double>(test.size());
  double residual = 0.0, total = 0.0;
  for (Eigen::Index i : test) {
    const double predicted = w[0] + x.row(i).dot(w.tail(x.cols()));
    residual += (y[i] - predicted) * (y[i] - predicted);
    total += (y[i] - mean) * (y[i] - mean);
  }
  return 1.0 - residual / total;
}

TEST(ExpertLabels, UtilityIsNotLinearInTheFeatures) {
  // 300 candidates of the checkout task (5 sampling runs of 60); a linear least-squares fit of
  // the utility on the scaled features phi over 200 of them, R^2 on the other 100. As a
  // control, a target that is linear in phi is recovered by the same fit. Sampled without level
  // candidates: they vary along more feature directions than 200 candidates determine (the
  // control then reaches only R^2 = 0.93), which would make the control meaningless.
  const SampledTask task("baxter-checkout");
  std::vector<Trajectory> candidates;
  for (std::uint64_t seed = 1; seed <= 5; ++seed)
    for (auto& t : task.sample(60, seed, false)) candidates.push_back(std::move(t));
  const Eigen::MatrixXd raw = candidate_features(task.world, candidates, FeatureOptions{});
  std::vector<std::string> names;
  for (const auto& info : feature_table(task.scene.vocabulary)) names.push_back(info.name);
  const Eigen::MatrixXd phi = FeatureScaling::fit(raw, names).apply_rows(raw);
  std::vector<Eigen::Index> train, test;
  for (Eigen::Index i = 0; i < phi.rows(); ++i) (i % 3 == 2 ? test : train).push_back(i);
  ASSERT_GT(static_cast<Eigen::Index>(train.size()), phi.cols() / 2);

  const std::vector<double> u = SimulatedExpert().scores(task.scene, task.world, candidates);
  const Eigen::VectorXd utility = Eigen::Map<const Eigen::VectorXd>(u.data(), static_cast<Eigen::Index>(u.size()));
  Rng rng(1);
  Eigen::VectorXd w(phi.cols());
  for (Eigen::Index j = 0; j < w.size(); ++j) w[j] = standard_normal(rng);
  const Eigen::VectorXd linear = phi * w;

  const double r2_linear = held_out_r2(phi, linear, train, test);
  const double r2_expert = held_out_r2(phi, utility, train, test);
  std::printf("held-out R^2: expert utility %.3f, linear control %.6f (%zu train, %zu test, %td features)\n", r2_expert,
              r2_linear, train.size(), test.size(), phi.cols());
  EXPECT_GT(r2_linear, 0.999);
  // Measured 0.63 on timed candidates (below 0.6 when every candidate moved at one constant
  // speed, its speed terms then saying less): far from what the same fit recovers of a
  // linear target.
  EXPECT_LT(r2_expert, 0.75);
}

}  // namespace
}  // namespace coactive
