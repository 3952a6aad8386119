#include "codec/entropy/partition_coder.h"

#include <string>

#include "codec/coverage/coverage.h"
#include "codec/entropy/binarization.h"
#include "codec/entropy/block_status.h"
#include "codec/validate/rules.h"

namespace famc::cabac {

namespace {
int id_bits(int32_t clusters) {
  return clusters > 1 ? binary_bits(static_cast<uint32_t>(clusters - 1)) : 1;
}
}  // namespace

StatusOr<DecodedPartition> decode_partition(const uint8_t* data, size_t size, int32_t clusters,
                                            size_t vertices, BinObserver* observer,
                                            RunRules rules) {
  DecodedPartition out;
  out.labels.reserve(vertices);
  Decoder d(data, size);
  d.set_observer(coverage::observer_for(observer, coverage::Block::kPartition));
  Context run_ctx = Context::from_init(kInit61);
  d.name_context(run_ctx, "runLength");
  const int nbits = id_bits(clusters);
  bool overflow = false;
  while (out.labels.size() < vertices) {
    const int32_t id = static_cast<int32_t>(d.bypass_bits(nbits));
    const uint32_t length = decode_ueg2(d, run_ctx, overflow) + 1;
    if (overflow || d.overrun())
      return rule_error(rule::kCabacOverrun, "run " + std::to_string(out.runs.size()) +
                                                 ": the CABAC stream ends inside the run");
    if (id >= clusters)
      return rule_error(rules.id, "run " + std::to_string(out.runs.size()) + ": cluster id " +
                                      std::to_string(id) + " is not below numberOfClusters " +
                                      std::to_string(clusters));
    if (length > vertices - out.labels.size())
      return rule_error(rules.run, "run " + std::to_string(out.runs.size()) + " of length " +
                                       std::to_string(length) + " goes past the " +
                                       std::to_string(vertices) + " vertices");
    out.runs.push_back({id, length});
    out.labels.insert(out.labels.end(), length, id);
  }
  FAMC_TRY(finish_block(d, size));
  return out;
}

std::vector<uint8_t> encode_partition(const std::vector<int32_t>& labels, int32_t clusters) {
  Encoder e;
  Context run_ctx = Context::from_init(kInit61);
  const int nbits = id_bits(clusters);
  for (size_t i = 0; i < labels.size();) {
    size_t j = i + 1;
    while (j < labels.size() && labels[j] == labels[i]) ++j;
    e.bypass_bits(static_cast<uint32_t>(labels[i]), nbits);
    encode_ueg2(e, run_ctx, static_cast<uint32_t>(j - i - 1));
    i = j;
  }
  e.terminate(1);
  return e.take();
}

}  // namespace famc::cabac
