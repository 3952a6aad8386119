// The reference streams at the syntax level: the trace equals the reference decoder's
// (outside LD frame buffers), rewriting gives the same bytes, and every truncation and
// the classic corruptions end in a clean error.

#include <gtest/gtest.h>

#include <cstring>
#include <sstream>

#include "codec/famc_stream.h"
#include "codec/mesh/mesh_io.h"
#include "codec/trace/famc_trace.h"
#include "codec/trace/trace_tsv.h"
#include "tests/symbols_util.h"
#include "tests/test_util.h"

namespace famc {
namespace {

// Offsets where a segment ends: a stream cut there is a shorter valid stream.
std::vector<size_t> segment_ends(const std::vector<uint8_t>& bytes) {
  std::vector<size_t> ends;
  Status st = parse_stream(bytes.data(), bytes.size(), [&](AnimationSegment& s, size_t, size_t at) {
    ends.push_back(at + s.animationSegmentSize);
    return Status();
  });
  EXPECT_TRUE(st.ok()) << st.message();
  return ends;
}

Status parse_all(const std::vector<uint8_t>& bytes, size_t size) {
  return parse_stream(bytes.data(), size,
                      [](AnimationSegment&, size_t, size_t) { return Status(); });
}

void put_u32(std::vector<uint8_t>& b, size_t at, uint32_t v) {
  for (int i = 0; i < 4; ++i) b[at + static_cast<size_t>(i)] = static_cast<uint8_t>(v >> (8 * i));
}

TEST(ConformanceSyntax, SharedMaterialPresent) {
  if (test::shared_dir().empty()) GTEST_SKIP() << "../shared/conformance is not here";
  EXPECT_GE(test::reference_streams().size(), 63u);
}

class ReferenceStream : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override { bytes_ = test::read_bytes(GetParam()); }
  std::vector<uint8_t> bytes_;
};

TEST_P(ReferenceStream, TraceMatchesReferenceOutsideLdBuffers) {
  TsvTrace trace;
  Status st = parse_stream(
      bytes_.data(), bytes_.size(), [](AnimationSegment&, size_t, size_t) { return Status(); },
      &trace);
  ASSERT_TRUE(st.ok()) << st.message();
  const std::string ref_path = GetParam().substr(0, GetParam().size() - 5) + ".trace.tsv";
  const auto ours = test::trace_columns(trace.text(), false);
  const auto ref = test::trace_columns(test::read_text(ref_path), true);
  ASSERT_FALSE(ref.empty());
  EXPECT_EQ(test::first_difference(ours, ref), "");
}

// The static mesh of a reference stream: NAME.static.wrl beside it, or the data folder's.
StatusOr<StaticMesh> mesh_for(const std::string& stream) {
  const std::string base = stream.substr(0, stream.size() - 5);
  auto m = read_static_mesh(base + ".static.wrl");
  if (m.ok()) return m;
  const std::string dir = stream.substr(0, stream.find_last_of('/') + 1);
  const std::string name = test::stem(stream);
  return read_static_mesh(dir + name.substr(0, name.find('_')) + ".static.wrl");
}

TEST_P(ReferenceStream, FullTraceWithStaticMeshMatchesReference) {
  auto mesh = mesh_for(GetParam());
  ASSERT_TRUE(mesh.ok()) << mesh.status().message();
  TraceResult t = trace_stream(bytes_.data(), bytes_.size(), &*mesh);
  if (t.status.code() == StatusCode::kUnsupported) GTEST_SKIP() << t.status.message();
  ASSERT_TRUE(t.status.ok()) << t.status.message();
  const std::string ref_path = GetParam().substr(0, GetParam().size() - 5) + ".trace.tsv";
  const auto ours = test::trace_columns(t.text, false);
  const auto ref = test::trace_columns(test::read_text(ref_path), false);
  EXPECT_EQ(test::first_difference(ours, ref), "");
  // The structure marks too (the reference's spatial-layer lines give each layer's size).
  auto marks = [](const std::string& text) {
    std::vector<std::string> out;
    std::istringstream in(text);
    std::string line;
    while (std::getline(in, line))
      if (line.rfind("#   spatial layer", 0) == 0) out.push_back(line);
    return out;
  };
  EXPECT_EQ(marks(t.text), marks(test::read_text(ref_path)));
}

TEST_P(ReferenceStream, RewriteIsByteIdentical) {
  auto stream = read_stream(bytes_.data(), bytes_.size());
  ASSERT_TRUE(stream.ok()) << stream.status().message();
  std::vector<uint8_t> out;
  Status st = write_stream(*stream, out);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_EQ(out.size(), bytes_.size());
  EXPECT_TRUE(out == bytes_);
  // And sizing the parsed segments again changes no size element.
  StreamState state;
  for (AnimationSegment& seg : stream->segments) {
    const uint32_t before = seg.animationSegmentSize;
    ASSERT_TRUE(finalize_sizes(seg, state).ok());
    EXPECT_EQ(seg.animationSegmentSize, before);
    state.advance(seg);
  }
}

TEST_P(ReferenceStream, EveryTruncationIsRejected) {
  const std::vector<size_t> ends = segment_ends(bytes_);
  // Every length up to 4 KiB and around each segment boundary, then every 7th byte
  // (the parse of a prefix is linear in its length; all lengths of the largest streams
  // would take minutes).
  std::vector<size_t> lengths;
  for (size_t n = 0; n < bytes_.size(); ++n) {
    bool near_end = false;
    for (size_t e : ends) near_end = near_end || (n + 64 > e && n < e + 64);
    if (n < 4096 || near_end || n % 7 == 0) lengths.push_back(n);
  }
  size_t rejected = 0;
  for (size_t n : lengths) {
    Status st = parse_all(bytes_, n);
    const bool at_boundary = std::find(ends.begin(), ends.end(), n) != ends.end();
    if (at_boundary) {
      EXPECT_TRUE(st.ok()) << "a stream cut after a whole segment is valid: " << st.message();
      continue;
    }
    ASSERT_FALSE(st.ok()) << "length " << n << " accepted";
    EXPECT_EQ(st.code(), StatusCode::kTruncated) << "length " << n << ": " << st.message();
    ++rejected;
  }
  EXPECT_GT(rejected, 0u);
}

TEST_P(ReferenceStream, BrokenStartCodeIsRejected) {
  auto b = bytes_;
  b[1] ^= 0x40;
  Status st = parse_all(b, b.size());
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("startCode at byte 0: 0x000041F0 is not 0x000001F0"),
            std::string::npos)
      << st.message();
}

