// Float to text exactly as C's printf("%.9g", (double)value), which gives every float back
// exactly: the canonical decoded format, the mesh and animation text formats and the symbol
// dumps use it. Several times faster than snprintf, which dominates writing a decoded
// animation as text. Below both the decoder and the mesh code, which share it.
#pragma once

#include <cstddef>
#include <string>

namespace famc {

// Longest output: "-1.23456789e-45" (15 characters). `out` needs kFloatTextMax bytes even
// for shorter texts (the digits are copied in 16-byte pieces).
inline constexpr size_t kFloatTextMax = 32;

// Writes the text (no terminating NUL) and returns its length.
size_t format_float_g9(float value, char* out);

// The canonical lines of `count` vectors ("x y z\n" each), written to `out`, which must hold
// vectors_text_capacity(count) bytes; returns the length.
inline constexpr size_t vectors_text_capacity(size_t count) {
  return count * 3 * 25 + 8;
}
size_t format_vectors_text(const float* values, size_t count, char* out);
// The same, appended to a string.
void append_vectors_text(const float* values, size_t count, std::string& out);

// `count` values one a line ("v\n" each), as the reference's dumps hash them; `out` must hold
// values_lines_capacity(count) bytes; returns the length.
inline constexpr size_t values_lines_capacity(size_t count) {
  return count * 16 + kFloatTextMax;
}
size_t format_values_lines(const float* values, size_t count, char* out);

}  // namespace famc
