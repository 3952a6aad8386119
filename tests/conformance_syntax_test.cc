// The reference streams at the syntax level: the trace equals the reference decoder's
// (outside LD frame buffers), rewriting gives the same bytes, and every truncation and
// the classic corruptions end in a clean error.

#include <gtest/gtest.h>

#include <cstring>

#include "codec/famc_stream.h"
#include "codec/trace_tsv.h"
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
  return parse_stream(bytes.data(), size, [](AnimationSegment&, size_t, size_t) { return Status(); });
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
  Status st = parse_stream(bytes_.data(), bytes_.size(),
                           [](AnimationSegment&, size_t, size_t) { return Status(); }, &trace);
  ASSERT_TRUE(st.ok()) << st.message();
  const std::string ref_path = GetParam().substr(0, GetParam().size() - 5) + ".trace.tsv";
  const auto ours = test::trace_columns(trace.text(), false);
  const auto ref = test::trace_columns(test::read_text(ref_path), true);
  ASSERT_FALSE(ref.empty());
  EXPECT_EQ(test::first_difference(ours, ref), "");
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
  EXPECT_NE(st.message().find("startCode at byte 0: 0x000041F0 is not 0x000001F0"), std::string::npos)
      << st.message();
}

TEST_P(ReferenceStream, WrongSegmentSizeIsRejected) {
  const uint32_t size = bytes_[4] | bytes_[5] << 8 | bytes_[6] << 16 | static_cast<uint32_t>(bytes_[7]) << 24;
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
  const size_t at = 15 + 4 * (seg.numberOfFrames - 1) + 1 + 24 + 2;  // header, nbits, max, min, layers
  ASSERT_EQ(static_cast<int32_t>(bytes_[at] | bytes_[at + 1] << 8), seg.globalMotion.layer[0].cabac_size);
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
       {std::vector<uint8_t>{0}, std::vector<uint8_t>{0xF0, 0x01, 0x00}, std::vector<uint8_t>{1, 2, 3, 4, 5}}) {
    auto b = bytes_;
    b.insert(b.end(), tail.begin(), tail.end());
    Status st = parse_all(b, b.size());
    ASSERT_FALSE(st.ok());
    EXPECT_NE(st.message().find("startCode at byte " + std::to_string(bytes_.size())), std::string::npos)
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
INSTANTIATE_TEST_SUITE_P(Shared, ReferenceStream, ::testing::ValuesIn(test::reference_streams()), case_name);

}  // namespace
}  // namespace famc