TEST_P(ReferenceStream, WrongSegmentSizeIsRejected) {
  const uint32_t size =
      bytes_[4] | bytes_[5] << 8 | bytes_[6] << 16 | static_cast<uint32_t>(bytes_[7]) << 24;
  for (int64_t delta : {-1, 1, 1000}) {
    auto b = bytes_;
    put_u32(b, 4, static_cast<uint32_t>(size + delta));
    Status st = parse_all(b, b.size());
    ASSERT_FALSE(st.ok()) << "delta " << delta;
    EXPECT_NE(st.message().find("animationSegmentSize"), std::string::npos)
        << "delta " << delta << ": " << st.message();
  }
  auto b = bytes_;
  put_u32(b, 4, 3);
  Status st = parse_all(b, b.size());
  EXPECT_EQ(st.message(), "animationSegmentSize at byte 4: 3 is out of range [8, 4294967295]");
}

TEST_P(ReferenceStream, WrongCabacSizeIsRejected) {
  // The global-motion layer's cabac_size (coordinates are animated in every reference stream).
  auto stream = read_stream(bytes_.data(), bytes_.size());
  ASSERT_TRUE(stream.ok());
  const AnimationSegment& seg = stream->segments[0];
  ASSERT_TRUE(seg.isCoordAnimated);
  const size_t at =
      15 + 4 * (seg.numberOfFrames - 1) + 1 + 24 + 2;  // header, nbits, max, min, layers
  ASSERT_EQ(static_cast<int32_t>(bytes_[at] | bytes_[at + 1] << 8),
            seg.globalMotion.layer[0].cabac_size);
  const std::string where = "globalMotion.layer[0].cabac_size at byte " + std::to_string(at);
  {
    auto b = bytes_;
    put_u32(b, at, 0xFFFFFFF0u);  // negative
    Status st = parse_all(b, b.size());
    EXPECT_EQ(st.message(), where + ": -16 is out of range [1, 2147483647]");
  }
  {
    auto b = bytes_;
    put_u32(b, at, seg.animationSegmentSize);  // longer than what is left of the segment
    Status st = parse_all(b, b.size());
    ASSERT_FALSE(st.ok());
    EXPECT_NE(st.message().find("globalMotion.layer[0].bytes at byte " + std::to_string(at + 4)),
              std::string::npos)
        << st.message();
    EXPECT_NE(st.message().find("the end that animationSegmentSize declares"), std::string::npos)
        << st.message();
  }
  {
    auto b = bytes_;
    put_u32(b, at, static_cast<uint32_t>(seg.globalMotion.layer[0].cabac_size + 1));
    EXPECT_FALSE(parse_all(b, b.size()).ok());
  }
}

TEST_P(ReferenceStream, TrailingBytesAreRejected) {
  for (const std::vector<uint8_t>& tail :
       {std::vector<uint8_t>{0}, std::vector<uint8_t>{0xF0, 0x01, 0x00},
        std::vector<uint8_t>{1, 2, 3, 4, 5}}) {
    auto b = bytes_;
    b.insert(b.end(), tail.begin(), tail.end());
    Status st = parse_all(b, b.size());
    ASSERT_FALSE(st.ok());
    EXPECT_NE(st.message().find("startCode at byte " + std::to_string(bytes_.size())),
              std::string::npos)
        << st.message();
  }
}

