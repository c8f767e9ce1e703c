// Segment checks (docs/collision.md, *Certified segment checks*): a straight joint-space
// segment proven free by halving it until every checked pair's clearance exceeds how far its
// elements can move within the stretch, or sampled at a fixed joint step.
#include "collision_parts.h"

namespace coactive {

namespace {

/// Moves `from`'s contents into `to` by swapping when their sizes match, else copies.
template <typename T>
void take(std::vector<T>& to, std::vector<T>& from) {
  if (to.size() == from.size())
    std::swap(to, from);
  else
    to = from;
}

}  // namespace

/// One call of segment_is_valid: the world's data, the workspace's nodes (the configurations
/// tested on the segment, with lower bounds of their pairs' distances) and the check's steps.
struct CollisionWorld::SegmentCheck {
  using Node = CollisionWorkspace::Impl::SegmentNode;

  const CollisionWorld& world;
  const Data& d;
  CollisionWorkspace& workspace;
  CollisionWorkspace::Impl& ws;
  double max_joint_step;
  double max_relative_motion;
  std::size_t pair_count = d.checked_pairs.size();
  std::size_t group_count = d.group_begin.size() - 1;

  // A pair's two elements, their bounds and poses at a node.
  const Bound& first_bound(const Node& node, const CheckedPair& pair) const {
    return pair.first < 0 ? node.held_bound : node.bounds[static_cast<std::size_t>(pair.first)];
  }
  const Bound& second_bound(const Node& node, const CheckedPair& pair) const {
    switch (pair.kind) {
      case CheckedPair::Kind::kObject: return d.object_bound[static_cast<std::size_t>(pair.second)];
      case CheckedPair::Kind::kBody: return d.body_bound[static_cast<std::size_t>(pair.second)];
      case CheckedPair::Kind::kMoving: break;
    }
    return node.bounds[static_cast<std::size_t>(pair.second)];
  }
  const Element& first_element(const CheckedPair& pair) const {
    return pair.first < 0 ? d.held : d.moving[static_cast<std::size_t>(pair.first)];
  }
  const Element& second_element(const CheckedPair& pair) const {
    switch (pair.kind) {
      case CheckedPair::Kind::kObject: return d.objects[static_cast<std::size_t>(pair.second)];
      case CheckedPair::Kind::kBody: return d.body[static_cast<std::size_t>(pair.second)];
      case CheckedPair::Kind::kMoving: break;
    }
    return d.moving[static_cast<std::size_t>(pair.second)];
  }
  const Pose& first_pose(const Node& node, const CheckedPair& pair) const {
    return pair.first < 0 ? node.held_pose : node.poses[static_cast<std::size_t>(pair.first)];
  }
  const Pose& second_pose(const Node& node, const CheckedPair& pair) const {
    switch (pair.kind) {
      case CheckedPair::Kind::kObject:
        return world.scene_.objects[static_cast<std::size_t>(pair.second)].pose;
      case CheckedPair::Kind::kBody: return d.body[static_cast<std::size_t>(pair.second)].offset;
      case CheckedPair::Kind::kMoving: break;
    }
    return node.poses[static_cast<std::size_t>(pair.second)];
  }

  // Tests q and records, when valid, its poses and bounds in `slot`, with `pairs` clearances
  // (all checked pairs at a segment's ends, the active ones in between) not yet measured.
  bool evaluate(std::size_t slot, const Eigen::VectorXd& q, std::size_t pairs, bool segment_end) {
    ++ws.counters.configurations;
    if (!world.is_valid(q, workspace)) return false;
    // The query placed only the elements it needed; the clearances need every one.
    for (std::size_t m = 0; m < d.moving.size(); ++m) ws.bound_of(d.moving, m);
    if (ws.nodes.size() <= slot) ws.nodes.resize(slot + 1);
    Node& node = ws.nodes[slot];
    node.q = q;
    // The query's poses and bounds are taken over (the next query writes an entry before it
    // reads it, so the node's old ones can go there).
    take(node.poses, ws.poses);
    take(node.bounds, ws.bounds);
    node.held_pose = ws.held_pose;
    node.held_bound = ws.held_bound;
    if (segment_end) node.frames = ws.frames;
    if (segment_end) {
      // A segment end: `measure` sets the clearances and levels of a group before they are read.
      node.clearance.resize(pairs);
      node.level.resize(pairs);
    } else {
      node.clearance.assign(pairs, 0.0);
      node.level.assign(pairs, -1);
    }
    node.group_clearance.assign(group_count, 0.0);
    node.group_measured.assign(group_count, 0);
    return true;
  }

