// The pairs a configuration query tests, bounded and grouped for certified segment checks
// (docs/collision.md): how far each pair's elements can move relative to each other per joint
// step (MotionBounds), the pairs that cannot touch anywhere within the joint limits (left out of
// every query), and the groups of pairs that share a motion bound.
#include "collision_parts.h"

namespace coactive {

namespace {

// Joints that cannot change a pair's distance are left out of its bound: a revolute joint
// turning a cylinder or sphere about its own symmetry axis (the occupied set stays the same),
// and a revolute joint turning the pair's later element about a symmetry axis of the earlier
// one when it is the first movable joint after it (the distance stays the same).
bool symmetric_about(const Element& element, const Pose& pose, const Eigen::Vector3d& axis) {
  if (!element.round || element.is_mesh()) return false;
  if (from_axis(pose.translation(), axis) > 1e-9) return false;  // primitives are centred on their frame
  if (element.sphere) return true;
  return (pose.linear() * Eigen::Vector3d::UnitZ()).cross(axis.normalized()).norm() < 1e-9;  // the cylinder's axis
}

}  // namespace

MotionBounds::Extent MotionBounds::extent(const Element& element, const Pose& offset) {
  Extent out{offset * element.box_centre, element.radius, {}};
  for (int corner = 0; corner < 8; ++corner) {
    const Eigen::Vector3d sign((corner & 1) ? 1.0 : -1.0, (corner & 2) ? 1.0 : -1.0, (corner & 4) ? 1.0 : -1.0);
    out.corners.push_back(offset * (element.box_centre + sign.cwiseProduct(element.box_half)));
  }
  return out;
}

double MotionBounds::travel(int i) const {
  const ChainFrame& chain = frames_[static_cast<std::size_t>(i)];
  if (chain.joint < 0) return 0.0;
  const ChainJoint& joint = robot_.joints()[static_cast<std::size_t>(chain.joint)];
  if (joint.type != JointType::kPrismatic) return 0.0;
  return std::max(std::abs(joint.lower), std::abs(joint.upper)) * chain.axis.norm();
}

bool MotionBounds::revolute(int i) const {
  const ChainFrame& chain = frames_[static_cast<std::size_t>(i)];
  return chain.joint >= 0 && robot_.joints()[static_cast<std::size_t>(chain.joint)].type != JointType::kPrismatic;
}

std::pair<int, Pose> MotionBounds::own_joint_frame(int k, Pose pose) const {
  for (int i = k; i > 0; --i) {
    if (frames_[static_cast<std::size_t>(i)].joint >= 0) return std::pair<int, Pose>{i, pose};
    pose = frames_[static_cast<std::size_t>(i)].origin * pose;
  }
  return std::pair<int, Pose>{0, pose};
}

int MotionBounds::own_symmetric_frame(const Element& element, int k, const Pose& pose) const {
  const auto [i, in_frame] = own_joint_frame(k, pose);
  return i > 0 && revolute(i) && symmetric_about(element, in_frame, frames_[static_cast<std::size_t>(i)].axis) ? i : 0;
}

int MotionBounds::partner_symmetric_frame(const Element& element, int k0, const Pose& pose) const {
  Pose to_next = Pose::Identity();  // frame k0 to the joint's frame before it moves
  for (int i = k0 + 1; i < static_cast<int>(frames_.size()); ++i) {
    to_next = to_next * frames_[static_cast<std::size_t>(i)].origin;
    if (frames_[static_cast<std::size_t>(i)].joint < 0) continue;
    return revolute(i) && symmetric_about(element, to_next.inverse() * pose, frames_[static_cast<std::size_t>(i)].axis) ? i : 0;
  }
  return 0;
}

Eigen::RowVectorXd MotionBounds::motion_row(int frame, const Extent& own, int relative_to,
                                           std::initializer_list<int> unmoving) const {
  Eigen::RowVectorXd row = Eigen::RowVectorXd::Zero(static_cast<Eigen::Index>(robot_.dof()));
  double reach = own.from_origin();  // from the origin of frame i + 1, for i < frame
  for (int i = frame; i > relative_to; --i) {
    const ChainFrame& chain = frames_[static_cast<std::size_t>(i)];
    if (chain.joint >= 0 && std::find(unmoving.begin(), unmoving.end(), i) == unmoving.end()) {
      const bool prismatic = robot_.joints()[static_cast<std::size_t>(chain.joint)].type == JointType::kPrismatic;
      double arm = 0.0;
      if (i == frame) {
        arm = own.from(chain.axis);
      } else {
        const Eigen::Vector3d next = frames_[static_cast<std::size_t>(i + 1)].origin.translation();
        arm = from_axis(next, chain.axis) + travel(i + 1) + reach;
      }
      row[chain.joint] += prismatic ? chain.axis.norm() : arm;
    }
    if (i < frame) reach += frames_[static_cast<std::size_t>(i + 1)].origin.translation().norm() + travel(i + 1);
  }
  return row;
}

// A pair of a moving element with another moving element, the body or a scene object that
// cannot touch anywhere within the joint limits is left out of every query (docs/collision.md,
// *Pairs apart within the limits*). A pair qualifies when its motion bound `row` involves at
// most two joints and neither shape is a mesh: the box of those joints' ranges is cut into
// cells, each proven free when a lower bound of the pair's distance at the cell's centre
// exceeds the most its elements can move relative to each other within the cell.
bool CollisionWorld::apart_within_limits(CollisionWorkspace& scratch, const Eigen::VectorXd& rest, const CheckedPair& pair,
                                         const Eigen::RowVectorXd& row) const {
  const Data& d = *data_;
  const CheckedPair::Kind kind = pair.kind;
  const int first = pair.first, second = pair.second;
  constexpr std::size_t kMaxJoints = 2;
  constexpr int kMaxCells = 1024;
  constexpr double kMargin = 1e-6;  // below FCL's distance, for its GJK tolerance
  if (!options_.certify_apart_pairs) return false;
  const Element& a = d.moving[static_cast<std::size_t>(first)];
  const Element& b = kind == CheckedPair::Kind::kMoving ? d.moving[static_cast<std::size_t>(second)]
                     : kind == CheckedPair::Kind::kBody ? d.body[static_cast<std::size_t>(second)]
                                                        : d.objects[static_cast<std::size_t>(second)];
  if (a.is_mesh() || b.is_mesh()) return false;
  std::vector<Eigen::Index> joints;
  for (Eigen::Index j = 0; j < row.size(); ++j)
    if (row[j] > 0.0) joints.push_back(j);
  if (joints.size() > kMaxJoints) return false;
  struct Cell {
    Eigen::Vector2d centre, half;
  };
  Cell whole{Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};
  for (std::size_t k = 0; k < joints.size(); ++k) {
    const ChainJoint& joint = robot_.joints()[static_cast<std::size_t>(joints[k])];
    const double lo = joint.continuous() ? -std::numbers::pi : joint.lower;
    const double hi = joint.continuous() ? std::numbers::pi : joint.upper;
    whole.centre[static_cast<Eigen::Index>(k)] = 0.5 * (lo + hi);
    whole.half[static_cast<Eigen::Index>(k)] = 0.5 * (hi - lo);
  }
  auto& ws = *scratch.impl_;
  const Pose fixed_pose = kind == CheckedPair::Kind::kBody ? b.offset
                          : kind == CheckedPair::Kind::kObject ? scene_.objects[static_cast<std::size_t>(second)].pose
                                                               : Pose::Identity();
  fcl::CollisionObjectd* fcl_a = ws.moving[static_cast<std::size_t>(first)].get();
  const fcl::CollisionObjectd* fcl_b = kind == CheckedPair::Kind::kMoving ? ws.moving[static_cast<std::size_t>(second)].get()
                                       : kind == CheckedPair::Kind::kBody ? d.body_fcl[static_cast<std::size_t>(second)].get()
                                                                          : d.object_fcl[static_cast<std::size_t>(second)].get();
  // Best first: the cell whose parent came nearest to touching is tested first, so that a
  // pair that can touch is found in a few cells.
  struct Pending {
    double margin;  // the parent's distance less its reach
    Cell cell;
    bool operator<(const Pending& other) const { return margin > other.margin; }
  };
  std::priority_queue<Pending> cells;
  cells.push({0.0, whole});
  Eigen::VectorXd q = rest;
  for (int tested = 0; !cells.empty(); ++tested) {
    if (tested == kMaxCells) return false;
    const Cell cell = cells.top().cell;
    cells.pop();
    double reach = 0.0;  // how far the elements can move relative to each other within the cell
    std::size_t widest = 0;
    for (std::size_t k = 0; k < joints.size(); ++k) {
      const auto kk = static_cast<Eigen::Index>(k);
      q[joints[k]] = cell.centre[kk];
      reach += row[joints[k]] * cell.half[kk];
      if (row[joints[k]] * cell.half[kk] > row[joints[widest]] * cell.half[static_cast<Eigen::Index>(widest)]) widest = k;
    }
    robot_.forward_kinematics(q, ws.frames);
    const Pose pose_a = ws.frames[static_cast<std::size_t>(a.frame)] * a.offset;
    const Pose pose_b = kind == CheckedPair::Kind::kMoving ? ws.frames[static_cast<std::size_t>(b.frame)] * b.offset : fixed_pose;
    Bound bound_a, bound_b;
    place(a, pose_a, bound_a);
    place(b, pose_b, bound_b);
    double gap = bound_gap(bound_a, bound_b, reach);
    if (gap <= reach && a.round && b.round) gap = std::max(gap, capsule_gap(a, pose_a, b, pose_b));
    if (gap <= reach && (a.round || b.round)) gap = std::max(gap, support_gap(a, bound_a, b, bound_b, reach));
    // FCL's distance only when the bounds cannot tell the shapes apart at all: a cell the
    // bounds leave short of its reach is cheaper to halve.
    if (gap <= 0.0) {
      fcl_a->setTransform(to_fcl(pose_a));
      if (kind == CheckedPair::Kind::kMoving) ws.moving[static_cast<std::size_t>(second)]->setTransform(to_fcl(pose_b));
      gap = separation(*fcl_a, *fcl_b) - kMargin;
      if (gap <= 0.0) return false;  // in contact, or nearly so, at a configuration within the limits
    }
    if (gap > reach) continue;
    Cell low = cell, high = cell;
    const auto w = static_cast<Eigen::Index>(widest);
    low.half[w] = high.half[w] = 0.5 * cell.half[w];
    low.centre[w] -= low.half[w];
    high.centre[w] += high.half[w];
    cells.push({gap - reach, low});
    cells.push({gap - reach, high});
  }
  return true;
}

void CollisionWorld::group_checked_pairs(PairGroups& groups) {
  Data& d = *data_;
  const int tool = static_cast<int>(robot_.tool_frame());
  const MotionBounds bounds(robot_);
  const MotionBounds::Extent held_extent = MotionBounds::extent(d.held, scene_.manipulated.grasp);
  CollisionWorkspace scratch = make_workspace();
  Eigen::VectorXd rest = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(robot_.dof()));
  for (std::size_t j = 0; j < robot_.dof(); ++j)
    rest[static_cast<Eigen::Index>(j)] = std::clamp(0.0, robot_.joints()[j].lower, robot_.joints()[j].upper);
  std::set<std::pair<int, int>> apart_moving, apart_body, apart_object;
  auto record_apart = [&](const Element& a, const Element& b) { apart_names_.emplace_back(a.name, b.name); };
  const int held_own = bounds.own_symmetric_frame(d.held, tool, scene_.manipulated.grasp);
  const Eigen::RowVectorXd held_row = bounds.motion_row(tool, held_extent, 0, {held_own});
  for (std::size_t i = 0; i < d.objects.size(); ++i) groups.add(CheckedPair::Kind::kObject, -1, static_cast<int>(i), held_row);
  for (std::size_t b = 0; b < d.body.size(); ++b) groups.add(CheckedPair::Kind::kBody, -1, static_cast<int>(b), held_row);
  for (std::size_t m = 0; m < d.moving.size(); ++m) {
    const Element& element = d.moving[m];
    const auto mi = static_cast<int>(m);
    const Eigen::RowVectorXd row =
        bounds.motion_row(element.frame, MotionBounds::extent(element, element.offset), 0, {bounds.own_symmetric_frame(element, element.frame, element.offset)});
    for (std::size_t i = 0; i < d.objects.size(); ++i) {
      const auto oi = static_cast<int>(i);
      if (apart_within_limits(scratch, rest, {CheckedPair::Kind::kObject, mi, oi}, row)) {
        apart_object.insert({mi, oi});
        record_apart(element, d.objects[i]);
      } else {
        groups.add(CheckedPair::Kind::kObject, mi, oi, row);
      }
    }
    for (const int b : d.body_partners[m]) {
      if (apart_within_limits(scratch, rest, {CheckedPair::Kind::kBody, mi, b}, row)) {
        apart_body.insert({mi, b});
        record_apart(element, d.body[static_cast<std::size_t>(b)]);
      } else {
        groups.add(CheckedPair::Kind::kBody, mi, b, row);
      }
    }
  }
  for (const int m : d.held_vs_moving) {
    const Element& link = d.moving[static_cast<std::size_t>(m)];
    groups.add(CheckedPair::Kind::kMoving, -1, m,
             bounds.motion_row(tool, held_extent, link.frame, {held_own, bounds.partner_symmetric_frame(link, link.frame, link.offset)}));
  }
  for (const auto& [i, j] : d.moving_pairs) {
    const Element& a = d.moving[static_cast<std::size_t>(i)];
    const Element& b = d.moving[static_cast<std::size_t>(j)];
    const bool b_later = b.frame >= a.frame;
    const Element& later = b_later ? b : a;
    const Element& earlier = b_later ? a : b;
    const Eigen::RowVectorXd row = bounds.motion_row(later.frame, MotionBounds::extent(later, later.offset), earlier.frame,
                                              {bounds.own_symmetric_frame(later, later.frame, later.offset),
                                               bounds.partner_symmetric_frame(earlier, earlier.frame, earlier.offset)});
    if (apart_within_limits(scratch, rest, {CheckedPair::Kind::kMoving, i, j}, row)) {
      apart_moving.insert({i, j});
      record_apart(a, b);
    } else {
      groups.add(CheckedPair::Kind::kMoving, i, j, row);
    }
  }
  // The configuration queries skip the same pairs.
  std::erase_if(d.moving_pairs, [&](const std::pair<int, int>& pair) { return apart_moving.count(pair) > 0; });
  std::erase_if(d.body_pairs, [&](const std::pair<int, int>& pair) { return apart_body.count(pair) > 0; });
  d.body_partners.assign(d.moving.size(), {});
  for (const auto& [i, j] : d.body_pairs) d.body_partners[static_cast<std::size_t>(i)].push_back(j);
  d.object_partners.assign(d.moving.size(), {});
  for (std::size_t m = 0; m < d.moving.size(); ++m)
    for (std::size_t i = 0; i < d.objects.size(); ++i)
      if (!apart_object.count({static_cast<int>(m), static_cast<int>(i)})) d.object_partners[m].push_back(static_cast<int>(i));
}

}  // namespace coactive
