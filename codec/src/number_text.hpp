// A number for an error message: %g (6 significant digits), not std::to_string's hundreds of
// digits for a huge double (issue 10).
#pragma once

#include <cstdio>
#include <string>

namespace bonestream::codec {

inline std::string ShortNumber(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

}  // namespace bonestream::codec
