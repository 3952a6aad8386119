#include "codec/entropy/ld_side_info_coder.h"

#include <string>

#include "codec/coverage/coverage.h"
#include "codec/entropy/binarization.h"
#include "codec/entropy/block_status.h"
#include "codec/entropy/partition_coder.h"
#include "codec/validate/rules.h"

namespace famc::cabac {

namespace {
constexpr uint32_t kMaxMode =
    7;  // half-edge collapse onto ring[0..5], or the two valence-6 retriangulations
}

StatusOr<std::vector<int32_t>> decode_vertex_layers(const uint8_t* data, size_t size,
                                                    int32_t layers, size_t vertices,
                                                    BinObserver* observer) {
  if (layers < 2)
    return rule_error(
        rule::kLdTransmittedLayers,
        "a transmitted decomposition needs at least 2 layers, not " + std::to_string(layers));
  auto p = decode_partition(data, size, layers, vertices,
                            coverage::observer_for(observer, coverage::Block::kVertexLayer),
                            {rule::kLdLayerId, rule::kLdLayerRun});
  if (!p.ok()) return p.status();
  return std::move(p->labels);
}

std::vector<uint8_t> encode_vertex_layers(const std::vector<int32_t>& vertex_layer,
                                          int32_t layers) {
  return encode_partition(vertex_layer, layers);
}

std::vector<size_t> layer_sizes(const std::vector<int32_t>& vertex_layer, int32_t layers) {
  std::vector<size_t> sizes(static_cast<size_t>(layers), 0);
  for (int32_t l : vertex_layer)
    if (l >= 0 && l < layers) ++sizes[static_cast<size_t>(l)];
  return sizes;
}

StatusOr<std::vector<std::vector<int32_t>>> decode_simplification_modes(
    const uint8_t* data, size_t size, const std::vector<int32_t>& vertex_layer, int32_t layers,
    BinObserver* observer) {
  std::vector<std::vector<int32_t>> modes(static_cast<size_t>(layers));
  const std::vector<size_t> sizes = layer_sizes(vertex_layer, layers);
  size_t at = 0;
  for (int32_t l = layers - 1; l >= 1; --l) {
    Decoder d(data + at, size - at);
    d.set_observer(coverage::observer_for(observer, coverage::Block::kSimplificationModes));
    Context ctx = Context::from_init(kInit61);
    d.name_context(ctx, "mode");
    bool overflow = false;
    auto& list = modes[static_cast<size_t>(l)];
    for (size_t i = 0; i < sizes[static_cast<size_t>(l)]; ++i) {
      const uint32_t m = decode_ueg2(d, ctx, overflow);
      if (overflow || d.overrun() || m > kMaxMode)
        return rule_error(
            overflow || d.overrun() ? rule::kCabacOverrun : rule::kLdSimplificationMode,
            "layer " + std::to_string(l) + ", vertex " + std::to_string(i) +
                ": simplification mode " + std::to_string(m) + " is above 7 (or the stream ends)");
      list.push_back(static_cast<int32_t>(m));
    }
    auto used = finish_unsized(d, size - at);
    if (!used.ok())  // the message keeps its rule tag
      return Status(StatusCode::kInvalidStream,
                    "layer " + std::to_string(l) + ": " + used.status().message());
    at += *used;
  }
  if (at != size)
    return rule_error(rule::kCabacConsumption, "the simplification modes end after " +
                                                   std::to_string(at) + " of the buffer's " +
                                                   std::to_string(size) + " bytes");
  return modes;
}

std::vector<uint8_t> encode_simplification_modes(const std::vector<std::vector<int32_t>>& modes) {
  std::vector<uint8_t> out;
  for (size_t l = modes.size(); l-- > 1;) {
    Encoder e;
    Context ctx = Context::from_init(kInit61);
    for (int32_t m : modes[l]) encode_ueg2(e, ctx, static_cast<uint32_t>(m));
    e.terminate(1);
    const auto bytes = e.take();
    out.insert(out.end(), bytes.begin(), bytes.end());
  }
  return out;
}

}  // namespace famc::cabac
