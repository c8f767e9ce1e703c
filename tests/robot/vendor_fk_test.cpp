// The built-in models must put every chain frame exactly where the vendors' own URDFs do.
#include <gtest/gtest.h>

#include "coactive/robot/robot_model.h"
#include "test_support.h"

namespace coactive {
namespace {

RobotModel load_vendor(const std::filesystem::path& urdf, const std::string& arm, double torso = 0.2) {
  RobotSpec spec;
  spec.model = urdf.string();
  spec.urdf_path = urdf.string();
  spec.arm = arm;
  if (urdf.filename() == "pr2.urdf") spec.locked_joints["torso_lift_joint"] = torso;
  return RobotModel::load(spec, "vendor test");
}

RobotModel load_builtin(const std::string& name, const std::string& arm, double torso = 0.2) {
  RobotSpec spec;
  spec.model = name;
  spec.arm = arm;
  if (name == "pr2") spec.locked_joints["torso_lift_joint"] = torso;
  return RobotModel::load(spec, "vendor test");
}

void expect_same_fk(const RobotModel& vendor, const RobotModel& builtin, std::uint64_t seed) {
  ASSERT_EQ(vendor.joint_names(), builtin.joint_names());
  ASSERT_EQ(vendor.frames().size(), builtin.frames().size());
  for (std::size_t i = 0; i < vendor.frames().size(); ++i) ASSERT_EQ(vendor.frames()[i].link, builtin.frames()[i].link);
  for (std::size_t j = 0; j < vendor.dof(); ++j) {
    EXPECT_EQ(vendor.joints()[j].lower, builtin.joints()[j].lower) << vendor.joints()[j].name;
    EXPECT_EQ(vendor.joints()[j].upper, builtin.joints()[j].upper) << vendor.joints()[j].name;
    EXPECT_EQ(vendor.joints()[j].type, builtin.joints()[j].type) << vendor.joints()[j].name;
  }
  Rng rng(seed);
  double worst_position = 0, worst_rotation = 0;
  for (int trial = 0; trial < 500; ++trial) {
    const Eigen::VectorXd q = vendor.random_configuration(rng);
    const auto a = vendor.forward_kinematics(q), b = builtin.forward_kinematics(q);
    for (std::size_t i = 0; i < a.size(); ++i) {
      worst_position = std::max(worst_position, (a[i].translation() - b[i].translation()).norm());
      worst_rotation = std::max(worst_rotation, (a[i].linear() - b[i].linear()).norm());
    }
  }
  EXPECT_LE(worst_position, 1e-9);
  EXPECT_LE(worst_rotation, 1e-9);
}

class VendorFk : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::vendor_robots_dir();
    if (!dir_) GTEST_SKIP() << "vendor URDFs not found (set COACTIVE_VENDOR_ROBOTS)";
  }
  std::optional<std::filesystem::path> dir_;
};

TEST_F(VendorFk, BaxterBothArms) {
  for (const std::string arm : {"right", "left"})
    expect_same_fk(load_vendor(*dir_ / "baxter" / "baxter.urdf", arm), load_builtin("baxter", arm), 21);
}

TEST_F(VendorFk, Pr2BothArmsAtSeveralTorsoHeights) {
  for (const double torso : {0.0, 0.2, 0.33})
    for (const std::string arm : {"right", "left"})
      expect_same_fk(load_vendor(*dir_ / "pr2" / "pr2.urdf", arm, torso), load_builtin("pr2", arm, torso), 22);
}

TEST_F(VendorFk, VendorMeshesResolveThroughPackageUris) {
  const RobotModel pr2 = load_vendor(*dir_ / "pr2" / "pr2.urdf", "right");
  std::size_t meshes = 0;
  for (const auto& c : pr2.collisions())
    if (const auto* mesh = std::get_if<Mesh>(&c.shape)) {
      ++meshes;
      EXPECT_TRUE(std::filesystem::is_regular_file(mesh->resolved_path)) << mesh->resolved_path;
    }
  EXPECT_GT(meshes, 10u);
  const RobotModel baxter = load_vendor(*dir_ / "baxter" / "baxter.urdf", "right");
  // Baxter's arm cylinders on fixed side branches move with the arm.
  bool elbow_cylinder_moves = false;
  for (const auto& c : baxter.collisions())
    if (c.link == "right_upper_elbow_visual") elbow_cylinder_moves = c.frame > 0;
  EXPECT_TRUE(elbow_cylinder_moves);
}

}  // namespace
}  // namespace coactive
