// Strict conformance check of a FAMC stream: every syntax rule of the table (ranges, fixed
// values, sizes, trailing bytes), exact consumption of every CABAC stream, and, with the static
// mesh, every rule of the decoding process (consistency with the mesh, layer counts, weights,
// cluster ids, ...). Each violation carries a rule id, the element and its byte offset.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "codec/decoder/limits.h"
#include "codec/mesh/static_mesh.h"
#include "codec/status.h"

namespace famc {

struct StreamViolation {
  std::string rule;     // "syntax.range", "cabac.consumption", "AnimationSegment.1", ...
  std::string element;  // "animationSegmentSize", "coordResiduals.layer[0]"
  size_t byte_offset = 0;
  std::string message;  // what is wrong, in full
};

struct ValidationReport {
  size_t bytes = 0;
  size_t segments = 0;        // parsed before the first syntax violation
  bool mesh_checked = false;  // the decoding-process rules were checked too
  std::vector<StreamViolation> violations;
  bool conforms() const { return violations.empty(); }
};

// Without a mesh only the syntax and what needs no mesh are checked (mesh_checked = false).
ValidationReport validate_stream(const uint8_t* data, size_t size, const StaticMesh* mesh);
// The same, decoding within the caps of codec/decoder/limits.h (a cap reached is reported as
// a "limit" violation: the stream may conform, but was not checked to the end).
ValidationReport validate_stream(const uint8_t* data, size_t size, const StaticMesh* mesh,
                                 const decoder::DecodeLimits& limits);

// The rule id and element a library error message stands for ("ELEMENT at byte N: ...").
StreamViolation classify_error(const Status& st);

std::string validation_json(const std::string& stream, const ValidationReport& r);

}  // namespace famc
