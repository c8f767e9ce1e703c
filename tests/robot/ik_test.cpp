#include "coactive/robot/ik.h"

#include <gtest/gtest.h>

#include "test_support.h"

namespace coactive {
namespace {

TEST(Ik, RoundTripsRandomReachablePoses) {
  for (const std::string name : {"pr2", "baxter"}) {
    for (const std::string arm : {"right", "left"}) {
      const RobotModel robot = RobotModel::load(name, arm);
      IkSolver solver(robot);
      Rng rng(5);
      int solved = 0;
      constexpr int kTrials = 40;
      for (int trial = 0; trial < kTrials; ++trial) {
        const Eigen::VectorXd q0 = robot.random_configuration(rng);
        const Pose target = robot.tool_pose(q0);
        IkOptions options;
        options.seed = static_cast<std::uint64_t>(trial);
        const IkResult result = solver.solve(target, options);
        if (!result.success) continue;
        ++solved;
        EXPECT_TRUE(robot.within_limits(result.q));
        const Pose reached = robot.tool_pose(result.q);
        EXPECT_LE((reached.translation() - target.translation()).norm(), 1e-6);
        EXPECT_LE(rotation_distance(reached.linear(), target.linear()), 1e-6);
        EXPECT_NEAR(result.position_error, (reached.translation() - target.translation()).norm(), 1e-15);
      }
      // Every target is reachable by construction; random restarts must find nearly all.
      EXPECT_GE(solved, kTrials - 1) << name << " " << arm;
    }
  }
}

TEST(Ik, SameSeedSameSolution) {
  const RobotModel robot = RobotModel::load("baxter", "right");
  Rng rng(9);
  const Pose target = robot.tool_pose(robot.random_configuration(rng));
  IkOptions options;
  options.seed = 42;
  options.initial_guess = Eigen::VectorXd::Zero(7);
  IkSolver a(robot), b(robot);
  const IkResult ra = a.solve(target, options), rb = b.solve(target, options);
  ASSERT_TRUE(ra.success);
  EXPECT_EQ(ra.q, rb.q);
}

TEST(Ik, UnreachablePoseFailsClearly) {
  const RobotModel robot = RobotModel::load("pr2", "right");
  IkSolver solver(robot);
  Pose far = Pose::Identity();
  far.translation() = Eigen::Vector3d(3.0, 0.0, 1.0);
  IkOptions options;
  options.max_attempts = 10;
  const IkResult result = solver.solve(far, options);
  EXPECT_FALSE(result.success);
  EXPECT_EQ(result.attempts, 10);
  EXPECT_GT(result.position_error, 1.0);
  EXPECT_NE(result.reason.find("did not reach the pose"), std::string::npos) << result.reason;
}

TEST(Ik, AcceptanceTestIsHonoured) {
  const RobotModel robot = RobotModel::load("baxter", "right");
  IkSolver solver(robot);
  Rng rng(2);
  const Pose target = robot.tool_pose(robot.random_configuration(rng));
  // Refuse solutions with a negative first joint: every accepted one must satisfy it.
  const auto solutions = solver.solve_many(target, 3, 0.1, IkOptions{}, [](const Eigen::VectorXd& q) { return q[2] > 0; });
  for (const auto& q : solutions) EXPECT_GT(q[2], 0);
  for (std::size_t i = 0; i < solutions.size(); ++i)
    for (std::size_t j = i + 1; j < solutions.size(); ++j)
      EXPECT_GE((solutions[i] - solutions[j]).cwiseAbs().maxCoeff(), 0.1);
}

}  // namespace
}  // namespace coactive
