// famc inspect's library side and command: the trace's bit extents (every bit of a stream in
// exactly one element or payload), the LD frame and residual layer costs, the spatial level of
// detail, the report page (self-contained, no URL, its data deflated and intact), and the
// command's errors. The page itself is tested in a browser by tests/inspect/browser_test.py.

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <regex>
#include <string>
#include <vector>

#include "codec/decoder/level_of_detail.h"
#include "codec/famc_stream.h"
#include "codec/inspect/segment_costs.h"
#include "codec/io/base64.h"
#include "codec/mesh/animation_io.h"
#include "codec/mesh/mesh_io.h"
#include "codec/trace/famc_trace.h"
#include "tests/command_util.h"
#include "tests/test_util.h"
#include "tools/inspect/report.h"

namespace famc {
namespace {

const std::string kSource = FAMC_SOURCE_DIR;

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  size_t at = 0;
  while (at < text.size()) {
    const size_t end = text.find('\n', at);
    out.push_back(text.substr(at, end - at));
    at = end == std::string::npos ? text.size() : end + 1;
  }
  return out;
}

// The project's streams: demo, and the encoder's in every mode.
std::vector<std::string> project_streams() {
  std::vector<std::string> out = {kSource + "/streams/syntax/demo.famc"};
  for (const char* input : {"blob-n", "flag-nc", "tube", "twist-c"})
    for (const char* mode : {"lift", "dct", "ld", "lift-ld", "dct-ld"})
      out.push_back(kSource + "/streams/encoded/" + input + "-" + mode + ".famc");
  return out;
}

StaticMesh mesh_beside(const std::string& stream) {
  auto m = read_static_mesh(stream.substr(0, stream.size() - 5) + ".static.wrl");
  EXPECT_TRUE(m.ok()) << stream;
  return m.ok() ? *m : StaticMesh();
}

// Every bit of a conforming stream lies in exactly one element, or in one payload that no
// element describes (a CABAC block; an LD frame buffer when it is not parsed).
void expect_exact_cover(const std::string& name, const std::vector<uint8_t>& bytes,
                        const TraceResult& t, bool ld_buffers_parsed) {
  ASSERT_TRUE(t.status.ok()) << name << ": " << t.status.message();
  const std::vector<std::string> lines = lines_of(t.text);
  ASSERT_EQ(t.spans.size(), lines.size()) << name;
  std::vector<int> cover(8 * bytes.size(), 0);
  size_t last_begin = 0;
  for (size_t i = 0; i < lines.size(); ++i) {
    const TraceSpan& s = t.spans[i];
    if (lines[i][0] == '#') {
      EXPECT_EQ(s.kind, TraceSpan::kMark) << name << " line " << i;
      continue;
    }
    ASSERT_EQ(s.kind, TraceSpan::kElement) << name << " line " << i;
    EXPECT_EQ(std::to_string(s.begin_bit / 8), lines[i].substr(0, lines[i].find('\t')))
        << name << ": " << lines[i];
    EXPECT_LE(s.begin_bit, s.end_bit) << lines[i];
    EXPECT_GE(s.begin_bit, last_begin) << name << ": out of order at " << lines[i];
    last_begin = s.begin_bit;
    ASSERT_LE(s.end_bit, cover.size()) << lines[i];
    for (size_t b = s.begin_bit; b < s.end_bit; ++b) ++cover[b];
  }
  for (const TracePayload& p : t.payloads) {
    // Each payload follows the element that gives its size.
    bool after_size = false;
    for (const TraceSpan& s : t.spans)
      after_size = after_size || (s.kind == TraceSpan::kElement && s.end_bit == 8 * p.offset &&
                                  s.end_bit > s.begin_bit);
    EXPECT_TRUE(after_size) << name << ": " << p.path << " at " << p.offset;
    if (p.path == "LD.frame.buffer" && ld_buffers_parsed) continue;
    for (size_t b = 8 * p.offset; b < 8 * (p.offset + p.size); ++b) ++cover[b];
  }
  for (size_t b = 0; b < cover.size(); ++b)
    ASSERT_EQ(cover[b], 1) << name << ": bit " << b % 8 << " of byte " << b / 8;
}

TEST(TraceSpans, EveryBitOfEveryProjectStreamInExactlyOneElement) {
  for (const std::string& path : project_streams()) {
    const std::vector<uint8_t> bytes = test::read_bytes(path);
    ASSERT_FALSE(bytes.empty()) << path;
    const StaticMesh mesh = mesh_beside(path);
    expect_exact_cover(path, bytes, trace_stream(bytes.data(), bytes.size(), &mesh), true);
    expect_exact_cover(path + " (no mesh)", bytes,
                       trace_stream(bytes.data(), bytes.size(), nullptr), false);
  }
}

TEST(TraceSpans, ElementWidths) {
  const std::string path = kSource + "/streams/syntax/demo.famc";
  const std::vector<uint8_t> bytes = test::read_bytes(path);
  const StaticMesh mesh = mesh_beside(path);
  const TraceResult t = trace_stream(bytes.data(), bytes.size(), &mesh);
  const std::vector<std::string> lines = lines_of(t.text);
  auto width = [&](const std::string& name) -> int64_t {
    for (size_t i = 0; i < lines.size(); ++i)
      if (lines[i].find("\t" + name + "\t") != std::string::npos)
        return static_cast<int64_t>(t.spans[i].end_bit - t.spans[i].begin_bit);
    return -1;
  };
  EXPECT_EQ(width("startCode"), 32);
  EXPECT_EQ(width("mask"), 8);
  EXPECT_EQ(width("timeFrame"), 4 * 32);  // 4 coded frames
  EXPECT_EQ(width("globalMotion.max"), 3 * 32);
  EXPECT_EQ(width("LD.frame.mask16"), 16);
  EXPECT_EQ(width("LD.coordsQuantizationStep"), 64);
  EXPECT_EQ(width("end_of_segment"), 0);
}

TEST(TraceSpans, LinesBelowTheSyntaxLevelSitAtTheirBlock) {
  const std::string path = kSource + "/streams/syntax/demo.famc";
  const std::vector<uint8_t> bytes = test::read_bytes(path);
  const StaticMesh mesh = mesh_beside(path);
  const TraceResult syntax = trace_stream(bytes.data(), bytes.size(), &mesh);
  const TraceResult t = trace_stream(bytes.data(), bytes.size(), &mesh, TraceLevel::kSymbols);
  ASSERT_TRUE(t.status.ok());
  const std::vector<std::string> lines = lines_of(t.text);
  ASSERT_EQ(t.spans.size(), lines.size());
  std::vector<std::string> syntax_lines;
  size_t blocks = 0;
  for (size_t i = 0; i < lines.size(); ++i) {
    if (t.spans[i].kind != TraceSpan::kBlock) {
      syntax_lines.push_back(lines[i]);
      continue;
    }
    ++blocks;
    EXPECT_EQ(t.spans[i].begin_bit, t.spans[i].end_bit);
    // At the first byte of a block: a payload's, or a length-less LD stream's element.
    const size_t at = t.spans[i].begin_bit / 8;
    bool known = false;
    for (const TracePayload& p : t.payloads) known = known || p.offset == at;
    for (size_t k = 0; k < t.spans.size(); ++k)
      known = known || (t.spans[k].kind == TraceSpan::kElement && t.spans[k].begin_bit == 8 * at &&
                        lines[k].find("cabac_bytes") != std::string::npos);
    EXPECT_TRUE(known) << lines[i];
  }
  EXPECT_GT(blocks, 20u);
  // Without them, the symbols trace is the syntax trace.
  EXPECT_EQ(syntax_lines, lines_of(syntax.text));
}

TEST(TraceSpans, AnInvalidStreamKeepsTheSpansUpToTheFailure) {
  const std::string dir = kSource + "/streams/syntax/invalid/";
  const std::vector<uint8_t> bytes = test::read_bytes(dir + "reference-before-first-frame.famc");
  const StaticMesh mesh = mesh_beside(kSource + "/streams/syntax/demo.famc");
  const TraceResult t = trace_stream(bytes.data(), bytes.size(), &mesh);
  EXPECT_FALSE(t.status.ok());
  const std::vector<std::string> lines = lines_of(t.text);
  ASSERT_EQ(t.spans.size(), lines.size());
  EXPECT_EQ(lines.back().substr(0, 4), "753\t");
  EXPECT_EQ(t.spans.back().end_bit - t.spans.back().begin_bit, 16u);
}

TEST(SegmentCosts, LdFramesAddUpAndFollowTheSyntax) {
  for (const std::string& path : project_streams()) {
    const std::vector<uint8_t> bytes = test::read_bytes(path);
    auto stream = read_stream(bytes.data(), bytes.size());
    ASSERT_TRUE(stream.ok()) << path;
    StreamState state;
    for (const AnimationSegment& s : stream->segments) {
      auto z = measure_segment(s, state);
      ASSERT_TRUE(z.ok());
      const std::vector<size_t> layers = inspect::residual_layer_bytes(s);
      size_t sum = 0;
      for (size_t b : layers) sum += b;
      EXPECT_EQ(sum, z->residual_layers) << path;
      if (s.transformType <= 1) {
        EXPECT_EQ(layers.size(), s.residualLayer.size());
      } else {
        EXPECT_TRUE(layers.empty());
        auto frames = inspect::ld_frame_costs(s.LD);
        ASSERT_TRUE(frames.ok()) << path;
        ASSERT_EQ(frames->size(), s.LD.frame.size());
        size_t bytes_sum = 0;
        std::vector<int> seen(frames->size(), 0);
        for (const inspect::LDFrameCost& f : *frames) {
          const syntax::LDFrame& syn = s.LD.frame[static_cast<size_t>(f.coding)];
          EXPECT_EQ(f.bytes, 9 + syn.bufSize);
          bytes_sum += f.bytes;
          ASSERT_GE(f.display, 0);
          ++seen[static_cast<size_t>(f.display)];
          EXPECT_EQ(f.type, syn.frameType);
          EXPECT_EQ(f.coord_pred, syn.coordPredMode);
          EXPECT_EQ(f.ref0 >= 0, f.type >= 1) << path << " frame " << f.coding;
          EXPECT_EQ(f.ref1 >= 0, f.type == 2);
          EXPECT_LT(f.ref0, f.coding);
          EXPECT_LT(f.ref1, f.coding);
          EXPECT_EQ(f.temporal_level == 0, f.type < 2);
        }
        EXPECT_EQ(bytes_sum, z->ld_frames) << path;
        EXPECT_EQ(std::count(seen.begin(), seen.end(), 1), static_cast<ptrdiff_t>(seen.size()));
      }
      state.advance(s);
    }
  }
}

TEST(LevelOfDetail, OfTheStreamsFirstDecomposition) {
  const std::string path = kSource + "/streams/encoded/tube-ld.famc";
  const std::vector<uint8_t> bytes = test::read_bytes(path);
  const StaticMesh mesh = mesh_beside(path);
  auto two = decoder::stream_level_of_detail(bytes.data(), bytes.size(), mesh, 2);
  ASSERT_TRUE(two.ok()) << two.status().message();
  ASSERT_TRUE(two->has_value());
  EXPECT_LT((*two)->mesh.num_vertices(), mesh.num_vertices());
  EXPECT_EQ((*two)->vertices.size(), (*two)->mesh.num_vertices());
  auto all = decoder::stream_level_of_detail(bytes.data(), bytes.size(), mesh, 3);
  ASSERT_TRUE(all.ok());
  EXPECT_FALSE(all->has_value());
  const std::vector<uint8_t> dct = test::read_bytes(kSource + "/streams/encoded/tube-dct.famc");
  auto none = decoder::stream_level_of_detail(dct.data(), dct.size(), mesh, 1);
  ASSERT_TRUE(none.ok());
  EXPECT_FALSE(none->has_value());
}

// demo.famc animates its normals in the DCT segment only: the LD segment's frames take the
// level's own normals, one per vertex of the level.
TEST(LevelOfDetail, NormalsOfASegmentThatDoesNotAnimateThem) {
  const std::string path = kSource + "/streams/syntax/demo.famc";
  const std::vector<uint8_t> bytes = test::read_bytes(path);
  const StaticMesh mesh = mesh_beside(path);
  auto lod = decoder::stream_level_of_detail(bytes.data(), bytes.size(), mesh, 1);
  ASSERT_TRUE(lod.ok() && lod->has_value());
  decoder::AnimationCollector frames;
  frames.mesh = &(*lod)->mesh;
  decoder::LevelOfDetailSink sink(**lod, frames);
  decoder::DecodeOptions opt;
  opt.spatial_layers = 1;
  ASSERT_TRUE(decoder::decode_stream(bytes.data(), bytes.size(), mesh, opt, sink).ok());
  const size_t n = (*lod)->vertices.size();
  EXPECT_EQ(frames.layout.vertices, n);
  EXPECT_EQ(frames.coords.size(), 8 * n * 3);
  EXPECT_EQ(frames.normals.size(), frames.coords.size());
}

TEST(Base64, KnownVectors) {
  auto b = [](const std::string& s) {
    return base64(reinterpret_cast<const uint8_t*>(s.data()), s.size());
  };
  EXPECT_EQ(b(""), "");
  EXPECT_EQ(b("f"), "Zg==");
  EXPECT_EQ(b("fo"), "Zm8=");
  EXPECT_EQ(b("foo"), "Zm9v");
  EXPECT_EQ(b("foobar"), "Zm9vYmFy");
}

// ---------------------------------------------------------------------------- the page

std::vector<uint8_t> unbase64(const std::string& s) {
  std::vector<uint8_t> out;
  uint32_t acc = 0;
  int bits = 0;
  for (char c : s) {
    const char* digits = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    const char* p = std::strchr(digits, c);
    if (c == '=' || !p || !c) continue;
    acc = acc << 6 | static_cast<uint32_t>(p - digits);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<uint8_t>(acc >> bits));
    }
  }
  return out;
}

