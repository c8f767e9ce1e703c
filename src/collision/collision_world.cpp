#include "coactive/collision/collision_world.h"

#include <algorithm>
#include <initializer_list>
#include <map>
#include <mutex>
#include <numbers>
#include <queue>
#include <sstream>
#include <set>
#include <stdexcept>
#include <tuple>

#include <fcl/broadphase/broadphase_dynamic_AABB_tree.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/collision_object.h>
#include <fcl/narrowphase/distance.h>

#include "coactive/collision/geometry.h"
#include "coactive/core/error.h"

namespace coactive {
namespace {

using Geometry = std::shared_ptr<fcl::CollisionGeometryd>;

struct Element {
  std::string name;  // scene object name or robot collision label
  std::string link;  // robot link (empty for scene objects)
  Shape shape;
  std::shared_ptr<const TriangleMesh> mesh;
  Geometry geometry;
  int frame = -1;
  Pose offset = Pose::Identity();
  int group = 0;
  // The shape's bounding box in its own frame (centre and half extents) and the radius of a
  // sphere about that centre holding the shape.
  Eigen::Vector3d box_centre = Eigen::Vector3d::Zero();
  Eigen::Vector3d box_half = Eigen::Vector3d::Zero();
  double radius = 0.0;
  // Cylinders and spheres (`round`): the capsule holding the shape (its axis segment in the
  // shape's own frame, from -half_length to +half_length along z, and its radius), for cheap
  // lower bounds of distances (capsule_gap) and the exact extent of projections (support_gap).
  bool round = false;
  bool sphere = false;
  double half_length = 0.0;  // 0 for a sphere
  Eigen::Vector3d capsule_a = Eigen::Vector3d::Zero(), capsule_b = Eigen::Vector3d::Zero();
  double capsule_radius = 0.0;
  bool is_mesh() const { return mesh != nullptr; }
};

/// A shape's oriented bounding box in the world, with its axis-aligned bounds and bounding
/// sphere: the conservative tests run before FCL's narrow phase.
struct Bound {
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();  // columns: the box axes in the world
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  Eigen::Vector3d half = Eigen::Vector3d::Zero();
  Eigen::Vector3d lo = Eigen::Vector3d::Zero(), hi = Eigen::Vector3d::Zero();
  double radius = 0.0;
};

/// The local box and bounding sphere of an element's shape (after FCL's conventions: boxes and
/// cylinders centred on their frame, cylinders along z; meshes: their vertex bounds).
void set_local_bounds(Element& element) {
  if (const auto* mesh = element.mesh.get()) {
    Eigen::AlignedBox3d box;
    for (const auto& v : mesh->vertices) box.extend(v);
    element.box_centre = box.center();
    element.box_half = 0.5 * box.sizes();
    double r = 0.0;
    for (const auto& v : mesh->vertices) r = std::max(r, (v - element.box_centre).norm());
    element.radius = r;
    return;
  }
  element.box_centre.setZero();
  if (const auto* box = std::get_if<Box>(&element.shape)) {
    element.box_half = 0.5 * box->size;
    element.radius = element.box_half.norm();
  } else if (const auto* cylinder = std::get_if<Cylinder>(&element.shape)) {
    element.box_half = Eigen::Vector3d(cylinder->radius, cylinder->radius, 0.5 * cylinder->length);
    element.radius = std::hypot(cylinder->radius, 0.5 * cylinder->length);
    element.round = true;
    element.half_length = 0.5 * cylinder->length;
    element.capsule_a = Eigen::Vector3d(0.0, 0.0, -element.half_length);
    element.capsule_b = Eigen::Vector3d(0.0, 0.0, element.half_length);
    element.capsule_radius = cylinder->radius;
  } else if (const auto* sphere = std::get_if<Sphere>(&element.shape)) {
    element.box_half.setConstant(sphere->radius);
    element.radius = sphere->radius;
    element.round = true;
    element.sphere = true;
    element.capsule_radius = sphere->radius;
  }
}

/// The world bound of `element` when its frame is at `pose`.
void place(const Element& element, const Pose& pose, Bound& bound) {
  bound.axes = pose.linear();
  bound.centre = pose * element.box_centre;
  bound.half = element.box_half;
  const Eigen::Vector3d extent = bound.axes.cwiseAbs() * bound.half;
  bound.lo = bound.centre - extent;
  bound.hi = bound.centre + extent;
  bound.radius = element.radius;
}

/// Axis-aligned bounds overlap, inlined (FCL's own is an out-of-line call on the hot path).
inline bool overlap(const Bound& a, const Bound& b) {
  return a.lo[0] <= b.hi[0] && b.lo[0] <= a.hi[0] && a.lo[1] <= b.hi[1] && b.lo[1] <= a.hi[1] && a.lo[2] <= b.hi[2] &&
         b.lo[2] <= a.hi[2];
}

fcl::Transform3d to_fcl(const Pose& pose) {
  fcl::Transform3d t = fcl::Transform3d::Identity();
  t.linear() = pose.linear();
  t.translation() = pose.translation();
  return t;
}

/// Penetration depth of two objects, or a negative number when they do not intersect.
double penetration(const fcl::CollisionObjectd& a, const fcl::CollisionObjectd& b, bool meshes) {
  // A boolean test first (GJK); the depth (MPR/EPA) only for pairs that intersect.
  fcl::CollisionRequestd boolean_request(1, false);
  boolean_request.gjk_solver_type = fcl::GST_LIBCCD;
  fcl::CollisionResultd boolean_result;
  fcl::collide(&a, &b, boolean_request, boolean_result);
  if (!boolean_result.isCollision()) return -1.0;
  fcl::CollisionRequestd request(meshes ? 64 : 1, true);
  request.gjk_solver_type = fcl::GST_LIBCCD;
  fcl::CollisionResultd result;
  fcl::collide(&a, &b, request, result);
  if (!result.isCollision()) return 0.0;
  double depth = 0.0;
  for (std::size_t i = 0; i < result.numContacts(); ++i)
    depth = std::max(depth, result.getContact(i).penetration_depth);
  return depth;
}

/// Distance between two objects (negative: penetration depth) with nearest points.
///
/// Intersecting pairs are found by FCL's boolean test first; their depth comes from the contact
/// query (MPR), with the contact point as both nearest points. Separate pairs get FCL's
/// unsigned distance (libccd GJK, tolerance 1e-8). FCL's signed distance is not used: its EPA
/// step aborts on assertions for some exactly touching shapes (a box resting on a table).
/// Box-box pairs also run FCL's own GJK and keep the smaller answer: libccd returns a
/// vertex-vertex distance for some parallel faces (FCL issue 508), and both solvers return
/// points on the two surfaces, so the smaller distance is the better one.
fcl::DistanceResultd pair_distance(const fcl::CollisionObjectd& a, const fcl::CollisionObjectd& b, bool meshes) {
  fcl::DistanceResultd result;
  fcl::CollisionRequestd boolean_request(1, false);
  boolean_request.gjk_solver_type = fcl::GST_LIBCCD;
  fcl::CollisionResultd boolean_result;
  fcl::collide(&a, &b, boolean_request, boolean_result);
  if (boolean_result.isCollision()) {
    fcl::CollisionRequestd request(meshes ? 64 : 1, true);
    request.gjk_solver_type = fcl::GST_LIBCCD;
    fcl::CollisionResultd contacts;
    fcl::collide(&a, &b, request, contacts);
    double depth = 0.0;
    Eigen::Vector3d point = 0.5 * (a.getTranslation() + b.getTranslation());
    for (std::size_t i = 0; i < contacts.numContacts(); ++i) {
      const auto& contact = contacts.getContact(i);
      if (i == 0 || contact.penetration_depth > depth) {
        depth = std::max(0.0, contact.penetration_depth);
        point = contact.pos;
      }
    }
    result.min_distance = -depth;
    result.nearest_points[0] = result.nearest_points[1] = point;
    return result;
  }
  const fcl::DistanceRequestd request(true, false, 0.0, 0.0, 1e-8, fcl::GST_LIBCCD);
  fcl::distance(&a, &b, request, result);
  if (a.getNodeType() == fcl::GEOM_BOX && b.getNodeType() == fcl::GEOM_BOX) {
    fcl::DistanceRequestd indep = request;
    indep.gjk_solver_type = fcl::GST_INDEP;
    fcl::DistanceResultd other;
    fcl::distance(&a, &b, indep, other);
    if (other.min_distance >= 0 && other.min_distance < result.min_distance) result = other;
  }
  result.min_distance = std::max(0.0, result.min_distance);
  return result;
}

}  // namespace

/// One pair of elements tested by a configuration query. `first` is a moving element, or -1
/// for the held object; `second` indexes the scene objects, the static body or the moving
/// elements, as `kind` says.
struct CheckedPair {
  enum class Kind : std::uint8_t { kObject, kBody, kMoving } kind = Kind::kObject;
  int first = -1;
  int second = 0;
  bool boxes = false;  // both shapes are boxes
};

/// Distance of `point` from the line through the origin along `axis`.
double from_axis(const Eigen::Vector3d& point, const Eigen::Vector3d& axis) {
  const Eigen::Vector3d u = axis.normalized();
  return (point - point.dot(u) * u).norm();
}

/// Lower bound of the distance between two bounded shapes: the largest gap between their
/// bounding spheres or between the projections of their oriented boxes on the separating axis
/// test's 15 axes (each axis normalised; cross products of edges within about 0.06 degrees of
/// parallel are skipped), less 1 nm of rounding. Stops at the first test whose gap exceeds
/// `enough`. 0 when nothing separates them.
double bound_gap(const Bound& a, const Bound& b, double enough = std::numeric_limits<double>::infinity()) {
  constexpr double kRounding = 1e-9;
  const Eigen::Vector3d between = b.centre - a.centre;
  double gap = between.norm() - a.radius - b.radius - kRounding;
  if (gap > enough) return gap;
  const Eigen::Matrix3d R = a.axes.transpose() * b.axes;  // b's axes in a's frame
  const Eigen::Vector3d t = a.axes.transpose() * between;
  const Eigen::Matrix3d Ra = R.cwiseAbs();
  const Eigen::Vector3d& ha = a.half;
  const Eigen::Vector3d& hb = b.half;
  auto raise = [&](double candidate) {
    gap = std::max(gap, candidate - kRounding);
    return gap > enough;
  };
  for (int i = 0; i < 3; ++i)
    if (raise(std::abs(t[i]) - ha[i] - Ra.row(i).dot(hb))) return gap;
  for (int j = 0; j < 3; ++j)
    if (raise(std::abs(t.dot(R.col(j))) - ha.dot(Ra.col(j)) - hb[j])) return gap;
  for (int i = 0; i < 3; ++i) {
    const int i1 = (i + 1) % 3, i2 = (i + 2) % 3;
    for (int j = 0; j < 3; ++j) {
      const int j1 = (j + 1) % 3, j2 = (j + 2) % 3;
      const double distance = std::abs(t[i2] * R(i1, j) - t[i1] * R(i2, j));
      const double ra = ha[i1] * Ra(i2, j) + ha[i2] * Ra(i1, j);
      const double rb = hb[j1] * Ra(i, j2) + hb[j2] * Ra(i, j1);
      // An axis that does not separate cannot raise the result (at least 0) above 0.
      if (distance - ra - rb <= 0.0) continue;
      // |a_i x b_j|, from the components the projection uses; near-parallel edges (where
      // rounding dominates) are skipped.
      const double length = std::hypot(R(i1, j), R(i2, j));
      if (length < 1e-3) continue;
      if (raise((distance - ra - rb) / length)) return gap;
    }
  }
  return std::max(gap, 0.0);
}

/// True when the two bounds are certainly apart: bound_gap finds them more than 1e-6 m apart.
/// Then the shapes inside them cannot be in contact, and FCL is not asked.
bool apart(const Bound& a, const Bound& b) {
  constexpr double kMargin = 1e-6;
  return bound_gap(a, b, kMargin) > kMargin;
}

/// Half the length of the projection of a bounded shape on the unit axis `n`, about its bound's
/// centre: exact for boxes, cylinders and spheres; a mesh's is its box's.
double half_extent(const Element& element, const Bound& bound, const Eigen::Vector3d& n) {
  if (!element.round) {
    return bound.half[0] * std::abs(bound.axes.col(0).dot(n)) + bound.half[1] * std::abs(bound.axes.col(1).dot(n)) +
           bound.half[2] * std::abs(bound.axes.col(2).dot(n));
  }
  if (element.sphere) return element.capsule_radius;
  // The radial term from |a x n|, not sqrt(1 - (a . n)^2): the latter loses the sine of small
  // angles (about 1e-8 rad and below) to rounding, which would overstate the gap.
  const Eigen::Vector3d axis = bound.axes.col(2);
  return element.half_length * std::abs(axis.dot(n)) + element.capsule_radius * axis.cross(n).norm();
}

/// Lower bound of the distance between two bounded shapes, at least one of them a cylinder or
/// a sphere, with the exact extents of the round shapes (their boxes' corners overstate them):
/// the largest gap between their projections on the cylinders' axes, the line between their
/// centres and its components across the cylinders' axes, then the other axes of the
/// separating axis test (the boxes' axes and their cross products). Stops at the first axis
/// whose gap exceeds `enough`. 0 when nothing separates them.
double support_gap(const Element& ea, const Bound& a, const Element& eb, const Bound& b,
                   double enough = std::numeric_limits<double>::infinity()) {
  constexpr double kRounding = 1e-9;  // of the projections
  const Eigen::Vector3d between = b.centre - a.centre;
  double gap = 0.0;
  auto along = [&](const Eigen::Vector3d& n) {
    gap = std::max(gap, std::abs(between.dot(n)) - half_extent(ea, a, n) - half_extent(eb, b, n) - kRounding);
    return gap > enough;
  };
  auto along_unnormalised = [&](const Eigen::Vector3d& v, double shortest) {
    const double length = v.norm();
    return length > shortest && along(v / length);
  };
  const bool cylinder_a = ea.round && !ea.sphere, cylinder_b = eb.round && !eb.sphere;
  if (cylinder_a && along(a.axes.col(2))) return gap;
  if (cylinder_b && along(b.axes.col(2))) return gap;
  if (along_unnormalised(between, 1e-6)) return gap;
  if (cylinder_a && along_unnormalised(between - between.dot(a.axes.col(2)) * a.axes.col(2), 1e-6)) return gap;
  if (cylinder_b && along_unnormalised(between - between.dot(b.axes.col(2)) * b.axes.col(2), 1e-6)) return gap;
  for (int i = 0; i < 3; ++i)
    if ((!cylinder_a || i < 2) && along(a.axes.col(i))) return gap;
  for (int j = 0; j < 3; ++j)
    if ((!cylinder_b || j < 2) && along(b.axes.col(j))) return gap;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if (along_unnormalised(a.axes.col(i).cross(b.axes.col(j)), 1e-3)) return gap;
  return gap;
}

/// Distance between the segments [p1, q1] and [p2, q2]: the closest points by the usual
/// clamped minimisation over the two segment parameters.
double segment_distance(const Eigen::Vector3d& p1, const Eigen::Vector3d& q1, const Eigen::Vector3d& p2,
                        const Eigen::Vector3d& q2) {
  constexpr double kTiny = 1e-15;
  const Eigen::Vector3d d1 = q1 - p1, d2 = q2 - p2, r = p1 - p2;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  double s = 0.0, t = 0.0;
  if (a <= kTiny && e <= kTiny) return r.norm();
  if (a <= kTiny) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= kTiny) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2);
      const double denominator = a * e - b * b;
      s = denominator > kTiny ? std::clamp((b * f - c * e) / denominator, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0.0) {
        t = 0.0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1.0) {
        t = 1.0;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  return (p1 + s * d1 - (p2 + t * d2)).norm();
}

