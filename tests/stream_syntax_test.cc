// Streams the project writes itself with the generated writer: the golden demo stream in
// streams/syntax, write/read symmetry, and the writer's refusal of broken structs.

#include <gtest/gtest.h>

#include "codec/demo_stream.h"
#include "codec/famc_stream.h"
#include "codec/mesh/mesh_io.h"
#include "codec/trace/famc_trace.h"
#include "codec/trace/trace_tsv.h"
#include "tests/test_util.h"

namespace famc {
namespace {

std::string trace_of(const std::vector<uint8_t>& bytes, Status* status = nullptr) {
  TsvTrace trace;
  Status st = parse_stream(
      bytes.data(), bytes.size(), [](AnimationSegment&, size_t, size_t) { return Status(); },
      &trace);
  if (status) *status = st;
  EXPECT_TRUE(status || st.ok()) << st.message();
  return trace.text();
}

Stream demo() {
  auto s = make_demo_stream();
  EXPECT_TRUE(s.ok()) << s.status().message();
  return s.ok() ? std::move(*s) : Stream{};
}

std::vector<uint8_t> demo_bytes() {
  auto bytes = write_demo_stream();
  EXPECT_TRUE(bytes.ok()) << bytes.status().message();
  return bytes.ok() ? *bytes : std::vector<uint8_t>{};
}

TEST(DemoStream, MatchesGoldenStreamAndTrace) {
  const std::string dir = std::string(FAMC_SOURCE_DIR) + "/streams/syntax/";
  const auto golden = test::read_bytes(dir + "demo.famc");
  ASSERT_FALSE(golden.empty()) << "regenerate with: famc demo -o streams/syntax";
  EXPECT_TRUE(demo_bytes() == golden)
      << "the writer's output changed; if intended, regenerate with: famc demo -o streams/syntax";
  auto mesh = read_static_mesh(dir + "demo.static.wrl");
  ASSERT_TRUE(mesh.ok()) << mesh.status().message();
  TraceResult t = trace_stream(golden.data(), golden.size(), &*mesh);
  ASSERT_TRUE(t.status.ok()) << t.status.message();
  EXPECT_EQ(t.text, test::read_text(dir + "demo.trace.tsv"));
  // Every CABAC block decodes and consumes exactly its bytes.
  TraceResult values = trace_stream(golden.data(), golden.size(), &*mesh, TraceLevel::kValues);
  EXPECT_TRUE(values.status.ok()) << values.status.message();
  EXPECT_NE(values.text.find("LD.coord.sigMapAndSigns.significantCount"), std::string::npos);
  // The mesh beside it is the one the code makes.
  EXPECT_EQ(mesh->num_vertices(), make_demo_mesh().num_vertices());
  EXPECT_EQ(mesh->faces, make_demo_mesh().faces);
}

TEST(DemoStream, WriteTraceEqualsReadBackTrace) {
  // The struct's own values, traced from what was written, and the bytes rewritten after reading.
  const auto bytes = demo_bytes();
  auto stream = read_stream(bytes.data(), bytes.size());
  ASSERT_TRUE(stream.ok()) << stream.status().message();
  std::vector<uint8_t> again;
  ASSERT_TRUE(write_stream(*stream, again).ok());
  EXPECT_TRUE(again == bytes);
  EXPECT_EQ(trace_of(again), trace_of(bytes));
  const Stream made = demo();
  ASSERT_EQ(stream->segments.size(), made.segments.size());
  EXPECT_EQ(stream->segments[0].coordResiduals.NLayers, 2);
  EXPECT_EQ(stream->segments[0].residualLayer[1].normal.bytes,
            made.segments[0].residualLayer[1].normal.bytes);
  EXPECT_EQ(stream->segments[1].LD.frame[2].refFrameNumberOffsetDec1, 1);
}

TEST(DemoStream, PrefixOfWholeSegmentsIsValidAndEverythingElseIsTruncated) {
  const auto bytes = demo_bytes();
  auto stream = read_stream(bytes.data(), bytes.size());
  ASSERT_TRUE(stream.ok());
  const size_t first = stream->segments[0].animationSegmentSize;
  for (size_t n = 0; n < bytes.size(); ++n) {
    Status st =
        parse_stream(bytes.data(), n, [](AnimationSegment&, size_t, size_t) { return Status(); });
    if (n == first) {
      EXPECT_TRUE(st.ok()) << st.message();
    } else {
      ASSERT_FALSE(st.ok()) << n;
      EXPECT_EQ(st.code(), StatusCode::kTruncated) << n << ": " << st.message();
    }
  }
}

TEST(StreamWriter, RejectsPayloadThatDisagreesWithItsSize) {
  Stream s = demo();
  StreamState state;
  ASSERT_TRUE(finalize_sizes(s.segments[0], state).ok());
  s.segments[0].partition.coded.bytes.push_back(0);
  std::vector<uint8_t> out{7};
  Status st = write_segment(s.segments[0], state, out);
  EXPECT_EQ(st.message(), "partition.bytes at byte 81: holds 6 bytes, but its size element says 5");
  EXPECT_EQ(out, std::vector<uint8_t>{7}) << "a failed write leaves the output as it was";
}

TEST(StreamWriter, RejectsWrongSegmentSize) {
  Stream s = demo();
  StreamState state;
  ASSERT_TRUE(finalize_sizes(s.segments[0], state).ok());
  s.segments[0].animationSegmentSize += 1;
  std::vector<uint8_t> out;
  Status st = write_segment(s.segments[0], state, out);
  EXPECT_EQ(st.message(), "animationSegmentSize at byte 0: says 471 bytes, but 470 were written");
}

TEST(StreamWriter, RejectsArrayOfWrongLength) {
  Stream s = demo();
  StreamState state;
  ASSERT_TRUE(finalize_sizes(s.segments[0], state).ok());
  s.segments[0].timeFrame.pop_back();
  std::vector<uint8_t> out;
  Status st = write_segment(s.segments[0], state, out);
  EXPECT_EQ(st.message(), "timeFrame at byte 15: holds 3 elements, but the syntax asks for 4");
}

TEST(StreamWriter, RejectsOutOfRangeBitField) {
  Stream s = demo();
  StreamState state;
  ASSERT_TRUE(finalize_sizes(s.segments[0], state).ok());
  s.segments[0].transformType = 5;
  std::vector<uint8_t> out;
  Status st = write_segment(s.segments[0], state, out);
  EXPECT_EQ(st.message(), "mask.transformType at byte 9: 5 is out of range [0, 4]");
  EXPECT_TRUE(out.empty());
}

TEST(StreamWriter, RejectsBrokenReferenceRule) {
  Stream s = demo();
  StreamState state;
  state.advance(s.segments[0]);
  AnimationSegment& ld = s.segments[1];
  ld.LD.frame[1].refFrameNumberOffsetDec0 = 2;  // frame 1 cannot look 2 frames back
  ASSERT_TRUE(finalize_sizes(ld, state).ok());
  std::vector<uint8_t> out;
  Status st = write_segment(ld, state, out);
  EXPECT_NE(st.message().find("LD.frame.mask16 at byte"), std::string::npos) << st.message();
  EXPECT_NE(st.message().find("must name an earlier frame in decoding order (frameType=1, "
                              "refFrameNumberOffsetDec0=2, j=1)"),
            std::string::npos)
      << st.message();
}

TEST(StreamReader, ReuseOfADecompositionNeedsAnEarlierOne) {
  Stream s = demo();
  AnimationSegment ld = s.segments[1];
  ld.LD.newLayeredDecompositionNeeded = 0;
  ld.LD.layeredDecompositionIsEncoded = 0;
  StreamState with_previous;
  with_previous.inheritedDecomposedLayers = 2;
  ASSERT_TRUE(finalize_sizes(ld, with_previous).ok());
  std::vector<uint8_t> bytes;
  ASSERT_TRUE(write_segment(ld, with_previous, bytes).ok());
  // Alone in a stream, nothing precedes it.
  Status st = parse_stream(bytes.data(), bytes.size(),
                           [](AnimationSegment&, size_t, size_t) { return Status(); });
  EXPECT_NE(st.message().find("LD.mask at byte"), std::string::npos) << st.message();
  EXPECT_NE(st.message().find("no earlier LD segment defined one"), std::string::npos)
      << st.message();
  // After an LD segment, it parses and inherits numberOfDecomposedLayers.
  std::vector<uint8_t> two;
  StreamState state;
  AnimationSegment first = s.segments[1];
  ASSERT_TRUE(finalize_sizes(first, state).ok());
  ASSERT_TRUE(write_segment(first, state, two).ok());
  state.advance(first);
  ASSERT_TRUE(write_segment(ld, state, two).ok());
  auto parsed = read_stream(two.data(), two.size());
  ASSERT_TRUE(parsed.ok()) << parsed.status().message();
  EXPECT_EQ(parsed->segments[1].LD.numberOfDecomposedLayers, 2u);
}

TEST(StreamReader, EmptyStreamIsRejected) {
  Status st = parse_stream(nullptr, 0, [](AnimationSegment&, size_t, size_t) { return Status(); });
  EXPECT_EQ(st.code(), StatusCode::kTruncated);
}

TEST(StreamReader, LayerCountBeyondCoordinateLayersIsRejected) {
  Stream s = demo();
  AnimationSegment seg = s.segments[0];
  seg.normalResiduals.NMaxLayers = 3;
  seg.normalResiduals.NLayers = 3;
  StreamState state;
  ASSERT_TRUE(finalize_sizes(seg, state).ok());
  std::vector<uint8_t> out;
  Status st = write_segment(seg, state, out);
  EXPECT_EQ(st.message().rfind("normalResiduals.NLayers at byte", 0), 0u) << st.message();
  EXPECT_NE(st.message().find("must not exceed the coordinate unit's layer count"),
            std::string::npos)
      << st.message();
  EXPECT_NE(
      st.message().find("normalResiduals.NLayers=3, isCoordAnimated=1, coordResiduals.NLayers=2"),
      std::string::npos)
      << st.message();
}

// Without animated coordinates, the reference decoder's coordinate unit keeps its default of
// three layers, and the normal layers are read in that loop.
TEST(StreamReader, NormalLayersWithoutAnimatedCoordinates) {
  AnimationSegment seg;
  seg.transformType = 1;
  seg.isNormalAnimated = 1;
  seg.numberOfFrames = 3;
  seg.timeFrame = {0, 40};
  seg.normalResiduals.nbits = 8;
  seg.normalResiduals.NMaxLayers = 2;
  seg.normalResiduals.NLayers = 2;
  StreamState state;
  ASSERT_TRUE(finalize_sizes(seg, state).ok());
  ASSERT_EQ(seg.residualLayer.size(), 3u);  // the sizer gives the loop its three entries
  seg.residualLayer[0].normal.bytes = {0xFE, 0x80};
  seg.residualLayer[1].normal.bytes = {0xFE, 0x80};
  ASSERT_TRUE(finalize_sizes(seg, state).ok());
  std::vector<uint8_t> out;
  ASSERT_TRUE(write_segment(seg, state, out).ok());
  auto back = read_stream(out.data(), out.size());
  ASSERT_TRUE(back.ok()) << back.status().message();
  EXPECT_EQ(back->segments[0].residualLayer[1].normal.bytes, seg.residualLayer[1].normal.bytes);
  seg.normalResiduals.NMaxLayers = 4;
  seg.normalResiduals.NLayers = 4;
  EXPECT_FALSE(write_segment(seg, state, out).ok());
}

}  // namespace
}  // namespace famc