struct Page {
  std::string html;
  std::string data;                         // the famc-data JSON
  std::vector<std::vector<uint8_t>> blobs;  // inflated
};

Page parse_page(const std::string& html) {
  Page p;
  p.html = html;
  const std::string open = "<script type=\"application/json\" id=\"famc-data\">";
  const size_t a = html.find(open);
  EXPECT_NE(a, std::string::npos);
  if (a == std::string::npos) return p;
  p.data = html.substr(a + open.size(), html.find("</script>", a) - a - open.size());
  for (size_t i = 0;; ++i) {
    const std::string tag = "id=\"famc-blob-" + std::to_string(i) + "\"";
    const size_t at = html.find(tag);
    if (at == std::string::npos) break;
    const size_t start = html.find('>', at) + 1;
    std::vector<uint8_t> bytes =
        unbase64(html.substr(start, html.find("</script>", start) - start));
    if (html.compare(at + tag.size(), 20, " data-deflated=\"1\">") == 0) {
      std::vector<uint8_t> out(64 << 20);
      uLongf size = out.size();
      EXPECT_EQ(uncompress(out.data(), &size, bytes.data(), bytes.size()), Z_OK) << "blob " << i;
      out.resize(size);
      bytes = std::move(out);
    }
    p.blobs.push_back(std::move(bytes));
  }
  return p;
}

