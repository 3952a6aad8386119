// The implementations behind format_vectors_text and format_values_lines, to be called by name:
// the tests run each of them on the same values, the bench times them side by side.
#pragma once

#include <cstddef>

namespace famc::float_text {

enum class Path {
  kGeneric,  // plain C++
  kSsse3,    // one value at a time, a byte shuffle for the fixed-notation layout
  kAvx512,   // eight values at a time in lanes (AVX-512 F/BW/DQ/VL/CD)
};

// Whether this processor runs `path` (kGeneric always).
bool path_supported(Path path);
// The fastest supported path: the one the plain functions take.
Path best_path();

// format_vectors_text and format_values_lines through `path`, which must be supported.
size_t format_vectors_text(Path path, const float* values, size_t count, char* out);
size_t format_values_lines(Path path, const float* values, size_t count, char* out);

}  // namespace famc::float_text
