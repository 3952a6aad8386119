#include "codec/ld/ld_frame_buffer.h"

#include <algorithm>
#include <cstring>
#include <string>

#include "codec/entropy/vx3_coder.h"
#include "codec/validate/rules.h"

namespace famc {

namespace {

bool has_pred_bits(int mode) {
  return mode == 3 || mode == 4;
}

// Decodes the Vx3 streams as the reader meets them, keeping each block's residuals, and
// reports them to a BlockTracer when there is one.
class Vx3Measurer {
 public:
  Vx3Measurer(BlockTracer* tracer, const uint8_t* buffer, size_t buffer_offset)
      : tracer_(tracer), buffer_(buffer), buffer_offset_(buffer_offset) {
    if (tracer_) dec_.set_observer(tracer_->observer());
  }

  StatusOr<size_t> measure(const std::string& path, const syntax_rt::PayloadDesc& d,
                           const uint8_t* data, size_t avail, const int64_t* args, size_t nargs) {
    // "internal:": the table gives every Vx3 stream its two arguments, in order.
    if (nargs != 2)
      return Status(StatusCode::kInvalidStream, "internal: Vx3 stream without its arguments");
    if (tracer_) tracer_->begin(path, buffer_offset_ + static_cast<size_t>(data - buffer_));
    if (std::strcmp(d.name, "sigMapAndSigns") == 0) {
      blocks_.emplace_back();
      auto n = dec_.decode_sig_map_and_signs(data, avail, args[0], args[1]);
      if (!n.ok()) return n;
      if (tracer_) {
        const auto& r = dec_.residuals();  // the signs; the magnitudes follow
        const auto zeros = std::count(r.begin(), r.end(), 0);
        const auto negative = std::count_if(r.begin(), r.end(), [](int32_t x) { return x < 0; });
        tracer_->symbol("significantCount", std::to_string(r.size() - static_cast<size_t>(zeros)));
        tracer_->symbol("negativeCount", std::to_string(negative));
      }
      return n;
    }
    if (blocks_.empty())
      return Status(StatusCode::kInvalidStream, "internal: Vx3 stream out of order");
    if (std::strcmp(d.name, "absValuesMinusOne") == 0) {
      auto n = dec_.decode_abs_values(data, avail, args[0], args[1]);
      if (!n.ok()) return n;
      blocks_.back().r = dec_.take_residuals();
      if (tracer_) tracer_->values("r", blocks_.back().r);
      return n;
    }
    auto n = dec_.decode_pred_bits(data, avail, args[0], args[1]);
    if (!n.ok()) return n;
    const auto& p = blocks_.back().pred_bits = dec_.take_pred_bits();
    if (tracer_) {
      tracer_->symbol("linearCount", std::to_string(std::count(p.begin(), p.end(), 1)));
      tracer_->values("bits", p);
    }
    return n;
  }
  std::vector<LDAttributeResiduals>& blocks() { return blocks_; }

 private:
  BlockTracer* tracer_;
  const uint8_t* buffer_;
  size_t buffer_offset_;
  cabac::Vx3Decoder dec_;
  std::vector<LDAttributeResiduals> blocks_;
};

}  // namespace

StatusOr<LDFrameContent> parse_ld_frame_buffer(const syntax::LDFrame& frame, size_t buffer_offset,
                                               const std::vector<size_t>& layer_sizes,
                                               uint32_t encoded_layers, LDAnimated animated,
                                               syntax_rt::TraceSink* trace, BlockTracer* symbols) {
  // Not a check a stream can fail: the table bounds numberOfEncodedLayers by
  // numberOfDecomposedLayers, the decomposition's layer count.
  if (encoded_layers > layer_sizes.size())
    return Status(StatusCode::kInvalidStream,
                  "LD.numberOfEncodedLayers " + std::to_string(encoded_layers) + " exceeds the " +
                      std::to_string(layer_sizes.size()) + " layers of the decomposition");
  LDFrameContent out;
  Vx3Measurer measurer(symbols, frame.buffer.data(), buffer_offset);
  syntax_rt::SyntaxReader reader(frame.buffer.data(), frame.buffer.size(), trace, buffer_offset);
  reader.set_measurer([&](const std::string& path, const syntax_rt::PayloadDesc& d,
                          const uint8_t* data, size_t avail, const int64_t* args, size_t nargs) {
    return measurer.measure(path, d, data, avail, args, nargs);
  });
  out.layers.resize(encoded_layers);
  reader.enter("LD");
  for (uint32_t l = 0; l < encoded_layers; ++l) {
    const size_t n = layer_sizes[l];
    if (trace)
      trace->mark("  spatial layer " + std::to_string(l) + ": " + std::to_string(n) + " vertices");
    const size_t first = measurer.blocks().size();
    Status st =
        syntax::visit(reader, out.layers[l], static_cast<int64_t>(n), animated.coord,
                      animated.normal, animated.color, has_pred_bits(frame.coordPredMode),
                      has_pred_bits(frame.normalPredMode), has_pred_bits(frame.colorPredMode));
    if (st.code() == StatusCode::kTruncated)  // the buffer ends, not the stream
      return rule_error(rule::kLdBufferSize, st.message() + " (LD.frame.bufSize " +
                                                 std::to_string(frame.buffer.size()) + ")");
    FAMC_TRY(st);
    auto& blocks = measurer.blocks();
    size_t b = first;
    for (auto [on, list] :
         {std::pair<bool, std::vector<LDAttributeResiduals>*>{animated.coord, &out.coord},
          {animated.normal, &out.normal},
          {animated.color, &out.color}})
      if (on) list->push_back(std::move(blocks[b++]));
  }
  reader.leave();
  if (reader.byte_pos() != frame.buffer.size())
    return rule_error(rule::kLdBufferSize,
                      "LD.frame.buffer at byte " + std::to_string(buffer_offset) +
                          ": its Vx3 blocks end after " + std::to_string(reader.byte_pos()) +
                          " of its " + std::to_string(frame.buffer.size()) + " bytes");
  return out;
}

}  // namespace famc
