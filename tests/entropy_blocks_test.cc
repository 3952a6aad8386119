// Every CABAC block of the reference streams: it decodes to the reference decoder's symbols
// (symbols.tsv, by count and MD5), consumes exactly its bytes, and re-encoding the decoded
// symbols gives the same bytes.

#include <gtest/gtest.h>

#include "codec/entropy/ld_side_info_coder.h"
#include "codec/entropy/normal_predictor_coder.h"
#include "codec/entropy/partition_coder.h"
#include "codec/entropy/residual_coder.h"
#include "codec/entropy/vx3_coder.h"
#include "codec/entropy/weights_coder.h"
#include "codec/famc_stream.h"
#include "codec/ld/ld_frame_buffer.h"
#include "codec/ld/ld_segment_layers.h"
#include "codec/mesh/mesh_io.h"
#include "tests/symbols_util.h"
#include "tests/test_util.h"

namespace famc {
namespace {

struct Case {
  std::string name;
  size_t vertices = 0;
  int transform = 0;
};

void PrintTo(const Case& c, std::ostream* os) {
  *os << c.name;
}

std::vector<Case> cases(bool ld_only) {
  std::vector<Case> out;
  for (const auto& [name, row] : test::conformance_cases()) {
    const int transform = std::stoi(row.at("transform"));
    if (!ld_only || transform >= 2)
      out.push_back({name, std::stoul(row.at("vertices")), transform});
  }
  return out;
}

class ReferenceBlocks : public ::testing::TestWithParam<Case> {
 protected:
  void SetUp() override {
    const std::string base = test::shared_dir() + "/conformance/streams/" + GetParam().name;
    bytes_ = test::read_bytes(base + ".famc");
    symbols_ = test::read_symbols(base + ".symbols.tsv");
    auto s = read_stream(bytes_.data(), bytes_.size());
    ASSERT_TRUE(s.ok()) << s.status().message();
    stream_ = std::move(*s);
  }
  std::string seg(size_t s, const std::string& name) const {
    return "seg[" + std::to_string(s) + "]." + name;
  }