  double sphere_gap(const Node& node, const CheckedPair& pair) const {
    const Bound& a = first_bound(node, pair);
    const Bound& b = second_bound(node, pair);
    return std::max((a.centre - b.centre).norm() - a.radius - b.radius, 0.0);
  }

  // The gaps between the bounding spheres of every pair at a segment end `slot`, and their
  // least per group.
  void measure(std::size_t slot) {
    Node& node = ws.nodes[slot];
    for (std::size_t g = 0; g < group_count; ++g) {
      double least = std::numeric_limits<double>::infinity();
      for (std::size_t p = d.group_begin[g]; p < d.group_begin[g + 1]; ++p) {
        node.clearance[p] = sphere_gap(node, d.checked_pairs[p]);
        node.level[p] = 0;
        least = std::min(least, node.clearance[p]);
      }
      node.group_clearance[g] = least;
      node.group_measured[g] = 1;
    }
  }

  // Raises the clearance of pair p at `node` (entry k of its arrays) by one level: the bounding
  // spheres' gap, the oriented boxes' and capsules' gaps, the exact projections of cylinders
  // and spheres (support_gap), then FCL's distance.
  void refine(Node& node, std::size_t k, std::size_t p) {
    const CheckedPair& pair = d.checked_pairs[p];
    double& clearance = node.clearance[k];
    signed char& level = node.level[k];
    const Element& ea = first_element(pair);
    const Element& eb = second_element(pair);
    if (level < 0) {
      level = 0;
      clearance = std::max(clearance, sphere_gap(node, pair));
      return;
    }
    if (level == 0) {
      // Pairs without a round shape skip level 2 (their boxes are exact or hold a mesh).
      level = ea.round || eb.round ? 1 : 2;
      double gap = bound_gap(first_bound(node, pair), second_bound(node, pair));
      // Two boxes that no axis of the separating axis test separates by more than about 1 nm
      // (less for the skipped near-parallel edge axes) are in contact or nearly so: FCL's
      // distance could not certify a stretch, which is sampled instead.
      if (pair.boxes && gap <= 0.0) level = 3;
      if (ea.round && eb.round) gap = std::max(gap, capsule_gap(ea, first_pose(node, pair), eb, second_pose(node, pair)));
      clearance = std::max(clearance, gap);
      return;
    }
    if (level == 1) {
      level = 2;
      clearance = std::max(clearance, support_gap(ea, first_bound(node, pair), eb, second_bound(node, pair)));
      return;
    }
    level = 3;
    clearance = std::max(clearance, fcl_clearance(node, pair));
  }

  // FCL's distance of the pair at `node`, less 1 um, which covers its GJK tolerance.
  double fcl_clearance(const Node& node, const CheckedPair& pair) {
    ++ws.counters.distance_queries;
    fcl::CollisionObjectd* first = nullptr;
    if (pair.first < 0) {
      ws.held->setTransform(to_fcl(node.held_pose));
      first = ws.held.get();
    } else {
      first = ws.moving[static_cast<std::size_t>(pair.first)].get();
      first->setTransform(to_fcl(node.poses[static_cast<std::size_t>(pair.first)]));
    }
    const fcl::CollisionObjectd* second = nullptr;
    switch (pair.kind) {
      case CheckedPair::Kind::kObject: second = d.object_fcl[static_cast<std::size_t>(pair.second)].get(); break;
      case CheckedPair::Kind::kBody: second = d.body_fcl[static_cast<std::size_t>(pair.second)].get(); break;
      case CheckedPair::Kind::kMoving: {
        fcl::CollisionObjectd* other = ws.moving[static_cast<std::size_t>(pair.second)].get();
        other->setTransform(to_fcl(node.poses[static_cast<std::size_t>(pair.second)]));
        second = other;
        break;
      }
    }
    constexpr double kMargin = 1e-6;
    return separation(*first, *second) - kMargin;
  }

