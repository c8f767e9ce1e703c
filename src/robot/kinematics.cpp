#include "coactive/robot/kinematics.h"

namespace coactive {

Pose to_pose(const KDL::Frame& frame) {
  Pose pose = Pose::Identity();
  for (int r = 0; r < 3; ++r) {
    pose.translation()[r] = frame.p[r];
    for (int c = 0; c < 3; ++c) pose.linear()(r, c) = frame.M(r, c);
  }
  return pose;
}

KDL::Frame to_kdl_frame(const Pose& pose) {
  const auto& R = pose.linear();
  const auto& p = pose.translation();
  return KDL::Frame(KDL::Rotation(R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1), R(2, 2)),
                    KDL::Vector(p.x(), p.y(), p.z()));
}

KDL::Chain to_kdl_chain(const RobotModel& model) {
  KDL::Chain chain;
  const auto& frames = model.frames();
  for (std::size_t i = 1; i < frames.size(); ++i) {
    const ChainFrame& frame = frames[i];
    const KDL::Frame origin = to_kdl_frame(frame.origin);
    KDL::Joint joint(frame.joint_name, KDL::Joint::None);
    if (frame.joint >= 0) {
      const KDL::Vector axis = origin.M * KDL::Vector(frame.axis.x(), frame.axis.y(), frame.axis.z());
      const bool prismatic = model.joints()[static_cast<std::size_t>(frame.joint)].type == JointType::kPrismatic;
      joint = KDL::Joint(frame.joint_name, origin.p, axis, prismatic ? KDL::Joint::TransAxis : KDL::Joint::RotAxis);
    }
    chain.addSegment(KDL::Segment(frame.link, joint, origin));
  }
  return chain;
}

}  // namespace coactive