class InspectReport : public ::testing::Test {
 protected:
  void SetUp() override {
    auto libs = inspect::find_page_libraries();
    if (!libs.ok()) GTEST_SKIP() << libs.status().message();
    libraries_ = *libs;
  }
  StatusOr<Page> build(const std::string& stream, const StaticMesh* mesh,
                       const Animation* original = nullptr, bool symbols = false) {
    bytes_ = test::read_bytes(stream);
    inspect::ReportInput in;
    in.name = test::stem(stream) + ".famc";
    in.stream = &bytes_;
    in.mesh = mesh;
    in.original = original;
    in.original_name = "original";
    in.symbols = symbols;
    auto html = inspect::build_report(in, libraries_);
    if (!html.ok()) return html.status();
    return parse_page(*html);
  }
  inspect::PageLibraries libraries_;
  std::vector<uint8_t> bytes_;
};

TEST_F(InspectReport, SelfContainedWithoutAnyUrl) {
  const std::string path = kSource + "/streams/syntax/demo.famc";
  const StaticMesh mesh = mesh_beside(path);
  auto page = build(path, &mesh, nullptr, true);
  ASSERT_TRUE(page.ok()) << page.status().message();
  const std::string& html = page->html;
  EXPECT_EQ(html.find("://"), std::string::npos);
  EXPECT_FALSE(std::regex_search(html, std::regex("<(script|link|img|iframe)[^>]+(src|href)=")));
  EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
  // three.js, its controls and each of the page's own scripts are in it.
  EXPECT_NE(html.find("REVISION"), std::string::npos);
  EXPECT_NE(html.find("OrbitControls"), std::string::npos);
  for (const char* s : {"FI.syntax = ", "FI.hex = ", "FI.viewer = ", "FI.selftest = ",
                        "FI.ldframes = ", "FI.validation = ", "FI.summary = ", "FI.showTab = "})
    EXPECT_NE(html.find(s), std::string::npos) << s;
  EXPECT_NE(html.find("id=\"famc-symbols\""), std::string::npos);
  // No script element ends early: every opening one has its own end.
  size_t opens = 0, closes = 0;
  for (size_t at = html.find("<script"); at != std::string::npos; at = html.find("<script", at + 1))
    ++opens;
  for (size_t at = html.find("</script>"); at != std::string::npos;
       at = html.find("</script>", at + 1))
    ++closes;
  EXPECT_EQ(opens, closes);
  // The stream itself, intact (blob 0 is not necessarily it: find it by content).
  EXPECT_NE(std::find(page->blobs.begin(), page->blobs.end(), bytes_), page->blobs.end());
}

