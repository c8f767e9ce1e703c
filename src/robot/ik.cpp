#include "coactive/robot/ik.h"

#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>

#include <kdl/chainiksolverpos_lma.hpp>
#include <kdl/jntarray.hpp>

#include "coactive/robot/kinematics.h"

namespace coactive {

struct IkSolver::Impl {
  explicit Impl(const RobotModel& m) : model(m), chain(to_kdl_chain(m)) {}
  const RobotModel& model;
  KDL::Chain chain;
  std::vector<Pose> frames;

  /// Shifts revolute values by multiples of 2*pi into their limits, wraps continuous joints.
  bool into_limits(Eigen::VectorXd& q) const {
    q = model.wrap(q);
    for (std::size_t i = 0; i < model.dof(); ++i) {
      const ChainJoint& joint = model.joints()[i];
      double& v = q[static_cast<Eigen::Index>(i)];
      if (joint.continuous() || joint.type == JointType::kPrismatic) continue;
      constexpr double kTwoPi = 2 * std::numbers::pi;
      while (v > joint.upper && v - kTwoPi >= joint.lower) v -= kTwoPi;
      while (v < joint.lower && v + kTwoPi <= joint.upper) v += kTwoPi;
    }
    return model.within_limits(q, 0.0);
  }

  /// Error of the tool frame at `q`: [position; rotation vector], both in the world frame.
  Eigen::Matrix<double, 6, 1> pose_error(const Eigen::VectorXd& q, const Pose& target) {
    model.forward_kinematics(q, frames);
    Eigen::Matrix<double, 6, 1> e;
    e.head<3>() = target.translation() - frames.back().translation();
    const Eigen::AngleAxisd rotation(target.linear() * frames.back().linear().transpose());
    e.tail<3>() = rotation.angle() * rotation.axis();
    return e;
  }

  /// Gauss-Newton refinement with the geometric Jacobian. KDL's LMA measures the rotation error
  /// through an arc cosine, which limits it to about 1e-7 rad; these steps reach 1e-15.
  void polish(Eigen::VectorXd& q, const Pose& target) {
    const std::size_t n = model.dof();
    Eigen::Matrix<double, 6, Eigen::Dynamic> jacobian(6, static_cast<Eigen::Index>(n));
    for (int iteration = 0; iteration < 8; ++iteration) {
      const Eigen::Matrix<double, 6, 1> e = pose_error(q, target);
      if (e.norm() < 1e-14) return;
      const Eigen::Vector3d tool = frames.back().translation();
      for (std::size_t i = 1; i < frames.size(); ++i) {
        const ChainFrame& frame = model.frames()[i];
        if (frame.joint < 0) continue;
        const Eigen::Vector3d axis = frames[i].linear() * frame.axis;
        auto column = jacobian.col(frame.joint);
        if (model.joints()[static_cast<std::size_t>(frame.joint)].type == JointType::kPrismatic) {
          column << axis, Eigen::Vector3d::Zero();
        } else {
          column << axis.cross(tool - frames[i].translation()), axis;
        }
      }
      const Eigen::Matrix<double, 6, 6> damped =
          jacobian * jacobian.transpose() + 1e-12 * Eigen::Matrix<double, 6, 6>::Identity();
      q += jacobian.transpose() * damped.ldlt().solve(e);
    }
  }

  /// Runs the restarts; collects up to `count` accepted, mutually separated solutions.
  std::vector<Eigen::VectorXd> run(const Pose& tool_target, std::size_t count, double min_separation,
                                   const IkOptions& options, const std::function<bool(const Eigen::VectorXd&)>& accept,
                                   IkResult& stats) {
    Eigen::Matrix<double, 6, 1> weights;
    weights << 1.0, 1.0, 1.0, 0.1, 0.1, 0.1;
    KDL::ChainIkSolverPos_LMA solver(chain, weights, 1e-10, options.max_iterations, 1e-16);
    const KDL::Frame target = to_kdl_frame(model.chain_base_pose().inverse() * tool_target);
    const auto n = static_cast<unsigned int>(model.dof());
    KDL::JntArray seed(n), out(n);
    Rng rng(options.seed);
    std::vector<Eigen::VectorXd> solutions;
    stats.position_error = stats.orientation_error = std::numeric_limits<double>::infinity();
    int unreached = 0, out_of_limits = 0;
    for (int attempt = 0; attempt < options.max_attempts && solutions.size() < count; ++attempt) {
      Eigen::VectorXd guess;
      if (attempt == 0)
        guess = options.initial_guess ? *options.initial_guess : model.middle_configuration();
      else
        guess = model.random_configuration(rng);
      for (unsigned int j = 0; j < n; ++j) seed(j) = guess[j];
      ++stats.attempts;
      solver.CartToJnt(seed, target, out);
      Eigen::VectorXd q(n);
      for (unsigned int j = 0; j < n; ++j) q[j] = out(j);
      if (pose_error(q, tool_target).norm() < 1e-3) polish(q, tool_target);
      model.forward_kinematics(q, frames);
      const double position_error = (frames.back().translation() - tool_target.translation()).norm();
      const double orientation_error = rotation_distance(frames.back().linear(), tool_target.linear());
      if (position_error + orientation_error < stats.position_error + stats.orientation_error) {
        stats.position_error = position_error;
        stats.orientation_error = orientation_error;
      }
      if (!(position_error <= options.position_tolerance && orientation_error <= options.orientation_tolerance)) {
        ++unreached;
        continue;
      }
      if (!into_limits(q)) {
        ++out_of_limits;
        continue;
      }
      bool distinct = true;
      for (const auto& other : solutions)
        distinct = distinct && (q - other).cwiseAbs().maxCoeff() >= min_separation;
      if (!distinct) continue;
      if (accept && !accept(q)) {
        ++stats.rejected;
        continue;
      }
      solutions.push_back(q);
    }
    if (solutions.empty()) {
      std::ostringstream reason;
      reason << "no valid configuration in " << stats.attempts << " attempts (" << unreached
             << " did not reach the pose, best error " << stats.position_error << " m / " << stats.orientation_error
             << " rad; " << out_of_limits << " outside the joint limits; " << stats.rejected << " in collision)";
      stats.reason = reason.str();
    }
    return solutions;
  }
};

IkSolver::IkSolver(const RobotModel& model) : impl_(std::make_unique<Impl>(model)) {}
IkSolver::~IkSolver() = default;

IkResult IkSolver::solve(const Pose& tool_target, const IkOptions& options,
                         const std::function<bool(const Eigen::VectorXd&)>& accept) {
  IkResult result;
  auto solutions = impl_->run(tool_target, 1, 0.0, options, accept, result);
  if (!solutions.empty()) {
    result.success = true;
    result.q = solutions.front();
    impl_->model.forward_kinematics(result.q, impl_->frames);
    result.position_error = (impl_->frames.back().translation() - tool_target.translation()).norm();
    result.orientation_error = rotation_distance(impl_->frames.back().linear(), tool_target.linear());
  }
  return result;
}

std::vector<Eigen::VectorXd> IkSolver::solve_many(const Pose& tool_target, std::size_t count, double min_separation,
                                                  const IkOptions& options,
                                                  const std::function<bool(const Eigen::VectorXd&)>& accept) {
  IkResult stats;
  return impl_->run(tool_target, count, min_separation, options, accept, stats);
}

}  // namespace coactive
