#include "coactive/core/attributes.h"

#include <stdexcept>

namespace coactive {

AttributeVocabulary::AttributeVocabulary(std::vector<std::string> names) : names_(std::move(names)) {
  if (names_.size() > 64) throw std::invalid_argument("an attribute vocabulary holds at most 64 names");
  for (std::size_t i = 0; i < names_.size(); ++i) {
    if (names_[i].empty()) throw std::invalid_argument("attribute names must not be empty");
    for (std::size_t j = 0; j < i; ++j)
      if (names_[i] == names_[j]) throw std::invalid_argument("attribute '" + names_[i] + "' is listed twice");
  }
}

AttributeVocabulary AttributeVocabulary::default_vocabulary() {
  return AttributeVocabulary({"heavy", "fragile", "sharp", "hot", "liquid", "electronic", "human"});
}

std::optional<std::size_t> AttributeVocabulary::index_of(const std::string& name) const {
  for (std::size_t i = 0; i < names_.size(); ++i)
    if (names_[i] == name) return i;
  return std::nullopt;
}

std::vector<std::string> AttributeVocabulary::names_of(AttributeMask mask) const {
  std::vector<std::string> out;
  for (std::size_t i = 0; i < names_.size(); ++i)
    if (mask & (AttributeMask{1} << i)) out.push_back(names_[i]);
  return out;
}

}  // namespace coactive