/// Lower bound of the distance between two capsule-bounded shapes at their poses.
double capsule_gap(const Element& a, const Pose& pose_a, const Element& b, const Pose& pose_b) {
  const double axes = segment_distance(pose_a * a.capsule_a, pose_a * a.capsule_b, pose_b * b.capsule_a, pose_b * b.capsule_b);
  return axes - a.capsule_radius - b.capsule_radius - 1e-9;
}

/// Distance between two separate objects, <= 0 when they touch or intersect. Box-box pairs
/// also run FCL's own GJK and keep the smaller answer (FCL issue 508, as pair_distance).
double separation(const fcl::CollisionObjectd& a, const fcl::CollisionObjectd& b) {
  const fcl::DistanceRequestd request(false, false, 0.0, 0.0, 1e-8, fcl::GST_LIBCCD);
  fcl::DistanceResultd result;
  fcl::distance(&a, &b, request, result);
  double distance = result.min_distance;
  if (a.getNodeType() == fcl::GEOM_BOX && b.getNodeType() == fcl::GEOM_BOX) {
    fcl::DistanceRequestd indep = request;
    indep.gjk_solver_type = fcl::GST_INDEP;
    fcl::DistanceResultd other;
    fcl::distance(&a, &b, indep, other);
    distance = std::min(distance, other.min_distance);
  }
  return distance;
}

