// The vertex-to-cluster partition: run-length coded, each run a cluster id in
// binary_bits(K-1) bypass bins (1 when K = 1), MSB first, then length-1 as UEG(2) with one
// context initialised with 61, until every vertex has a label; then a terminate bin.
#pragma once

#include <cstdint>
#include <vector>

#include "codec/status.h"
#include "codec/validate/rules.h"

namespace famc::cabac {

struct PartitionRun {
  int32_t cluster;
  uint32_t length;
};

struct DecodedPartition {
  std::vector<int32_t> labels;  // cluster of each vertex
  std::vector<PartitionRun> runs;
};

// The rules a bad id and a run past the vertices break: the partition's, or those of the LD
// vertex-to-layer ids, which use the same coding.
struct RunRules {
  const char* id = rule::kPartitionClusterId;
  const char* run = rule::kPartitionRunLength;
};

class BinObserver;
StatusOr<DecodedPartition> decode_partition(const uint8_t* data, size_t size, int32_t clusters,
                                            size_t vertices, BinObserver* observer = nullptr,
                                            RunRules rules = {});
std::vector<uint8_t> encode_partition(const std::vector<int32_t>& labels, int32_t clusters);

}  // namespace famc::cabac
