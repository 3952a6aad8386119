// Decoding one animation segment of transformType 0 (lifting) or 1 (DCT): skinning model,
// residual units, motion compensation, normals and colours. Segments are independent: each
// starts again from the static mesh.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "codec/decoder/diagnostics.h"
#include "codec/decoder/limits.h"
#include "codec/decoder/symbols.h"
#include "codec/ld/ld_segment_layers.h"
#include "codec/mesh/static_mesh.h"
#include "codec/status.h"
#include "codec/syntax/famc_syntax.h"

namespace famc::decoder {

struct DecodeOptions {
  // Residual quality layers (frequency bands) to decode per unit; -1 = all that are coded.
  int snr_layers = -1;
  // LD segments: spatial layers to decode (the first N; -1 = all that are coded). Vertices of
  // the layers left out keep their motion-compensated prediction.
  int spatial_layers = -1;
  // LD segments: temporal levels to decode (hierarchical B frames; 1 = I and P frames only,
  // -1 = all). The frames of the levels left out are not output.
  int temporal_layers = -1;
  // Go on after a rule violation where decoding is still defined, and list it.
  bool lenient = false;
  // Receives the intermediate arrays under the reference dump's names (may be null).
  SymbolSink* symbols = nullptr;
  // Threads for the transforms and motion compensation (0 = one per hardware thread). The
  // result does not depend on it.
  int threads = 0;
  // decode_stream: hand each segment to the sink on a thread of its own while the next one is
  // decoded, unless that one is an LD segment (the sink is still called in stream order, one
  // call at a time).
  bool overlap_sink = false;
  // Caps on frames, clusters, layers, mesh and stream size and working memory, checked before
  // anything is allocated from a stream value (codec/decoder/limits.h).
  DecodeLimits limits;
};

// The output frames 1..F of one segment, frame-major.
struct DecodedSegment {
  size_t index = 0;        // in stream order
  size_t byte_offset = 0;  // of its startCode
  size_t first_frame = 0;  // global index of its first output frame
  int frames = 0;          // F
  size_t vertices = 0, normals = 0, colors = 0;
  bool coords_animated = false, normals_animated = false, colors_animated = false;
  std::vector<float> coords;         // F x V x 3 (the static coordinates when not animated)
  std::vector<float> normal_values;  // F x N x 3 when normals are animated, else empty
  std::vector<float> color_values;   // F x C x 3 when colours are animated, else empty

  const float* frame_coords(int f) const { return coords.data() + size_t(f) * vertices * 3; }
  const float* frame_normals(int f) const { return normal_values.data() + size_t(f) * normals * 3; }
  const float* frame_colors(int f) const { return color_values.data() + size_t(f) * colors * 3; }
};

// Byte offsets of the segment's elements by trace name ("weights.nbits",
// "coordResiduals.layer[1].cabac_size"), for error messages.
using ElementOffsets = std::map<std::string, size_t>;

struct SegmentInput {
  const syntax::AnimationSegment* segment = nullptr;
  size_t index = 0;
  size_t byte_offset = 0;
  size_t first_frame = 0;
  const ElementOffsets* offsets = nullptr;  // may be null
  // LD segments (transformType 2..4): where each LD frame's buffer starts in the stream, and
  // the layered decomposition in use, which an LD segment may keep for the next (in/out).
  const std::vector<size_t>* ld_buffer_offsets = nullptr;
  SharedDecomposition* ld_decomposition = nullptr;
};

// Decodes every transform type: 0 and 1 through the residual units, 2, 3 and 4 through the
// layered decomposition (LD), then motion compensation.
StatusOr<DecodedSegment> decode_segment(const SegmentInput& in, const StaticMesh& mesh,
                                        const DecodeOptions& options, Diagnostics& diag);

}  // namespace famc::decoder