TEST_F(InspectReport, HoldsTheCanonicalTraceLineForLine) {
  const std::string path = kSource + "/streams/encoded/blob-n-ld.famc";
  const StaticMesh mesh = mesh_beside(path);
  auto page = build(path, &mesh);
  ASSERT_TRUE(page.ok()) << page.status().message();
  const TraceResult t = trace_stream(bytes_.data(), bytes_.size(), &mesh);
  const std::vector<std::string> lines = lines_of(t.text);
  // As JSON strings, in order.
  size_t at = page->data.find("\"lines\":[");
  ASSERT_NE(at, std::string::npos);
  for (const std::string& line : lines) {
    std::string quoted = "\"";
    for (char c : line) quoted += c == '\t' ? std::string("\\t") : std::string(1, c);
    quoted += "\"";
    const size_t next = page->data.find(quoted, at);
    ASSERT_NE(next, std::string::npos) << line;
    at = next + quoted.size();
  }
  // The LD frames with their costs, the variants of the 3D view.
  EXPECT_NE(page->data.find("\"ld\":{\"decomposed\":3"), std::string::npos);
  EXPECT_NE(page->data.find("\"spatialLayers\":3"), std::string::npos);
  EXPECT_NE(page->data.find("2 of 3 spatial layers"), std::string::npos);
}

