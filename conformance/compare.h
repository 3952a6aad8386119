// What a decoder's output is compared with: traces (columns 1-3, '#' lines ignored), decoded
// geometry (canonical decoded text, per-component tolerances) and bytes. Each comparison
// names the first divergence, or returns nothing when the output conforms.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "codec/status.h"

namespace famc::conformance {

struct Divergence {
  std::string check;  // stream-md5, roundtrip, trace, layout, coords, normals, colors, decoder ...
  std::string text;   // the whole description, one line
  // Traces: the 1-based line among the compared (non-'#') lines, and both lines' columns.
  size_t line = 0;
  std::string offset, element, expected, actual;
  // Geometry: the first frame and vertex (or normal, colour) over tolerance.
  int64_t frame = -1, index = -1;
  double expected_xyz[3] = {0, 0, 0}, actual_xyz[3] = {0, 0, 0};
  double error = 0, tolerance = 0;
  // Bytes: the first differing byte (-1 when one is a prefix of the other: the shorter length).
  int64_t byte = -1;
};

// --------------------------------------------------------------------------------- traces
struct TraceLine {
  std::string_view offset, element, value;
  size_t source_line = 0;  // 1-based, in the whole text
};
std::vector<TraceLine> trace_lines(std::string_view text);
std::optional<Divergence> compare_traces(std::string_view actual, std::string_view expected);

// ------------------------------------------------------------------------------- geometry
struct Geometry {
  size_t frames = 0, vertices = 0, normals = 0, colors = 0;
  bool has_normals = false, has_colors = false;
  std::vector<float> coords, normal_values, color_values;  // frame-major, x y z
};
// Parses the canonical decoded text: "frames F vertices V", F*V lines "x y z", then optionally
// "normals F count N" and F*N lines, and "colors F count C" and F*C lines.
StatusOr<Geometry> parse_decoded_text(std::string_view text, const std::string& name);
// The frame-0 bounding-box diagonal.
double bbox_diagonal(const Geometry& g);

struct GeometryStats {
  size_t values = 0, exact = 0;  // components compared, and bit-exactly equal
  double max_coord_error = 0, max_normal_error = 0, max_color_error = 0;
  size_t over_tolerance = 0;  // vectors
};
std::optional<Divergence> compare_geometry(const Geometry& actual, const Geometry& expected,
                                           double coord_tolerance, double normal_tolerance,
                                           double color_tolerance, GeometryStats* stats);

// ---------------------------------------------------------------------------------- bytes
std::optional<Divergence> compare_bytes(const uint8_t* actual, size_t actual_size,
                                        const uint8_t* expected, size_t expected_size,
                                        const std::string& check);

}  // namespace famc::conformance
