// MoveIt's plain-text planning-scene format, read token by token with line numbers for the
// messages.

#include "coactive/core/moveit_scene.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <set>
#include <sstream>

#include "coactive/core/error.h"

namespace coactive {
namespace {

/// Whitespace-separated tokens of the text, each with its line (1-based).
class Tokens {
 public:
  Tokens(const std::string& text, std::string source) : source_(std::move(source)) {
    std::istringstream in(text);
    std::string line;
    std::size_t number = 0;
    while (std::getline(in, line)) {
      ++number;
      lines_.push_back(line);
      std::istringstream words(line);
      std::string word;
      while (words >> word) tokens_.push_back({word, number});
    }
  }

  bool done() const { return next_ >= tokens_.size(); }
  std::size_t line() const { return next_ < tokens_.size() ? tokens_[next_].line : lines_.size(); }
  const std::string& source() const { return source_; }

  /// Fails at the next token's line.
  [[noreturn]] void fail(const std::string& where, const std::string& message) const { fail_at(line(), where, message); }
  /// Fails at the line of the token read last.
  [[noreturn]] void fail_last(const std::string& where, const std::string& message) const {
    fail_at(next_ > 0 ? tokens_[next_ - 1].line : 1, where, message);
  }
  [[noreturn]] void fail_at(std::size_t line, const std::string& where, const std::string& message) const {
    throw InputError(source_, "line " + std::to_string(line) + (where.empty() ? "" : " (" + where + ")"), message);
  }

  std::string word(const std::string& where, const std::string& what) {
    if (done()) fail(where, "the file ends where " + what + " was expected");
    return tokens_[next_++].text;
  }

  double number(const std::string& where, const std::string& what) {
    if (done()) fail(where, "the file ends where " + what + " was expected");
    const std::string& text = tokens_[next_].text;
    errno = 0;
    char* end = nullptr;
    const double value = std::strtod(text.c_str(), &end);
    if (end != text.c_str() + text.size() || errno == ERANGE || !std::isfinite(value))
      fail(where, "expected " + what + " (a finite number), got '" + text + "'");
    ++next_;
    return value;
  }

  std::size_t count(const std::string& where, const std::string& what) {
    const double value = number(where, what);
    if (value < 0 || value != std::floor(value) || value > 1e6) {
      --next_;
      fail(where, "expected " + what + " (a whole number >= 0), got '" + tokens_[next_].text + "'");
    }
    return static_cast<std::size_t>(value);
  }

  /// The rest of the current token's line, from the current token, trimmed; moves past it.
  std::string rest_of_line(const std::string& where, const std::string& what) {
    if (done()) fail(where, "the file ends where " + what + " was expected");
    const std::size_t at = tokens_[next_].line;
    std::string text = lines_[at - 1];
    const auto first = text.find(tokens_[next_].text);
    text = text.substr(first);
    while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back()))) text.pop_back();
    while (next_ < tokens_.size() && tokens_[next_].line == at) ++next_;
    return text;
  }

  /// The first line of the file (the scene name), whatever it holds.
  std::string first_line() const { return lines_.empty() ? std::string() : lines_[0]; }
  void skip_line(std::size_t number) {
    while (next_ < tokens_.size() && tokens_[next_].line <= number) ++next_;
  }
  /// The line after the first `* ` marker line, as MoveIt tells the two formats apart.
  std::string line_after_first_object() const {
    for (std::size_t i = 1; i < lines_.size(); ++i) {
      const auto start = lines_[i].find_first_not_of(" \t\r");
      if (start != std::string::npos && lines_[i][start] == '*') {
        for (std::size_t j = i + 1; j < lines_.size(); ++j)
          if (lines_[j].find_first_not_of(" \t\r") != std::string::npos) return lines_[j];
        return "";
      }
    }
    return "";
  }

 private:
  struct Token {
    std::string text;
    std::size_t line;
  };
  std::string source_;
  std::vector<std::string> lines_;
  std::vector<Token> tokens_;
  std::size_t next_ = 0;
};

