// Hostile input at the syntax and entropy levels: single-bit flips in the headers and in the
// CABAC payloads of every reference stream, each run through the whole parse and the decode of
// every CABAC block (LD frame buffers and the layered decomposition included). Each must end
// in a clean status: no crash, no hang, no runaway allocation.

#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <filesystem>
#include <random>

#include "codec/decoder/decoded_output.h"
#include "codec/decoder/decoder.h"
#include "codec/famc_stream.h"
#include "codec/mesh/mesh_io.h"
#include "codec/trace/famc_trace.h"
#include "codec/validate/validator.h"
#include "tests/test_util.h"

namespace famc {
namespace {

// The parameter is the stream's path without ".famc"; its static mesh is BASE.static.wrl.
class FlippedStream : public ::testing::TestWithParam<std::string> {};

TEST_P(FlippedStream, EveryFlipEndsCleanly) {
  const std::string base = GetParam();
  const auto bytes = test::read_bytes(base + ".famc");
  auto mesh = read_static_mesh(base + ".static.wrl");
  ASSERT_TRUE(mesh.ok());
  decoder::DecodeOptions opt;
  opt.lenient = true;
  opt.threads = 1;
  // The clean stream's trace and decode: what a flipped one may cost, times a margin, so that
  // the check means the same in an optimised, a sanitised and a coverage build.
  const auto clean_start = std::chrono::steady_clock::now();
  {
    TraceResult clean = trace_stream(bytes.data(), bytes.size(), &*mesh, TraceLevel::kSymbols);
    ASSERT_TRUE(clean.status.ok()) << clean.status.message();
    decoder::NullSink sink;
    ASSERT_TRUE(decoder::decode_stream(bytes.data(), bytes.size(), *mesh, opt, sink).ok());
  }
  const double clean_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - clean_start).count();
  std::mt19937 rng(static_cast<uint32_t>(bytes.size()));
  std::vector<size_t> positions;
  for (size_t i = 0; i < std::min<size_t>(bytes.size(), 48); ++i) positions.push_back(i);  // header
  for (int i = 0; i < 24; ++i) positions.push_back(rng() % bytes.size());  // anywhere
  size_t rejected = 0;
  const auto start = std::chrono::steady_clock::now();
  for (size_t at : positions) {
    auto copy = bytes;
    copy[at] ^= static_cast<uint8_t>(1u << (rng() % 8));
    TraceResult t = trace_stream(copy.data(), copy.size(), &*mesh, TraceLevel::kSymbols);
    if (!t.status.ok()) {
      ++rejected;
      EXPECT_FALSE(t.status.message().empty());
    }
    // And the whole decoder, lenient so that it goes as far as decoding stays defined.
    decoder::NullSink sink;
    auto d = decoder::decode_stream(copy.data(), copy.size(), *mesh, opt, sink);
    if (!d.ok()) {
      EXPECT_FALSE(d.status().message().empty());
    }
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  // A hang guard, not a speed claim: a flip may make a stream decode more (a longer loop, a
  // bigger count within the limits) but not crawl.
  const double allowed =
      std::max(60.0, 20.0 * clean_seconds * static_cast<double>(positions.size()));
  EXPECT_LT(seconds, allowed) << "corrupted streams must not make decoding crawl";
  EXPECT_GT(rejected, positions.size() / 4) << "most flips in headers and payloads break a rule";
}

// Cut short anywhere, every stream must be rejected, by the trace and by the decoder alike,
// without reading past its end.
TEST_P(FlippedStream, EveryTruncationIsRejected) {
  const std::string base = GetParam();
  const auto bytes = test::read_bytes(base + ".famc");
  auto mesh = read_static_mesh(base + ".static.wrl");
  ASSERT_TRUE(mesh.ok());
  std::mt19937 rng(static_cast<uint32_t>(bytes.size()) + 1);
  std::vector<size_t> cuts = {0, 1, 4, 7, 8, 12, bytes.size() / 2, bytes.size() - 1};
  for (int i = 0; i < 8; ++i) cuts.push_back(rng() % bytes.size());
  for (size_t cut : cuts) {
    // A copy of exactly `cut` bytes, so that ASan sees any read beyond it.
    const std::vector<uint8_t> part(bytes.begin(), bytes.begin() + static_cast<ptrdiff_t>(cut));
    TraceResult t = trace_stream(part.data(), part.size(), &*mesh, TraceLevel::kSymbols);
    EXPECT_FALSE(t.status.ok()) << "cut at " << cut;
    decoder::DecodeOptions opt;
    opt.threads = 1;
    decoder::NullSink sink;
    auto d = decoder::decode_stream(part.data(), part.size(), *mesh, opt, sink);
    ASSERT_FALSE(d.ok()) << "cut at " << cut;
    EXPECT_FALSE(d.status().message().empty());
  }
}

// The reference conformance streams (../shared), and the project's own (streams/syntax,
// streams/encoded).
std::vector<std::string> shared_streams() {
  std::vector<std::string> out;
  for (const auto& [name, row] : test::conformance_cases())
    out.push_back(test::shared_dir() + "/conformance/streams/" + name);
  return out;
}

std::vector<std::string> project_streams() {
  std::vector<std::string> out = {std::string(FAMC_SOURCE_DIR) + "/streams/syntax/demo"};
  std::vector<std::string> encoded;
  for (const auto& e :
       std::filesystem::directory_iterator(std::string(FAMC_SOURCE_DIR) + "/streams/encoded"))
    if (e.path().extension() == ".famc")
      encoded.push_back((e.path().parent_path() / e.path().stem()).string());
  std::sort(encoded.begin(), encoded.end());
  out.insert(out.end(), encoded.begin(), encoded.end());
  return out;
}

std::string test_name(const ::testing::TestParamInfo<std::string>& i) {
  std::string name = test::stem(i.param + ".famc");
  for (char& c : name)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return name;
}

GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(FlippedStream);
INSTANTIATE_TEST_SUITE_P(Shared, FlippedStream, ::testing::ValuesIn(shared_streams()), test_name);
INSTANTIATE_TEST_SUITE_P(Project, FlippedStream, ::testing::ValuesIn(project_streams()), test_name);

// Limits (codec/decoder/limits.h): a stream's sizes are checked before anything is allocated
// from them, naming the element, its offset, the value and the cap.
class Limits : public ::testing::Test {
 protected:
  void SetUp() override {
    bytes = test::read_bytes(std::string(FAMC_SOURCE_DIR) + "/streams/syntax/demo.famc");
    auto m = read_static_mesh(std::string(FAMC_SOURCE_DIR) + "/streams/syntax/demo.static.wrl");
    ASSERT_TRUE(m.ok());
    mesh = std::move(*m);
  }
  Status decode(const std::vector<uint8_t>& b, const decoder::DecodeLimits& limits) {
    decoder::DecodeOptions opt;
    opt.limits = limits;
    decoder::AnimationCollector frames;
    auto d = decoder::decode_stream(b.data(), b.size(), mesh, opt, frames);
    return d.ok() ? Status() : d.status();
  }
  // The demo's first segment: numberOfFrames at byte 11, numberOfClusters at byte 73.
  std::vector<uint8_t> with_u32(size_t at, uint32_t value) const {
    auto b = bytes;
    for (int i = 0; i < 4; ++i)
      b[at + static_cast<size_t>(i)] = static_cast<uint8_t>(value >> (8 * i));
    return b;
  }
  std::vector<uint8_t> bytes;
  StaticMesh mesh;
};

TEST_F(Limits, DefaultsDecodeTheDemo) {
  EXPECT_TRUE(decode(bytes, {}).ok());
}

TEST_F(Limits, HugeFrameCountIsRejectedByTheBytesPresent) {
  // 2^31 frames would need 8 GB of key times: the reader refuses before reading them.
  const Status st = decode(with_u32(11, 0x80000000u), {});
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("timeFrame at byte 15"), std::string::npos) << st.message();
  EXPECT_NE(st.message().find("do not fit"), std::string::npos) << st.message();
}

TEST_F(Limits, HugeClusterCountIsRejectedBeforeDecoding) {
  const Status st = decode(with_u32(73, 0x40000000u), {});
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.code(), StatusCode::kUnsupported);
  EXPECT_EQ(st.message(),
            "partition.numberOfClusters at byte 73: 1073741824 clusters are above the limit of "
            "1048576 (max_clusters)");
  // The trace of the CABAC blocks and the validator check the same caps.
  TraceResult t = trace_stream(with_u32(73, 0x40000000u).data(), bytes.size(), &mesh,
                               TraceLevel::kSymbols, decoder::DecodeLimits());
  EXPECT_EQ(t.status.message(), st.message());
}

