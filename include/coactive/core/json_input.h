#pragma once

#include <filesystem>
#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

namespace coactive {

/// Reads a JSON file; a syntax error becomes an InputError naming the file, line and column.
/// @throws InputError when the file cannot be read or is not valid JSON
nlohmann::json read_json_file(const std::filesystem::path& path);

/// Parses JSON text; `source` names where it came from in error messages.
/// @throws InputError on a syntax error
nlohmann::json parse_json_text(std::string_view text, const std::string& source);

/// A read-only view of one JSON value that knows where it sits (source and field path), so
/// every validation failure names the file and the field. All accessors reject NaN and
/// infinite numbers and values of the wrong type.
class JsonField {
 public:
  JsonField(const nlohmann::json& value, std::string source, std::string path = "");

  const nlohmann::json& value() const { return *value_; }
  const std::string& source() const { return source_; }
  const std::string& path() const { return path_; }

  bool has(std::string_view key) const;
  /// @throws InputError when this is not an object or `key` is missing
  JsonField at(std::string_view key) const;
  std::optional<JsonField> find(std::string_view key) const;
  /// @throws InputError when this is not an array or `index` is out of range
  JsonField at(std::size_t index) const;
  std::size_t array_size() const;

  /// @throws InputError when this object holds a key not in `allowed`
  void allow_only(std::initializer_list<std::string_view> allowed) const;

  std::string as_string() const;
  std::string as_nonempty_string() const;
  double as_number() const;
  double as_positive_number() const;
  bool as_bool() const;
  std::vector<double> as_number_array() const;
  std::vector<std::string> as_string_array() const;
  /// @throws InputError unless this is an array of exactly three finite numbers
  Eigen::Vector3d as_vector3() const;

  /// Throws an InputError for this field.
  [[noreturn]] void fail(const std::string& message) const;

 private:
  JsonField child(const nlohmann::json& value, std::string path) const;
  const nlohmann::json* value_;
  std::string source_;
  std::string path_;
};

}  // namespace coactive