TEST_F(InspectReport, TheFramesDecodeBackFromTheirSixteenBitSteps) {
  const std::string path = kSource + "/streams/encoded/tube-dct.famc";
  const StaticMesh mesh = mesh_beside(path);
  auto page = build(path, &mesh);
  ASSERT_TRUE(page.ok()) << page.status().message();
  auto decoded = famc::read_animation(kSource + "/streams/encoded/tube-dct.decoded.txt",
                                      path.substr(0, path.size() - 5) + ".static.wrl");
  ASSERT_TRUE(decoded.ok()) << decoded.status().message();
  // The first variant: "coords":ID,"lo":[..],"step":[..]
  std::smatch m;
  ASSERT_TRUE(std::regex_search(
      page->data, m,
      std::regex("\"coords\":(\\d+),\"lo\":\\[([^\\]]*)\\],\"step\":\\[([^\\]]*)\\]")));
  const std::vector<uint8_t>& planes = page->blobs[std::stoul(m[1])];
  double lo[3], step[3];
  ASSERT_EQ(std::sscanf(m[2].str().c_str(), "%lf,%lf,%lf", &lo[0], &lo[1], &lo[2]), 3);
  ASSERT_EQ(std::sscanf(m[3].str().c_str(), "%lf,%lf,%lf", &step[0], &step[1], &step[2]), 3);
  const size_t n = 3 * decoded->vertices(), count = planes.size() / 2;
  ASSERT_EQ(count, decoded->frames * n);
  std::vector<uint16_t> q(count);
  for (size_t i = 0; i < count; ++i)
    q[i] = static_cast<uint16_t>(planes[i] << 8 | planes[count + i]);
  for (size_t i = n; i < count; ++i) q[i] = static_cast<uint16_t>(q[i] + q[i - n]);
  for (size_t i = 0; i < count; ++i) {
    const double x = lo[i % 3] + q[i] * step[i % 3];
    // Half a step, and %.9g's rounding of lo and step.
    EXPECT_NEAR(x, decoded->coords[i], 0.5 * step[i % 3] + 1e-6 * std::fabs(x) + 1e-9) << i;
  }
}

