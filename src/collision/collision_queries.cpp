// The collision world's queries (docs/collision.md): a configuration's validity (its frame
// groups' boxes first, then the elements' bounds, then FCL), contacts, the held object's
// distances to the scene and clearances.
#include "collision_parts.h"

namespace coactive {

namespace {

struct SceneQuery {
  const Element* probe;
  double tolerance;
  std::vector<Contact>* contacts;
  bool hit = false;
};

bool scene_callback(fcl::CollisionObjectd* a, fcl::CollisionObjectd* b, void* data) {
  auto& query = *static_cast<SceneQuery*>(data);
  // The registered scene object carries its Element as user data; the probe carries none.
  fcl::CollisionObjectd* object = a->getUserData() ? a : b;
  fcl::CollisionObjectd* probe = object == a ? b : a;
  const auto* element = static_cast<const Element*>(object->getUserData());
  const double depth = penetration(*probe, *object, element->is_mesh() || query.probe->is_mesh());
  if (depth > query.tolerance) {
    query.hit = true;
    if (query.contacts) query.contacts->push_back({query.probe->name, element->name, depth});
    return query.contacts == nullptr;  // stop at the first contact unless all are wanted
  }
  return false;
}

}  // namespace

/// One configuration query (check): the world's data, the workspace's poses, bounds and FCL
/// objects, and the contacts found. Bounds first: each frame group's box, then an element's own
/// bound only when its group's box meets something; an FCL object gets its transform only when
/// one of its pairs needs FCL.
struct CollisionWorld::ConfigurationCheck {
  const CollisionWorld& world;
  const Data& d;
  CollisionWorkspace::Impl& ws;
  std::vector<Contact>* contacts;
  double tol = world.options_.contact_tolerance;
  // The frame boxes and body clusters only skip pairs whose own bounds cannot overlap; with
  // the bounding-volume tests off (the reference) every pair is tested on its own bounds.
  bool prefilter = world.options_.bounding_volume_tests;
  bool hit = false;

  bool done() const { return hit && contacts == nullptr; }
  const Bound& bound_of(std::size_t m) { return ws.bound_of(d.moving, m); }
  template <typename A, typename B>
  bool boxes_meet(const A& a, const B& b) const {
    return !prefilter || (a.lo[0] <= b.hi[0] && b.lo[0] <= a.hi[0] && a.lo[1] <= b.hi[1] && b.lo[1] <= a.hi[1] &&
                          a.lo[2] <= b.hi[2] && b.lo[2] <= a.hi[2]);
  }
  const fcl::CollisionObjectd& moving_fcl(std::size_t m) {
    if (!ws.placed[m]) {
      ws.moving[m]->setTransform(to_fcl(ws.poses[m]));
      ws.placed[m] = 1;
    }
    return *ws.moving[m];
  }
  const fcl::CollisionObjectd& held_fcl() {
    if (!ws.held_placed) {
      ws.held->setTransform(to_fcl(ws.held_pose));
      ws.held_placed = true;
    }
    return *ws.held;
  }
  auto held_object() {
    return [this]() -> const fcl::CollisionObjectd& { return held_fcl(); };
  }
  auto moving_object(std::size_t m) {
    return [this, m]() -> const fcl::CollisionObjectd& { return moving_fcl(m); };
  }
  static auto fixed(const fcl::CollisionObjectd& object) {
    return [&object]() -> const fcl::CollisionObjectd& { return object; };
  }

  // The bounds decide most pairs; FCL's narrow phase runs only for those they cannot.
  template <typename FclA, typename FclB>
  void pair(const Bound& ba, const Element& ea, const Bound& bb, const Element& eb, FclA&& fcl_a, FclB&& fcl_b) {
    if (!overlap(ba, bb)) return;
    if (world.options_.bounding_volume_tests &&
        (apart(ba, bb) || ((ea.round || eb.round) && support_gap(ea, ba, eb, bb, 1e-6) > 1e-6)))
      return;
    const double depth = penetration(fcl_a(), fcl_b(), ea.is_mesh() || eb.is_mesh());
    if (depth > tol) {
      hit = true;
      if (contacts) contacts->push_back({ea.name, eb.name, depth});
    }
  }

