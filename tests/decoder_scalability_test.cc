// Spatial and temporal scalability of the LD modes: a level of detail has the vertex count
// the reference trace gives its layers and valid connectivity; a temporal subset is exactly
// the full decode's I and P (and coarser B) frames.

#include <gtest/gtest.h>

#include <sstream>

#include "codec/decoder/decoder.h"
#include "codec/decoder/level_of_detail.h"
#include "codec/famc_stream.h"
#include "codec/ld/ld_reconstruction.h"
#include "codec/ld/ld_segment_layers.h"
#include "codec/mesh/mesh_io.h"
#include "tests/test_util.h"

namespace famc {
namespace {

std::string base_of(const std::string& name) {
  return test::shared_dir() + "/conformance/streams/" + name;
}

// "#   spatial layer l: N vertices" of the first LD frame of the reference trace.
std::vector<size_t> trace_layer_sizes(const std::string& name) {
  std::vector<size_t> sizes;
  std::istringstream in(test::read_text(base_of(name) + ".trace.tsv"));
  std::string line;
  while (std::getline(in, line)) {
    size_t l, n;
    if (std::sscanf(line.c_str(), "#   spatial layer %zu: %zu vertices", &l, &n) == 2) {
      if (l < sizes.size()) break;  // the next frame starts again at layer 0
      sizes.push_back(n);
    }
  }
  return sizes;
}

std::vector<std::string> multilayer_cases() {
  std::vector<std::string> out;
  for (const auto& [name, row] : test::conformance_cases())
    if (std::stoi(row.at("transform")) >= 2 && std::stoi(row.at("LD_L")) >= 3) out.push_back(name);
  return out;
}

class SpatialLayers : public ::testing::TestWithParam<std::string> {};

TEST_P(SpatialLayers, LevelOfDetailHasTheTracedVertexCountAndValidFaces) {
  const std::string name = GetParam();
  const auto bytes = test::read_bytes(base_of(name) + ".famc");
  auto mesh = read_static_mesh(base_of(name) + ".static.wrl");
  ASSERT_TRUE(mesh.ok());
  auto stream = read_stream(bytes.data(), bytes.size());
  ASSERT_TRUE(stream.ok());
  auto d = ld_segment_decomposition(stream->segments[0].LD, *mesh, nullptr);
  ASSERT_TRUE(d.ok()) << d.status().message();
  const std::vector<size_t> traced = trace_layer_sizes(name);
  ASSERT_EQ(traced.size(), (*d)->layers.size());
  size_t expected = 0;
  for (int n = 1; n < static_cast<int>(traced.size()); ++n) {
    expected += traced[static_cast<size_t>(n - 1)];
    auto lod = decoder::level_of_detail(*mesh, **d, n);
    ASSERT_TRUE(lod.ok()) << lod.status().message();
    EXPECT_EQ(lod->mesh.num_vertices(), expected) << n << " layers";
    EXPECT_FALSE(lod->mesh.faces.empty());
    EXPECT_TRUE(validate_static_mesh(lod->mesh).ok());
    // Fewer vertices give fewer faces (validate_static_mesh checked they index the level's own).
    EXPECT_LT(lod->mesh.faces.size(), mesh->faces.size());
    // Decoding to the level of detail: its frames have that many vertices.
    decoder::DecodeOptions opt;
    opt.spatial_layers = n;
    decoder::AnimationCollector all;
    decoder::LevelOfDetailSink sink(*lod, all);
    auto r = decoder::decode_stream(bytes.data(), bytes.size(), *mesh, opt, sink);
    ASSERT_TRUE(r.ok()) << r.status().message();
    EXPECT_EQ(all.layout.vertices, expected);
    EXPECT_EQ(all.coords.size(), all.layout.frames * expected * 3);
  }
}

GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(SpatialLayers);
INSTANTIATE_TEST_SUITE_P(Shared, SpatialLayers, ::testing::ValuesIn(multilayer_cases()),
                         [](const ::testing::TestParamInfo<std::string>& i) { return i.param; });

TEST(TemporalLayers, SubsetIsTheFullDecodesCoarserFrames) {
  if (test::shared_dir().empty()) GTEST_SKIP() << "../shared/conformance is not here";
  for (const char* name : {"dance_t2_L3_p2", "dance_t2_L1_p1", "eagle_t2_L1_p1", "dance_t2_seg4"}) {
    SCOPED_TRACE(name);
    const auto bytes = test::read_bytes(base_of(name) + ".famc");
    auto mesh = read_static_mesh(base_of(name) + ".static.wrl");
    ASSERT_TRUE(mesh.ok());
    decoder::AnimationCollector full;
    ASSERT_TRUE(decoder::decode_stream(bytes.data(), bytes.size(), *mesh, {}, full).ok());
    auto stream = read_stream(bytes.data(), bytes.size());
    ASSERT_TRUE(stream.ok());
    for (int levels = 1; levels <= 3; ++levels) {
      decoder::DecodeOptions opt;
      opt.temporal_layers = levels;
      decoder::AnimationCollector part;
      auto r = decoder::decode_stream(bytes.data(), bytes.size(), *mesh, opt, part);
      ASSERT_TRUE(r.ok()) << r.status().message();
      // The frames kept, in output order: per segment, the displays whose level is below.
      std::vector<size_t> kept;
      size_t first = 0;
      for (const AnimationSegment& seg : stream->segments) {
        auto display = ld_display_order(seg.LD);
        ASSERT_TRUE(display.ok());
        const auto level = ld_temporal_levels(seg.LD);
        std::vector<char> keep(seg.LD.frame.size(), 0);
        for (size_t j = 0; j < level.size(); ++j)
          if (level[j] < levels) keep[static_cast<size_t>((*display)[j])] = 1;
        for (size_t k = 0; k < keep.size(); ++k)
          if (keep[k]) kept.push_back(first + k);
        first += seg.LD.frame.size();
      }
      ASSERT_EQ(part.layout.frames, kept.size());
      const size_t fs = mesh->num_vertices() * 3;
      for (size_t i = 0; i < kept.size(); ++i)
        ASSERT_TRUE(std::equal(part.coords.begin() + static_cast<ptrdiff_t>(i * fs),
                               part.coords.begin() + static_cast<ptrdiff_t>((i + 1) * fs),
                               full.coords.begin() + static_cast<ptrdiff_t>(kept[i] * fs)))
            << "output frame " << i << " = full frame " << kept[i];
      if (levels == 1 && std::string(name) != "dance_t2_seg4") {  // seg4 has no B frame
        EXPECT_LT(kept.size(), full.layout.frames);
      }
    }
  }
}

TEST(TemporalLayers, NeedFramesNotCoefficients) {
  if (test::shared_dir().empty()) GTEST_SKIP() << "../shared/conformance is not here";
  const auto bytes = test::read_bytes(base_of("dance_t4_L1_p1") + ".famc");
  auto mesh = read_static_mesh(base_of("dance_t4_L1_p1") + ".static.wrl");
  ASSERT_TRUE(mesh.ok());
  decoder::DecodeOptions opt;
  opt.temporal_layers = 1;
  decoder::AnimationCollector part;
  auto r = decoder::decode_stream(bytes.data(), bytes.size(), *mesh, opt, part);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("transform coefficients"), std::string::npos);
}

}  // namespace
}  // namespace famc
