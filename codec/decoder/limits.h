// Caps on what a stream may make the decoder allocate. Every size the decoder allocates from
// (frames, clusters, layers, the mesh it animates, the stream itself) is checked against them
// before the allocation, so that a hostile stream ends in a clear error instead of an
// out-of-memory kill. The defaults are far above any real animation; lower them to decode
// untrusted input in a tight memory budget.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>

#include "codec/mesh/static_mesh.h"
#include "codec/status.h"
#include "codec/syntax/famc_syntax.h"

namespace famc::decoder {

struct DecodeLimits {
  size_t max_frames = size_t{1} << 20;         // output frames of the whole stream
  size_t max_vertices = size_t{1} << 24;       // vertices, normals, colours of the static mesh
  size_t max_clusters = size_t{1} << 20;       // numberOfClusters
  size_t max_layers = 255;                     // quality layers and LD layers of a unit
  size_t max_payload_bytes = size_t{1} << 32;  // the stream
  // Working memory of one segment: its decoded values, coefficients and DCT basis.
  size_t max_memory_bytes = size_t{16} << 30;
};

// Where an element of the segment starts ("numberOfFrames" -> byte offset).
using OffsetLookup = std::function<size_t(const std::string& element)>;

// The stream's size and the static mesh, before anything is parsed.
Status check_stream_limits(size_t stream_bytes, const StaticMesh& mesh, const DecodeLimits& limits);

// One parsed segment against `mesh`: frames (and `frames_before`, the output frames of the
// earlier segments), clusters, layers and the estimated working memory. Errors are kUnsupported,
// "ELEMENT at byte N: VALUE ... above the limit of CAP (max_...)".
Status check_segment_limits(const syntax::AnimationSegment& seg, const StaticMesh& mesh,
                            size_t frames_before, const DecodeLimits& limits,
                            const OffsetLookup& offset_of);

// Bytes check_segment_limits estimates the segment needs.
size_t estimated_segment_memory(const syntax::AnimationSegment& seg, const StaticMesh& mesh);

}  // namespace famc::decoder
