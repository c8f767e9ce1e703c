// The collision world's construction (docs/collision.md): its elements, the pairs it checks
// (allowed links and always-colliding pairs left out), the static bounds, the moving elements'
// frame groups and the static body's clusters. The pairs' motion bounds and the certification
// of pairs apart within the limits are in collision_pairs.cpp; queries in collision_queries.cpp
// and segment checks in collision_segments.cpp, over the parts of collision_parts.h.
#include "collision_parts.h"

namespace coactive {

CollisionWorkspace::CollisionWorkspace(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
CollisionWorkspace::~CollisionWorkspace() = default;
CollisionWorkspace::CollisionWorkspace(CollisionWorkspace&&) noexcept = default;
CollisionWorkspace& CollisionWorkspace::operator=(CollisionWorkspace&&) noexcept = default;
const std::vector<Pose>& CollisionWorkspace::frames() const { return impl_->frames; }
const SegmentCheckCounters& CollisionWorkspace::segment_counters() const { return impl_->counters; }

CollisionWorld::CollisionWorld(const Scene& scene, const RobotModel& robot, const CollisionOptions& options)
    : scene_(scene), robot_(robot), options_(options), data_(std::make_unique<Data>()) {
  add_elements();
  choose_pairs(allowed_link_pairs());
  // Drop pairs that collide in every sampled configuration: nested geometry at a joint.
  drop_always_colliding_pairs();
  place_static_bounds();
  PairGroups groups;
  group_checked_pairs(groups);
  build_frame_groups();
  build_body_clusters();
  finish_pair_groups(groups);
}

/// Scene objects (with their FCL objects in a broad-phase manager), the robot's static and
/// moving collision elements, and the held object.
void CollisionWorld::add_elements() {
  Data& d = *data_;
  d.object_manager = std::make_unique<fcl::DynamicAABBTreeCollisionManagerd>();
  for (std::size_t i = 0; i < scene_.objects.size(); ++i) {
    const SceneObject& object = scene_.objects[i];
    d.objects.push_back(d.make(object.name, "", object.shape, scene_.source, "objects[" + std::to_string(i) + "].shape.file"));
    d.object_bounds.push_back(world_bounds(object.shape, object.pose, d.objects.back().mesh.get()));
    auto fcl_object = std::make_unique<fcl::CollisionObjectd>(d.objects.back().geometry, to_fcl(object.pose));
    fcl_object->computeAABB();
    d.object_fcl.push_back(std::move(fcl_object));
  }
  for (std::size_t i = 0; i < d.objects.size(); ++i) {
    d.object_fcl[i]->setUserData(&d.objects[i]);
    d.object_manager->registerObject(d.object_fcl[i].get());
  }
  d.object_manager->setup();

  for (const LinkCollision& link : robot_.collisions()) {
    Element element = d.make(link.label, link.link, link.shape, robot_.source(),
                             "link '" + link.link + "' collision " + link.label.substr(link.link.size() + 1, link.label.size() - link.link.size() - 2));
    element.frame = link.frame;
    element.offset = link.offset;
    element.group = link.group;
    if (link.frame < 0) {
      auto fcl_object = std::make_unique<fcl::CollisionObjectd>(element.geometry, to_fcl(link.offset));
      fcl_object->computeAABB();
      d.body_fcl.push_back(std::move(fcl_object));
      d.body.push_back(std::move(element));
    } else {
      d.moving.push_back(std::move(element));
    }
  }
  d.held = d.make(scene_.manipulated.name, "", scene_.manipulated.shape, scene_.source, "manipulated.shape.file");

}

/// Links the scene (robot.allowed_collisions) and the robot's SRDF allow to touch, both ways round.
std::set<std::pair<std::string, std::string>> CollisionWorld::allowed_link_pairs() const {
  std::set<std::pair<std::string, std::string>> allowed;
  std::set<std::string> links;
  for (const auto& frame : robot_.frames()) links.insert(frame.link);
  for (const auto& link : robot_.collisions()) links.insert(link.link);
  for (std::size_t i = 0; i < scene_.robot.allowed_collisions.size(); ++i) {
    const auto& [a, b] = scene_.robot.allowed_collisions[i];
    for (const auto& name : {a, b})
      if (!links.count(name))
        throw InputError(scene_.source, "robot.allowed_collisions[" + std::to_string(i) + "]",
                         "no robot link with collision geometry is named '" + name + "'");
    allowed.insert({a, b});
    allowed.insert({b, a});
  }
  for (const auto& [a, b] : robot_.allowed_collisions()) {  // the SRDF's disabled pairs
    allowed.insert({a, b});
    allowed.insert({b, a});
  }

  return allowed;
}

/// The pairs a configuration query may test: moving elements two or more frame groups apart,
/// and moving elements against the static body, unless their links may touch.
void CollisionWorld::choose_pairs(const std::set<std::pair<std::string, std::string>>& allowed) {
  Data& d = *data_;
  const int tool_group = robot_.frames().back().group;
  for (int i = 0; i < static_cast<int>(d.moving.size()); ++i) {
    const Element& a = d.moving[static_cast<std::size_t>(i)];
    if (a.group < tool_group) d.held_vs_moving.push_back(i);
    for (int j = i + 1; j < static_cast<int>(d.moving.size()); ++j) {
      const Element& b = d.moving[static_cast<std::size_t>(j)];
      if (std::abs(a.group - b.group) > 1 && !allowed.count({a.link, b.link})) d.moving_pairs.emplace_back(i, j);
    }
    for (int j = 0; j < static_cast<int>(d.body.size()); ++j) {
      const Element& b = d.body[static_cast<std::size_t>(j)];
      if (std::abs(a.group - b.group) > 1 && !allowed.count({a.link, b.link})) d.body_pairs.emplace_back(i, j);
    }
  }

}

void CollisionWorld::drop_always_colliding_pairs() {
  Data& d = *data_;
  if (options_.always_colliding_samples > 0 && (!d.moving_pairs.empty() || !d.body_pairs.empty())) {
    CollisionWorkspace workspace = make_workspace();
    auto& ws = *workspace.impl_;
    std::vector<int> moving_hits(d.moving_pairs.size(), 0), body_hits(d.body_pairs.size(), 0);
    Rng rng(options_.seed);
    // Sample -1 is the zero configuration (clamped into the limits): pairs in contact there
    // count as always colliding, as in a robot's default collision matrix.
    Eigen::VectorXd zero = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(robot_.dof()));
    for (std::size_t j = 0; j < robot_.dof(); ++j)
      zero[static_cast<Eigen::Index>(j)] = std::clamp(0.0, robot_.joints()[j].lower, robot_.joints()[j].upper);
    const int samples = options_.always_colliding_samples;
    for (int s = -1; s < samples; ++s) {
      robot_.forward_kinematics(s < 0 ? zero : robot_.random_configuration(rng), ws.frames);
      const int weight = s < 0 ? samples : 1;
      for (std::size_t m = 0; m < d.moving.size(); ++m) {
        ws.moving[m]->setTransform(to_fcl(ws.frames[static_cast<std::size_t>(d.moving[m].frame)] * d.moving[m].offset));
        ws.moving[m]->computeAABB();
      }
      for (std::size_t k = 0; k < d.moving_pairs.size(); ++k) {
        const auto [i, j] = d.moving_pairs[k];
        const bool meshes = d.moving[static_cast<std::size_t>(i)].is_mesh() || d.moving[static_cast<std::size_t>(j)].is_mesh();
        if (penetration(*ws.moving[static_cast<std::size_t>(i)], *ws.moving[static_cast<std::size_t>(j)], meshes) >
            options_.contact_tolerance)
          moving_hits[k] += weight;
      }
      for (std::size_t k = 0; k < d.body_pairs.size(); ++k) {
        const auto [i, j] = d.body_pairs[k];
        const bool meshes = d.moving[static_cast<std::size_t>(i)].is_mesh() || d.body[static_cast<std::size_t>(j)].is_mesh();
        if (penetration(*ws.moving[static_cast<std::size_t>(i)], *d.body_fcl[static_cast<std::size_t>(j)], meshes) >
            options_.contact_tolerance)
          body_hits[k] += weight;
      }
    }
    std::vector<std::pair<int, int>> kept;
    for (std::size_t k = 0; k < d.moving_pairs.size(); ++k) {
      const auto [i, j] = d.moving_pairs[k];
      if (moving_hits[k] >= samples)
        always_colliding_names_.emplace_back(d.moving[static_cast<std::size_t>(i)].name, d.moving[static_cast<std::size_t>(j)].name);
      else
        kept.push_back(d.moving_pairs[k]);
    }
    d.moving_pairs = kept;
    kept.clear();
    for (std::size_t k = 0; k < d.body_pairs.size(); ++k) {
      const auto [i, j] = d.body_pairs[k];
      if (body_hits[k] >= samples)
        always_colliding_names_.emplace_back(d.moving[static_cast<std::size_t>(i)].name, d.body[static_cast<std::size_t>(j)].name);
      else
        kept.push_back(d.body_pairs[k]);
    }
    d.body_pairs = kept;
  }
}

/// Each moving element's body partners, and the world bounds of the scene objects and the
/// static body.
void CollisionWorld::place_static_bounds() {
  Data& d = *data_;
  d.body_partners.assign(d.moving.size(), {});
  for (const auto& [i, j] : d.body_pairs) d.body_partners[static_cast<std::size_t>(i)].push_back(j);
  for (std::size_t i = 0; i < d.objects.size(); ++i) {
    d.object_bound.emplace_back();
    place(d.objects[i], scene_.objects[i].pose, d.object_bound.back());
  }
  for (std::size_t b = 0; b < d.body.size(); ++b) {
    d.body_bound.emplace_back();
    place(d.body[b], d.body[b].offset, d.body_bound.back());
    d.body_bounds.lo = b == 0 ? d.body_bound[b].lo : d.body_bounds.lo.cwiseMin(d.body_bound[b].lo);
    d.body_bounds.hi = b == 0 ? d.body_bound[b].hi : d.body_bounds.hi.cwiseMax(d.body_bound[b].hi);
  }

}

/// The moving elements by chain frame, with the box in the frame holding each group.
void CollisionWorld::build_frame_groups() {
  Data& d = *data_;
  std::map<int, std::size_t> group_at_frame;
  d.frame_group_of.assign(d.moving.size(), 0);
  for (std::size_t m = 0; m < d.moving.size(); ++m) {
    const Element& element = d.moving[m];
    const auto [at, inserted] = group_at_frame.try_emplace(element.frame, d.frame_groups.size());
    if (inserted) {
      d.frame_groups.emplace_back();
      d.frame_groups.back().frame = element.frame;
    }
    d.frame_group_of[m] = static_cast<int>(at->second);
    d.frame_groups[at->second].elements.push_back(static_cast<int>(m));
  }
  for (Data::FrameGroup& group : d.frame_groups) {
    Eigen::AlignedBox3d box;
    for (const int m : group.elements) {
      const Element& element = d.moving[static_cast<std::size_t>(m)];
      for (const Eigen::Vector3d& corner : MotionBounds::extent(element, element.offset).corners) box.extend(corner);
    }
    group.centre = box.center();
    group.half = 0.5 * box.sizes();
  }
}

void CollisionWorld::build_body_clusters() {
  Data& d = *data_;
  // Body clusters: halve the body's elements at the median of their centres along the longest
  // side of the centres' box until at most four are left.
  std::vector<int> cluster_of(d.body.size(), 0);
  {
    std::vector<std::vector<int>> pending(1);
    for (std::size_t b = 0; b < d.body.size(); ++b) pending[0].push_back(static_cast<int>(b));
    while (!pending.empty()) {
      std::vector<int> members = std::move(pending.back());
      pending.pop_back();
      if (members.empty()) continue;
      if (members.size() <= 4) {
        Data::BodyCluster cluster{d.body_bound[static_cast<std::size_t>(members[0])].lo, d.body_bound[static_cast<std::size_t>(members[0])].hi};
        for (const int b : members) {
          cluster.lo = cluster.lo.cwiseMin(d.body_bound[static_cast<std::size_t>(b)].lo);
          cluster.hi = cluster.hi.cwiseMax(d.body_bound[static_cast<std::size_t>(b)].hi);
          cluster_of[static_cast<std::size_t>(b)] = static_cast<int>(d.body_clusters.size());
        }
        d.body_clusters.push_back(cluster);
        continue;
      }
      Eigen::AlignedBox3d centres;
      for (const int b : members) centres.extend(d.body_bound[static_cast<std::size_t>(b)].centre);
      Eigen::Index axis = 0;
      centres.sizes().maxCoeff(&axis);
      std::sort(members.begin(), members.end(), [&](int x, int y) {
        const double cx = d.body_bound[static_cast<std::size_t>(x)].centre[axis], cy = d.body_bound[static_cast<std::size_t>(y)].centre[axis];
        return cx < cy || (cx == cy && x < y);
      });
      const auto half = static_cast<std::ptrdiff_t>(members.size() / 2);
      pending.emplace_back(members.begin() + half, members.end());
      pending.emplace_back(members.begin(), members.begin() + half);
    }
  }
  d.body_partners_by_cluster.assign(d.moving.size(), {});
  for (std::size_t m = 0; m < d.moving.size(); ++m) {
    std::map<int, std::vector<int>> by_cluster;
    for (const int b : d.body_partners[m]) by_cluster[cluster_of[static_cast<std::size_t>(b)]].push_back(b);
    for (auto& [cluster, elements] : by_cluster) d.body_partners_by_cluster[m].push_back({cluster, std::move(elements)});
  }
}

/// The moving pairs by frame groups, and every checked pair once in its group of motion bound,
/// with the joints that move each world-anchored group's element.
void CollisionWorld::finish_pair_groups(const PairGroups& groups) {
  Data& d = *data_;
  const auto& frames = robot_.frames();
  const int tool = static_cast<int>(robot_.tool_frame());
  const std::vector<Eigen::RowVectorXd>& rows = groups.rows;
  // In the order of the groups' indices, so that the order of the tests (and of the contacts
  // reported) does not depend on which pairs were left out.
  std::map<std::pair<int, int>, std::vector<std::pair<int, int>>> pairs_of_groups;
  for (const auto& [i, j] : d.moving_pairs)
    pairs_of_groups[{d.frame_group_of[static_cast<std::size_t>(i)], d.frame_group_of[static_cast<std::size_t>(j)]}].emplace_back(i, j);
  for (auto& [groups, pairs] : pairs_of_groups) d.group_pairs.push_back({groups.first, groups.second, std::move(pairs)});
  d.group_motion.resize(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(robot_.dof()));
  d.group_anchor.resize(rows.size());
  for (std::size_t g = 0; g < rows.size(); ++g) {
    Data::WorldAnchor& anchor = d.group_anchor[g];
    std::tie(anchor.anchored, anchor.element) = groups.group_element[g];
    if (anchor.anchored) {
      const int top = anchor.element < 0 ? tool : d.moving[static_cast<std::size_t>(anchor.element)].frame;
      for (int i = top; i > 0; --i) {
        const ChainFrame& chain = frames[static_cast<std::size_t>(i)];
        if (chain.joint < 0 || rows[g][chain.joint] <= 0.0) continue;
        const bool prismatic = robot_.joints()[static_cast<std::size_t>(chain.joint)].type == JointType::kPrismatic;
        anchor.levers.push_back({i, chain.joint, rows[g][chain.joint], prismatic, chain.axis.normalized()});
      }
    }
    d.group_motion.row(static_cast<Eigen::Index>(g)) = rows[g];
    d.group_begin.push_back(d.checked_pairs.size());
    d.checked_pairs.insert(d.checked_pairs.end(), groups.grouped[g].begin(), groups.grouped[g].end());
  }
  d.group_begin.push_back(d.checked_pairs.size());
  for (CheckedPair& pair : d.checked_pairs) {
    const Element& first = pair.first < 0 ? d.held : d.moving[static_cast<std::size_t>(pair.first)];
    const Element& second = pair.kind == CheckedPair::Kind::kObject ? d.objects[static_cast<std::size_t>(pair.second)]
                            : pair.kind == CheckedPair::Kind::kBody ? d.body[static_cast<std::size_t>(pair.second)]
                                                                     : d.moving[static_cast<std::size_t>(pair.second)];
    pair.boxes = !first.is_mesh() && !second.is_mesh() && std::holds_alternative<Box>(first.shape) &&
                 std::holds_alternative<Box>(second.shape);
  }
}

CollisionWorld::~CollisionWorld() = default;

CollisionWorkspace CollisionWorld::make_workspace() const {
  // FCL's CollisionObject constructor writes the geometry's local bounds. Primitives are cheap:
  // each workspace gets its own copy. Meshes are shared; their objects are built under a lock
  // (the bounds written are the values already there).
  static std::mutex mesh_mutex;
  auto own = [&](const Element& element) {
    if (!element.is_mesh()) return std::make_unique<fcl::CollisionObjectd>(make_fcl_geometry(element.shape));
    const std::lock_guard<std::mutex> lock(mesh_mutex);
    return std::make_unique<fcl::CollisionObjectd>(element.geometry);
  };
  auto impl = std::make_unique<CollisionWorkspace::Impl>();
  for (const Element& element : data_->moving) impl->moving.push_back(own(element));
  impl->held = own(data_->held);
  impl->poses.resize(data_->moving.size(), Pose::Identity());
  impl->bounds.resize(data_->moving.size());
  impl->placed.resize(data_->moving.size(), 0);
  impl->bounded.resize(data_->moving.size(), 0);
  impl->group_boxes.resize(data_->frame_groups.size());
  impl->object_near.resize(data_->frame_groups.size() * data_->objects.size(), 0);
  return CollisionWorkspace(std::move(impl));
}

const Eigen::AlignedBox3d& CollisionWorld::object_bounds(std::size_t index) const {
  return data_->object_bounds.at(index);
}

}  // namespace coactive
