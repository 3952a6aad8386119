#include "codec/famc_stream.h"

#include <string>

namespace famc {

namespace {

// The generated visit functions take non-const structs (one body serves reading too);
// writing and sizing never modify them.
AnimationSegment& mutable_ref(const AnimationSegment& seg) {
  return const_cast<AnimationSegment&>(seg);
}

template <class T, class... Args>
size_t bytes_of(T& part, Args... args) {
  syntax_rt::SyntaxSizer sizer;
  if (!syntax::visit(sizer, part, args...).ok()) return 0;
  return sizer.bytes();
}

}  // namespace

void StreamState::advance(const AnimationSegment& seg) {
  if (seg.transformType >= 2) inheritedDecomposedLayers = seg.LD.numberOfDecomposedLayers;
}

Status parse_stream(const uint8_t* data, size_t size, const SegmentCallback& on_segment,
                    TraceSink* trace) {
  return parse_stream(data, size, on_segment, trace, nullptr);
}

Status parse_stream(const uint8_t* data, size_t size, const SegmentCallback& on_segment,
                    TraceSink* trace, syntax_rt::SyntaxReader::PayloadObserver payloads) {
  syntax_rt::SyntaxReader reader(data, size, trace);
  if (payloads) reader.set_payload_observer(std::move(payloads));
  StreamState state;
  size_t index = 0;
  while (reader.byte_pos() < size) {
    const size_t offset = reader.byte_pos();
    if (trace) trace->mark("---- animation segment " + std::to_string(index) + " ----");
    AnimationSegment seg;
    FAMC_TRY(syntax::visit(reader, seg, state.inheritedDecomposedLayers));
    if (trace)
      trace->element_bits(reader.bit_pos(), reader.bit_pos(), "end_of_segment", "",
                          "(bytes parsed so far)");
    state.advance(seg);
    FAMC_TRY(on_segment(seg, index, offset));
    ++index;
  }
  if (index == 0)
    return Status(StatusCode::kTruncated, "byte 0: the stream is empty (no animation segment)");
  if (trace)
    trace->element_bits(reader.bit_pos(), reader.bit_pos(), "end_of_stream", "", "(no more bytes)");
  return Status();
}

StatusOr<Stream> read_stream(const uint8_t* data, size_t size, TraceSink* trace) {
  Stream stream;
  Status st = parse_stream(
      data, size,
      [&](AnimationSegment& seg, size_t, size_t) {
        stream.segments.push_back(std::move(seg));
        return Status();
      },
      trace);
  if (!st.ok()) return st;
  return stream;
}

Status write_segment(const AnimationSegment& seg, const StreamState& state,
                     std::vector<uint8_t>& out) {
  // Written to the side first, so that a rule broken half-way leaves `out` as it was.
  std::vector<uint8_t> bytes;
  syntax_rt::SyntaxWriter writer(bytes);
  FAMC_TRY(syntax::visit(writer, mutable_ref(seg), state.inheritedDecomposedLayers));
  out.insert(out.end(), bytes.begin(), bytes.end());
  return Status();
}

Status write_stream(const Stream& stream, std::vector<uint8_t>& out) {
  StreamState state;
  for (const AnimationSegment& seg : stream.segments) {
    FAMC_TRY(write_segment(seg, state, out));
    state.advance(seg);
  }
  return Status();
}

Status finalize_sizes(AnimationSegment& seg, const StreamState& state) {
  syntax_rt::SyntaxSizer sizer(/*fix_sizes=*/true);
  return syntax::visit(sizer, seg, state.inheritedDecomposedLayers);
}

Status finalize_sizes(Stream& stream) {
  StreamState state;
  for (AnimationSegment& seg : stream.segments) {
    FAMC_TRY(finalize_sizes(seg, state));
    state.advance(seg);
  }
  return Status();
}

StatusOr<SegmentSizes> measure_segment(const AnimationSegment& seg, const StreamState& state) {
  AnimationSegment& s = mutable_ref(seg);
  SegmentSizes z;
  z.total = bytes_of(s, state.inheritedDecomposedLayers);
  if (z.total == 0) return Status(StatusCode::kInvalidArgument, "the segment cannot be sized");
  if (s.isCoordAnimated) {
    z.global_motion = bytes_of(s.globalMotion, int64_t{1});
    z.partition = bytes_of(s.partition);
    z.affine_transforms = bytes_of(s.affineTransforms, int64_t{1});
    z.weights = bytes_of(s.weights);
  }
  if (s.isNormalAnimated && s.maskPred == 3) z.normal_predictors = bytes_of(s.normalPredictors);
  if (s.transformType <= 1) {
    if (s.isCoordAnimated) z.residual_headers += bytes_of(s.coordResiduals, int64_t{0});
    if (s.isNormalAnimated) z.residual_headers += bytes_of(s.normalResiduals, int64_t{0});
    if (s.isColorAnimated) z.residual_headers += bytes_of(s.colorResiduals, int64_t{0});
    for (auto& layer : s.residualLayer)
      for (auto* b : {&layer.coord, &layer.normal, &layer.color})
        if (!b->bytes.empty()) z.residual_layers += bytes_of(*b);
  }
  if (s.transformType == 3)
    z.lift_ld = bytes_of(s.liftLD, int64_t{s.isCoordAnimated}, int64_t{s.isNormalAnimated},
                         int64_t{s.isColorAnimated});
  if (s.transformType >= 2) {
    for (size_t j = 0; j < s.LD.frame.size(); ++j)
      z.ld_frames += bytes_of(s.LD.frame[j], static_cast<int64_t>(j));
    const size_t ld = bytes_of(
        s.LD, int64_t{s.isCoordAnimated}, int64_t{s.isNormalAnimated}, int64_t{s.isColorAnimated},
        static_cast<int64_t>(s.numberOfFrames) - 1, state.inheritedDecomposedLayers);
    z.ld_header = ld - z.ld_frames;
  }
  z.header = z.total - z.global_motion - z.partition - z.affine_transforms - z.weights -
             z.normal_predictors - z.residual_headers - z.residual_layers - z.lift_ld -
             z.ld_header - z.ld_frames;
  return z;
}

}  // namespace famc
