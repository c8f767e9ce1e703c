#include "coactive/core/scene.h"

#include <cmath>

#include <map>
#include <set>
#include <system_error>

#include "coactive/core/error.h"
#include "coactive/core/files.h"
#include "coactive/core/moveit_scene.h"
#include "coactive/core/resources.h"

namespace coactive {
namespace {

AttributeMask read_attributes(const JsonField& field, const AttributeVocabulary& vocabulary) {
  AttributeMask mask = 0;
  const std::size_t n = field.array_size();
  for (std::size_t i = 0; i < n; ++i) {
    const JsonField entry = field.at(i);
    const std::string name = entry.as_string();
    const auto index = vocabulary.index_of(name);
    if (!index) {
      std::string known;
      for (const auto& v : vocabulary.names()) known += (known.empty() ? "" : ", ") + v;
      entry.fail("unknown attribute '" + name + "' (vocabulary: " + known + ")");
    }
    const AttributeMask bit = AttributeMask{1} << *index;
    if (mask & bit) entry.fail("attribute '" + name + "' is listed twice");
    mask |= bit;
  }
  return mask;
}

std::string read_name(const JsonField& field) {
  std::string name = field.as_nonempty_string();
  for (const char c : name)
    if (static_cast<unsigned char>(c) < 0x20) field.fail("names must not contain control characters");
  return name;
}

RobotSpec read_robot(const JsonField& field, const std::filesystem::path& directory) {
  field.allow_only({"model", "srdf", "group", "arm", "chain", "base_pose", "start", "locked_joints", "landmarks",
                    "allowed_collisions", "joint_limits_file", "joint_limits"});
  RobotSpec robot;
  const JsonField model = field.at("model");
  robot.model = model.as_nonempty_string();
  // A file the robot entry names (relative to the scene): its absolute path, or bad input.
  auto existing_file = [&](const JsonField& entry, const std::string& name, const std::string& expected) {
    std::filesystem::path path(name);
    if (path.is_relative()) path = directory / path;
    if (const std::string problem = file_problem(path); !problem.empty())
      entry.fail("expected " + expected + "; '" + path.string() + "' " + problem);
    return std::filesystem::absolute(path).lexically_normal().string();
  };
  if (!is_builtin_robot(robot.model))
    robot.urdf_path = existing_file(model, robot.model, "\"pr2\", \"baxter\", \"panda\" or the path of a URDF file");
  if (const auto srdf = field.find("srdf"))
    robot.srdf_path = existing_file(*srdf, srdf->as_nonempty_string(), "the path of an SRDF file");
  if (const auto group = field.find("group")) {
    robot.group = group->as_nonempty_string();
    if (field.find("chain")) group->fail("give either a chain or an SRDF group, not both");
    if (robot.srdf_path.empty() && robot.model != "panda")
      group->fail("a planning group needs the robot's SRDF: name it in robot.srdf");
  }
  if (const auto arm = field.find("arm")) {
    robot.arm = arm->as_string();
    if (robot.arm != "right" && robot.arm != "left")
      arm->fail("expected \"right\" or \"left\", got \"" + robot.arm + "\"");
  }
  if (const auto chain = field.find("chain")) {
    chain->allow_only({"base", "tip"});
    robot.chain = ChainSpec{chain->at("base").as_nonempty_string(), chain->at("tip").as_nonempty_string()};
  }
  if (const auto landmarks = field.find("landmarks")) {
    landmarks->allow_only({"shoulder", "elbow", "wrist"});
    if (const auto f = landmarks->find("shoulder")) robot.landmarks.shoulder = f->as_nonempty_string();
    if (const auto f = landmarks->find("elbow")) robot.landmarks.elbow = f->as_nonempty_string();
    if (const auto f = landmarks->find("wrist")) robot.landmarks.wrist = f->as_nonempty_string();
  }
  if (const auto base_pose = field.find("base_pose")) robot.base_pose = pose_from_json(*base_pose);
  if (const auto start = field.find("start")) {
    if (start->value().is_string())
      robot.start_state = start->as_nonempty_string();
    else
      robot.start = start->as_number_array();
  }
  if (const auto locked = field.find("locked_joints")) {
    if (!locked->value().is_object()) locked->fail("expected an object {\"joint\": value}");
    for (const auto& [joint, unused] : locked->value().items())
      robot.locked_joints[joint] = locked->at(joint).as_number();
  }
  if (const auto allowed = field.find("allowed_collisions")) {
    for (std::size_t i = 0; i < allowed->array_size(); ++i) {
      const JsonField pair = allowed->at(i);
      const auto names = pair.as_string_array();
      if (names.size() != 2) pair.fail("expected a pair of link names [\"a\", \"b\"]");
      robot.allowed_collisions.emplace_back(names[0], names[1]);
    }
  }
  if (const auto file = field.find("joint_limits_file"))
    robot.joint_limits_path = existing_file(*file, file->as_nonempty_string(), "the path of a MoveIt joint_limits.yaml");
  if (const auto limits = field.find("joint_limits")) {
    if (!limits->value().is_object()) limits->fail("expected an object {\"joint\": {\"max_velocity\": v, \"max_acceleration\": a}}");
    for (const auto& [joint, unused] : limits->value().items()) {
      const JsonField entry = limits->at(joint);
      entry.allow_only({"max_velocity", "max_acceleration"});
      JointLimitSpec limit;
      auto positive = [&](const char* key, std::optional<double>& out) {
        if (const auto value = entry.find(key)) {
          const double v = value->as_number();
          if (!(v > 0.0) || !std::isfinite(v)) value->fail("expected a positive number");
          out = v;
        }
      };
      positive("max_velocity", limit.max_velocity);
      positive("max_acceleration", limit.max_acceleration);
      robot.joint_limits[joint] = limit;
    }
  }
  return robot;
}

/// The objects of a MoveIt `.scene` file (docs/scene-format.md), with the attributes and
/// surfaces the scene gives them by id, placed by the robot's base pose (the `.scene` frame is
/// the robot's planning frame, its URDF root).
void read_moveit_objects(const JsonField& field, const std::filesystem::path& directory, Scene& scene,
                         std::set<std::string>& names) {
  field.allow_only({"file", "attributes", "surfaces"});
  const JsonField file = field.at("file");
  std::filesystem::path path(file.as_nonempty_string());
  if (path.is_relative()) path = directory / path;
  if (const std::string problem = file_problem(path); !problem.empty())
    file.fail("expected the path of a MoveIt .scene file; '" + path.string() + "' " + problem);
  const MoveItScene moveit = parse_moveit_scene(read_text_file(path, "", "a MoveIt .scene file"), path.string());
  // An id names every shape of its object; "<id>/<k>" one shape of an object of several.
  auto matches = [](const MoveItSceneShape& shape, const std::string& key) {
    return shape.name == key || shape.name.rfind(key + "/", 0) == 0;
  };
  auto check_key = [&](const JsonField& at, const std::string& key) {
    for (const MoveItSceneShape& shape : moveit.shapes)
      if (matches(shape, key)) return;
    at.fail("no object of " + path.string() + " has the id '" + key + "'");
  };
  std::map<std::string, AttributeMask> attributes;
  if (const auto given = field.find("attributes")) {
    if (!given->value().is_object()) given->fail("expected an object {\"<object id>\": [attributes]}");
    for (const auto& [key, unused] : given->value().items()) {
      check_key(given->at(key), key);
      attributes[key] = read_attributes(given->at(key), scene.vocabulary);
    }
  }
  std::set<std::string> surfaces;
  if (const auto given = field.find("surfaces")) {
    const auto list = given->as_string_array();
    for (std::size_t i = 0; i < list.size(); ++i) {
      check_key(given->at(i), list[i]);
      surfaces.insert(list[i]);
    }
  }
  for (const MoveItSceneShape& shape : moveit.shapes) {
    SceneObject object;
    object.name = shape.name;
    if (object.name.empty()) file.fail(path.string() + " has an object without an id");
    if (!names.insert(object.name).second)
      file.fail("the object '" + object.name + "' of " + path.string() + " has the name of another object");
    object.shape = shape.shape;
    object.pose = scene.robot.base_pose * shape.pose;
    for (const auto& [key, mask] : attributes)
      if (matches(shape, key)) object.attributes |= mask;
    for (const std::string& key : surfaces) object.surface = object.surface || matches(shape, key);
    scene.objects.push_back(std::move(object));
  }
}

}  // namespace

bool is_builtin_robot(const std::string& model) { return model == "pr2" || model == "baxter" || model == "panda"; }

std::optional<std::size_t> Scene::find_object(const std::string& object_name) const {
  for (std::size_t i = 0; i < objects.size(); ++i)
    if (objects[i].name == object_name) return i;
  return std::nullopt;
}

Scene parse_scene(const nlohmann::json& document, const std::string& source,
                  const std::filesystem::path& directory, const SceneReadOptions& options) {
  const JsonField root(document, source);
  root.allow_only({"name", "description", "robot", "objects", "moveit_scene", "manipulated", "table",
                   "attribute_vocabulary", "meta"});
  Scene scene;
  scene.source = source;
  scene.directory = directory;
  scene.name = read_name(root.at("name"));
  if (const auto description = root.find("description")) scene.description = description->as_string();
  scene.vocabulary = options.vocabulary;
  if (const auto vocabulary = root.find("attribute_vocabulary")) {
    try {
      scene.vocabulary = AttributeVocabulary(vocabulary->as_string_array());
    } catch (const std::invalid_argument& error) {
      vocabulary->fail(error.what());
    }
  }
  if (const auto meta = root.find("meta")) {
    if (!meta->value().is_object()) meta->fail("expected an object");
    scene.meta = meta->value();
  }
  scene.robot = read_robot(root.at("robot"), directory);

  const JsonField manipulated = root.at("manipulated");
  manipulated.allow_only({"name", "shape", "attributes", "grasp", "goal"});
  scene.manipulated.name = read_name(manipulated.at("name"));
  scene.manipulated.shape = shape_from_json(manipulated.at("shape"), directory.string());
  if (const auto attributes = manipulated.find("attributes"))
    scene.manipulated.attributes = read_attributes(*attributes, scene.vocabulary);
  if (const auto grasp = manipulated.find("grasp")) scene.manipulated.grasp = pose_from_json(*grasp);
  scene.manipulated.goal = pose_from_json(manipulated.at("goal"));

  const JsonField objects = root.at("objects");
  std::set<std::string> names{scene.manipulated.name};
  for (std::size_t i = 0; i < objects.array_size(); ++i) {
    const JsonField entry = objects.at(i);
    entry.allow_only({"name", "shape", "pose", "attributes", "surface"});
    SceneObject object;
    const JsonField name_field = entry.at("name");
    object.name = read_name(name_field);
    if (!names.insert(object.name).second)
      name_field.fail("the name '" + object.name + "' is used by another object");
    object.shape = shape_from_json(entry.at("shape"), directory.string());
    object.pose = pose_from_json(entry.at("pose"));
    if (const auto attributes = entry.find("attributes"))
      object.attributes = read_attributes(*attributes, scene.vocabulary);
    if (const auto surface = entry.find("surface")) object.surface = surface->as_bool();
    scene.objects.push_back(std::move(object));
  }

  const std::size_t json_objects = scene.objects.size();
  if (const auto moveit = root.find("moveit_scene")) read_moveit_objects(*moveit, directory, scene, names);

  if (const auto table = root.find("table")) {
    const std::string table_name = table->as_nonempty_string();
    const auto index = scene.find_object(table_name);
    if (!index) table->fail("no object is named '" + table_name + "'");
    if (*index < json_objects && objects.at(*index).has("surface") && !scene.objects[*index].surface)
      table->fail("the table '" + table_name + "' is marked \"surface\": false");
    scene.objects[*index].surface = true;
    scene.table = table_name;
  }
  return scene;
}

Scene read_scene_file(const std::filesystem::path& path, const SceneReadOptions& options) {
  const nlohmann::json document = read_json_file(path);
  const std::filesystem::path directory = std::filesystem::absolute(path).parent_path();
  return parse_scene(document, path.string(), directory, options);
}

Scene default_scene() { return builtin_scene("default"); }

std::vector<std::string> builtin_scene_names() {
  std::vector<std::string> names;
  for (const std::string& key : embedded_resource_keys())
    if (key.rfind("scenes/", 0) == 0 && key.size() > 12 && key.substr(key.size() - 5) == ".json")
      names.push_back(key.substr(7, key.size() - 12));
  return names;
}

Scene builtin_scene(const std::string& name) {
  const auto text = embedded_resource("scenes/" + name + ".json");
  if (!text) {
    std::string known;
    for (const auto& n : builtin_scene_names()) known += (known.empty() ? "" : ", ") + n;
    throw InputError(name, "", "no such scene file or built-in scene (built-in: " + known + ")");
  }
  const std::string source = name == "default" ? "<built-in default scene>" : "<built-in scene " + name + ">";
  return parse_scene(parse_json_text(*text, source), source, std::filesystem::current_path());
}

Scene read_scene(const std::string& spec, const SceneReadOptions& options) {
  std::error_code error;
  if (!std::filesystem::exists(spec, error) && embedded_resource("scenes/" + spec + ".json")) return builtin_scene(spec);
  return read_scene_file(spec, options);
}

nlohmann::json scene_to_json(const Scene& scene) {
  nlohmann::json robot = {{"model", scene.robot.urdf_path.empty() ? scene.robot.model : scene.robot.urdf_path},
                          {"arm", scene.robot.arm},
                          {"base_pose", pose_to_json(scene.robot.base_pose)}};
  if (!scene.robot.srdf_path.empty()) robot["srdf"] = scene.robot.srdf_path;
  if (!scene.robot.group.empty()) robot["group"] = scene.robot.group;
  if (!scene.robot.start_state.empty()) robot["start"] = scene.robot.start_state;
  if (scene.robot.chain) robot["chain"] = {{"base", scene.robot.chain->base}, {"tip", scene.robot.chain->tip}};
  if (scene.robot.start) robot["start"] = *scene.robot.start;
  if (!scene.robot.locked_joints.empty()) robot["locked_joints"] = scene.robot.locked_joints;
  nlohmann::json landmarks = nlohmann::json::object();
  if (!scene.robot.landmarks.shoulder.empty()) landmarks["shoulder"] = scene.robot.landmarks.shoulder;
  if (!scene.robot.landmarks.elbow.empty()) landmarks["elbow"] = scene.robot.landmarks.elbow;
  if (!scene.robot.landmarks.wrist.empty()) landmarks["wrist"] = scene.robot.landmarks.wrist;
  if (!landmarks.empty()) robot["landmarks"] = landmarks;
  if (!scene.robot.allowed_collisions.empty()) {
    nlohmann::json pairs = nlohmann::json::array();
    for (const auto& [a, b] : scene.robot.allowed_collisions) pairs.push_back({a, b});
    robot["allowed_collisions"] = pairs;
  }
  if (!scene.robot.joint_limits_path.empty()) robot["joint_limits_file"] = scene.robot.joint_limits_path;
  if (!scene.robot.joint_limits.empty()) {
    nlohmann::json limits = nlohmann::json::object();
    for (const auto& [joint, limit] : scene.robot.joint_limits) {
      nlohmann::json entry = nlohmann::json::object();
      if (limit.max_velocity) entry["max_velocity"] = *limit.max_velocity;
      if (limit.max_acceleration) entry["max_acceleration"] = *limit.max_acceleration;
      limits[joint] = entry;
    }
    robot["joint_limits"] = limits;
  }
  nlohmann::json objects = nlohmann::json::array();
  for (const SceneObject& object : scene.objects) {
    objects.push_back({{"name", object.name},
                       {"shape", shape_to_json(object.shape)},
                       {"pose", pose_to_json(object.pose)},
                       {"attributes", scene.vocabulary.names_of(object.attributes)},
                       {"surface", object.surface}});
  }
  nlohmann::json document = {
      {"name", scene.name},
      {"attribute_vocabulary", scene.vocabulary.names()},
      {"robot", robot},
      {"objects", objects},
      {"manipulated",
       {{"name", scene.manipulated.name},
        {"shape", shape_to_json(scene.manipulated.shape)},
        {"attributes", scene.vocabulary.names_of(scene.manipulated.attributes)},
        {"grasp", pose_to_json(scene.manipulated.grasp)},
        {"goal", pose_to_json(scene.manipulated.goal)}}}};
  if (!scene.description.empty()) document["description"] = scene.description;
  if (scene.table) document["table"] = *scene.table;
  if (!scene.meta.empty()) document["meta"] = scene.meta;
  return document;
}

}  // namespace coactive