struct CollisionWorld::Data {
  std::vector<Element> objects;  // scene objects, in scene order
  std::vector<Eigen::AlignedBox3d> object_bounds;
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> object_fcl;
  std::unique_ptr<fcl::DynamicAABBTreeCollisionManagerd> object_manager;
  std::vector<Element> body;  // static robot links
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> body_fcl;
  std::vector<Element> moving;  // robot links that move with the chain
  Element held;
  std::vector<std::pair<int, int>> moving_pairs;     // moving x moving
  std::vector<std::pair<int, int>> body_pairs;       // moving x body
  std::vector<int> held_vs_moving;                   // moving elements the held object is checked against
  std::vector<Bound> object_bound;                   // per scene object
  std::vector<Bound> body_bound;                     // per static body element
  Bound body_bounds;                                 // its lo and hi: the union of the static body's boxes
  std::vector<std::vector<int>> body_partners;       // per moving element, the body elements to check
  std::vector<std::vector<int>> object_partners;     // per moving element, the scene objects to check
  // Moving elements by chain frame, with a box in the frame holding all of them: a
  // configuration query tests a frame's box first and places its elements only when needed.
  struct FrameGroup {
    int frame = 0;
    std::vector<int> elements;
    Eigen::Vector3d centre = Eigen::Vector3d::Zero(), half = Eigen::Vector3d::Zero();
  };
  std::vector<FrameGroup> frame_groups;
  std::vector<int> frame_group_of;  // per moving element
  // The moving pairs by the frame groups of their elements.
  struct GroupPairs {
    int first = 0, second = 0;
    std::vector<std::pair<int, int>> pairs;
  };
  std::vector<GroupPairs> group_pairs;
  // The static body in spatial clusters of at most four elements, each with the box holding
  // them; per moving element, its body partners by cluster.
  struct BodyCluster {
    Eigen::Vector3d lo, hi;
  };
  std::vector<BodyCluster> body_clusters;
  struct ClusterPartners {
    int cluster = 0;
    std::vector<int> elements;
  };
  std::vector<std::vector<ClusterPartners>> body_partners_by_cluster;  // per moving element
  // Every checked pair once (the pairs check() tests), for certified segment checks, in
  // groups of pairs that share their motion bound: row g of group_motion bounds how far the
  // elements of group g's pairs move relative to each other per unit of each joint's step
  // (docs/collision.md). Group g holds pairs group_begin[g] to group_begin[g + 1] - 1.
  std::vector<CheckedPair> checked_pairs;
  std::vector<std::size_t> group_begin;
  Eigen::MatrixXd group_motion;
  // Per group whose pairs are one element (`element`: -1 the held object, else a moving
  // element) against scene objects or the static body: the joints that move the element, from
  // the tool end to the base, for the configuration-aware bound of segment checks.
  struct Lever {
    int frame;             // chain frame of the joint
    Eigen::Index joint;    // its index
    double reach;          // the group's row entry: the farthest the element gets from the joint's axis
    bool prismatic;
    Eigen::Vector3d axis;  // unit axis in the frame
  };
  struct WorldAnchor {
    bool anchored = false;
    int element = -1;
    std::vector<Lever> levers;
  };
  std::vector<WorldAnchor> group_anchor;
  std::map<std::string, std::shared_ptr<const TriangleMesh>> mesh_cache;