Pose read_pose(Tokens& in, const std::string& where) {
  Eigen::Vector3d p;
  for (int i = 0; i < 3; ++i) {
    p[i] = in.number(where, "a position coordinate");
    if (std::abs(p[i]) > kMaxPositionMagnitude) {
      std::ostringstream text;
      text << "coordinates beyond " << kMaxPositionMagnitude << " m are not a place in a robot's workspace";
      in.fail_last(where, text.str());
    }
  }
  double q[4];
  for (double& value : q) value = in.number(where, "a quaternion component (x y z w)");
  const Eigen::Quaterniond rotation(q[3], q[0], q[1], q[2]);
  // As a scene's JSON: a unit quaternion, to the few digits a file writes.
  if (std::abs(rotation.norm() - 1.0) > kQuaternionNormTolerance) {
    std::ostringstream text;
    text << "the orientation quaternion (x y z w) must have unit norm, its norm is " << rotation.norm();
    in.fail_last(where, text.str());
  }
  Pose pose = Pose::Identity();
  pose.translation() = p;
  pose.linear() = rotation.normalized().toRotationMatrix();
  return pose;
}

/// A size (m): positive and, as in a scene's JSON, at most 1000.
double positive(Tokens& in, const std::string& where, const std::string& what) {
  const double value = in.number(where, what);
  if (!(value > 0)) in.fail_last(where, what + " must be positive, got " + std::to_string(value));
  if (value > kMaxShapeSize) in.fail_last(where, what + ": sizes beyond 1000 m are not objects a robot handles");
  return value;
}

Shape read_shape(Tokens& in, const std::string& where) {
  const std::string type = in.word(where, "a shape type");
  if (type == "box") {
    Box box;
    for (int i = 0; i < 3; ++i) box.size[i] = positive(in, where, "a box size");
    return box;
  }
  if (type == "sphere") return Sphere{positive(in, where, "a sphere radius")};
  if (type == "cylinder") {
    Cylinder cylinder;
    cylinder.radius = positive(in, where, "a cylinder radius");
    cylinder.length = positive(in, where, "a cylinder length");
    return cylinder;
  }
  if (type == "cone" || type == "plane" || type == "mesh")
    in.fail_last(where, "a " + type +
                       " shape cannot be read (boxes, spheres and cylinders can; give a mesh as a file in a scene "
                       "JSON's objects)");
  in.fail_last(where, "unknown shape type '" + type + "' (expected box, sphere or cylinder)");
}

}  // namespace

MoveItScene parse_moveit_scene(const std::string& text, const std::string& source) {
  Tokens in(text, source);
  MoveItScene scene;
  scene.name = in.first_line();
  while (!scene.name.empty() && std::isspace(static_cast<unsigned char>(scene.name.back()))) scene.name.pop_back();
  in.skip_line(1);
  // MoveIt's rule: in the newer format the line after the first object's marker is its
  // position (three numbers), in the older one its shape count (one).
  std::size_t words = 0;
  {
    std::istringstream line(in.line_after_first_object());
    std::string word;
    while (line >> word) ++words;
  }
  const bool with_object_poses = words > 1;
  std::set<std::string> ids;
  while (true) {
    const std::string marker = in.word("", "an object marker '*' or the closing '.'");
    if (marker == ".") break;
    if (marker != "*") in.fail_last("", "unknown marker '" + marker + "' (expected '*' before an object or '.' at the end)");
    const std::string id = in.rest_of_line("", "an object id after '*'");
    const std::string where = "object '" + id + "'";
    if (!ids.insert(id).second) in.fail_last(where, "an earlier object has the same id");
    const Pose object_pose = with_object_poses ? read_pose(in, where) : Pose::Identity();
    const std::size_t shapes = in.count(where, "the number of shapes");
    for (std::size_t k = 0; k < shapes; ++k) {
      const std::string shape_where = where + " shape " + std::to_string(k);
      MoveItSceneShape entry;
      entry.name = shapes == 1 ? id : id + "/" + std::to_string(k);
      entry.shape = read_shape(in, shape_where);
      entry.pose = object_pose * read_pose(in, shape_where);
      for (int c = 0; c < 4; ++c) in.number(shape_where, "a colour component (r g b a)");
      scene.shapes.push_back(std::move(entry));
    }
    if (with_object_poses) {
      const std::size_t subframes = in.count(where, "the number of subframes");
      for (std::size_t k = 0; k < subframes; ++k) {
        in.word(where, "a subframe name");
        read_pose(in, where + " subframe " + std::to_string(k));
      }
    }
  }
  if (!in.done()) in.fail("", "text after the closing '.'");
  return scene;
}

}  // namespace coactive