std::string case_name(const ::testing::TestParamInfo<std::string>& info) {
  std::string s = test::stem(info.param);
  for (char& c : s)
    if (!isalnum(static_cast<unsigned char>(c))) c = '_';
  return s;
}

GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(ReferenceStream);
INSTANTIATE_TEST_SUITE_P(Shared, ReferenceStream, ::testing::ValuesIn(test::reference_streams()),
                         case_name);

}  // namespace
}  // namespace famc

namespace famc {
namespace {

// The levels below the syntax: the syntax lines stay as they are, in order, and what the
// blocks decode to agrees with the reference decoder's symbol dump.
TEST(TraceLevels, SymbolAndValueLinesAgreeWithTheReferenceDump) {
  if (test::shared_dir().empty()) GTEST_SKIP() << "../shared/conformance is not here";
  for (const char* name : {"dance_t1_K4", "eagle_t1_np3", "dance_t2_L3_p2_auto"}) {
    SCOPED_TRACE(name);
    const std::string base = test::shared_dir() + "/conformance/streams/" + name;
    const auto bytes = test::read_bytes(base + ".famc");
    auto mesh = read_static_mesh(base + ".static.wrl");
    ASSERT_TRUE(mesh.ok());
    TraceResult plain = trace_stream(bytes.data(), bytes.size(), &*mesh);
    TraceResult values = trace_stream(bytes.data(), bytes.size(), &*mesh, TraceLevel::kValues);
    ASSERT_TRUE(values.status.ok()) << values.status.message();
    // The syntax lines are a subsequence of the values trace, in the same order.
    const auto syntax_lines = test::trace_columns(plain.text, false);
    const auto all_lines = test::trace_columns(values.text, false);
    size_t i = 0;
    for (const std::string& l : all_lines)
      if (i < syntax_lines.size() && l == syntax_lines[i]) ++i;
    EXPECT_EQ(i, syntax_lines.size());
    // Values lines against the dump.
    const auto dump = test::read_symbols(base + ".symbols.tsv");
    std::map<std::string, std::vector<int32_t>> arrays;
    std::istringstream in(values.text);
    std::string line;
    while (std::getline(in, line)) {
      std::istringstream ls(line);
      std::string offset, element, value;
      std::getline(ls, offset, '\t');
      std::getline(ls, element, '\t');
      std::getline(ls, value, '\t');
      if (element != "partition.labels" && element != "normalPredictors.pred" &&
          element != "LD.vertexLayer.ids")
        continue;
      std::istringstream vs(value);
      int32_t x;
      while (vs >> x) arrays[element].push_back(x);
    }
    const std::string n = name;
    EXPECT_EQ(test::compare_symbols(dump, "seg[0].partition.labels", arrays["partition.labels"]),
              "");
    if (n == "eagle_t1_np3") {
      EXPECT_EQ(
          test::compare_symbols(dump, "seg[0].normalPredictors", arrays["normalPredictors.pred"]),
          "");
    }
    if (n == "dance_t2_L3_p2_auto") {
      EXPECT_EQ(test::compare_symbols(dump, "seg[0].LD.vertexLayer", arrays["LD.vertexLayer.ids"]),
                "");
    }
  }
}

TEST(TraceLevels, BinLinesStartFromEachContextsInitialState) {
  if (test::shared_dir().empty()) GTEST_SKIP() << "../shared/conformance is not here";
  const std::string base = test::shared_dir() + "/conformance/streams/dance_t1_q10";
  const auto bytes = test::read_bytes(base + ".famc");
  auto mesh = read_static_mesh(base + ".static.wrl");
  ASSERT_TRUE(mesh.ok());
  TraceResult bins = trace_stream(bytes.data(), bytes.size(), &*mesh, TraceLevel::kBins);
  ASSERT_TRUE(bins.status.ok()) << bins.status.message();
  // The partition's run-length context starts from init value 61 (state 2, MPS 0); every
  // residual context from 64 (state 0, MPS 1); each block ends with a terminate bin of 1.
  // One run of 1502 vertices: its id in one bypass bin, then UEG2(1501) opens with a 1.
  EXPECT_NE(bins.text.find("partition.bin\t0\tn=0 bypass range=510"), std::string::npos);
  EXPECT_NE(bins.text.find("partition.bin\t1\tn=1 ctx=runLength state=2 mps=0 range=510"),
            std::string::npos);
  EXPECT_NE(bins.text.find("coordResiduals.layer[0].bin\t1\tn=0 ctx=cbp state=0 mps=1 range=510"),
            std::string::npos);
  size_t terminates = 0;
  for (size_t at = 0; (at = bins.text.find("\t1\tn=", at)) != std::string::npos; ++at)
    if (bins.text.compare(bins.text.find(' ', at) + 1, 9, "terminate") == 0) ++terminates;
  EXPECT_EQ(terminates, 5u);  // global motion, partition, affine transforms, weights, coord layer
}

}  // namespace
}  // namespace famc