  // Raises the clearances of entry k (pair p) at nodes x and y until they add up to more than
  // `moved`; false when FCL's distances at both ends are not enough.
  bool certify(Node& x, Node& y, std::size_t kx, std::size_t ky, std::size_t p, double moved) {
    while (x.clearance[kx] + y.clearance[ky] <= moved) {
      const int level = std::min(x.level[kx], y.level[ky]);
      if (level == 3) return false;
      if (x.level[kx] == level) refine(x, kx, p);
      if (y.level[ky] == level) refine(y, ky, p);
    }
    return true;
  }

  // The segment's ends in slots 0 and 1, all pairs, measured group by group when needed; the
  // start is kept from the last segment when it ended there. False when an end is invalid.
  bool place_ends(const Eigen::VectorXd& from, const Eigen::VectorXd& to) {
    const bool from_kept =
        ws.last_end_kept && ws.nodes.size() > 1 && ws.nodes[1].q.size() == from.size() && ws.nodes[1].q == from;
    ws.last_end_kept = false;
    if (from_kept)
      std::swap(ws.nodes[0], ws.nodes[1]);
    else if (!evaluate(0, from, pair_count, true))
      return false;
    return evaluate(1, to, pair_count, true);
  }

  // For a group of one element against the world, a bound that uses the configurations at the
  // ends: along the segment, the element's distance from the axis of joint j stays within the
  // distal joints' motion bound of its values at the ends, so each joint's factor is at most
  // the mean of the two distances (bounding sphere: centre's distance plus radius) plus half
  // the distal motion, and never above the row's entry (docs/collision.md, *Motion bounds*).
  double anchored_motion(const Data::WorldAnchor& anchor, const Eigen::VectorXd& step) const {
    const Node& a = ws.nodes[0];
    const Node& b = ws.nodes[1];
    const Bound& at_a = anchor.element < 0 ? a.held_bound : a.bounds[static_cast<std::size_t>(anchor.element)];
    const Bound& at_b = anchor.element < 0 ? b.held_bound : b.bounds[static_cast<std::size_t>(anchor.element)];
    auto from_axis_at = [](const Node& node, const Data::Lever& lever, const Bound& bound) {
      const Pose& frame = node.frames[static_cast<std::size_t>(lever.frame)];
      const Eigen::Vector3d u = frame.linear() * lever.axis;
      const Eigen::Vector3d r = bound.centre - frame.translation();
      return (r - r.dot(u) * u).norm() + bound.radius;
    };
    double moved = 0.0, distal = 0.0;  // distal: the motion bound of the joints after the current one
    for (const Data::Lever& lever : anchor.levers) {
      const double dq = step[lever.joint];
      if (dq == 0.0) continue;
      double factor = lever.reach;
      if (!lever.prismatic) {
        const double ra = from_axis_at(a, lever, at_a), rb = from_axis_at(b, lever, at_b);
        factor = std::min({lever.reach, 0.5 * (ra + rb + distal), ra + distal, rb + distal});
      }
      moved += dq * factor;
      distal += dq * lever.reach;
    }
    return moved;
  }

  // Pairs certified over the whole segment are certified over every part of it (the clearances
  // in between are at least those at the ends less the motion since): only the others, the
  // active pairs, are followed into the halves. Fills ws.active with them and ws.active_motion
  // with their motion bounds over the segment (`step`: the joints' steps over it).
  void find_active_pairs(const Eigen::VectorXd& step, double joint_step) {
    const Eigen::VectorXd motion = d.group_motion * step;
    auto& active = ws.active;                // pair indices
    auto& active_motion = ws.active_motion;  // their motion bound over the whole segment
    active.clear();
    active_motion.clear();
    for (std::size_t g = 0; g < group_count; ++g) {
      double moved = motion[static_cast<Eigen::Index>(g)];
      Node& a = ws.nodes[0];
      Node& b = ws.nodes[1];
      // A pair that cannot move relative to itself keeps the distance it has at the (valid) ends;
      // one moving no more than the resolutions allow needs no certificate either.
      if (moved <= 0.0 || (joint_step <= max_joint_step && moved <= max_relative_motion)) continue;
      if (a.group_clearance[g] + b.group_clearance[g] > moved) continue;
      if (d.group_anchor[g].anchored) {
        moved = std::min(moved, anchored_motion(d.group_anchor[g], step));
        if (joint_step <= max_joint_step && moved <= max_relative_motion) continue;
        if (a.group_clearance[g] + b.group_clearance[g] > moved) continue;
      }
      if (!a.group_measured[g]) measure(0);
      if (!b.group_measured[g]) measure(1);
      if (a.group_clearance[g] + b.group_clearance[g] > moved) continue;
      for (std::size_t p = d.group_begin[g]; p < d.group_begin[g + 1]; ++p) {
        if (certify(a, b, p, p, p, moved)) continue;
        active.push_back(p);
        active_motion.push_back(moved);
      }
    }
  }

