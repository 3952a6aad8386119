// Where a segment's bytes go, beyond measure_segment's parts (famc_stream.h): the bytes of each
// residual quality layer, and the LD frames one by one, in coding order, with their display
// index, type, references, temporal level and predictors. For analysers (famc inspect).
#pragma once

#include <cstddef>
#include <vector>

#include "codec/famc_stream.h"
#include "codec/status.h"

namespace famc::inspect {

// Bytes of residualLayer[l] (every attribute's CABAC block of quality layer l, sizes
// included), for l = 0 .. layers - 1; empty for LD segments (transformType >= 2).
std::vector<size_t> residual_layer_bytes(const AnimationSegment& seg);

struct LDFrameCost {
  int coding = 0;            // j, the index in coding (decoding) order
  int display = 0;           // display index within the segment's LD frames
  int type = 0;              // frameType: 0 I, 1 P, 2 B
  int ref0 = -1, ref1 = -1;  // coding indices of the references (-1: none)
  int temporal_level = 0;    // ld_temporal_levels: 0 for I and P frames
  int coord_pred = 0, normal_pred = 0, color_pred = 0;  // prediction modes 0..4
  size_t bytes = 0;  // the frame's syntax: its 9-byte header and its buffer
};

// One entry per LD frame, in coding order; kInvalidStream when the display indices are not a
// permutation (ld_display_order).
StatusOr<std::vector<LDFrameCost>> ld_frame_costs(const syntax::LDSegment& ld);

}  // namespace famc::inspect
