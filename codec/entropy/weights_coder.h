// Animation weights (one CABAC stream): the filter bin of every vertex (1 = explicit
// weights), the cluster adjacency lists, then the quantised weights in bit-planes, MSB first.
#pragma once

#include <cstdint>
#include <vector>

#include "codec/status.h"

namespace famc::cabac {

struct DecodedWeights {
  std::vector<uint8_t> filter;                  // per vertex
  std::vector<std::vector<int32_t>> adjacency;  // per cluster: itself, then its neighbours
  std::vector<uint32_t> q;  // for each vertex with filter 1, one per entry of its cluster's list
};

class BinObserver;
StatusOr<DecodedWeights> decode_weights(const uint8_t* data, size_t size, int nbits,
                                        const std::vector<int32_t>& labels, int32_t clusters,
                                        BinObserver* observer = nullptr);
std::vector<uint8_t> encode_weights(const DecodedWeights& w, int nbits);

}  // namespace famc::cabac
