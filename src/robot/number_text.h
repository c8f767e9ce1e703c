#pragma once

// A number in the robot loader's error messages, with 17 significant digits (robot_model.cpp,
// urdf_model.cpp).

#include <sstream>
#include <string>

namespace coactive::detail {

inline std::string number_text(double value) {
  std::ostringstream text;
  text.precision(17);
  text << value;
  return text.str();
}

}  // namespace coactive::detail
