#include "codec/trace/block_trace.h"

#include <fmt/format.h>

#include <algorithm>

#include "codec/entropy/ld_side_info_coder.h"
#include "codec/entropy/normal_predictor_coder.h"
#include "codec/entropy/partition_coder.h"
#include "codec/entropy/residual_coder.h"
#include "codec/entropy/weights_coder.h"

namespace famc {

void BlockTracer::flush() {
  for (const Bin& b : pending_bins_) sink_.element(b.offset, block_ + ".bin", b.value, b.comment);
  pending_bins_.clear();
}

void BlockTracer::begin(const std::string& block, size_t offset) {
  flush();
  block_ = block;
  offset_ = offset;
  bins_ = 0;
  names_.clear();  // contexts live per block; their addresses are reused
}

void BlockTracer::symbol(const std::string& name, const std::string& value) {
  sink_.element(offset_, block_ + "." + name, value, "");
}

void BlockTracer::name_context(const cabac::Context* ctx, const char* name, int index) {
  names_[ctx] = index >= 0 ? fmt::format("{}[{}]", name, index) : std::string(name);
}

void BlockTracer::on_bin(cabac::BinKind kind, const cabac::Context* ctx, cabac::Context before,
                         uint32_t range, uint32_t offset, size_t bits, int bin) {
  std::string comment;
  if (kind == cabac::BinKind::kDecision) {
    auto it = names_.find(ctx);
    comment =
        fmt::format("n={} ctx={} state={} mps={} range={} offset={}", bins_,
                    it == names_.end() ? "?" : it->second, before.state, before.mps, range, offset);
  } else {
    comment = fmt::format("n={} {} range={} offset={}", bins_,
                          kind == cabac::BinKind::kBypass ? "bypass" : "terminate", range, offset);
  }
  ++bins_;
  // A bin's first bit is the one after the 9 read at the start, counted from the block start.
  const size_t at = offset_ + (bits > 9 ? (bits - 9) / 8 : 0);
  pending_bins_.push_back({at, std::to_string(bin), std::move(comment)});
}

namespace {

// "<block> at byte <first payload byte>: <what the block decoder said>".
Status block_error(const BlockTracer& t, const std::string& block, const Status& st) {
  return Status(st.code(), block + " at byte " + std::to_string(t.offset()) + ": " + st.message());
}

struct Blocks {
  const std::map<std::string, size_t>& payloads;
  BlockTracer& t;