  // Slots 2 and 3: the ends' poses and bounds with the clearances of the active pairs only.
  void copy_active_ends() {
    const std::size_t count = ws.active.size();
    for (std::size_t end = 0; end < 2; ++end) {
      if (ws.nodes.size() <= 2 + end) ws.nodes.resize(3 + end);
      Node& full = ws.nodes[end];
      Node& view = ws.nodes[2 + end];
      view.q = full.q;
      // The start's node is not needed again (the end's is kept for the next segment).
      if (end == 0) {
        std::swap(view.poses, full.poses);
        std::swap(view.bounds, full.bounds);
      } else {
        view.poses = full.poses;
        view.bounds = full.bounds;
      }
      view.held_pose = full.held_pose;
      view.held_bound = full.held_bound;
      view.clearance.resize(count);
      view.level.resize(count);
      for (std::size_t k = 0; k < count; ++k) {
        view.clearance[k] = full.clearance[ws.active[k]];
        view.level[k] = full.level[ws.active[k]];
      }
    }
  }

  // Halving over the active pairs, from the ends in slots 2 and 3; the halves' configurations
  // go to slots 4 on. False when one of them is invalid.
  bool halve(double joint_step) {
    const auto& active = ws.active;
    const auto& active_motion = ws.active_motion;
    const std::size_t count = active.size();
    std::size_t next_slot = 4;
    ws.stack.assign(1, {2, 3, 1.0});
    while (!ws.stack.empty()) {
      const auto [a, b, scale] = ws.stack.back();
      ws.stack.pop_back();
      bool split = false;
      const bool joint_fine = joint_step * scale <= max_joint_step;
      for (std::size_t k = 0; k < count && !split; ++k) {
        const double moved = scale * active_motion[k];
        if (joint_fine && moved <= max_relative_motion) continue;  // sampled densely enough
        split = !certify(ws.nodes[a], ws.nodes[b], k, k, active[k], moved);
      }
      if (!split) continue;
      const std::size_t middle = next_slot++;
      if (!evaluate(middle, 0.5 * (ws.nodes[a].q + ws.nodes[b].q), count, false)) return false;
      // The middle inherits the larger of its neighbours' clearances less half the motion.
      Node& m = ws.nodes[middle];
      const Node& left = ws.nodes[a];
      const Node& right = ws.nodes[b];
      for (std::size_t k = 0; k < count; ++k)
        m.clearance[k] =
            std::max(std::max(left.clearance[k], right.clearance[k]) - 0.5 * scale * active_motion[k], 0.0);
      ws.stack.push_back({middle, b, 0.5 * scale});
      ws.stack.push_back({a, middle, 0.5 * scale});
    }
    return true;
  }
};

bool CollisionWorld::segment_is_valid(const Eigen::VectorXd& from, const Eigen::VectorXd& to, double max_joint_step,
                                      double max_relative_motion, CollisionWorkspace& workspace) const {
  if (!(max_joint_step > 0.0) || !(max_relative_motion > 0.0))
    throw std::invalid_argument("CollisionWorld::segment_is_valid: resolutions must be positive");
  SegmentCheck check{*this, *data_, workspace, *workspace.impl_, max_joint_step, max_relative_motion};
  auto& ws = check.ws;
  ++ws.counters.segments;
  if (!check.place_ends(from, to)) return false;
  const Eigen::VectorXd step = (ws.nodes[1].q - ws.nodes[0].q).cwiseAbs();
  const double joint_step = step.size() == 0 ? 0.0 : step.maxCoeff();
  check.find_active_pairs(step, joint_step);
  if (ws.active.empty()) {
    ws.last_end_kept = true;
    return true;
  }
  check.copy_active_ends();
  if (!check.halve(joint_step)) return false;
  ws.last_end_kept = true;
  return true;
}

}  // namespace coactive