  // The frame groups' boxes and the held object's bound at the workspace's frames; the moving
  // elements' bounds and FCL transforms not yet computed.
  void place_group_boxes() {
    for (std::size_t g = 0; g < d.frame_groups.size(); ++g) {
      const Data::FrameGroup& group = d.frame_groups[g];
      const Pose& frame = ws.frames[static_cast<std::size_t>(group.frame)];
      const Eigen::Vector3d centre = frame * group.centre;
      const Eigen::Vector3d extent = frame.linear().cwiseAbs() * group.half;
      ws.group_boxes[g] = {centre - extent, centre + extent};
    }
    std::fill(ws.bounded.begin(), ws.bounded.end(), 0);
    std::fill(ws.placed.begin(), ws.placed.end(), 0);
    ws.held_pose = world.held_pose(ws.frames.back());
    place(d.held, ws.held_pose, ws.held_bound);
    ws.held_placed = false;
  }

  void held_against_objects() {
    for (std::size_t i = 0; i < d.objects.size() && !done(); ++i)
      pair(ws.held_bound, d.held, d.object_bound[i], d.objects[i], held_object(), fixed(*d.object_fcl[i]));
  }

  // Which scene objects each frame group's box meets, then each moving element against those.
  void moving_against_objects() {
    const std::size_t object_count = d.objects.size();
    for (std::size_t g = 0; g < d.frame_groups.size(); ++g)
      for (std::size_t i = 0; i < object_count; ++i)
        ws.object_near[g * object_count + i] = boxes_meet(ws.group_boxes[g], d.object_bound[i]) ? 1 : 0;
    for (std::size_t m = 0; m < d.moving.size() && !done(); ++m) {
      const char* near = ws.object_near.data() + static_cast<std::size_t>(d.frame_group_of[m]) * object_count;
      for (const int i : d.object_partners[m]) {
        if (done()) break;
        const auto k = static_cast<std::size_t>(i);
        if (!near[k]) continue;
        pair(bound_of(m), d.moving[m], d.object_bound[k], d.objects[k], moving_object(m), fixed(*d.object_fcl[k]));
      }
    }
  }

  void held_against_body() {
    if (!d.body.empty() && overlap(ws.held_bound, d.body_bounds))
      for (std::size_t b = 0; b < d.body.size() && !done(); ++b)
        pair(ws.held_bound, d.held, d.body_bound[b], d.body[b], held_object(), fixed(*d.body_fcl[b]));
  }

  void held_against_moving() {
    for (const int m : d.held_vs_moving) {
      if (done()) break;
      const auto k = static_cast<std::size_t>(m);
      if (!boxes_meet(ws.held_bound, ws.group_boxes[static_cast<std::size_t>(d.frame_group_of[k])])) continue;
      pair(ws.held_bound, d.held, bound_of(k), d.moving[k], held_object(), moving_object(k));
    }
  }

  // The moving pairs by frame group pair, skipped together when the groups' boxes are apart.
  void moving_against_moving() {
    for (const Data::GroupPairs& group : d.group_pairs) {
      if (done()) break;
      if (!boxes_meet(ws.group_boxes[static_cast<std::size_t>(group.first)],
                      ws.group_boxes[static_cast<std::size_t>(group.second)]))
        continue;
      for (const auto& [i, j] : group.pairs) {
        if (done()) break;
        const auto a = static_cast<std::size_t>(i), b = static_cast<std::size_t>(j);
        pair(bound_of(a), d.moving[a], bound_of(b), d.moving[b], moving_object(a), moving_object(b));
      }
    }
  }