TEST_F(InspectReport, AnInvalidOrTruncatedStreamStillGivesAPage) {
  const std::string dir = kSource + "/streams/syntax/invalid/";
  const StaticMesh mesh = mesh_beside(kSource + "/streams/syntax/demo.famc");
  for (const char* name :
       {"truncated.famc", "bad-start-code.famc", "wrong-segment-size.famc", "trailing-bytes.famc",
        "out-of-range-field.famc", "cabac-bytes-left.famc", "reference-before-first-frame.famc",
        "huge-cluster-count.famc"}) {
    auto page = build(dir + name, &mesh);
    ASSERT_TRUE(page.ok()) << name << ": " << page.status().message();
    EXPECT_NE(page->data.find("\"conforms\":false"), std::string::npos) << name;
  }
  auto page = build(dir + "reference-before-first-frame.famc", &mesh);
  ASSERT_TRUE(page.ok());
  EXPECT_NE(
      page->data.find("\"rule\":\"LDFrame.1\",\"element\":\"LD.frame.mask16\",\"offset\":753"),
      std::string::npos);
  // The segment before the failure is decoded: its 4 frames.
  EXPECT_NE(page->data.find("\"decodedFrames\":4"), std::string::npos);
  EXPECT_NE(page->data.find("\"prefixBytes\":470"), std::string::npos);
}

TEST_F(InspectReport, ViewFramesKeepsEvenlySpacedFrames) {
  const std::string path = kSource + "/streams/encoded/blob-n-ld.famc";
  const StaticMesh mesh = mesh_beside(path);
  bytes_ = test::read_bytes(path);
  inspect::ReportInput in;
  in.stream = &bytes_;
  in.mesh = &mesh;
  in.view_frames = 3;
  inspect::ReportStats stats;
  auto html = inspect::build_report(in, libraries_, &stats);
  ASSERT_TRUE(html.ok());
  EXPECT_EQ(stats.frames_shown, 3u);
  EXPECT_NE(html->find("\"decodedFrames\":10,\"ok\":true,\"faces\":"), std::string::npos);
  EXPECT_NE(html->find("\"frames\":[0,5,9]"), std::string::npos);
}

TEST_F(InspectReport, WithoutTheMeshTheSyntaxOnly) {
  auto page = build(kSource + "/streams/encoded/tube-ld.famc", nullptr);
  ASSERT_TRUE(page.ok()) << page.status().message();
  EXPECT_NE(page->data.find("\"available\":false"), std::string::npos);
  EXPECT_NE(page->data.find("\"unparsedLdBuffers\":10"), std::string::npos);
}

