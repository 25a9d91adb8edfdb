// A number as the configuration's messages and generated tables write it: whole numbers without a
// decimal point (up to 1e15), anything else as an ostream prints a double.
#pragma once

#include <cmath>
#include <sstream>
#include <string>

namespace focrt::config {

inline std::string number_text(double v) {
  std::ostringstream os;
  if (v == std::floor(v) && std::fabs(v) < 1e15) {
    os << static_cast<long long>(v);
  } else {
    os << v;
  }
  return os.str();
}

}  // namespace focrt::config