  std::shared_ptr<const TriangleMesh> mesh_for(const Shape& shape) {
    const auto* mesh = std::get_if<Mesh>(&shape);
    if (!mesh) return nullptr;
    std::ostringstream key;
    key << mesh->resolved_path << '|' << mesh->scale.transpose();
    auto& slot = mesh_cache[key.str()];
    if (!slot) slot = load_triangle_mesh(mesh->resolved_path, mesh->scale);
    return slot;
  }
  /// `source` and `field` name where the shape came from, for mesh errors.
  Element make(std::string name, std::string link, const Shape& shape, const std::string& source, const std::string& field) {
    Element element;
    element.name = std::move(name);
    element.link = std::move(link);
    element.shape = shape;
    try {
      element.mesh = mesh_for(shape);
    } catch (const InputError& error) {
      throw InputError(source, field, error.what());
    }
    element.geometry = make_fcl_geometry(shape, element.mesh.get());
    set_local_bounds(element);
    return element;
  }
};

struct CollisionWorkspace::Impl {
  std::vector<Pose> frames;
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> moving;
  std::unique_ptr<fcl::CollisionObjectd> held;
  // Configuration queries: world poses and bounds of the moving elements and the held object;
  // the FCL objects get their transforms only when a pair reaches the narrow phase. `check`
  // writes an entry of `poses` and `bounds` (and sets `bounded`) before it reads it, and only
  // `check` and the segment check read them: the segment check completes every entry after a
  // query, takes them over and leaves other vectors of the same size in their place.
  std::vector<Pose> poses;
  std::vector<Bound> bounds;
  std::vector<char> placed;
  std::vector<char> bounded;  // per moving element: poses and bounds hold this query's
  /// Element m's pose and bound from the query's frames, computed once per query.
  const Bound& bound_of(const std::vector<Element>& elements, std::size_t m) {
    if (!bounded[m]) {
      poses[m] = frames[static_cast<std::size_t>(elements[m].frame)] * elements[m].offset;
      place(elements[m], poses[m], bounds[m]);
      bounded[m] = 1;
    }
    return bounds[m];
  }
  struct Box {
    Eigen::Vector3d lo, hi;
  };
  std::vector<Box> group_boxes;  // per frame group
  std::vector<char> object_near;  // per frame group and scene object: their boxes overlap
  Pose held_pose = Pose::Identity();
  Bound held_bound;
  bool held_placed = false;
  // Segment checks: the configurations tested on the current segment (slot 0 and 1 are its
  // ends), with their element poses and a lower bound of each checked pair's distance. Once
  // the halving starts, slot 0's poses and bounds have moved to slot 2 (slot 1 stays whole:
  // it is the next segment's start).
  struct SegmentNode {
    Eigen::VectorXd q;
    std::vector<Pose> poses;
    std::vector<Bound> bounds;
    Pose held_pose = Pose::Identity();
    Bound held_bound;
    std::vector<Pose> frames;          // chain frames, at a segment's ends
    std::vector<double> clearance;     // per checked pair, a lower bound of its distance
    std::vector<signed char> level;  // of that bound: -1 inherited, 0 bounding spheres, 1 boxes and capsules,
                                     // 2 exact projections of round shapes, 3 FCL
    // Per group, a lower bound of the least distance of its pairs; `group_measured` when the
    // pairs' clearances are lower bounds too (else they are unknown, at a segment end).
    std::vector<double> group_clearance;
    std::vector<char> group_measured;
  };
  std::vector<SegmentNode> nodes;
  bool last_end_kept = false;  // nodes[1] is the end of the last segment checked, valid
  struct Stretch {
    std::size_t first, second;  // node slots
    double scale;               // its share of the segment
  };
  std::vector<Stretch> stack;
  std::vector<std::size_t> active;   // pairs not certified over the whole segment
  std::vector<double> active_motion;  // their motion bounds over it
  SegmentCheckCounters counters;
};