  // Each moving element against the static body, cluster by cluster.
  void moving_against_body() {
    for (std::size_t i = 0; i < d.moving.size() && !done(); ++i) {
      if (d.body_partners[i].empty() ||
          !boxes_meet(ws.group_boxes[static_cast<std::size_t>(d.frame_group_of[i])], d.body_bounds) ||
          !overlap(bound_of(i), d.body_bounds))
        continue;
      for (const Data::ClusterPartners& partners : d.body_partners_by_cluster[i]) {
        if (done()) break;
        if (!boxes_meet(ws.bounds[i], d.body_clusters[static_cast<std::size_t>(partners.cluster)])) continue;
        for (const int j : partners.elements) {
          if (done()) break;
          const auto b = static_cast<std::size_t>(j);
          pair(ws.bounds[i], d.moving[i], d.body_bound[b], d.body[b], moving_object(i), fixed(*d.body_fcl[b]));
        }
      }
    }
  }
};

bool CollisionWorld::check(const Eigen::VectorXd& q, CollisionWorkspace& workspace, std::vector<Contact>* contacts,
                           bool frames_ready) const {
  auto& ws = *workspace.impl_;
  if (!frames_ready) robot_.forward_kinematics(q, ws.frames);
  ConfigurationCheck query{*this, *data_, ws, contacts};
  query.place_group_boxes();
  // The held object, then each moving element, against the scene objects; the held object
  // against the static body and the moving elements; the moving elements against each other
  // and the static body.
  query.held_against_objects();
  query.moving_against_objects();
  query.held_against_body();
  query.held_against_moving();
  query.moving_against_moving();
  query.moving_against_body();
  return query.hit;
}

bool CollisionWorld::is_valid(const Eigen::VectorXd& q, CollisionWorkspace& workspace) const {
  return robot_.within_limits(q) && !check(q, workspace, nullptr);
}

const std::vector<Pose>& CollisionWorld::compute_frames(const Eigen::VectorXd& q, CollisionWorkspace& workspace) const {
  robot_.forward_kinematics(q, workspace.impl_->frames);
  return workspace.impl_->frames;
}

bool CollisionWorld::is_valid_with_frames(const Eigen::VectorXd& q, CollisionWorkspace& workspace) const {
  return robot_.within_limits(q) && !check(q, workspace, nullptr, true);
}

std::vector<Contact> CollisionWorld::contacts(const Eigen::VectorXd& q, CollisionWorkspace& workspace) const {
  std::vector<Contact> found;
  check(q, workspace, &found);
  return found;
}

std::vector<Contact> CollisionWorld::body_contacts() const {
  std::vector<Contact> found;
  for (std::size_t b = 0; b < data_->body.size(); ++b) {
    SceneQuery query{&data_->body[b], options_.contact_tolerance, &found};
    data_->object_manager->collide(data_->body_fcl[b].get(), &query, scene_callback);
  }
  return found;
}

std::vector<Contact> CollisionWorld::held_object_contacts(const Pose& pose, CollisionWorkspace& workspace) const {
  auto& ws = *workspace.impl_;
  ws.held->setTransform(to_fcl(pose));
  ws.held->computeAABB();
  std::vector<Contact> found;
  SceneQuery query{&data_->held, options_.contact_tolerance, &found};
  data_->object_manager->collide(ws.held.get(), &query, scene_callback);
  return found;
}

std::vector<ObjectDistance> CollisionWorld::object_distances(const Pose& pose, CollisionWorkspace& workspace,
                                                             const std::vector<bool>* wanted) const {
  const Data& d = *data_;
  auto& ws = *workspace.impl_;
  ws.held->setTransform(to_fcl(pose));
  ws.held->computeAABB();
  const Eigen::AlignedBox3d held = world_bounds(d.held.shape, pose, d.held.mesh.get());
  std::vector<ObjectDistance> out;
  out.reserve(d.objects.size());
  for (std::size_t i = 0; i < d.objects.size(); ++i) {
    if (wanted && !(*wanted)[i]) continue;
    const fcl::DistanceResultd result = pair_distance(*ws.held, *d.object_fcl[i], d.held.is_mesh() || d.objects[i].is_mesh());
    ObjectDistance entry;
    entry.object = i;
    entry.distance = result.min_distance;
    entry.on_held = result.nearest_points[0];
    entry.on_object = result.nearest_points[1];
    const Eigen::AlignedBox3d& other = d.object_bounds[i];
    const bool xy_overlap = held.min().x() < other.max().x() && held.max().x() > other.min().x() &&
                            held.min().y() < other.max().y() && held.max().y() > other.min().y();
    entry.below = xy_overlap && other.max().z() <= held.min().z() + options_.contact_tolerance;
    out.push_back(entry);
  }
  return out;
}

Clearance CollisionWorld::clearance(const Pose& pose, CollisionWorkspace& workspace,
                                    const std::vector<ObjectDistance>* known) const {
  const Data& d = *data_;
  auto& ws = *workspace.impl_;
  ws.held->setTransform(to_fcl(pose));
  ws.held->computeAABB();
  const Eigen::AlignedBox3d held = world_bounds(d.held.shape, pose, d.held.mesh.get());
  const double tol = options_.contact_tolerance;
  auto distance_to = [&](std::size_t i) {
    if (known)
      for (const ObjectDistance& entry : *known)
        if (entry.object == i) return entry.distance;
    return pair_distance(*ws.held, *d.object_fcl[i], d.held.is_mesh() || d.objects[i].is_mesh()).min_distance;
  };
  Clearance out;
  for (std::size_t i = 0; i < d.objects.size(); ++i) {
    if (!scene_.objects[i].surface) continue;
    const Eigen::AlignedBox3d& surface = d.object_bounds[i];
    const bool xy_overlap = held.min().x() < surface.max().x() && held.max().x() > surface.min().x() &&
                            held.min().y() < surface.max().y() && held.max().y() > surface.min().y();
    if (xy_overlap && surface.max().z() <= held.min().z() + tol) {
      const double gap = held.min().z() - surface.max().z();
      if (gap < out.vertical) {
        out.vertical = gap;
        out.vertical_surface = i;
      }
    } else if (surface.max().z() > held.min().z() + tol && surface.min().z() < held.max().z() - tol) {
      const double gap = distance_to(i);
      if (gap < out.horizontal) {
        out.horizontal = gap;
        out.horizontal_surface = i;
      }
    }
  }
  if (scene_.table) out.table = distance_to(*scene_.find_object(*scene_.table));
  return out;
}

std::pair<double, Contact> CollisionWorld::arm_clearance(const Eigen::VectorXd& q, CollisionWorkspace& workspace) const {
  const Data& d = *data_;
  auto& ws = *workspace.impl_;
  robot_.forward_kinematics(q, ws.frames);
  std::pair<double, Contact> best{std::numeric_limits<double>::infinity(), {}};
  auto measure = [&](fcl::CollisionObjectd& probe, const Element& element) {
    for (std::size_t i = 0; i < d.objects.size(); ++i) {
      const fcl::DistanceResultd result = pair_distance(probe, *d.object_fcl[i], element.is_mesh() || d.objects[i].is_mesh());
      if (result.min_distance < best.first) best = {result.min_distance, {element.name, d.objects[i].name, 0.0}};
    }
  };
  for (std::size_t m = 0; m < d.moving.size(); ++m) {
    ws.moving[m]->setTransform(to_fcl(ws.frames[static_cast<std::size_t>(d.moving[m].frame)] * d.moving[m].offset));
    ws.moving[m]->computeAABB();
    measure(*ws.moving[m], d.moving[m]);
  }
  ws.held->setTransform(to_fcl(held_pose(ws.frames.back())));
  ws.held->computeAABB();
  measure(*ws.held, d.held);
  return best;
}


}  // namespace coactive
