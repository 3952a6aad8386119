// The canonical trace of a whole stream: every syntax element of the segments and, when the
// static mesh is known, the elements inside LD frame buffers (which need the entropy decoder
// and the spatial layers' sizes), in stream order.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "codec/decoder/limits.h"
#include "codec/mesh/static_mesh.h"
#include "codec/status.h"
#include "codec/trace/block_trace.h"

namespace famc {

// Where one line of the trace lies in the stream.
struct TraceSpan {
  enum Kind : uint8_t {
    kMark,     // a '#' line: no bits
    kElement,  // a syntax element: its bits [begin_bit, end_bit) (equal for end_of_segment)
    kBlock,    // below the syntax level: at the byte its line names (begin = end): its CABAC
               // block's first byte, or at the bins level the byte of the bin
  };
  Kind kind = kMark;
  size_t begin_bit = 0, end_bit = 0;
};

// A payload that a size element declares (CABAC blocks, LD frame buffers): it starts where
// its size element ends.
struct TracePayload {
  std::string path;  // "globalMotion.layer[0].bytes", "LD.frame.buffer"
  size_t offset = 0, size = 0;
};

struct TraceResult {
  std::string text;                    // the trace, up to the error when there is one
  Status status;                       // the first error
  size_t unparsed_ld_buffers = 0;      // LD frame buffers left opaque (no static mesh)
  std::vector<TraceSpan> spans;        // one per line of `text`
  std::vector<TracePayload> payloads;  // in stream order
};

// Levels above kSyntax decode every CABAC block and need the static mesh.
TraceResult trace_stream(const uint8_t* data, size_t size, const StaticMesh* mesh,
                         TraceLevel level = TraceLevel::kSyntax);
// The same, with the caps of codec/decoder/limits.h checked before each segment's blocks are
// decoded (the defaults above).
TraceResult trace_stream(const uint8_t* data, size_t size, const StaticMesh* mesh, TraceLevel level,
                         const decoder::DecodeLimits& limits);

}  // namespace famc