CollisionWorkspace::CollisionWorkspace(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
CollisionWorkspace::~CollisionWorkspace() = default;
CollisionWorkspace::CollisionWorkspace(CollisionWorkspace&&) noexcept = default;
CollisionWorkspace& CollisionWorkspace::operator=(CollisionWorkspace&&) noexcept = default;
const std::vector<Pose>& CollisionWorkspace::frames() const { return impl_->frames; }
const SegmentCheckCounters& CollisionWorkspace::segment_counters() const { return impl_->counters; }

CollisionWorld::CollisionWorld(const Scene& scene, const RobotModel& robot, const CollisionOptions& options)
    : scene_(scene), robot_(robot), options_(options), data_(std::make_unique<Data>()) {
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

  // Links the scene allows to touch.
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

  // Drop pairs that collide in every sampled configuration: nested geometry at a joint.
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

  // The checked pairs and their motion bounds. A revolute step dq of the joint of frame i
  // moves a point at most (its distance from the joint's axis) * |dq|, a prismatic step |dq|.
  // For an element on frame k that distance is bounded without knowing the configuration:
  // for i = k, the farthest corner of its box (or its bounding sphere) from the axis; for
  // i < k, the distance from the axis of frame i+1's origin, plus the lengths of the frame
  // origins from i+2 to k, plus the travel of the prismatic joints from i+1 to k, plus the
  // element's extent from frame k's origin. Relative to
  // an element on frame k0 < k, only the joints of frames k0+1..k move it.
  const auto& frames = robot_.frames();
  const int tool = static_cast<int>(robot_.tool_frame());
  // The element in the frame it follows: its bounding sphere and the corners of its box.
  struct Extent {
    Eigen::Vector3d centre;
    double radius;
    std::vector<Eigen::Vector3d> corners;
    // Farthest point from the frame's origin, and from an axis through it.
    double from_origin() const {
      double corner = 0.0;
      for (const auto& c : corners) corner = std::max(corner, c.norm());
      return std::min(centre.norm() + radius, corner);
    }
    double from(const Eigen::Vector3d& axis) const {
      double corner = 0.0;
      for (const auto& c : corners) corner = std::max(corner, from_axis(c, axis));
      return std::min(from_axis(centre, axis) + radius, corner);
    }
  };
  auto extent = [](const Element& element, const Pose& offset) {
    Extent out{offset * element.box_centre, element.radius, {}};
    for (int corner = 0; corner < 8; ++corner) {
      const Eigen::Vector3d sign((corner & 1) ? 1.0 : -1.0, (corner & 2) ? 1.0 : -1.0, (corner & 4) ? 1.0 : -1.0);
      out.corners.push_back(offset * (element.box_centre + sign.cwiseProduct(element.box_half)));
    }
    return out;
  };
  // How far a prismatic joint can shift its frame's origin from where `origin` puts it.
  auto travel = [&](int i) {
    const ChainFrame& chain = frames[static_cast<std::size_t>(i)];
    if (chain.joint < 0) return 0.0;
    const ChainJoint& joint = robot_.joints()[static_cast<std::size_t>(chain.joint)];
    if (joint.type != JointType::kPrismatic) return 0.0;
    return std::max(std::abs(joint.lower), std::abs(joint.upper)) * chain.axis.norm();
  };
  // Joints that cannot change a pair's distance are left out of its bound: a revolute joint
  // turning a cylinder or sphere about its own symmetry axis (the occupied set stays the
  // same), and a revolute joint turning the pair's later element about a symmetry axis of the
  // earlier one when it is the first movable joint after it (the distance stays the same).
  auto symmetric_about = [](const Element& element, const Pose& pose, const Eigen::Vector3d& axis) {
    if (!element.round || element.is_mesh()) return false;
    if (from_axis(pose.translation(), axis) > 1e-9) return false;  // primitives are centred on their frame
    if (element.sphere) return true;
    return (pose.linear() * Eigen::Vector3d::UnitZ()).cross(axis.normalized()).norm() < 1e-9;  // the cylinder's axis
  };
  auto revolute = [&](int i) {
    const ChainFrame& chain = frames[static_cast<std::size_t>(i)];
    return chain.joint >= 0 && robot_.joints()[static_cast<std::size_t>(chain.joint)].type != JointType::kPrismatic;
  };
  // The frame of the first movable joint at or below frame k (through fixed joints) and the
  // pose in it of something at `pose` in frame k; 0 when there is none.
  auto own_joint_frame = [&](int k, Pose pose) {
    for (int i = k; i > 0; --i) {
      if (frames[static_cast<std::size_t>(i)].joint >= 0) return std::pair<int, Pose>{i, pose};
      pose = frames[static_cast<std::size_t>(i)].origin * pose;
    }
    return std::pair<int, Pose>{0, pose};
  };
  // The frame whose joint turns an element at `pose` on frame k about its own symmetry axis, or 0.
  auto own_symmetric_frame = [&](const Element& element, int k, const Pose& pose) {
    const auto [i, in_frame] = own_joint_frame(k, pose);
    return i > 0 && revolute(i) && symmetric_about(element, in_frame, frames[static_cast<std::size_t>(i)].axis) ? i : 0;
  };
  // The first movable joint's frame after frame k0 if it turns everything after it about a
  // symmetry axis of `element` (at `pose` on frame k0), or 0.
  auto partner_symmetric_frame = [&](const Element& element, int k0, const Pose& pose) {
    Pose to_next = Pose::Identity();  // frame k0 to the joint's frame before it moves
    for (int i = k0 + 1; i < static_cast<int>(frames.size()); ++i) {
      to_next = to_next * frames[static_cast<std::size_t>(i)].origin;
      if (frames[static_cast<std::size_t>(i)].joint < 0) continue;
      return revolute(i) && symmetric_about(element, to_next.inverse() * pose, frames[static_cast<std::size_t>(i)].axis) ? i : 0;
    }
    return 0;
  };
  auto motion_row = [&](int frame, const Extent& own, int relative_to, std::initializer_list<int> unmoving = {}) {
    Eigen::RowVectorXd row = Eigen::RowVectorXd::Zero(static_cast<Eigen::Index>(robot_.dof()));
    double reach = own.from_origin();  // from the origin of frame i + 1, for i < frame
    for (int i = frame; i > relative_to; --i) {
      const ChainFrame& chain = frames[static_cast<std::size_t>(i)];
      if (chain.joint >= 0 && std::find(unmoving.begin(), unmoving.end(), i) == unmoving.end()) {
        const bool prismatic = robot_.joints()[static_cast<std::size_t>(chain.joint)].type == JointType::kPrismatic;
        double arm = 0.0;
        if (i == frame) {
          arm = own.from(chain.axis);
        } else {
          const Eigen::Vector3d next = frames[static_cast<std::size_t>(i + 1)].origin.translation();
          arm = from_axis(next, chain.axis) + travel(i + 1) + reach;
        }
        row[chain.joint] += prismatic ? chain.axis.norm() : arm;
      }
      if (i < frame) reach += frames[static_cast<std::size_t>(i + 1)].origin.translation().norm() + travel(i + 1);
    }
    return row;
  };
  const Extent held_extent = extent(d.held, scene_.manipulated.grasp);
  // Groups by motion bound, in order of first appearance.
  // A group's key is its row, and for pairs against the world (scene objects, static body)
  // also the element, so that such a group follows one element.
  std::map<std::vector<double>, std::size_t> group_of;
  std::vector<Eigen::RowVectorXd> rows;
  std::vector<std::vector<CheckedPair>> grouped;
  std::vector<std::pair<bool, int>> group_element;  // (against the world, element)
  auto add_pair = [&](CheckedPair::Kind kind, int first, int second, const Eigen::RowVectorXd& row) {
    const bool world = kind != CheckedPair::Kind::kMoving;
    std::vector<double> key(row.data(), row.data() + row.size());
    key.push_back(world ? static_cast<double>(first) : -2.0);
    const auto [at, inserted] = group_of.try_emplace(std::move(key), rows.size());
    if (inserted) {
      rows.push_back(row);
      grouped.emplace_back();
      group_element.emplace_back(world, first);
    }
    grouped[at->second].push_back({kind, first, second});
  };
  // Pairs of a moving element with another moving element, the body or a scene object that
  // cannot touch anywhere within the joint limits are left out of every query
  // (docs/collision.md, *Pairs apart within the limits*). A pair qualifies when its motion
  // bound `row` involves at most two joints and neither shape is a mesh: the box of those
  // joints' ranges is cut into cells, each proven free when a lower bound of the pair's
  // distance at the cell's centre exceeds the most its elements can move relative to each
  // other within the cell.
  CollisionWorkspace scratch = make_workspace();
  Eigen::VectorXd rest = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(robot_.dof()));
  for (std::size_t j = 0; j < robot_.dof(); ++j)
    rest[static_cast<Eigen::Index>(j)] = std::clamp(0.0, robot_.joints()[j].lower, robot_.joints()[j].upper);
  auto apart_within_limits = [&](CheckedPair::Kind kind, int first, int second, const Eigen::RowVectorXd& row) {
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
  };
  std::set<std::pair<int, int>> apart_moving, apart_body, apart_object;
  auto record_apart = [&](const Element& a, const Element& b) { apart_names_.emplace_back(a.name, b.name); };
  const int held_own = own_symmetric_frame(d.held, tool, scene_.manipulated.grasp);
  const Eigen::RowVectorXd held_row = motion_row(tool, held_extent, 0, {held_own});
  for (std::size_t i = 0; i < d.objects.size(); ++i) add_pair(CheckedPair::Kind::kObject, -1, static_cast<int>(i), held_row);
  for (std::size_t b = 0; b < d.body.size(); ++b) add_pair(CheckedPair::Kind::kBody, -1, static_cast<int>(b), held_row);
  for (std::size_t m = 0; m < d.moving.size(); ++m) {
    const Element& element = d.moving[m];
    const auto mi = static_cast<int>(m);
    const Eigen::RowVectorXd row =
        motion_row(element.frame, extent(element, element.offset), 0, {own_symmetric_frame(element, element.frame, element.offset)});
    for (std::size_t i = 0; i < d.objects.size(); ++i) {
      const auto oi = static_cast<int>(i);
      if (apart_within_limits(CheckedPair::Kind::kObject, mi, oi, row)) {
        apart_object.insert({mi, oi});
        record_apart(element, d.objects[i]);
      } else {
        add_pair(CheckedPair::Kind::kObject, mi, oi, row);
      }
    }
    for (const int b : d.body_partners[m]) {
      if (apart_within_limits(CheckedPair::Kind::kBody, mi, b, row)) {
        apart_body.insert({mi, b});
        record_apart(element, d.body[static_cast<std::size_t>(b)]);
      } else {
        add_pair(CheckedPair::Kind::kBody, mi, b, row);
      }
    }
  }
  for (const int m : d.held_vs_moving) {
    const Element& link = d.moving[static_cast<std::size_t>(m)];
    add_pair(CheckedPair::Kind::kMoving, -1, m,
             motion_row(tool, held_extent, link.frame, {held_own, partner_symmetric_frame(link, link.frame, link.offset)}));
  }
  for (const auto& [i, j] : d.moving_pairs) {
    const Element& a = d.moving[static_cast<std::size_t>(i)];
    const Element& b = d.moving[static_cast<std::size_t>(j)];
    const bool b_later = b.frame >= a.frame;
    const Element& later = b_later ? b : a;
    const Element& earlier = b_later ? a : b;
    const Eigen::RowVectorXd row = motion_row(later.frame, extent(later, later.offset), earlier.frame,
                                              {own_symmetric_frame(later, later.frame, later.offset),
                                               partner_symmetric_frame(earlier, earlier.frame, earlier.offset)});
    if (apart_within_limits(CheckedPair::Kind::kMoving, i, j, row)) {
      apart_moving.insert({i, j});
      record_apart(a, b);
    } else {
      add_pair(CheckedPair::Kind::kMoving, i, j, row);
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
      for (const Eigen::Vector3d& corner : extent(element, element.offset).corners) box.extend(corner);
    }
    group.centre = box.center();
    group.half = 0.5 * box.sizes();
  }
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
    std::tie(anchor.anchored, anchor.element) = group_element[g];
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
    d.checked_pairs.insert(d.checked_pairs.end(), grouped[g].begin(), grouped[g].end());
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

bool CollisionWorld::check(const Eigen::VectorXd& q, CollisionWorkspace& workspace, std::vector<Contact>* contacts,
                           bool frames_ready) const {
  const Data& d = *data_;
  auto& ws = *workspace.impl_;
  if (!frames_ready) robot_.forward_kinematics(q, ws.frames);
  const double tol = options_.contact_tolerance;
  bool hit = false;
  auto done = [&] { return hit && contacts == nullptr; };

  // Bounds first: each frame group's box, then an element's own bound only when its group's box
  // meets something; an FCL object gets its transform only when one of its pairs needs FCL.
  for (std::size_t g = 0; g < d.frame_groups.size(); ++g) {
    const Data::FrameGroup& group = d.frame_groups[g];
    const Pose& frame = ws.frames[static_cast<std::size_t>(group.frame)];
    const Eigen::Vector3d centre = frame * group.centre;
    const Eigen::Vector3d extent = frame.linear().cwiseAbs() * group.half;
    ws.group_boxes[g] = {centre - extent, centre + extent};
  }
  std::fill(ws.bounded.begin(), ws.bounded.end(), 0);
  std::fill(ws.placed.begin(), ws.placed.end(), 0);
  ws.held_pose = held_pose(ws.frames.back());
  place(d.held, ws.held_pose, ws.held_bound);
  ws.held_placed = false;
  auto bound_of = [&](std::size_t m) -> const Bound& { return ws.bound_of(d.moving, m); };
  // The frame boxes and body clusters only skip pairs whose own bounds cannot overlap; with
  // the bounding-volume tests off (the reference) every pair is tested on its own bounds.
  const bool prefilter = options_.bounding_volume_tests;
  auto boxes_meet = [prefilter](const auto& a, const auto& b) {
    return !prefilter || (a.lo[0] <= b.hi[0] && b.lo[0] <= a.hi[0] && a.lo[1] <= b.hi[1] && b.lo[1] <= a.hi[1] &&
                          a.lo[2] <= b.hi[2] && b.lo[2] <= a.hi[2]);
  };
  auto moving_fcl = [&](std::size_t m) -> const fcl::CollisionObjectd& {
    if (!ws.placed[m]) {
      ws.moving[m]->setTransform(to_fcl(ws.poses[m]));
      ws.placed[m] = 1;
    }
    return *ws.moving[m];
  };
  auto held_fcl = [&]() -> const fcl::CollisionObjectd& {
    if (!ws.held_placed) {
      ws.held->setTransform(to_fcl(ws.held_pose));
      ws.held_placed = true;
    }
    return *ws.held;
  };
  // The bounds decide most pairs; FCL's narrow phase runs only for those they cannot.
  auto pair = [&](const Bound& ba, const Element& ea, const Bound& bb, const Element& eb, auto&& fcl_a, auto&& fcl_b) {
    if (!overlap(ba, bb)) return;
    if (options_.bounding_volume_tests &&
        (apart(ba, bb) || ((ea.round || eb.round) && support_gap(ea, ba, eb, bb, 1e-6) > 1e-6)))
      return;
    const double depth = penetration(fcl_a(), fcl_b(), ea.is_mesh() || eb.is_mesh());
    if (depth > tol) {
      hit = true;
      if (contacts) contacts->push_back({ea.name, eb.name, depth});
    }
  };
  auto moving_object = [&](std::size_t m) { return [&, m]() -> const fcl::CollisionObjectd& { return moving_fcl(m); }; };
  auto fixed = [](const fcl::CollisionObjectd& object) { return [&object]() -> const fcl::CollisionObjectd& { return object; }; };

  // The held object, then each moving element, against the scene objects.
  for (std::size_t i = 0; i < d.objects.size() && !done(); ++i)
    pair(ws.held_bound, d.held, d.object_bound[i], d.objects[i], held_fcl, fixed(*d.object_fcl[i]));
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
  if (!d.body.empty() && overlap(ws.held_bound, d.body_bounds))
    for (std::size_t b = 0; b < d.body.size() && !done(); ++b)
      pair(ws.held_bound, d.held, d.body_bound[b], d.body[b], held_fcl, fixed(*d.body_fcl[b]));
  for (const int m : d.held_vs_moving) {
    if (done()) break;
    const auto k = static_cast<std::size_t>(m);
    if (!boxes_meet(ws.held_bound, ws.group_boxes[static_cast<std::size_t>(d.frame_group_of[k])])) continue;
    pair(ws.held_bound, d.held, bound_of(k), d.moving[k], held_fcl, moving_object(k));
  }
  for (const Data::GroupPairs& group : d.group_pairs) {
    if (done()) break;
    if (!boxes_meet(ws.group_boxes[static_cast<std::size_t>(group.first)], ws.group_boxes[static_cast<std::size_t>(group.second)]))
      continue;
    for (const auto& [i, j] : group.pairs) {
      if (done()) break;
      const auto a = static_cast<std::size_t>(i), b = static_cast<std::size_t>(j);
      pair(bound_of(a), d.moving[a], bound_of(b), d.moving[b], moving_object(a), moving_object(b));
    }
  }
  for (std::size_t i = 0; i < d.moving.size() && !done(); ++i) {
    if (d.body_partners[i].empty() || !boxes_meet(ws.group_boxes[static_cast<std::size_t>(d.frame_group_of[i])], d.body_bounds) ||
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
  return hit;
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

bool CollisionWorld::segment_is_valid(const Eigen::VectorXd& from, const Eigen::VectorXd& to, double max_joint_step,
                                      double max_relative_motion, CollisionWorkspace& workspace) const {
  if (!(max_joint_step > 0.0) || !(max_relative_motion > 0.0))
    throw std::invalid_argument("CollisionWorld::segment_is_valid: resolutions must be positive");
  const Data& d = *data_;
  auto& ws = *workspace.impl_;
  using Node = CollisionWorkspace::Impl::SegmentNode;
  const std::size_t pair_count = d.checked_pairs.size();
  const std::size_t group_count = d.group_begin.size() - 1;
  ++ws.counters.segments;
  auto first_bound = [&](const Node& node, const CheckedPair& pair) -> const Bound& {
    return pair.first < 0 ? node.held_bound : node.bounds[static_cast<std::size_t>(pair.first)];
  };
  auto second_bound = [&](const Node& node, const CheckedPair& pair) -> const Bound& {
    switch (pair.kind) {
      case CheckedPair::Kind::kObject: return d.object_bound[static_cast<std::size_t>(pair.second)];
      case CheckedPair::Kind::kBody: return d.body_bound[static_cast<std::size_t>(pair.second)];
      case CheckedPair::Kind::kMoving: break;
    }
    return node.bounds[static_cast<std::size_t>(pair.second)];
  };
  auto first_element = [&](const CheckedPair& pair) -> const Element& {
    return pair.first < 0 ? d.held : d.moving[static_cast<std::size_t>(pair.first)];
  };
  auto second_element = [&](const CheckedPair& pair) -> const Element& {
    switch (pair.kind) {
      case CheckedPair::Kind::kObject: return d.objects[static_cast<std::size_t>(pair.second)];
      case CheckedPair::Kind::kBody: return d.body[static_cast<std::size_t>(pair.second)];
      case CheckedPair::Kind::kMoving: break;
    }
    return d.moving[static_cast<std::size_t>(pair.second)];
  };
  auto first_pose = [&](const Node& node, const CheckedPair& pair) -> const Pose& {
    return pair.first < 0 ? node.held_pose : node.poses[static_cast<std::size_t>(pair.first)];
  };
  auto second_pose = [&](const Node& node, const CheckedPair& pair) -> const Pose& {
    switch (pair.kind) {
      case CheckedPair::Kind::kObject: return scene_.objects[static_cast<std::size_t>(pair.second)].pose;
      case CheckedPair::Kind::kBody: return d.body[static_cast<std::size_t>(pair.second)].offset;
      case CheckedPair::Kind::kMoving: break;
    }
    return node.poses[static_cast<std::size_t>(pair.second)];
  };
  // Tests q and records, when valid, its poses and bounds in `slot`, with `pairs` clearances
  // (all checked pairs at a segment's ends, the active ones in between) not yet measured.
  auto evaluate = [&](std::size_t slot, const Eigen::VectorXd& q, std::size_t pairs, bool segment_end) {
    ++ws.counters.configurations;
    if (!is_valid(q, workspace)) return false;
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
  };
  auto sphere_gap = [&](const Node& node, const CheckedPair& pair) {
    const Bound& a = first_bound(node, pair);
    const Bound& b = second_bound(node, pair);
    return std::max((a.centre - b.centre).norm() - a.radius - b.radius, 0.0);
  };
  // The gaps between the bounding spheres of every pair at a segment end `slot`, and their
  // least per group.
  auto measure = [&](std::size_t slot) {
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
  };
  // Raises the clearance of pair p at `node` (entry k of its arrays) by one level: the bounding
  // spheres' gap, the oriented boxes' and capsules' gaps, the exact projections of cylinders
  // and spheres (support_gap), then FCL's distance.
  auto refine = [&](Node& node, std::size_t k, std::size_t p) {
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
    // 1 um below FCL's answer covers its GJK tolerance.
    constexpr double kMargin = 1e-6;
    clearance = std::max(clearance, separation(*first, *second) - kMargin);
  };
  // Raises the clearances of entry k (pair p) at nodes x and y until they add up to more than
  // `moved`; false when FCL's distances at both ends are not enough.
  auto certify = [&](Node& x, Node& y, std::size_t kx, std::size_t ky, std::size_t p, double moved) {
    while (x.clearance[kx] + y.clearance[ky] <= moved) {
      const int level = std::min(x.level[kx], y.level[ky]);
      if (level == 3) return false;
      if (x.level[kx] == level) refine(x, kx, p);
      if (y.level[ky] == level) refine(y, ky, p);
    }
    return true;
  };

  // The segment's ends: all pairs, measured group by group when needed.
  const bool from_kept = ws.last_end_kept && ws.nodes.size() > 1 && ws.nodes[1].q.size() == from.size() &&
                         ws.nodes[1].q == from;
  ws.last_end_kept = false;
  if (from_kept)
    std::swap(ws.nodes[0], ws.nodes[1]);
  else if (!evaluate(0, from, pair_count, true))
    return false;
  if (!evaluate(1, to, pair_count, true)) return false;

  // Pairs certified over the whole segment are certified over every part of it (the clearances
  // in between are at least those at the ends less the motion since): only the others, the
  // active pairs, are followed into the halves.
  const Eigen::VectorXd step = (ws.nodes[1].q - ws.nodes[0].q).cwiseAbs();
  const Eigen::VectorXd motion = d.group_motion * step;
  const double joint_step = step.size() == 0 ? 0.0 : step.maxCoeff();
  // For a group of one element against the world, a bound that uses the configurations at the
  // ends: along the segment, the element's distance from the axis of joint j stays within the
  // distal joints' motion bound of its values at the ends, so each joint's factor is at most
  // the mean of the two distances (bounding sphere: centre's distance plus radius) plus half
  // the distal motion, and never above the row's entry (docs/collision.md, *Motion bounds*).
  auto anchored_motion = [&](const Data::WorldAnchor& anchor) {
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
  };
  auto& active = ws.active;        // pair indices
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
      moved = std::min(moved, anchored_motion(d.group_anchor[g]));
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
  if (active.empty()) {
    ws.last_end_kept = true;
    return true;
  }

  // Halving, over the active pairs only. Slots 2 and 3 hold the ends' clearances of the active
  // pairs; the halves' configurations go to slots 4 on.
  const std::size_t count = active.size();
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
      view.clearance[k] = full.clearance[active[k]];
      view.level[k] = full.level[active[k]];
    }
  }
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
      m.clearance[k] = std::max(std::max(left.clearance[k], right.clearance[k]) - 0.5 * scale * active_motion[k], 0.0);
    ws.stack.push_back({middle, b, 0.5 * scale});
    ws.stack.push_back({a, middle, 0.5 * scale});
  }
  ws.last_end_kept = true;
  return true;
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
