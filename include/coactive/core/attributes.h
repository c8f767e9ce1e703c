#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace coactive {

/// Bit i is set when an object has attribute i of its vocabulary.
using AttributeMask = std::uint64_t;

/// The ordered list of object attributes (the paper's M binary properties l^1..l^M). The
/// order fixes the layout of the object-object features, so it is saved with every model.
class AttributeVocabulary {
 public:
  /// At most 64 distinct, non-empty names.
  /// @throws std::invalid_argument for duplicates, empty names or more than 64 names
  explicit AttributeVocabulary(std::vector<std::string> names);

  /// heavy, fragile, sharp, hot, liquid, electronic, human (in that order).
  static AttributeVocabulary default_vocabulary();

  std::size_t size() const { return names_.size(); }
  const std::vector<std::string>& names() const { return names_; }
  std::optional<std::size_t> index_of(const std::string& name) const;
  /// Names of the attributes set in `mask`, in vocabulary order.
  std::vector<std::string> names_of(AttributeMask mask) const;

  bool operator==(const AttributeVocabulary& other) const = default;

 private:
  std::vector<std::string> names_;
};

}  // namespace coactive
