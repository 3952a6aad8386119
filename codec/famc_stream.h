// A FAMC stream: a plain concatenation of animation segments, parsed and written
// through the code generated from syntax/famc.xml.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

#include "codec/status.h"
#include "codec/syntax/famc_syntax.h"
#include "codec/syntax/visitors.h"

namespace famc {

using syntax::AnimationSegment;
using syntax_rt::TraceSink;

// What one segment hands to the next: LD segments may reuse the last decomposition.
struct StreamState {
  int64_t inheritedDecomposedLayers = 0;
  void advance(const AnimationSegment& seg);
};

// Calls on_segment with each segment in stream order (it may move the segment away).
using SegmentCallback =
    std::function<Status(AnimationSegment& seg, size_t index, size_t byte_offset)>;

// Parses a whole stream, strictly: every segment must parse and fill exactly its
// animationSegmentSize, and nothing may follow the last one. With a TraceSink, reports
// every element and the structure marks (segment starts, end_of_segment, end_of_stream).
Status parse_stream(const uint8_t* data, size_t size, const SegmentCallback& on_segment,
                    TraceSink* trace = nullptr);

// The same, with a reader hook that learns where each payload starts.
Status parse_stream(const uint8_t* data, size_t size, const SegmentCallback& on_segment,
                    TraceSink* trace, syntax_rt::SyntaxReader::PayloadObserver payloads);

struct Stream {
  std::vector<AnimationSegment> segments;
};

StatusOr<Stream> read_stream(const uint8_t* data, size_t size, TraceSink* trace = nullptr);

// Appends the encoded segment; every rule is checked before anything is written.
Status write_segment(const AnimationSegment& seg, const StreamState& state,
                     std::vector<uint8_t>& out);
Status write_stream(const Stream& stream, std::vector<uint8_t>& out);

// Sets every size element (cabac_size, bufSize, buffer sizes, animationSegmentSize)
// from the payloads it describes, so that a producer need not count bytes.
Status finalize_sizes(AnimationSegment& seg, const StreamState& state);
// The same for every segment of a stream, in order.
Status finalize_sizes(Stream& stream);

// Bytes a segment takes, and those of its parts, for summaries.
struct SegmentSizes {
  size_t total = 0, header = 0, global_motion = 0, partition = 0, affine_transforms = 0,
         weights = 0, normal_predictors = 0, residual_headers = 0, residual_layers = 0, lift_ld = 0,
         ld_header = 0, ld_frames = 0;
};
StatusOr<SegmentSizes> measure_segment(const AnimationSegment& seg, const StreamState& state);

}  // namespace famc
