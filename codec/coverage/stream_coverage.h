// The coverage points one stream reaches: its syntax (parsed) and, with its static mesh, its
// decoding process and CABAC contexts (decoded, into nothing).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "codec/decoder/segment_decoder.h"
#include "codec/mesh/static_mesh.h"
#include "codec/status.h"

namespace famc::coverage {

struct StreamCoverage {
  std::vector<uint8_t> reached;  // per point of points()
  bool decoded = false;          // with a mesh: the decoding points were measured too
  // The first error: the points up to it still count (an invalid stream covers what it
  // reached before it broke).
  Status status;
};

// Decodes with `options` (all layers by default); null `mesh`: the syntax only.
StreamCoverage measure_stream(const uint8_t* data, size_t size, const StaticMesh* mesh,
                              const decoder::DecodeOptions& options = {});

}  // namespace famc::coverage
