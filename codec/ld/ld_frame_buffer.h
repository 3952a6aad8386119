// The contents of one LD frame buffer: for each coded spatial layer, a Vx3 block per
// animated attribute (coord, normal, colour), parsed through the generated LDLayerBuffer
// syntax with the Vx3 entropy decoder measuring each length-less CABAC stream.
#pragma once

#include <cstdint>
#include <vector>

#include "codec/status.h"
#include "codec/syntax/famc_syntax.h"
#include "codec/syntax/visitors.h"
#include "codec/trace/block_trace.h"

namespace famc {

struct LDAttributeResiduals {
  std::vector<int32_t> r;          // 3 per vertex of the layer, in layer coding order
  std::vector<uint8_t> pred_bits;  // per vertex, when the prediction mode is 3 or 4
};

struct LDFrameContent {
  std::vector<syntax::LDLayerBuffer> layers;  // the syntax, per coded layer
  // Decoded residuals per coded layer: coord, normal, color (empty when not animated).
  std::vector<LDAttributeResiduals> coord, normal, color;
};

struct LDAnimated {
  bool coord = false, normal = false, color = false;
};

// `buffer_offset`: where the frame's buffer starts in the stream (for traces and errors).
// `layer_sizes[l]`: vertices of spatial layer l; the first `frame`-independent
// numberOfEncodedLayers of them are coded.
StatusOr<LDFrameContent> parse_ld_frame_buffer(const syntax::LDFrame& frame, size_t buffer_offset,
                                               const std::vector<size_t>& layer_sizes,
                                               uint32_t encoded_layers, LDAnimated animated,
                                               syntax_rt::TraceSink* trace,
                                               BlockTracer* symbols = nullptr);

}  // namespace famc
