#include "codec/entropy/weights_coder.h"

#include <string>

#include "codec/coverage/coverage.h"
#include "codec/entropy/binarization.h"
#include "codec/entropy/block_status.h"
#include "codec/validate/rules.h"

namespace famc::cabac {

StatusOr<DecodedWeights> decode_weights(const uint8_t* data, size_t size, int nbits,
                                        const std::vector<int32_t>& labels, int32_t clusters,
                                        BinObserver* observer) {
  DecodedWeights out;
  Decoder d(data, size);
  d.set_observer(coverage::observer_for(observer, coverage::Block::kWeights));
  const size_t vertices = labels.size();
  out.filter.resize(vertices);
  Context ctx = Context::from_init(kInit61);
  d.name_context(ctx, "weights");
  size_t explicit_entries = 0;
  for (size_t v = 0; v < vertices; ++v) out.filter[v] = static_cast<uint8_t>(d.decision(ctx));

  ctx = Context::from_init(kInit61);
  const int id_bits = binary_bits(static_cast<uint32_t>(clusters - 1));
  bool overflow = false;
  out.adjacency.resize(static_cast<size_t>(clusters));
  for (int32_t k = 0; k < clusters; ++k) {
    const uint32_t neighbours = decode_ueg2(d, ctx, overflow);
    if (overflow || d.overrun())
      return rule_error(rule::kCabacOverrun, "cluster " + std::to_string(k) +
                                                 ": the CABAC stream ends inside the adjacency");
    if (neighbours >= static_cast<uint32_t>(clusters))
      return rule_error(rule::kWeightsNeighbourCount,
                        "cluster " + std::to_string(k) + " has " + std::to_string(neighbours) +
                            " neighbours, more than the other " + std::to_string(clusters - 1) +
                            " clusters");
    auto& list = out.adjacency[static_cast<size_t>(k)];
    list.push_back(k);
    for (uint32_t n = 0; n < neighbours; ++n) {
      const int32_t id = static_cast<int32_t>(d.bypass_bits(id_bits));
      if (id >= clusters)
        return rule_error(rule::kWeightsNeighbourId,
                          "cluster " + std::to_string(k) + ": neighbour id " + std::to_string(id) +
                              " is not below numberOfClusters " + std::to_string(clusters));
      list.push_back(id);
    }
  }

  for (size_t v = 0; v < vertices; ++v)
    if (out.filter[v]) explicit_entries += out.adjacency[static_cast<size_t>(labels[v])].size();
  out.q.assign(explicit_entries, 0);
  ctx = Context::from_init(2);
  for (int bp = nbits - 1; bp >= 0; --bp) {
    for (size_t i = 0; i < out.q.size(); ++i) {
      out.q[i] |= static_cast<uint32_t>(d.decision(ctx)) << bp;
      if ((i & 1023) == 0 && d.overrun()) break;  // garbage: stop early, finish_block reports it
    }
  }
  FAMC_TRY(finish_block(d, size));
  return out;
}

std::vector<uint8_t> encode_weights(const DecodedWeights& w, int nbits) {
  Encoder e;
  Context ctx = Context::from_init(kInit61);
  for (uint8_t f : w.filter) e.decision(ctx, f);
  ctx = Context::from_init(kInit61);
  const int id_bits = binary_bits(static_cast<uint32_t>(w.adjacency.size() - 1));
  for (const auto& list : w.adjacency) {
    encode_ueg2(e, ctx, static_cast<uint32_t>(list.size() - 1));
    for (size_t n = 1; n < list.size(); ++n) e.bypass_bits(static_cast<uint32_t>(list[n]), id_bits);
  }
  ctx = Context::from_init(2);
  for (int bp = nbits - 1; bp >= 0; --bp)
    for (uint32_t q : w.q) e.decision(ctx, static_cast<int>((q >> bp) & 1));
  e.terminate(1);
  return e.take();
}

}  // namespace famc::cabac
