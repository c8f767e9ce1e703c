#include "coactive/core/resources.h"

#include <map>

namespace coactive {
namespace embedded {
const std::map<std::string, std::string_view>& resource_table();
}

std::optional<std::string_view> embedded_resource(const std::string& key) {
  const auto& table = embedded::resource_table();
  const auto it = table.find(key);
  if (it == table.end()) return std::nullopt;
  return it->second;
}

std::vector<std::string> embedded_resource_keys() {
  std::vector<std::string> keys;
  for (const auto& [key, unused] : embedded::resource_table()) keys.push_back(key);
  return keys;
}

}  // namespace coactive
