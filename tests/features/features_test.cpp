// Features against closed-form answers on hand-built trajectories.
#include "coactive/features/features.h"

#include <cmath>
#include <cstdio>
#include <map>
#include <numbers>
#include <set>

#include <gtest/gtest.h>

#include "coactive/learning/scaling.h"
#include "coactive/features/spectrogram.h"
#include "test_support.h"

namespace coactive {
namespace {

using testing::at;

/// A table (top at 0.75) and a laptop on it; a PR2 far away (its frames are not used: the
/// trajectories below carry their own landmark positions).
struct Fixture {
  Fixture() : scene(make_scene()), robot(RobotModel::load(scene.robot, scene.source)), world(scene, robot), ws(world.make_workspace()) {
    for (const auto& f : feature_table(scene.vocabulary)) index[f.name] = static_cast<Eigen::Index>(f.index);
  }
  static Scene make_scene() {
    Scene scene;
    scene.name = "features";
    scene.source = "features-test";
    scene.robot.base_pose = at(-50, 0, 0);
    SceneObject table;
    table.name = "table";
    table.shape = Box{Eigen::Vector3d(2, 2, 0.75)};
    table.pose = at(0, 0, 0.375);
    table.surface = true;
    SceneObject laptop;
    laptop.name = "laptop";
    laptop.shape = Box{Eigen::Vector3d(0.3, 0.2, 0.02)};
    laptop.pose = at(0.5, 0, 0.76);
    laptop.attributes = AttributeMask{1} << *scene.vocabulary.index_of("electronic");
    scene.objects = {table, laptop};
    scene.table = "table";
    scene.manipulated.name = "cup";
    scene.manipulated.shape = Cylinder{0.04, 0.12};
    scene.manipulated.attributes = AttributeMask{1} << *scene.vocabulary.index_of("liquid");
    scene.manipulated.goal = at(1.0, 0, 1.0);
    return scene;
  }
  /// Waypoints with the given object poses; shoulder at (0, 0, 1.2), wrist 0.2 m behind the
  /// object, elbow at (0.2, -0.3, 1.0), tool at the object.
  Trajectory trajectory(const std::vector<Pose>& objects) const {
    Trajectory t;
    for (std::size_t i = 0; i < objects.size(); ++i) {
      Waypoint w;
      w.t = 0.1 * static_cast<double>(i);
      w.q = Eigen::VectorXd::Zero(7);
      w.object = objects[i];
      w.tool = objects[i];
      w.shoulder = Eigen::Vector3d(0, 0, 1.2);
      w.elbow = Eigen::Vector3d(0.2, -0.3, 1.0);
      w.wrist = objects[i].translation() - Eigen::Vector3d(0.2, 0, 0);
      t.waypoints.push_back(w);
    }
    t.duration = t.waypoints.back().t;
    return t;
  }
  Eigen::VectorXd phi(const Trajectory& t, const FeatureOptions& options = {}) { return trajectory_features(world, t, options, ws); }
  double get(const Eigen::VectorXd& v, const std::string& name) const { return v[index.at(name)]; }

