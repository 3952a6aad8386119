// Every CABAC block decoder on hostile payloads. Byte 0 picks the decoder, the next bytes give
// its parameters (within the ranges the segment decoder lets through), the rest is the payload.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "codec/entropy/ld_side_info_coder.h"
#include "codec/entropy/normal_predictor_coder.h"
#include "codec/entropy/partition_coder.h"
#include "codec/entropy/residual_coder.h"
#include "codec/entropy/vx3_coder.h"
#include "codec/entropy/weights_coder.h"

namespace {

// Parameter bytes, then the payload; missing parameter bytes read as 0.
struct Input {
  const uint8_t* data;
  size_t size;
  size_t at = 0;
  uint32_t byte() { return at < size ? data[at++] : 0u; }
  uint32_t u16() {
    const uint32_t hi = byte();
    return (hi << 8) | byte();
  }
  const uint8_t* rest() const { return data + std::min(at, size); }
  size_t rest_size() const { return size - std::min(at, size); }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace famc::cabac;
  Input in{data, size};
  const uint32_t which = in.byte() % 8;
  switch (which) {
    case 0: {  // partition: clusters 1..256, vertices 1..4096
      const int32_t clusters = static_cast<int32_t>(in.byte()) + 1;
      const size_t vertices = in.u16() % 4096 + 1;
      (void)decode_partition(in.rest(), in.rest_size(), clusters, vertices);
      break;
    }
    case 1: {  // weights: nbits 0..31, labels from the next bytes
      const int nbits = static_cast<int>(in.byte() % 32);
      const int32_t clusters = static_cast<int32_t>(in.byte() % 16) + 1;
      const size_t vertices = in.byte() % 64 + 1;
      std::vector<int32_t> labels(vertices);
      for (auto& l : labels) l = static_cast<int32_t>(in.byte() % static_cast<uint32_t>(clusters));
      (void)decode_weights(in.rest(), in.rest_size(), nbits, labels, clusters);
      break;
    }
    case 2: {  // normal predictors: 1..4096 normals
      const size_t normals = in.u16() % 4096 + 1;
      (void)decode_normal_predictors(in.rest(), in.rest_size(), normals);
      break;
    }
    case 3: {  // residual block: nbr 1..1024 vectors, len 1..64 coefficients
      const int nbr = static_cast<int>(in.u16() % 1024) + 1;
      const int len = static_cast<int>(in.byte() % 64) + 1;
      (void)decode_residual_block(in.rest(), in.rest_size(), nbr, len);
      break;
    }
    case 4: {  // Vx3: the three unsized streams, one after the other, as in an LD buffer
      const int64_t vertices = in.u16() % 4096;
      const int64_t sig_init = in.byte();
      const int64_t abs_init = in.byte();
      const int64_t planes = in.byte() % 40;
      const int64_t pred_init = in.byte();
      Vx3Decoder d;
      size_t at = 0;
      auto n = d.decode_sig_map_and_signs(in.rest(), in.rest_size(), vertices * 3, sig_init);
      if (!n.ok()) break;
      at += *n;
      n = d.decode_abs_values(in.rest() + at, in.rest_size() - at, abs_init, planes);
      if (!n.ok()) break;
      at += *n;
      (void)d.decode_pred_bits(in.rest() + at, in.rest_size() - at, vertices, pred_init);
      break;
    }
    case 5: {  // LD vertex-to-layer RLE: layers 1..32, vertices 1..4096
      const int32_t layers = static_cast<int32_t>(in.byte() % 32) + 1;
      const size_t vertices = in.u16() % 4096 + 1;
      (void)decode_vertex_layers(in.rest(), in.rest_size(), layers, vertices);
      break;
    }
    case 6: {  // LD simplification modes, for a layer map from the next bytes
      const int32_t layers = static_cast<int32_t>(in.byte() % 8) + 1;
      const size_t vertices = in.byte() % 128 + 1;
      std::vector<int32_t> vertex_layer(vertices);
      for (auto& l : vertex_layer)
        l = static_cast<int32_t>(in.byte() % static_cast<uint32_t>(layers));
      (void)decode_simplification_modes(in.rest(), in.rest_size(), vertex_layer, layers);
      break;
    }
    default: {  // the partition, then the weights on what it decoded, as a segment does
      const int32_t clusters = static_cast<int32_t>(in.byte() % 16) + 1;
      const size_t vertices = in.byte() % 256 + 1;
      const int nbits = static_cast<int>(in.byte() % 32);
      const size_t split = std::min<size_t>(in.u16(), in.rest_size());
      auto p = decode_partition(in.rest(), split, clusters, vertices);
      if (!p.ok()) break;
      (void)decode_weights(in.rest() + split, in.rest_size() - split, nbits, p->labels, clusters);
      break;
    }
  }
  return 0;
}
