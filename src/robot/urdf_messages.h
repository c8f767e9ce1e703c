#pragma once

#include <string>

namespace coactive::detail {

/// Runs urdfdom's parser with its console output captured instead of printed; returns the
/// captured error and warning lines (empty when none).
class UrdfMessageCapture {
 public:
  UrdfMessageCapture();
  ~UrdfMessageCapture();
  UrdfMessageCapture(const UrdfMessageCapture&) = delete;
  UrdfMessageCapture& operator=(const UrdfMessageCapture&) = delete;
  std::string text() const;
  /// Error-level messages only.
  std::string errors() const;
};

}  // namespace coactive::detail