  Scene scene;
  RobotModel robot;
  CollisionWorld world;
  CollisionWorkspace ws;
  std::map<std::string, Eigen::Index> index;
};

std::vector<Pose> straight(double x0, double x1, double y, double z, std::size_t n) {
  std::vector<Pose> poses;
  for (std::size_t i = 0; i < n; ++i) poses.push_back(at(x0 + (x1 - x0) * static_cast<double>(i) / static_cast<double>(n - 1), y, z));
  return poses;
}

TEST(FeatureTable, LayoutOfThePaper) {
  const auto table = feature_table(AttributeVocabulary::default_vocabulary());
  ASSERT_EQ(table.size(), 196u + 75u);
  std::set<std::string> names;
  for (std::size_t i = 0; i < table.size(); ++i) {
    EXPECT_EQ(table[i].index, i);
    EXPECT_TRUE(names.insert(table[i].name).second) << table[i].name;
  }
  // Block of attribute pair (p, q) at 4 (p M + q): electronic (5) object, liquid (4) held.
  EXPECT_EQ(table[4 * (5 * 7 + 4) + 3].name, "oo.electronic-liquid.below");
  std::map<std::string, std::size_t> groups;
  for (const auto& f : table) ++groups[f.group];
  EXPECT_EQ(groups["object-object"], 196u);
  EXPECT_EQ(groups["arm"], 27u);
  EXPECT_EQ(groups["object"], 28u);
  EXPECT_EQ(groups["object-environment"], 20u);
  EXPECT_EQ(table[196].name, "arm.p0.wrist_r_max");
  EXPECT_EQ(table[196 + 27].name, "object.p0.cos_max_tilt");
  EXPECT_EQ(table[196 + 27 + 28].name, "env.p0.vertical_min");
  EXPECT_EQ(table.back().name, "env.vertical_psd.t2.high");
  EXPECT_EQ(feature_table(AttributeVocabulary({"a", "b"})).size(), 16u + 75u);
}

TEST(Features, StraightLevelMoveAboveTheTable) {
  Fixture f;
  // Cup (half length 0.06) at z = 1.0 over the table (top 0.75), y = 0.6 (away from the laptop).
  const auto phi = f.phi(f.trajectory(straight(-0.5, 0.5, 0.6, 1.0, 30)));
  ASSERT_EQ(phi.size(), 271);
  for (int p = 0; p < 3; ++p) {
    const std::string part = ".p" + std::to_string(p) + ".";
    EXPECT_NEAR(f.get(phi, "env" + part + "vertical_min"), 1.0 - 0.06 - 0.75, 1e-9);
    EXPECT_NEAR(f.get(phi, "env" + part + "table_min"), 1.0 - 0.06 - 0.75, 1e-6);
    EXPECT_DOUBLE_EQ(f.get(phi, "env" + part + "horizontal_min"), 1.0);  // no surface beside: the cap
    EXPECT_NEAR(f.get(phi, "object" + part + "cos_max_tilt"), 1.0, 1e-12);
    EXPECT_NEAR(f.get(phi, "object" + part + "z_psd_low"), 0.0, 1e-20);
    EXPECT_NEAR(f.get(phi, "object" + part + "tilt_psd_high"), 0.0, 1e-20);
  }
  EXPECT_NEAR(f.get(phi, "env.vertical_mean"), 0.19, 1e-9);
  EXPECT_NEAR(f.get(phi, "object.max_tilt"), 0.0, 1e-12);
  // The goal is at (1, 0, 1): the last part ends 0.6 m (in y) and 0.5 m (in x) from it.
  EXPECT_NEAR(f.get(phi, "env.p2.goal_min"), std::hypot(0.5, 0.6), 1e-12);
  // The vertical gap never changes: no power in its spectrogram.
  EXPECT_NEAR(f.get(phi, "env.vertical_psd.t1.low"), 0.0, 1e-20);
  // Motion along x only: power in x, none in y.
  EXPECT_GT(f.get(phi, "object.p1.x_psd_low"), 0.0);
  EXPECT_NEAR(f.get(phi, "object.p1.y_psd_low"), 0.0, 1e-20);
}

TEST(Features, TiltByAKnownAngle) {
  Fixture f;
  auto poses = straight(-0.5, 0.5, 0.6, 1.0, 30);
  const double angle = 0.4;
  for (std::size_t i = 12; i < 17; ++i) poses[i].rotate(Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitY()));
  const auto phi = f.phi(f.trajectory(poses));
  EXPECT_NEAR(f.get(phi, "object.p0.cos_max_tilt"), 1.0, 1e-12);
  EXPECT_NEAR(f.get(phi, "object.p1.cos_max_tilt"), std::cos(angle), 1e-12);
  EXPECT_NEAR(f.get(phi, "object.p2.cos_max_tilt"), 1.0, 1e-12);
  EXPECT_NEAR(f.get(phi, "object.max_tilt"), angle, 1e-12);
  EXPECT_GT(f.get(phi, "object.p1.tilt_psd_low"), 0.0);  // the tilt changes inside part 1
  EXPECT_NEAR(f.get(phi, "object.p0.tilt_psd_low"), 0.0, 1e-20);
}

TEST(Features, PassingDirectlyOverTheLaptop) {
  Fixture f;
  // Along y = 0 at z = 1.0: the laptop (x 0.35..0.65) lies below the cup (radius 0.04) for
  // object x in (0.31, 0.69). Waypoints every 0.05 m from -0.5 to 1.0.
  const auto poses = straight(-0.5, 1.0, 0.0, 1.0, 31);
  std::size_t over = 0;
  double dz = 0.0;
  for (const auto& p : poses)
    if (p.translation().x() > 0.31 && p.translation().x() < 0.69) {
      ++over;
      dz += -(1.0 - 0.06 - 0.77);
    }
  FeatureOptions options;
  options.edge_distance = 0.05;  // only the objects below make edges
  const auto phi = f.phi(f.trajectory(poses), options);
  EXPECT_DOUBLE_EQ(f.get(phi, "oo.electronic-liquid.below"), static_cast<double>(over));
  EXPECT_NEAR(f.get(phi, "oo.electronic-liquid.dz"), dz, 1e-6);
  EXPECT_NEAR(f.get(phi, "oo.electronic-liquid.dx"), 0.0, 1e-6);
  // No other attribute pair gets anything: the table has no attributes.
  double others = 0.0;
  for (Eigen::Index i = 0; i < 196; ++i)
    if (i < f.index.at("oo.electronic-liquid.dx") || i > f.index.at("oo.electronic-liquid.below")) others += std::abs(phi[i]);
  EXPECT_EQ(others, 0.0);
}

TEST(Features, NearObjectsMakeEdgesWithTheirNearestPointVector) {
  Fixture f;
  // Beside the laptop, 0.1 m from its +y side at its height: an edge by distance, not below.
  const std::vector<Pose> poses(9, at(0.5, 0.1 + 0.04 + 0.1, 0.77 + 0.06 + 0.001));
  const auto phi = f.phi(f.trajectory(poses));
  EXPECT_NEAR(f.get(phi, "oo.electronic-liquid.dy"), 9 * -0.1, 1e-5);
  EXPECT_DOUBLE_EQ(f.get(phi, "oo.electronic-liquid.below"), 0.0);
}

TEST(Features, TheTemporalPartsReadTimeNotWaypoints) {
  // One motion: x from -0.5 to 0.5 m and z oscillating at 1.25 Hz over 4.9 s. Seen at 50
  // waypoints 0.1 s apart, and at 150 waypoints crowded near both ends (as a timed path from
  // rest to rest has them): the features read both alike. Read by waypoint index instead (the
  // 150 waypoints evenly timed), the same positions give other features.
  Fixture f;
  const double duration = 4.9;
  auto motion = [](double t) {
    return at(-0.5 + t / 4.9, 0.6, 1.0 + 0.02 * std::sin(2 * std::numbers::pi * 1.25 * t));
  };
  std::vector<Pose> even, crowded;
  std::vector<double> crowded_times;
  for (int i = 0; i < 50; ++i) even.push_back(motion(0.1 * i));
  for (int i = 0; i < 150; ++i) {
    const double u = i / 149.0;
    crowded_times.push_back(duration * u * u * (3 - 2 * u));
    crowded.push_back(motion(crowded_times.back()));
  }
  const auto a = f.phi(f.trajectory(even));
  Trajectory timed = f.trajectory(crowded);
  for (std::size_t i = 0; i < crowded.size(); ++i) timed.waypoints[i].t = crowded_times[i];
  timed.duration = duration;
  const auto b = f.phi(timed);
  const auto by_index = f.phi(f.trajectory(crowded));
  double largest_by_time = 0.0, largest_by_index = 0.0;
  for (int p = 0; p < 3; ++p)
    for (const char* name : {"z_psd_low", "z_psd_high", "x_psd_low", "x_psd_high"}) {
      // Relative to the part's z power in the low band, where the oscillation is.
      const std::string key = "object.p" + std::to_string(p) + "." + name;
      const double reference = f.get(a, "object.p" + std::to_string(p) + ".z_psd_low");
      largest_by_time = std::max(largest_by_time, std::abs(f.get(b, key) - f.get(a, key)) / reference);
      largest_by_index = std::max(largest_by_index, std::abs(f.get(by_index, key) - f.get(a, key)) / reference);
    }
  EXPECT_LT(largest_by_time, 0.1);
  EXPECT_GT(largest_by_index, 1.0);
  // The thirds are thirds of the time: the smallest distance to the goal in the first third is
  // where the object is at 1.63 s, whatever the waypoints' spacing.
  EXPECT_NEAR(f.get(b, "env.p0.goal_min"), f.get(a, "env.p0.goal_min"), 0.01);
  // Two waypoints are enough now: 50 samples along the segment between them.
  const auto two = f.phi(f.trajectory({at(-0.5, 0.6, 1.0), at(0.5, 0.6, 1.0)}));
  EXPECT_NEAR(f.get(two, "arm.p2.wrist_r_max"), f.get(f.phi(f.trajectory(straight(-0.5, 0.5, 0.6, 1.0, 50))), "arm.p2.wrist_r_max"), 1e-9);
}

TEST(Features, OscillationInZLandsInTheRightBand) {
  Fixture f;
  auto slow = straight(-0.5, 0.5, 0.6, 1.0, 50);  // 50 evenly timed waypoints: the 50 time samples
  auto fast = slow;
  for (std::size_t i = 0; i < slow.size(); ++i) {
    // 0.125 cycles per waypoint: bin 1 of an 8-sample window (low band); 0.375: bin 3 (high).
    slow[i].translation().z() += 0.02 * std::sin(2 * std::numbers::pi * 0.125 * static_cast<double>(i));
    fast[i].translation().z() += 0.02 * std::sin(2 * std::numbers::pi * 0.375 * static_cast<double>(i));
  }
  const auto a = f.phi(f.trajectory(slow));
  const auto b = f.phi(f.trajectory(fast));
  for (int p = 0; p < 3; ++p) {
    const std::string part = "object.p" + std::to_string(p) + ".";
    EXPECT_GT(f.get(a, part + "z_psd_low"), 10 * f.get(a, part + "z_psd_high")) << p;
    // A Hann window leaks a quarter of the amplitude into the neighbouring bin (bin 2, low band).
    EXPECT_GT(f.get(b, part + "z_psd_high"), 4 * f.get(b, part + "z_psd_low")) << p;
  }
  // The vertical gap oscillates the same way (whole-trajectory spectrogram, 16-sample window).
  EXPECT_GT(f.get(b, "env.vertical_psd.t1.high"), 4 * f.get(b, "env.vertical_psd.t1.low"));
  EXPECT_GT(f.get(a, "env.vertical_psd.t1.low"), 10 * f.get(a, "env.vertical_psd.t1.high"));
}

TEST(Features, SpectrogramOfASinusoid) {
  // A unit sinusoid at bin 2 of a 16-sample window: after the Hann window, its power sits in
  // bins 1..3, peaking at bin 2, and Parseval gives the total.
  std::vector<double> signal(64);
  for (std::size_t i = 0; i < signal.size(); ++i) signal[i] = std::sin(2 * std::numbers::pi * 2.0 * static_cast<double>(i) / 16.0);
  const Eigen::MatrixXd s = spectrogram(signal, 16, 4);
  ASSERT_EQ(s.rows(), 13);
  ASSERT_EQ(s.cols(), 9);
  for (Eigen::Index r = 0; r < s.rows(); ++r) {
    Eigen::Index peak;
    s.row(r).maxCoeff(&peak);
    EXPECT_EQ(peak, 2);
    EXPECT_LT(s(r, 6), 1e-20);
  }
}

TEST(Features, CylindricalCoordinatesOfTheArm) {
  // Hand-computed: wrist at shoulder + (0.3, 0.4, -0.1) in the base axes: r = 0.5,
  // theta = atan2(0.4, 0.3), z = -0.1; in a base turned by 90 degrees about z, theta drops by pi/2.
  const Eigen::Vector3d shoulder(0.1, -0.2, 1.0);
  const Eigen::Vector3d c = cylindrical(shoulder + Eigen::Vector3d(0.3, 0.4, -0.1), shoulder, Eigen::Matrix3d::Identity());
  EXPECT_NEAR(c[0], 0.5, 1e-15);
  EXPECT_NEAR(c[1], std::atan2(0.4, 0.3), 1e-15);
  EXPECT_NEAR(c[2], -0.1, 1e-15);
  const Eigen::Matrix3d turned = Eigen::AngleAxisd(std::numbers::pi / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  EXPECT_NEAR(cylindrical(shoulder + Eigen::Vector3d(0.3, 0.4, -0.1), shoulder, turned)[1], std::atan2(0.4, 0.3) - std::numbers::pi / 2, 1e-12);

  Fixture f;
  // Object (and tool) along x from -0.5 to 0.5 at z 1.0, y 0.6; wrist 0.2 m behind the object;
  // elbow fixed at (0.2, -0.3, 1.0); shoulder (0, 0, 1.2); the PR2 base axes are the world's.
  const auto poses = straight(-0.5, 0.5, 0.6, 1.0, 30);
  const auto phi = f.phi(f.trajectory(poses));
  const double last_x = poses[29].translation().x() - 0.2;  // wrist x at the end
  EXPECT_NEAR(f.get(phi, "arm.p2.wrist_r_max"), std::hypot(last_x, 0.6), 1e-12);
  EXPECT_NEAR(f.get(phi, "arm.p2.wrist_z_max"), -0.2, 1e-12);
  EXPECT_NEAR(f.get(phi, "arm.p0.wrist_theta_max"), std::atan2(0.6, -0.7 + 0.0), 1e-12);
  EXPECT_NEAR(f.get(phi, "arm.p1.elbow_r_at_tool_r_max"), std::hypot(0.2, 0.3), 1e-12);
  EXPECT_NEAR(f.get(phi, "arm.p1.elbow_z_at_tool_z_max"), -0.2, 1e-12);
  EXPECT_NEAR(f.get(phi, "arm.p1.elbow_theta_at_tool_theta_max"), std::atan2(-0.3, 0.2), 1e-12);
}

TEST(FeatureScaling, StandardisesAndRoundTrips) {
  Eigen::MatrixXd rows(4, 3);
  rows << 1, 10, 5,  //
      2, 10, 5,      //
      3, 10, 5,      //
      6, 10, 5;
  const FeatureScaling scaling = FeatureScaling::fit(rows, {"a", "b", "c"});
  EXPECT_DOUBLE_EQ(scaling.offset[0], 3.0);
  // Population standard deviation of 1, 2, 3, 6: sqrt(14 / 4).
  EXPECT_NEAR(scaling.scale[0], 1.0 / std::sqrt(3.5), 1e-15);
  EXPECT_EQ(scaling.scale[1], 1.0);  // constant dimensions keep their unit scale
  const Eigen::MatrixXd scaled = scaling.apply_rows(rows);
  EXPECT_NEAR(scaled.col(0).mean(), 0.0, 1e-15);
  EXPECT_NEAR(scaled.col(0).squaredNorm() / 4.0, 1.0, 1e-12);
  EXPECT_NEAR(scaling.bound, 3.0 / std::sqrt(3.5), 1e-12);
  const nlohmann::json saved = scaling.to_json();
  const FeatureScaling loaded = FeatureScaling::from_json(JsonField(saved, "model.json", "scaling"), {"a", "b", "c"});
  EXPECT_EQ(loaded.apply(rows.row(3).transpose()), scaling.apply(rows.row(3).transpose()));
  COACTIVE_EXPECT_INPUT_ERROR(FeatureScaling::from_json(JsonField(saved, "model.json", "scaling"), {"a", "b"}),
                              "model\\.json: scaling\\.names: the feature names differ");
  // A dimension nearly constant in the fitting data is clipped at 10 standard deviations on
  // new data: 1000 rows of 0 and one of 1e-3 have sd ~3.16e-5, so 1 would scale to ~3.2e4.
  Eigen::MatrixXd rare = Eigen::MatrixXd::Zero(1001, 1);
  rare(1000, 0) = 1e-3;
  const FeatureScaling rare_scaling = FeatureScaling::fit(rare, {"rare"});
  EXPECT_EQ(rare_scaling.apply(Eigen::VectorXd::Constant(1, 1.0))[0], 10.0);
  EXPECT_EQ(rare_scaling.apply(Eigen::VectorXd::Constant(1, -1.0))[0], -10.0);
  EXPECT_EQ(rare_scaling.apply_rows(Eigen::MatrixXd::Constant(2, 1, 1.0)), Eigen::MatrixXd::Constant(2, 1, 10.0));
  // Saved scalings without "clip" (older files) are applied unclipped.
  nlohmann::json old = rare_scaling.to_json();
  old.erase("clip");
  const FeatureScaling unclipped = FeatureScaling::from_json(JsonField(old, "old.json"), {"rare"});
  EXPECT_NEAR(unclipped.apply(Eigen::VectorXd::Constant(1, 1.0))[0], (1.0 - rare_scaling.offset[0]) * rare_scaling.scale[0], 1e-9);
  EXPECT_GT(unclipped.apply(Eigen::VectorXd::Constant(1, 1.0))[0], 3e4);
}

TEST(Features, CandidateSetIsTheSameWhateverTheThreadCount) {
  Fixture f;
  std::vector<Trajectory> set;
  for (int k = 0; k < 7; ++k) set.push_back(f.trajectory(straight(-0.5, 0.5 + 0.1 * k, 0.05 * k, 1.0, 20)));
  const Eigen::MatrixXd one = candidate_features(f.world, set, {}, 1);
  const Eigen::MatrixXd two = candidate_features(f.world, set, {}, 2);
  EXPECT_EQ(one, two);
  EXPECT_EQ(one.row(3).transpose(), f.phi(set[3]));
}

}  // namespace
}  // namespace coactive
