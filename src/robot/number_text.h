#pragma once

// A number in the robot loader's error messages, in the shortest text that reads back as the
// same double (-3.0718, not -3.0718000000000001; robot_model.cpp, urdf_model.cpp).

#include <charconv>
#include <string>

namespace coactive::detail {

inline std::string number_text(double value) {
  char text[32];
  const auto end = std::to_chars(text, text + sizeof(text), value).ptr;
  return std::string(text, end);
}

}  // namespace coactive::detail
