// Strict number parsing for the text mesh formats: the whole token must be a finite number.
#pragma once

#include <charconv>
#include <cmath>
#include <string_view>
#include <system_error>

namespace famc::mesh_text {

inline bool parse_float(std::string_view s, float& out) {
  const char* b = s.data();
  const char* e = b + s.size();
  if (b != e && *b == '+') ++b;
  if (b == e) return false;
  // from_chars also takes "inf" and "nan": no mesh coordinate.
  const char c = (*b == '-' && b + 1 < e) ? b[1] : *b;
  if (!((c >= '0' && c <= '9') || c == '.')) return false;
  auto r = std::from_chars(b, e, out);
  if (r.ec == std::errc::result_out_of_range) {
    // Underflow reads as zero; overflow is an error.
    double d = 0;
    r = std::from_chars(b, e, d);
    if (r.ec != std::errc() || r.ptr != e || !(std::fabs(d) < 1.0)) return false;
    out = std::signbit(d) ? -0.0f : 0.0f;
    return true;
  }
  return r.ec == std::errc() && r.ptr == e && std::isfinite(out);
}

template <class Int>
bool parse_int(std::string_view s, Int& out) {
  const char* b = s.data();
  const char* e = b + s.size();
  if (b != e && *b == '+') ++b;
  const auto r = std::from_chars(b, e, out);
  return b != e && r.ec == std::errc() && r.ptr == e;
}

}  // namespace famc::mesh_text
