#include "codec/ld/ld_frame_buffer.h"

#include <cstring>
#include <string>

#include "codec/entropy/vx3_coder.h"

namespace famc {

namespace {

bool has_pred_bits(int mode) { return mode == 3 || mode == 4; }

// Decodes the Vx3 streams as the reader meets them, keeping each block's residuals.
class Vx3Measurer {
 public:
  StatusOr<size_t> measure(const syntax_rt::PayloadDesc& d, const uint8_t* data, size_t avail,
                           const int64_t* args, size_t nargs) {
    if (nargs != 2) return Status(StatusCode::kInvalidStream, "internal: Vx3 stream without its arguments");
    if (std::strcmp(d.name, "sigMapAndSigns") == 0) {
      blocks_.emplace_back();
      auto n = dec_.decode_sig_map_and_signs(data, avail, args[0], args[1]);
      if (n.ok()) blocks_.back().r = dec_.residuals();
      return n;
    }
    if (blocks_.empty()) return Status(StatusCode::kInvalidStream, "internal: Vx3 stream out of order");
    if (std::strcmp(d.name, "absValuesMinusOne") == 0) {
      auto n = dec_.decode_abs_values(data, avail, args[0], args[1]);
      if (n.ok()) blocks_.back().r = dec_.residuals();
      return n;
    }
    auto n = dec_.decode_pred_bits(data, avail, args[0], args[1]);
    if (n.ok()) blocks_.back().pred_bits = dec_.pred_bits();
    return n;
  }
  std::vector<LDAttributeResiduals>& blocks() { return blocks_; }

 private:
  cabac::Vx3Decoder dec_;
  std::vector<LDAttributeResiduals> blocks_;
};

}  // namespace

StatusOr<LDFrameContent> parse_ld_frame_buffer(const syntax::LDFrame& frame, size_t buffer_offset,
                                               const std::vector<size_t>& layer_sizes,
                                               uint32_t encoded_layers, LDAnimated animated,
                                               syntax_rt::TraceSink* trace) {
  if (encoded_layers > layer_sizes.size())
    return Status(StatusCode::kInvalidStream,
                  "LD.numberOfEncodedLayers " + std::to_string(encoded_layers) + " exceeds the " +
                      std::to_string(layer_sizes.size()) + " layers of the decomposition");
  LDFrameContent out;
  Vx3Measurer measurer;
  syntax_rt::SyntaxReader reader(frame.buffer.data(), frame.buffer.size(), trace, buffer_offset);
  reader.set_measurer([&](const syntax_rt::PayloadDesc& d, const uint8_t* data, size_t avail,
                          const int64_t* args, size_t nargs) {
    return measurer.measure(d, data, avail, args, nargs);
  });
  out.layers.resize(encoded_layers);
  reader.enter("LD");
  for (uint32_t l = 0; l < encoded_layers; ++l) {
    const size_t n = layer_sizes[l];
    if (trace)
      trace->mark("  spatial layer " + std::to_string(l) + ": " + std::to_string(n) + " vertices");
    const size_t first = measurer.blocks().size();
    FAMC_TRY(syntax::visit(reader, out.layers[l], static_cast<int64_t>(n), animated.coord, animated.normal,
                           animated.color, has_pred_bits(frame.coordPredMode),
                           has_pred_bits(frame.normalPredMode), has_pred_bits(frame.colorPredMode)));
    auto& blocks = measurer.blocks();
    size_t b = first;
    for (auto [on, list] : {std::pair<bool, std::vector<LDAttributeResiduals>*>{animated.coord, &out.coord},
                            {animated.normal, &out.normal},
                            {animated.color, &out.color}})
      if (on) list->push_back(std::move(blocks[b++]));
  }
  reader.leave();
  if (reader.byte_pos() != frame.buffer.size())
    return Status(StatusCode::kInvalidStream,
                  "LD.frame.buffer at byte " + std::to_string(buffer_offset) + ": its Vx3 blocks end after " +
                      std::to_string(reader.byte_pos()) + " of its " + std::to_string(frame.buffer.size()) +
                      " bytes");
  return out;
}

}  // namespace famc