  // Starts a block at its payload's offset; false when the payload was not seen.
  bool begin(const std::string& block, const std::string& payload_path) {
    auto it = payloads.find(payload_path);
    if (it == payloads.end()) return false;
    t.begin(block, it->second);
    return true;
  }
};

Status residual_layer(Blocks& b, const std::string& unit, size_t l,
                      const syntax::ScalableResiduals& header, const syntax::CabacBlock& block,
                      int len, int nbr) {
  const std::string name = fmt::format("{}.layer[{}]", unit, l);
  if (!b.begin(name, name + ".bytes")) return Status();
  const int band = len / header.NMaxLayers;
  const int width =
      static_cast<int>(l) == header.NMaxLayers - 1 ? len - band * static_cast<int>(l) : band;
  auto r = cabac::decode_residual_block(block.bytes.data(), block.bytes.size(), nbr, width,
                                        b.t.observer());
  if (!r.ok()) return block_error(b.t, name, r.status());
  size_t significant = 0, negative = 0, predicted = 0;
  for (int32_t x : r->residual) {
    significant += x != 0;
    negative += x < 0;
  }
  for (int32_t p : r->pred) predicted += p != 0;
  b.t.symbol("bandDim", std::to_string(width));
  b.t.symbol("golPar", std::to_string(r->gol_par));
  b.t.symbol("cutOff", std::to_string(r->cut_off));
  b.t.symbol("significantCount", std::to_string(significant));
  b.t.symbol("negativeCount", std::to_string(negative));
  b.t.symbol("predictedVectors", std::to_string(predicted));
  if (b.t.level() >= TraceLevel::kValues) {
    for (int v = 0; v < nbr; ++v) {
      std::vector<int32_t> q(
          r->values.begin() + static_cast<ptrdiff_t>(r->index(v, 0, 0)),
          r->values.begin() +
              static_cast<ptrdiff_t>(r->index(v, 0, 0) + 3 * static_cast<size_t>(width)));
      b.t.values(fmt::format("q[{}]", v), q);
      const size_t at = static_cast<size_t>(v) * 3;
      if (r->pred[at] || r->pred[at + 1] || r->pred[at + 2])
        b.t.symbol(fmt::format("pred[{}]", v),
                   fmt::format("{} {} {} {} {} {}", r->pred[at], r->dim[at], r->pred[at + 1],
                               r->dim[at + 1], r->pred[at + 2], r->dim[at + 2]));
    }
  }
  return Status();
}

}  // namespace

Status trace_segment_blocks(const AnimationSegment& seg, const StaticMesh& mesh,
                            const std::map<std::string, size_t>& payloads, BlockTracer& tracer) {
  Blocks b{payloads, tracer};
  const int len = static_cast<int>(seg.numberOfFrames) - 1;
  const size_t vertices = mesh.num_vertices();
  std::vector<int32_t> labels;
  if (seg.isCoordAnimated) {
    // A unit with nbits 0 or NLayers 0 carries no layer.
    if (!seg.globalMotion.layer.empty())
      FAMC_TRY(residual_layer(b, "globalMotion", 0, seg.globalMotion, seg.globalMotion.layer[0],
                              len, 1));
    if (b.begin("partition", "partition.bytes")) {
      const auto& bytes = seg.partition.coded.bytes;
      auto p = cabac::decode_partition(bytes.data(), bytes.size(), seg.partition.numberOfClusters,
                                       vertices, tracer.observer());
      if (!p.ok()) return block_error(tracer, "partition", p.status());
      labels = p->labels;
      tracer.symbol("runCount", std::to_string(p->runs.size()));
      for (size_t i = 0; i < p->runs.size(); ++i) {
        tracer.symbol(fmt::format("run[{}].clusterId", i), std::to_string(p->runs[i].cluster));
        tracer.symbol(fmt::format("run[{}].length", i), std::to_string(p->runs[i].length));
      }
      tracer.values("labels", p->labels);
    }
    if (!seg.affineTransforms.layer.empty())
      FAMC_TRY(residual_layer(b, "affineTransforms", 0, seg.affineTransforms,
                              seg.affineTransforms.layer[0], len,
                              4 * seg.partition.numberOfClusters));
    if (b.begin("weights", "weights.bytes") && !labels.empty()) {
      const auto& bytes = seg.weights.coded.bytes;
      auto w = cabac::decode_weights(bytes.data(), bytes.size(), seg.weights.nbits, labels,
                                     seg.partition.numberOfClusters, tracer.observer());
      if (!w.ok()) return block_error(tracer, "weights", w.status());
      tracer.symbol("explicitVertices",
                    std::to_string(std::count(w->filter.begin(), w->filter.end(), 1)));
      for (size_t k = 0; k < w->adjacency.size(); ++k) {
        const auto& list = w->adjacency[k];
        tracer.symbol(fmt::format("adjacency[{}].neighbourCount", k),
                      std::to_string(list.size() - 1));
        for (size_t n = 1; n < list.size(); ++n)
          tracer.symbol(fmt::format("adjacency[{}].neighbour[{}]", k, n - 1),
                        std::to_string(list[n]));
      }
      tracer.symbol("quantisedWeights", std::to_string(w->q.size()));
      tracer.values("filter", w->filter);
      tracer.values("q", w->q);
    }
  }
  if (seg.isNormalAnimated && seg.maskPred == 3 &&
      b.begin("normalPredictors", "normalPredictors.bytes")) {
    const auto& bytes = seg.normalPredictors.bytes;
    auto p = cabac::decode_normal_predictors(bytes.data(), bytes.size(), mesh.num_normals(),
                                             tracer.observer());
    if (!p.ok()) return block_error(tracer, "normalPredictors", p.status());
    size_t counts[3] = {0, 0, 0};
    for (int32_t x : *p) ++counts[x];
    tracer.symbol("delta", std::to_string(counts[0]));
    tracer.symbol("skinning", std::to_string(counts[1]));
    tracer.symbol("tangentSkinning", std::to_string(counts[2]));
    tracer.values("pred", *p);
  }
  for (size_t l = 0; l < seg.residualLayer.size(); ++l) {
    const auto& layer = seg.residualLayer[l];
    if (seg.isCoordAnimated)
      FAMC_TRY(residual_layer(b, "coordResiduals", l, seg.coordResiduals, layer.coord, len,
                              static_cast<int>(vertices)));
    if (seg.isNormalAnimated && static_cast<int>(l) < seg.normalResiduals.NLayers)
      FAMC_TRY(residual_layer(b, "normalResiduals", l, seg.normalResiduals, layer.normal, len,
                              static_cast<int>(mesh.num_normals())));
    if (seg.isColorAnimated && static_cast<int>(l) < seg.colorResiduals.NLayers)
      FAMC_TRY(residual_layer(b, "colorResiduals", l, seg.colorResiduals, layer.color, len,
                              static_cast<int>(mesh.num_colors())));
  }
  if (seg.transformType >= 2 && seg.LD.newLayeredDecompositionNeeded &&
      seg.LD.layeredDecompositionIsEncoded) {
    const int32_t layers = static_cast<int32_t>(seg.LD.numberOfDecomposedLayers);
    std::vector<int32_t> vl;
    if (b.begin("LD.vertexLayer", "LD.compressedPartitionBuffer")) {
      const auto& bytes = seg.LD.compressedPartitionBuffer;
      auto r = cabac::decode_vertex_layers(bytes.data(), bytes.size(), layers, vertices,
                                           tracer.observer());
      if (!r.ok()) return block_error(tracer, "LD.compressedPartitionBuffer", r.status());
      vl = *r;
      const auto sizes = cabac::layer_sizes(vl, layers);
      for (size_t i = 0; i < sizes.size(); ++i)
        tracer.symbol(fmt::format("layer[{}].vertices", i), std::to_string(sizes[i]));
      tracer.values("ids", vl);
    }
    if (!vl.empty() && b.begin("LD.simplificationMode", "LD.simplificationModeBuffer")) {
      const auto& bytes = seg.LD.simplificationModeBuffer;
      auto m = cabac::decode_simplification_modes(bytes.data(), bytes.size(), vl, layers,
                                                  tracer.observer());
      if (!m.ok()) return block_error(tracer, "LD.simplificationModeBuffer", m.status());
      for (size_t l = m->size(); l-- > 1;) {
        tracer.symbol(fmt::format("layer[{}].count", l), std::to_string((*m)[l].size()));
        tracer.values(fmt::format("layer[{}].modes", l), (*m)[l]);
      }
    }
  }
  return Status();
}

}  // namespace famc
