// The conformance suite manifest (conformance/README.md): an XML file naming, per case, the
// stream, its static mesh, the decode options and what is expected of a decoder.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "codec/status.h"

namespace famc::conformance {

enum class CaseType { kDecode, kInvalid, kEncode };
const char* case_type_name(CaseType type);

struct DecodeSettings {
  int snr_layers = -1;  // -1: all
  int spatial_layers = -1;
  int temporal_layers = -1;
  bool lenient = false;
  bool is_default() const {
    return snr_layers < 0 && spatial_layers < 0 && temporal_layers < 0 && !lenient;
  }
};

struct GeometryExpectation {
  std::string path;  // the reference canonical decoded text
  std::string md5;   // of that file, optional
  // Coordinates: within coord_tolerance (absolute) when set, else coord_tolerance_bbox x
  // bbox_diag (bbox_diag: attribute, else the reference's frame-0 bounding-box diagonal).
  std::optional<double> coord_tolerance;
  double coord_tolerance_bbox = 1e-6;
  std::optional<double> bbox_diag;
  double normal_tolerance = 1e-5;
  double color_tolerance = 1e-5;
};

struct ErrorExpectation {
  std::string contains;  // a substring of the error message ("" = any)
  int64_t offset = -1;   // the byte offset the error names (-1 = any)
  std::string code;      // invalid_stream, truncated ... ("" = any rejection)
};

struct Case {
  std::string name;
  CaseType type = CaseType::kDecode;
  int line = 0;            // in the manifest
  std::string stream;      // resolved path
  std::string stream_md5;  // expected, optional ("" = not checked)
  // Optional: a copy of the expected stream; when the md5 differs, the report names the
  // first differing byte.
  std::string stream_reference;
  std::string mesh;  // resolved path ("" for none)
  DecodeSettings options;
  std::optional<GeometryExpectation> decoded;
  std::optional<std::string> trace;  // resolved path of the reference trace
  bool roundtrip = false;
  std::optional<ErrorExpectation> error;  // invalid cases
  // Encoder cases: the input animation (read_animation; `mesh` is its static mesh, when it
  // has none), famc encode's options by name without the dashes ("segment-size", "8"), and
  // `stream`, when given, the expected stream (for the first differing byte). The stream
  // made is decoded and judged like a decode case's, and against the encoder's
  // reconstruction.
  std::string input;
  std::vector<std::pair<std::string, std::string>> encoder_options;
  double timeout_seconds = 0;  // 0: the suite's
  // Informative: what the case is in the suite for, and, when the reference decoder is known
  // to mishandle a valid stream, how ("" when it decodes it as famc does).
  std::string purpose, reference_decoder;
};

struct Suite {
  std::string path;  // of the manifest
  std::string name;
  std::string base_dir;  // where relative case paths start
  double timeout_seconds = 60;
  std::vector<Case> cases;
};

// Reads and checks a manifest; every unknown element or attribute is an error naming its line.
StatusOr<Suite> load_suite(const std::string& path);
StatusOr<Suite> parse_suite(const std::string& xml, const std::string& path);

// "${NAME}" and "${NAME:-default}" replaced from the environment.
std::string expand_variables(const std::string& text);
// `path` against `dir` unless it is absolute.
std::string resolve_path(const std::string& dir, const std::string& path);
std::string directory_of(const std::string& path);

}  // namespace famc::conformance
