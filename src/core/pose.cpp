#include "coactive/core/pose.h"

#include <cmath>
#include <sstream>

namespace coactive {

Pose pose_from_json(const JsonField& field) {
  field.allow_only({"position", "orientation"});
  Pose pose = Pose::Identity();
  const JsonField position = field.at("position");
  pose.translation() = position.as_vector3();
  if (pose.translation().cwiseAbs().maxCoeff() > kMaxPositionMagnitude) {
    std::ostringstream text;
    text << "coordinates beyond " << kMaxPositionMagnitude << " m are not a place in a robot's workspace";
    position.fail(text.str());
  }
  if (const auto orientation = field.find("orientation")) {
    if (orientation->array_size() != 4)
      orientation->fail("expected a quaternion [qx, qy, qz, qw], found " +
                        std::to_string(orientation->array_size()) + " numbers");
    const std::vector<double> q = orientation->as_number_array();
    const Eigen::Quaterniond quaternion(q[3], q[0], q[1], q[2]);
    const double norm = quaternion.norm();
    if (std::abs(norm - 1.0) > kQuaternionNormTolerance) {
      std::ostringstream text;
      text << "quaternion [qx, qy, qz, qw] must have unit norm, its norm is " << norm;
      orientation->fail(text.str());
    }
    pose.linear() = quaternion.normalized().toRotationMatrix();
  }
  return pose;
}

nlohmann::json pose_to_json(const Pose& pose) {
  Eigen::Quaterniond q(pose.rotation());
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  const Eigen::Vector3d p = pose.translation();
  return {{"position", {p.x(), p.y(), p.z()}}, {"orientation", {q.x(), q.y(), q.z(), q.w()}}};
}

double rotation_distance(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle();
}

}  // namespace coactive
