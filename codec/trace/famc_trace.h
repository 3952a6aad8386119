// The canonical trace of a whole stream: every syntax element of the segments and, when the
// static mesh is known, the elements inside LD frame buffers (which need the entropy decoder
// and the spatial layers' sizes), in stream order.
#pragma once

#include <cstdint>
#include <string>

#include "codec/decoder/limits.h"
#include "codec/mesh/static_mesh.h"
#include "codec/status.h"
#include "codec/trace/block_trace.h"

namespace famc {

struct TraceResult {
  std::string text;                // the trace, up to the error when there is one
  Status status;                   // the first error
  size_t unparsed_ld_buffers = 0;  // LD frame buffers left opaque (no static mesh)
};

// Levels above kSyntax decode every CABAC block and need the static mesh.
TraceResult trace_stream(const uint8_t* data, size_t size, const StaticMesh* mesh,
                         TraceLevel level = TraceLevel::kSyntax);
// The same, with the caps of codec/decoder/limits.h checked before each segment's blocks are
// decoded (the defaults above).
TraceResult trace_stream(const uint8_t* data, size_t size, const StaticMesh* mesh, TraceLevel level,
                         const decoder::DecodeLimits& limits);

}  // namespace famc
