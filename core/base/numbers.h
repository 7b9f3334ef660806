#pragma once
#include <cstdio>
#include <string>
// Numbers from text, the same in every process whatever its locale: std::strtod follows the C
// locale, which a Qt application takes from the desktop (a German one reads "32.5" as 32), so the
// core's readers use these instead.

#include <charconv>
#include <string_view>
#include <system_error>

namespace fringe::base {

/// The whole of `text` as a double ("32.5", "-1e-3", "+4"; no spaces, no trailing characters).
/// "inf" and "nan" parse too: callers that need finite values check them.
/// `v` for a message: at most 6 significant digits ("1e+300", not 301 digits; "inf", "nan").
inline std::string ShortNumber(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

inline bool ParseDouble(std::string_view text, double* value) {
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  if (text.empty()) return false;
  const auto r = std::from_chars(text.data(), text.data() + text.size(), *value);
  return r.ec == std::errc() && r.ptr == text.data() + text.size();
}

}  // namespace fringe::base
