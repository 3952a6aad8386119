// Numbers in the text mesh and animation formats. Parsing is strict: the whole token must be
// a finite number. Printing is %.9g (format_float_g9), which gives every float32 back exactly.
#pragma once

#include <charconv>
#include <cmath>
#include <cstdint>
#include <string>
#include <string_view>
#include <system_error>

#include "codec/io/float_text.h"
#include "codec/mesh/static_mesh.h"

namespace famc::formats {

// A decimal number starts with a digit or '.', after an optional sign ('+' already skipped).
// from_chars also takes "inf" and "nan": no mesh coordinate.
inline bool starts_decimal(const char* b, const char* e) {
  if (b == e) return false;
  const char c = (*b == '-' && b + 1 < e) ? b[1] : *b;
  return (c >= '0' && c <= '9') || c == '.';
}

// Clinger's fast path: a plain decimal ("-0.701517", "12", ".5") whose digits make an integer
// m <= 2^24 with at most 10 of them after the point. m and 10^k are then exact floats, and
// m / 10^k is one correctly rounded division: the float from_chars gives, for a seventh of
// its time. False for anything else (exponents, more digits), which takes from_chars.
inline bool parse_plain_float(const char* b, const char* e, float& out) {
  static constexpr float kPow10[11] = {1e0f, 1e1f, 1e2f, 1e3f, 1e4f, 1e5f,
                                       1e6f, 1e7f, 1e8f, 1e9f, 1e10f};
  const bool negative = b != e && *b == '-';
  uint32_t m = 0;
  int fraction = -1, digits = 0;  // fraction: digits after the point, -1 before it
  for (const char* p = b + negative; p != e; ++p) {
    const uint32_t d = static_cast<uint32_t>(*p - '0');
    if (d < 10) {
      if (m > (1u << 24) / 10) return false;
      m = m * 10 + d;
      ++digits;
      if (fraction >= 0) ++fraction;
    } else if (*p == '.' && fraction < 0) {
      fraction = 0;
    } else {
      return false;
    }
  }
  if (digits == 0 || m > (1u << 24) || fraction > 10) return false;
  const float x = static_cast<float>(m) / kPow10[fraction > 0 ? fraction : 0];
  out = negative ? -x : x;
  return true;
}

inline bool parse_float(std::string_view s, float& out) {
  const char* b = s.data();
  const char* e = b + s.size();
  if (b != e && *b == '+') ++b;
  if (!starts_decimal(b, e)) return false;
  if (parse_plain_float(b, e, out)) return true;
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

// As parse_float, in double precision (e.g. a VRML SFTime).
inline bool parse_double(std::string_view s, double& out) {
  const char* b = s.data();
  const char* e = b + s.size();
  if (b != e && *b == '+') ++b;
  if (!starts_decimal(b, e)) return false;
  const auto r = std::from_chars(b, e, out);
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

inline void put_float(std::string& out, float v) {
  char buf[kFloatTextMax];
  out.append(buf, format_float_g9(v, buf));
}

inline void put_int(std::string& out, int64_t v) {
  char buf[24];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

// "x y z"
inline void put_vec3(std::string& out, const Vec3f& v) {
  for (int k = 0; k < 3; ++k) {
    if (k > 0) out += ' ';
    put_float(out, v[k]);
  }
}

}  // namespace famc::formats
