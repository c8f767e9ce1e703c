#include "coactive/core/json_input.h"

#include <cmath>
#include <set>
#include <sstream>

#include "coactive/core/error.h"
#include "coactive/core/files.h"

namespace coactive {

nlohmann::json parse_json_text(std::string_view text, const std::string& source) {
  // Duplicate keys are legal JSON but a silent "last one wins" would hide mistakes: reject them.
  std::vector<std::set<std::string>> keys;
  std::string duplicate;
  // Nesting beyond any document of ours is refused while parsing: a value nested 200,000 deep
  // parses, but copying or destroying it recurses once per level and overflows the stack.
  constexpr int kMaxDepth = 256;
  const nlohmann::json::parser_callback_t reject_duplicates = [&](int depth, nlohmann::json::parse_event_t event,
                                                                  nlohmann::json& parsed) {
    if (depth > kMaxDepth)
      throw InputError(source, "", "values nested more than " + std::to_string(kMaxDepth) + " levels deep");
    if (event == nlohmann::json::parse_event_t::object_start) keys.emplace_back();
    else if (event == nlohmann::json::parse_event_t::object_end && !keys.empty()) keys.pop_back();
    else if (event == nlohmann::json::parse_event_t::key && !keys.empty() && duplicate.empty() &&
             !keys.back().insert(parsed.get<std::string>()).second)
      duplicate = parsed.get<std::string>();
    return true;
  };
  try {
    nlohmann::json document = nlohmann::json::parse(text.begin(), text.end(), reject_duplicates);
    if (!duplicate.empty()) throw InputError(source, duplicate, "the key appears twice in the same object");
    return document;
  } catch (const nlohmann::json::parse_error& error) {
    // Locate the byte the parser stopped at as line:column for the message.
    std::size_t line = 1, column = 1;
    const std::size_t stop = std::min<std::size_t>(error.byte == 0 ? 0 : error.byte - 1, text.size());
    for (std::size_t i = 0; i < stop; ++i) {
      if (text[i] == '\n') {
        ++line;
        column = 1;
      } else {
        ++column;
      }
    }
    std::string what = error.what();
    const auto cut = what.find("syntax error");
    if (cut != std::string::npos) what = what.substr(cut);
    throw InputError(source, "", "invalid JSON at line " + std::to_string(line) + ", column " +
                                     std::to_string(column) + ": " + what);
  } catch (const nlohmann::json::exception& error) {
    // e.g. a number too large for a double ("1e999"), which JSON allows but no scene can use.
    std::string what = error.what();
    const auto cut = what.find("] ");
    if (cut != std::string::npos) what = what.substr(cut + 2);
    throw InputError(source, "", "invalid JSON: " + what);
  }
}

nlohmann::json read_json_file(const std::filesystem::path& path) {
  // A pipe or a device (/dev/stdin, a process substitution) is read like a file.
  return parse_json_text(read_text_file(path, "", "a JSON file"), path.string());
}

JsonField::JsonField(const nlohmann::json& value, std::string source, std::string path)
    : value_(&value), source_(std::move(source)), path_(std::move(path)) {}

JsonField JsonField::child(const nlohmann::json& value, std::string path) const {
  return JsonField(value, source_, std::move(path));
}

void JsonField::fail(const std::string& message) const {
  throw InputError(source_, path_.empty() ? "(document)" : path_, message);
}

namespace {
std::string type_name(const nlohmann::json& value) { return value.type_name(); }
}  // namespace

bool JsonField::has(std::string_view key) const {
  return value_->is_object() && value_->contains(key);
}

JsonField JsonField::at(std::string_view key) const {
  if (!value_->is_object()) fail("expected an object, found " + type_name(*value_));
  const auto it = value_->find(key);
  const std::string sub = path_.empty() ? std::string(key) : path_ + "." + std::string(key);
  if (it == value_->end()) throw InputError(source_, sub, "required field is missing");
  return child(*it, sub);
}

std::optional<JsonField> JsonField::find(std::string_view key) const {
  if (!value_->is_object()) fail("expected an object, found " + type_name(*value_));
  const auto it = value_->find(key);
  if (it == value_->end()) return std::nullopt;
  return child(*it, path_.empty() ? std::string(key) : path_ + "." + std::string(key));
}

JsonField JsonField::at(std::size_t index) const {
  if (!value_->is_array()) fail("expected an array, found " + type_name(*value_));
  if (index >= value_->size()) fail("index " + std::to_string(index) + " out of range");
  return child((*value_)[index], path_ + "[" + std::to_string(index) + "]");
}

std::size_t JsonField::array_size() const {
  if (!value_->is_array()) fail("expected an array, found " + type_name(*value_));
  return value_->size();
}

void JsonField::allow_only(std::initializer_list<std::string_view> allowed) const {
  if (!value_->is_object()) fail("expected an object, found " + type_name(*value_));
  for (const auto& [key, unused] : value_->items()) {
    bool known = false;
    for (const auto name : allowed) known = known || key == name;
    if (!known) {
      std::string list;
      for (const auto name : allowed) list += (list.empty() ? "" : ", ") + std::string(name);
      throw InputError(source_, path_.empty() ? key : path_ + "." + key,
                       "unknown field (expected one of: " + list + ")");
    }
  }
}

std::string JsonField::as_string() const {
  if (!value_->is_string()) fail("expected a string, found " + type_name(*value_));
  return value_->get<std::string>();
}

std::string JsonField::as_nonempty_string() const {
  std::string text = as_string();
  if (text.empty()) fail("must not be empty");
  return text;
}

double JsonField::as_number() const {
  if (!value_->is_number()) fail("expected a number, found " + type_name(*value_));
  const double number = value_->get<double>();
  if (!std::isfinite(number)) fail("number is not finite");
  return number;
}

double JsonField::as_positive_number() const {
  const double number = as_number();
  if (!(number > 0.0)) {
    std::ostringstream text;
    text << "must be positive, got " << number;
    fail(text.str());
  }
  return number;
}

bool JsonField::as_bool() const {
  if (!value_->is_boolean()) fail("expected true or false, found " + type_name(*value_));
  return value_->get<bool>();
}

std::vector<double> JsonField::as_number_array() const {
  const std::size_t n = array_size();
  std::vector<double> numbers;
  numbers.reserve(n);
  for (std::size_t i = 0; i < n; ++i) numbers.push_back(at(i).as_number());
  return numbers;
}

std::vector<std::string> JsonField::as_string_array() const {
  const std::size_t n = array_size();
  std::vector<std::string> strings;
  strings.reserve(n);
  for (std::size_t i = 0; i < n; ++i) strings.push_back(at(i).as_string());
  return strings;
}

Eigen::Vector3d JsonField::as_vector3() const {
  if (array_size() != 3) fail("expected 3 numbers, found " + std::to_string(array_size()));
  return {at(0).as_number(), at(1).as_number(), at(2).as_number()};
}

}  // namespace coactive
