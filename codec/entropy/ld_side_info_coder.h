// The transmitted layered decomposition (LD_auto 1): the vertex-to-layer RLE (the partition's
// scheme with layer ids in binary_bits(L-1) bypass bins) and, for layer L-1 down to 1, one
// CABAC stream of simplification modes (UEG2, context 61) per layer, concatenated.
#pragma once

#include <cstdint>
#include <vector>

#include "codec/status.h"

namespace famc::cabac {

class BinObserver;
StatusOr<std::vector<int32_t>> decode_vertex_layers(const uint8_t* data, size_t size,
                                                    int32_t layers, size_t vertices,
                                                    BinObserver* observer = nullptr);
std::vector<uint8_t> encode_vertex_layers(const std::vector<int32_t>& vertex_layer, int32_t layers);

// modes[l] = the modes of layer l's vertices in increasing vertex index (modes[0] is empty).
StatusOr<std::vector<std::vector<int32_t>>> decode_simplification_modes(
    const uint8_t* data, size_t size, const std::vector<int32_t>& vertex_layer, int32_t layers,
    BinObserver* observer = nullptr);
std::vector<uint8_t> encode_simplification_modes(const std::vector<std::vector<int32_t>>& modes);

// Vertices of each layer, from a vertex-to-layer map.
std::vector<size_t> layer_sizes(const std::vector<int32_t>& vertex_layer, int32_t layers);

}  // namespace famc::cabac
