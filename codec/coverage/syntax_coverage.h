// Syntax coverage of parsed structures: walks them with syntax_rt::SyntaxCoverage and marks
// the points they reach in this thread's recorder (codec/coverage/coverage.h).
#pragma once

#include <cstdint>

#include "codec/famc_stream.h"
#include "codec/syntax/famc_syntax.h"

namespace famc::coverage {

// A segment as the reader filled it; `state` is what the earlier segments handed on, and
// moves on past this one.
void cover_segment(const syntax::AnimationSegment& seg, StreamState& state);

// One spatial layer of an LD frame buffer, with the arguments it was read with.
void cover_ld_layer(const syntax::LDLayerBuffer& layer, int64_t values, bool coord, bool normal,
                    bool color, bool coord_bits, bool normal_bits, bool color_bits);

}  // namespace famc::coverage
