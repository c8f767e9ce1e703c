#pragma once
// The collision world's parts that its source files share (not installed): the elements
// (robot links, scene objects, the held object) with their local bounds, the world bounds and
// the cheap lower bounds of distances tried before FCL's narrow phase, the world's data
// (CollisionWorld::Data) and a workspace's (CollisionWorkspace::Impl), the motion bounds of
// pairs per joint step (MotionBounds) and the groups of checked pairs (PairGroups).
//
// collision_world.cpp builds the world (elements, pairs, frame groups, body clusters);
// collision_pairs.cpp bounds the pairs' motion and certifies pairs apart within the limits;
// collision_queries.cpp answers configuration queries, contacts and clearances;
// collision_segments.cpp checks segments, certified or sampled.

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
namespace collision_detail {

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
inline void set_local_bounds(Element& element) {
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
inline void place(const Element& element, const Pose& pose, Bound& bound) {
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

inline fcl::Transform3d to_fcl(const Pose& pose) {
  fcl::Transform3d t = fcl::Transform3d::Identity();
  t.linear() = pose.linear();
  t.translation() = pose.translation();
  return t;
}

/// Penetration depth of two objects, or a negative number when they do not intersect.
inline double penetration(const fcl::CollisionObjectd& a, const fcl::CollisionObjectd& b, bool meshes) {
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
inline fcl::DistanceResultd pair_distance(const fcl::CollisionObjectd& a, const fcl::CollisionObjectd& b, bool meshes) {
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


}  // namespace collision_detail

using namespace collision_detail;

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
inline double from_axis(const Eigen::Vector3d& point, const Eigen::Vector3d& axis) {
  const Eigen::Vector3d u = axis.normalized();
  return (point - point.dot(u) * u).norm();
}

/// Lower bound of the distance between two bounded shapes: the largest gap between their
/// bounding spheres or between the projections of their oriented boxes on the separating axis
/// test's 15 axes (each axis normalised; cross products of edges within about 0.06 degrees of
/// parallel are skipped), less 1 nm of rounding. Stops at the first test whose gap exceeds
/// `enough`. 0 when nothing separates them.
inline double bound_gap(const Bound& a, const Bound& b, double enough = std::numeric_limits<double>::infinity()) {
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
inline bool apart(const Bound& a, const Bound& b) {
  constexpr double kMargin = 1e-6;
  return bound_gap(a, b, kMargin) > kMargin;
}

/// Half the length of the projection of a bounded shape on the unit axis `n`, about its bound's
/// centre: exact for boxes, cylinders and spheres; a mesh's is its box's.
inline double half_extent(const Element& element, const Bound& bound, const Eigen::Vector3d& n) {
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
inline double support_gap(const Element& ea, const Bound& a, const Element& eb, const Bound& b,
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
inline double segment_distance(const Eigen::Vector3d& p1, const Eigen::Vector3d& q1, const Eigen::Vector3d& p2,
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
inline double capsule_gap(const Element& a, const Pose& pose_a, const Element& b, const Pose& pose_b) {
  const double axes = segment_distance(pose_a * a.capsule_a, pose_a * a.capsule_b, pose_b * b.capsule_a, pose_b * b.capsule_b);
  return axes - a.capsule_radius - b.capsule_radius - 1e-9;
}

/// Distance between two separate objects, <= 0 when they touch or intersect. Box-box pairs
/// also run FCL's own GJK and keep the smaller answer (FCL issue 508, as pair_distance).
inline double separation(const fcl::CollisionObjectd& a, const fcl::CollisionObjectd& b) {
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

/// How far an element can move relative to another per unit step of each joint, bounded
/// without knowing the configuration (docs/collision.md, *Certified segment checks*). A revolute
/// step dq of the joint of frame i moves a point at most (its distance from the joint's axis) *
/// |dq|, a prismatic step |dq|. For an element on frame k that distance is bounded: for i = k,
/// the farthest corner of its box (or its bounding sphere) from the axis; for i < k, the
/// distance from the axis of frame i+1's origin, plus the lengths of the frame origins from i+2
/// to k, plus the travel of the prismatic joints from i+1 to k, plus the element's extent from
/// frame k's origin. Relative to an element on frame k0 < k, only the joints of frames k0+1..k
/// move it.
class MotionBounds {
 public:
  explicit MotionBounds(const RobotModel& robot) : robot_(robot), frames_(robot.frames()) {}

  /// The element in the frame it follows: its bounding sphere and the corners of its box.
  struct Extent {
    Eigen::Vector3d centre;
    double radius;
    std::vector<Eigen::Vector3d> corners;
    /// Farthest point from the frame's origin.
    double from_origin() const {
      double corner = 0.0;
      for (const auto& c : corners) corner = std::max(corner, c.norm());
      return std::min(centre.norm() + radius, corner);
    }
    /// Farthest point from an axis through the frame's origin.
    double from(const Eigen::Vector3d& axis) const {
      double corner = 0.0;
      for (const auto& c : corners) corner = std::max(corner, from_axis(c, axis));
      return std::min(from_axis(centre, axis) + radius, corner);
    }
  };
  static Extent extent(const Element& element, const Pose& offset);
  /// The frame whose joint turns an element at `pose` on frame k about its own symmetry axis, or 0.
  int own_symmetric_frame(const Element& element, int k, const Pose& pose) const;
  /// The first movable joint's frame after frame k0 if it turns everything after it about a
  /// symmetry axis of `element` (at `pose` on frame k0), or 0.
  int partner_symmetric_frame(const Element& element, int k0, const Pose& pose) const;
  /// The bound per joint of how far an element of extent `own` on `frame` moves relative to
  /// frame `relative_to`, the joints of the frames in `unmoving` left out (they cannot change
  /// the pair's distance).
  Eigen::RowVectorXd motion_row(int frame, const Extent& own, int relative_to, std::initializer_list<int> unmoving = {}) const;

 private:
  /// How far a prismatic joint can shift its frame's origin from where `origin` puts it.
  double travel(int i) const;
  bool revolute(int i) const;
  /// The frame of the first movable joint at or below frame k (through fixed joints) and the
  /// pose in it of something at `pose` in frame k; 0 when there is none.
  std::pair<int, Pose> own_joint_frame(int k, Pose pose) const;

  const RobotModel& robot_;
  const std::vector<ChainFrame>& frames_;
};

/// The checked pairs grouped by motion bound, in order of first appearance. A group's key is
/// its row, and for pairs against the world (scene objects, static body) also the element, so
/// that such a group follows one element.
struct PairGroups {
  std::map<std::vector<double>, std::size_t> group_of;
  std::vector<Eigen::RowVectorXd> rows;
  std::vector<std::vector<CheckedPair>> grouped;
  std::vector<std::pair<bool, int>> group_element;  // (against the world, element)
  void add(CheckedPair::Kind kind, int first, int second, const Eigen::RowVectorXd& row) {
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
  }
};

}  // namespace coactive