TEST_F(InspectReport, TheOriginalMustBeTheStreamsAnimation) {
  const std::string path = kSource + "/streams/encoded/blob-n-dct.famc";
  const StaticMesh mesh = mesh_beside(path);
  auto original = read_animation(kSource + "/streams/encoded/inputs/blob-n.wrl");
  ASSERT_TRUE(original.ok());
  auto page = build(path, &mesh, &*original);
  ASSERT_TRUE(page.ok()) << page.status().message();
  EXPECT_NE(page->data.find("\"error\":{\"heat\":"), std::string::npos);
  // Another animation of as many vertices and frames: a note.
  auto tube = read_animation(kSource + "/streams/encoded/inputs/tube.wrl");
  ASSERT_TRUE(tube.ok());
  bytes_ = test::read_bytes(path);
  inspect::ReportInput in;
  in.stream = &bytes_;
  in.mesh = &mesh;
  in.original = &*tube;
  in.original_name = "tube.wrl";
  inspect::ReportStats stats;
  ASSERT_TRUE(inspect::build_report(in, libraries_, &stats).ok());
  ASSERT_EQ(stats.notes.size(), 1u);
  EXPECT_NE(stats.notes[0].find("triangles are not the static mesh's"), std::string::npos);
  auto other = read_animation(kSource + "/streams/encoded/inputs/flag-nc.wrl");
  ASSERT_TRUE(other.ok());
  auto bad = build(path, &mesh, &*other);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(bad.status().message().find("vertices"), std::string::npos);
}

// ---------------------------------------------------------------------------- the command

bool exists(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0;
}

TEST(InspectCommand, WritesThePageOrNothing) {
  if (!inspect::find_page_libraries().ok()) GTEST_SKIP() << "libjs-three is not installed";
  const std::string dir = test::make_temp_dir("famc-inspect");
  const std::string cli = FAMC_CLI, demo = kSource + "/streams/syntax/demo.famc";
  const std::string out = dir + "/demo.html";
  auto ok = test::run_command(cli + " inspect " + demo + " -o " + out);
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
  EXPECT_TRUE(exists(out));
  EXPECT_NE(ok.err.find("decode(s) in the 3D view"), std::string::npos);

  EXPECT_EQ(test::run_command(cli + " inspect --help").exit_code, 0);
  EXPECT_EQ(test::run_command(cli + " inspect " + demo).exit_code, 2);  // no -o
  EXPECT_EQ(test::run_command(cli + " inspect " + demo + " -o x.html --level bins").exit_code, 2);

  auto missing = test::run_command(cli + " inspect " + dir + "/none.famc -o " + dir + "/a.html");
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.err.find("none.famc"), std::string::npos) << missing.err;
  EXPECT_FALSE(exists(dir + "/a.html"));

  auto bad_mesh = test::run_command(cli + " inspect " + demo + " --static-mesh " + demo + " -o " +
                                    dir + "/b.html");
  EXPECT_EQ(bad_mesh.exit_code, 1) << bad_mesh.err;
  EXPECT_FALSE(exists(dir + "/b.html"));

  auto no_dir = test::run_command(cli + " inspect " + demo + " -o " + dir + "/no/such/c.html");
  EXPECT_EQ(no_dir.exit_code, 1);
  EXPECT_FALSE(exists(dir + "/no"));

  auto no_three = test::run_command("FAMC_THREE_DIR=" + dir + " " + cli + " inspect " + demo +
                                    " -o " + dir + "/d.html");
  EXPECT_EQ(no_three.exit_code, 1);
  EXPECT_NE(no_three.err.find("libjs-three"), std::string::npos) << no_three.err;
  EXPECT_FALSE(exists(dir + "/d.html"));

  auto wrong_original = test::run_command(cli + " inspect " + demo + " --original " + kSource +
                                          "/streams/encoded/inputs/tube.wrl -o " + dir + "/e.html");
  EXPECT_EQ(wrong_original.exit_code, 1);
  EXPECT_NE(wrong_original.err.find("vertices"), std::string::npos) << wrong_original.err;
  EXPECT_FALSE(exists(dir + "/e.html"));

  // A temporary file of a failed write does not stay behind either.
  auto listing = test::run_command("ls -A " + dir);
  EXPECT_EQ(listing.out, "demo.html\n");
  std::system(("rm -rf " + dir).c_str());
}

}  // namespace
}  // namespace famc