TEST_F(Limits, LowCapsRejectALegitimateStreamNamingTheCap) {
  decoder::DecodeLimits frames;
  frames.max_frames = 2;
  Status st = decode(bytes, frames);
  EXPECT_EQ(st.message(),
            "numberOfFrames at byte 11: 4 output frames are above the limit of 2 "
            "(max_frames)");
  decoder::DecodeLimits total;
  total.max_frames = 5;  // the first segment's 4 frames pass, not the second's
  st = decode(bytes, total);
  EXPECT_NE(st.message().find("with those of the earlier segments) are above the limit of 5"),
            std::string::npos)
      << st.message();
  decoder::DecodeLimits clusters;
  clusters.max_clusters = 1;
  st = decode(bytes, clusters);
  EXPECT_EQ(st.message(),
            "partition.numberOfClusters at byte 73: 2 clusters are above the limit of 1 "
            "(max_clusters)");
  decoder::DecodeLimits layers;
  layers.max_layers = 0;
  st = decode(bytes, layers);
  EXPECT_EQ(st.message(),
            "globalMotion.NMaxLayers at byte 56: 1 layers are above the limit of 0 (max_layers)");
  decoder::DecodeLimits memory;
  memory.max_memory_bytes = 1000;
  st = decode(bytes, memory);
  EXPECT_NE(st.message().find("numberOfFrames at byte 11: 4 frames of 18 vertices need about"),
            std::string::npos)
      << st.message();
  EXPECT_NE(st.message().find("(max_memory_bytes)"), std::string::npos);
  decoder::DecodeLimits payload;
  payload.max_payload_bytes = 100;
  st = decode(bytes, payload);
  EXPECT_EQ(st.message(),
            "stream at byte 0: 856 bytes are above the limit of 100 "
            "(max_payload_bytes)");
  decoder::DecodeLimits vertices;
  vertices.max_vertices = 10;
  st = decode(bytes, vertices);
  EXPECT_NE(st.message().find("the static mesh has 18 vertices, above the limit of 10"),
            std::string::npos)
      << st.message();
  // The validator reports a cap as "decode.limit", with the element and offset.
  ValidationReport r = validate_stream(bytes.data(), bytes.size(), &mesh, frames);
  ASSERT_EQ(r.violations.size(), 1u);
  EXPECT_EQ(r.violations[0].rule, "decode.limit");
  EXPECT_EQ(r.violations[0].element, "numberOfFrames");
  EXPECT_EQ(r.violations[0].byte_offset, 11u);
}

}  // namespace
}  // namespace famc
