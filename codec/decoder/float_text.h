// Float to text exactly as C's printf("%.9g", (double)value), which gives every float back
// exactly: the canonical decoded format and the symbol dumps use it. Several times faster
// than snprintf, which dominates writing a decoded animation as text.
#pragma once

#include <cstddef>

namespace famc::decoder {

// Longest output: "-1.23456789e-45" (15 characters). `out` needs kFloatTextMax bytes even
// for shorter texts (the digits are copied in fixed-size pieces).
inline constexpr size_t kFloatTextMax = 24;

// Writes the text (no terminating NUL) and returns its length.
size_t format_float_g9(float value, char* out);

}  // namespace famc::decoder