  std::vector<uint8_t> bytes_;
  std::map<std::string, test::SymbolLine> symbols_;
  Stream stream_;
};

TEST_P(ReferenceBlocks, Partition) {
  for (size_t s = 0; s < stream_.segments.size(); ++s) {
    const AnimationSegment& a = stream_.segments[s];
    if (!a.isCoordAnimated) continue;
    const auto& block = a.partition.coded.bytes;
    auto p = cabac::decode_partition(block.data(), block.size(), a.partition.numberOfClusters,
                                     GetParam().vertices);
    ASSERT_TRUE(p.ok()) << p.status().message();
    EXPECT_EQ(test::compare_symbols(symbols_, seg(s, "partition.labels"), p->labels), "");
    EXPECT_EQ(cabac::encode_partition(p->labels, a.partition.numberOfClusters), block);
  }
}

TEST_P(ReferenceBlocks, Weights) {
  for (size_t s = 0; s < stream_.segments.size(); ++s) {
    const AnimationSegment& a = stream_.segments[s];
    if (!a.isCoordAnimated) continue;
    const auto& pb = a.partition.coded.bytes;
    auto p = cabac::decode_partition(pb.data(), pb.size(), a.partition.numberOfClusters,
                                     GetParam().vertices);
    ASSERT_TRUE(p.ok());
    const auto& block = a.weights.coded.bytes;
    auto w = cabac::decode_weights(block.data(), block.size(), a.weights.nbits, p->labels,
                                   a.partition.numberOfClusters);
    ASSERT_TRUE(w.ok()) << w.status().message();
    std::vector<int32_t> filter(w->filter.begin(), w->filter.end()), adjacency,
        q(w->q.begin(), w->q.end());
    for (const auto& list : w->adjacency)
      adjacency.insert(adjacency.end(), list.begin(), list.end());
    EXPECT_EQ(test::compare_symbols(symbols_, seg(s, "weights.filter"), filter), "");
    EXPECT_EQ(test::compare_symbols(symbols_, seg(s, "weights.adjacency"), adjacency), "");
    EXPECT_EQ(test::compare_symbols(symbols_, seg(s, "weights.q"), q), "");
    EXPECT_EQ(cabac::encode_weights(*w, a.weights.nbits), block);
  }
}

TEST_P(ReferenceBlocks, NormalPredictors) {
  for (size_t s = 0; s < stream_.segments.size(); ++s) {
    const AnimationSegment& a = stream_.segments[s];
    if (!a.isNormalAnimated || a.maskPred != 3) continue;
    const size_t normals = symbols_.at(seg(s, "normalPredictors")).count;
    const auto& block = a.normalPredictors.bytes;
    auto p = cabac::decode_normal_predictors(block.data(), block.size(), normals);
    ASSERT_TRUE(p.ok()) << p.status().message();
    EXPECT_EQ(test::compare_symbols(symbols_, seg(s, "normalPredictors"), *p), "");
    EXPECT_EQ(cabac::encode_normal_predictors(*p), block);
  }
}

// One layer of a ScalableResiduals unit: its band's width and the vectors it holds.
void check_layer(const std::map<std::string, test::SymbolLine>& symbols, const std::string& name,
                 const syntax::ScalableResiduals& unit, const syntax::CabacBlock& block, int l,
                 int len, int nbr) {
  const int band = len / unit.NMaxLayers;
  const int width = l == unit.NMaxLayers - 1 ? len - band * l : band;
  auto r = cabac::decode_residual_block(block.bytes.data(), block.bytes.size(), nbr, width);
  ASSERT_TRUE(r.ok()) << name << ": " << r.status().message();
  EXPECT_EQ(test::compare_symbols(symbols, name, r->values), "");
  EXPECT_EQ(cabac::encode_residual_block(*r), block.bytes) << name;
}

TEST_P(ReferenceBlocks, ScalableResidualLayers) {
  for (size_t s = 0; s < stream_.segments.size(); ++s) {
    const AnimationSegment& a = stream_.segments[s];
    const int len = static_cast<int>(a.numberOfFrames) - 1;
    if (a.isCoordAnimated) {
      ASSERT_EQ(a.globalMotion.layer.size(), 1u);
      check_layer(symbols_, seg(s, "globalMotion.layer[0].q"), a.globalMotion,
                  a.globalMotion.layer[0], 0, len, 1);
      check_layer(symbols_, seg(s, "affineTransforms.layer[0].q"), a.affineTransforms,
                  a.affineTransforms.layer[0], 0, len, 4 * a.partition.numberOfClusters);
    }
    for (size_t l = 0; l < a.residualLayer.size(); ++l) {
      const std::string layer = ".layer[" + std::to_string(l) + "].q";
      const int li = static_cast<int>(l);
      if (a.isCoordAnimated)
        check_layer(symbols_, seg(s, "coordResiduals" + layer), a.coordResiduals,
                    a.residualLayer[l].coord, li, len, static_cast<int>(GetParam().vertices));
      if (a.isNormalAnimated && li < a.normalResiduals.NLayers)
        check_layer(symbols_, seg(s, "normalResiduals" + layer), a.normalResiduals,
                    a.residualLayer[l].normal, li, len,
                    static_cast<int>(symbols_.at(seg(s, "normalPredictors")).count));
    }
  }
}

// The Vx3 blocks of every LD frame whose layer sizes need no decimation (one layer, or a
// transmitted decomposition): residuals as the reference decoded them, exact stream
// extents, identical bytes when re-encoded.
using ReferenceLdBlocks = ReferenceBlocks;

TEST_P(ReferenceLdBlocks, FrameBuffers) {
  auto mesh = read_static_mesh(test::shared_dir() + "/conformance/streams/" + GetParam().name +
                               ".static.wrl");
  ASSERT_TRUE(mesh.ok()) << mesh.status().message();
  SharedDecomposition previous;
  size_t checked = 0;
  for (size_t s = 0; s < stream_.segments.size(); ++s) {
    const AnimationSegment& a = stream_.segments[s];
    if (a.transformType < 2) continue;
    auto decomposition = ld_segment_decomposition(a.LD, *mesh, previous);
    ASSERT_TRUE(decomposition.ok()) << decomposition.status().message();
    previous = *decomposition;
    const std::vector<size_t> sizes = ld_layer_sizes(**decomposition);
    // The reference symbol dump lists the layers' vertices.
    for (size_t l = 0; l < sizes.size(); ++l) {
      const std::string name = seg(s, "LD.layer[" + std::to_string(l) + "].vertices");
      if (symbols_.count(name)) {
        EXPECT_EQ(test::compare_symbols(symbols_, name, (*decomposition)->layers[l].vertices), "");
      }
    }
    for (size_t j = 0; j < a.LD.frame.size(); ++j) {
      const syntax::LDFrame& f = a.LD.frame[j];
      auto c = parse_ld_frame_buffer(
          f, 0, sizes, a.LD.numberOfEncodedLayers,
          {a.isCoordAnimated != 0, a.isNormalAnimated != 0, a.isColorAnimated != 0}, nullptr);
      ASSERT_TRUE(c.ok()) << "frame " << j << ": " << c.status().message();
      for (size_t l = 0; l < c->layers.size(); ++l) {
        const std::string prefix =
            seg(s, "LD.frame[" + std::to_string(j) + "].layer[" + std::to_string(l) + "].");
        struct Attr {
          const char* name;
          bool on;
          const std::vector<LDAttributeResiduals>* decoded;
          const syntax::Vx3Block* block;
          int mode;
        };
        for (const Attr& at : {Attr{"coord", a.isCoordAnimated != 0, &c->coord, &c->layers[l].coord,
                                    f.coordPredMode},
                               Attr{"normal", a.isNormalAnimated != 0, &c->normal,
                                    &c->layers[l].normal, f.normalPredMode}}) {
          if (!at.on) continue;
          const LDAttributeResiduals& res = (*at.decoded)[l];
          EXPECT_EQ(test::compare_symbols(symbols_, prefix + at.name + ".r", res.r), "");
          const bool pred = at.mode == 3 || at.mode == 4;
          if (pred) {
            std::vector<int32_t> bits(res.pred_bits.begin(), res.pred_bits.end());
            EXPECT_EQ(test::compare_symbols(symbols_, prefix + at.name + ".predBits", bits), "");
          }
          const cabac::Vx3Streams enc =
              cabac::encode_vx3(res.r, at.block->sigMapInitProb, at.block->absInitProb,
                                pred ? &res.pred_bits : nullptr, at.block->bitsInitProb);
          EXPECT_EQ(enc.sig_map_and_signs, at.block->sigMapAndSigns) << prefix << at.name;
          EXPECT_EQ(enc.abs_values, at.block->absValuesMinusOne) << prefix << at.name;
          EXPECT_EQ(enc.number_of_abs_values_bit_planes, at.block->numberOfAbsValuesBitPlanes);
          if (pred) {
            EXPECT_EQ(enc.pred_bits, at.block->predBits);
          }
          ++checked;
        }
      }
    }
  }
  EXPECT_GT(checked, 0u);
}

TEST_P(ReferenceLdBlocks, TransmittedDecomposition) {
  size_t checked = 0;
  for (size_t s = 0; s < stream_.segments.size(); ++s) {
    const AnimationSegment& a = stream_.segments[s];
    if (a.transformType < 2 || !a.LD.newLayeredDecompositionNeeded ||
        !a.LD.layeredDecompositionIsEncoded)
      continue;
    const int32_t layers = static_cast<int32_t>(a.LD.numberOfDecomposedLayers);
    const auto& vb = a.LD.compressedPartitionBuffer;
    auto vl = cabac::decode_vertex_layers(vb.data(), vb.size(), layers, GetParam().vertices);
    ASSERT_TRUE(vl.ok()) << vl.status().message();
    EXPECT_EQ(test::compare_symbols(symbols_, seg(s, "LD.vertexLayer"), *vl), "");
    EXPECT_EQ(cabac::encode_vertex_layers(*vl, layers), vb);
    const auto& mb = a.LD.simplificationModeBuffer;
    auto modes = cabac::decode_simplification_modes(mb.data(), mb.size(), *vl, layers);
    ASSERT_TRUE(modes.ok()) << modes.status().message();
    EXPECT_EQ(cabac::encode_simplification_modes(*modes), mb);
    ++checked;
  }
  if (checked == 0) return;  // derived from connectivity: nothing transmitted to check
}

std::string case_name(const ::testing::TestParamInfo<Case>& info) {
  return info.param.name;
}

GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(ReferenceBlocks);
INSTANTIATE_TEST_SUITE_P(Shared, ReferenceBlocks, ::testing::ValuesIn(cases(false)), case_name);
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(ReferenceLdBlocks);
INSTANTIATE_TEST_SUITE_P(Shared, ReferenceLdBlocks, ::testing::ValuesIn(cases(true)), case_name);

}  // namespace
}  // namespace famc
