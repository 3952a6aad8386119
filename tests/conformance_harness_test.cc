// The conformance harness: the manifest, the comparisons (trace, geometry, bytes), the
// runner's verdicts (the built-in decoder and a command template, with its timeout), the
// reports, --generate, and the reference suite of ../shared with deliberately corrupted
// copies of a case, which must fail naming their first divergence.

#include <gtest/gtest.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <pugixml.hpp>

#include "codec/decoder/decoder.h"
#include "codec/decoder/md5.h"
#include "codec/encoder/encoder.h"
#include "codec/encoder/named_options.h"
#include "codec/mesh/animation_io.h"
#include "codec/mesh/mesh_io.h"
#include "codec/mesh/synthetic_animation.h"
#include "conformance/compare.h"
#include "conformance/manifest.h"
#include "conformance/report.h"
#include "conformance/runner.h"
#include "tests/test_util.h"

namespace famc {
namespace {

using test::TempDir;

namespace fc = famc::conformance;
namespace fs = std::filesystem;

void write(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}
std::string text_of(const std::vector<uint8_t>& b) {
  return std::string(b.begin(), b.end());
}
void write_bytes(const std::string& path, const std::vector<uint8_t>& b) {
  std::ofstream(path, std::ios::binary)
      .write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

fc::Suite parse(const std::string& xml, const std::string& path) {
  auto s = fc::parse_suite(xml, path);
  EXPECT_TRUE(s.ok()) << s.status().message();
  return s.ok() ? *s : fc::Suite{};
}

// ------------------------------------------------------------------------------ manifest

TEST(ConformanceManifest, ParsesEveryCaseType) {
  ::setenv("FAMC_TEST_BASE_VAR", "/data", 1);
  const std::string xml = R"(<?xml version="1.0"?>
<conformance-suite name="s" base="${FAMC_TEST_BASE_VAR}/x" timeout="5">
  <case name="a">
    <stream path="a.famc" md5="00ff"/>
    <mesh path="/abs/a.wrl"/>
    <options snr-layers="2" spatial-layers="3" temporal-layers="1" lenient="true"/>
    <decoded path="a.txt" bbox-diag="10" coord-tolerance-bbox="1e-5" normal-tolerance="1e-4"/>
    <trace path="a.tsv"/>
    <roundtrip/>
  </case>
  <case name="bad" type="invalid" timeout="1.5">
    <stream path="${FAMC_TEST_UNSET_VAR:-dflt}/b.famc"/>
    <error contains="out of range" offset="4" code="invalid_stream"/>
  </case>
  <case name="enc" type="encode">
    <input path="in.wrl"/>
    <encoder-options transform="1" q-coord="12" partition="parts.txt"/>
    <stream md5="abcd"/>
  </case>
</conformance-suite>)";
  fc::Suite s = parse(xml, "suites/s.xml");
  ASSERT_EQ(s.cases.size(), 3u);
  EXPECT_EQ(s.name, "s");
  EXPECT_EQ(s.base_dir, "/data/x");
  EXPECT_EQ(s.timeout_seconds, 5);
  const fc::Case& a = s.cases[0];
  EXPECT_EQ(a.type, fc::CaseType::kDecode);
  EXPECT_EQ(a.stream, "/data/x/a.famc");
  EXPECT_EQ(a.stream_md5, "00ff");
  EXPECT_EQ(a.mesh, "/abs/a.wrl");
  EXPECT_EQ(a.options.snr_layers, 2);
  EXPECT_EQ(a.options.spatial_layers, 3);
  EXPECT_EQ(a.options.temporal_layers, 1);
  EXPECT_TRUE(a.options.lenient);
  ASSERT_TRUE(a.decoded.has_value());
  EXPECT_EQ(a.decoded->path, "/data/x/a.txt");
  EXPECT_EQ(*a.decoded->bbox_diag, 10);
  EXPECT_EQ(a.decoded->coord_tolerance_bbox, 1e-5);
  EXPECT_EQ(a.decoded->normal_tolerance, 1e-4);
  EXPECT_FALSE(a.decoded->coord_tolerance.has_value());
  EXPECT_EQ(*a.trace, "/data/x/a.tsv");
  EXPECT_TRUE(a.roundtrip);
  const fc::Case& b = s.cases[1];
  EXPECT_EQ(b.type, fc::CaseType::kInvalid);
  EXPECT_EQ(b.stream, "/data/x/dflt/b.famc");
  EXPECT_EQ(b.error->contains, "out of range");
  EXPECT_EQ(b.error->offset, 4);
  EXPECT_EQ(b.error->code, "invalid_stream");
  EXPECT_EQ(b.timeout_seconds, 1.5);
  const fc::Case& e = s.cases[2];
  EXPECT_EQ(e.type, fc::CaseType::kEncode);
  EXPECT_EQ(e.input, "/data/x/in.wrl");
  ASSERT_EQ(e.encoder_options.size(), 3u);
  EXPECT_EQ(e.encoder_options[1].first, "q-coord");
  EXPECT_EQ(e.encoder_options[1].second, "12");
  EXPECT_EQ(e.encoder_options[2].second, "/data/x/parts.txt");  // a path, like the others
  EXPECT_EQ(e.stream_md5, "abcd");
  EXPECT_EQ(e.stream, "");
}

TEST(ConformanceManifest, RelativeBaseStartsAtTheManifest) {
  fc::Suite s = parse(
      "<conformance-suite base='../streams'><case name='a'><stream path='a.famc'/></case>"
      "</conformance-suite>",
      "/x/suites/s.xml");
  EXPECT_EQ(s.cases.at(0).stream, "/x/streams/a.famc");
}

TEST(ConformanceManifest, ErrorsNameTheLine) {
  auto s = fc::parse_suite(
      "<conformance-suite>\n<case name='a'>\n<stream path='a' sha='1'/></case>\n"
      "</conformance-suite>",
      "m.xml");
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.status().message().find("m.xml:3: unknown attribute 'sha'"), std::string::npos)
      << s.status().message();
  // Encoder options are famc encode's, by name.
  s = fc::parse_suite(
      "<conformance-suite>\n<case name='e' type='encode'><input path='a.wrl'/>\n"
      "<encoder-options transform='dct' sizeAnimSeg='8'/></case></conformance-suite>",
      "m.xml");
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.status().message().find("m.xml:3: unknown encoder option 'sizeAnimSeg'"),
            std::string::npos)
      << s.status().message();
  for (const char* bad :
       {"<suite/>", "<conformance-suite><case><stream path='a'/></case></conformance-suite>",
        "<conformance-suite><case name='a'/></conformance-suite>",
        "<conformance-suite><case name='a'><stream path='a'/></case><case name='a'><stream "
        "path='b'/></case></conformance-suite>",
        "<conformance-suite><case name='a' type='x'><stream path='a'/></case>"
        "</conformance-suite>",
        "<conformance-suite><case name='a'><stream path='a'/><options snr-layers='-3'/>"
        "</case></conformance-suite>",
        "<conformance-suite><case name='a'><stream path='a'/><error/></case>"
        "</conformance-suite>",
        "<conformance-suite><unclosed></conformance-suite>"}) {
    EXPECT_FALSE(fc::parse_suite(bad, "m.xml").ok()) << bad;
  }
}

// ---------------------------------------------------------------------------- comparisons

TEST(ConformanceCompare, TraceNamesTheFirstDifferingLine) {
  const std::string ref =
      "# segment 0\n0\tstartCode\t0x000001F0\n4\tanimationSegmentSize\t100\tcomment\n"
      "# mark\n8\tmask\t0x11\tcoord=1\n9\tnumberOfFrames\t12\n";
  // Comments and '#' lines are not compared.
  EXPECT_FALSE(fc::compare_traces(
      "0\tstartCode\t0x000001F0\tx\n4\tanimationSegmentSize\t100\n8\tmask\t0x11\n"
      "# other\n9\tnumberOfFrames\t12\tmore\n",
      ref));
  auto d = fc::compare_traces(
      "0\tstartCode\t0x000001F0\n4\tanimationSegmentSize\t100\n8\tmask\t0x13\n9\tnumberOfFrames\t12"
      "\n",
      ref);
  ASSERT_TRUE(d);
  EXPECT_EQ(d->check, "trace");
  EXPECT_EQ(d->line, 3u);
  EXPECT_EQ(d->offset, "8");
  EXPECT_EQ(d->element, "mask");
  EXPECT_EQ(d->expected, "0x11");
  EXPECT_EQ(d->actual, "0x13");
  EXPECT_NE(d->text.find("reference line 5"), std::string::npos) << d->text;
  // An element at another offset.
  d = fc::compare_traces("0\tstartCode\t0x000001F0\n5\tanimationSegmentSize\t100\n", ref);
  ASSERT_TRUE(d);
  EXPECT_EQ(d->line, 2u);
  EXPECT_NE(d->text.find("offset 5, expected 4"), std::string::npos) << d->text;
  // The decoder's trace stops early, or runs on.
  d = fc::compare_traces("0\tstartCode\t0x000001F0\n", ref);
  ASSERT_TRUE(d);
  EXPECT_EQ(d->line, 2u);
  EXPECT_EQ(d->element, "animationSegmentSize");
  EXPECT_NE(d->text.find("ends after 1 lines"), std::string::npos) << d->text;
  d = fc::compare_traces(ref + "13\textra\t1\n", ref);
  ASSERT_TRUE(d);
  EXPECT_EQ(d->line, 5u);
  EXPECT_EQ(d->element, "extra");
}

TEST(ConformanceCompare, GeometryNamesTheFirstFrameAndVertexOverTolerance) {
  const std::string ref_text =
      "frames 2 vertices 2\n0 0 0\n1 1 1\n2 2 2\n3 3 3\nnormals 2 count 1\n0 0 1\n0 1 0\n";
  auto ref = fc::parse_decoded_text(ref_text, "ref");
  ASSERT_TRUE(ref.ok()) << ref.status().message();
  EXPECT_EQ(ref->frames, 2u);
  EXPECT_EQ(ref->normals, 1u);
  EXPECT_NEAR(fc::bbox_diagonal(*ref), std::sqrt(3.0), 1e-12);
  fc::GeometryStats stats;
  EXPECT_FALSE(fc::compare_geometry(*ref, *ref, 0, 0, 0, &stats));
  EXPECT_EQ(stats.values, 18u);
  EXPECT_EQ(stats.exact, 18u);

  fc::Geometry g = *ref;
  g.coords[1 * 6 + 0 * 3 + 2] = 2.5f;    // frame 1 vertex 0 z: 0.5 off
  g.coords[1 * 6 + 1 * 3 + 0] = 3.001f;  // frame 1 vertex 1 x: within 0.01
  stats = {};
  auto d = fc::compare_geometry(g, *ref, 0.01, 1e-5, 1e-5, &stats);
  ASSERT_TRUE(d);
  EXPECT_EQ(d->check, "coords");
  EXPECT_EQ(d->frame, 1);
  EXPECT_EQ(d->index, 0);
  EXPECT_EQ(d->expected_xyz[2], 2.0);
  EXPECT_EQ(d->actual_xyz[2], 2.5);
  EXPECT_NEAR(d->error, 0.5, 1e-9);
  EXPECT_EQ(stats.over_tolerance, 1u);
  EXPECT_EQ(stats.exact, 16u);
  EXPECT_NE(d->text.find("frame 1 vertex 0: decoder (2 2 2.5), reference (2 2 2)"),
            std::string::npos)
      << d->text;

  g = *ref;
  g.normal_values[4] = 0.9f;
  d = fc::compare_geometry(g, *ref, 0, 1e-5, 1e-5, nullptr);
  ASSERT_TRUE(d);
  EXPECT_EQ(d->check, "normals");
  EXPECT_EQ(d->frame, 1);
  EXPECT_EQ(d->index, 0);

  g = *ref;
  g.vertices = 3;
  d = fc::compare_geometry(g, *ref, 0, 0, 0, nullptr);
  ASSERT_TRUE(d);
  EXPECT_EQ(d->check, "layout");

  EXPECT_FALSE(fc::parse_decoded_text("frames 2 vertices 2\n0 0 0\n", "short").ok());
  EXPECT_FALSE(fc::parse_decoded_text("frames 1 vertices 1\n0 x 0\n", "bad").ok());
  EXPECT_FALSE(fc::parse_decoded_text("frames 1 vertices 1\n0 0 0\nnormals 2 count 1\n", "n").ok());
}

TEST(ConformanceCompare, BytesNameTheFirstDifferingByte) {
  const std::vector<uint8_t> a = {1, 2, 3, 4}, b = {1, 2, 9, 4}, c = {1, 2};
  EXPECT_FALSE(fc::compare_bytes(a.data(), a.size(), a.data(), a.size(), "x"));
  auto d = fc::compare_bytes(b.data(), b.size(), a.data(), a.size(), "roundtrip");
  ASSERT_TRUE(d);
  EXPECT_EQ(d->byte, 2);
  EXPECT_EQ(d->text, "roundtrip: first differing byte 2: 0x09, expected 0x03");
  d = fc::compare_bytes(c.data(), c.size(), a.data(), a.size(), "roundtrip");
  ASSERT_TRUE(d);
  EXPECT_EQ(d->byte, 2);
  EXPECT_NE(d->text.find("2 bytes, expected 4"), std::string::npos);
}

// ----------------------------------------------------------------------------- the runner

std::string demo_dir() {
  return std::string(FAMC_SOURCE_DIR) + "/streams/syntax";
}

TEST(ConformanceRunner, EncoderCaseWithoutItsInputAndInvalidStreamsAreJudged) {
  TempDir tmp;
  auto demo = test::read_bytes(demo_dir() + "/demo.famc");
  ASSERT_GT(demo.size(), 100u);
  write_bytes(tmp.file("cut.famc"), std::vector<uint8_t>(demo.begin(), demo.begin() + 50));
  write(tmp.file("s.xml"),
        "<conformance-suite base='" + tmp.path() +
            "'>"
            "<case name='enc' type='encode'><input path='in.wrl'/><encoder-options q-coord='1'/>"
            "<stream md5='00'/></case>"
            "<case name='cut' type='invalid'><stream path='cut.famc'/>"
            "<error contains='run past' offset='4' code='truncated'/></case>"
            "<case name='cut-wrong' type='invalid'><stream path='cut.famc'/>"
            "<error offset='9'/></case>"
            "<case name='demo-accepted' type='invalid'><stream path='" +
            demo_dir() + "/demo.famc'/><mesh path='" + demo_dir() +
            "/demo.static.wrl'/></case>"
            "<case name='missing'><stream path='nothing.famc'/></case>"
            "</conformance-suite>");
  auto suite = fc::load_suite(tmp.file("s.xml"));
  ASSERT_TRUE(suite.ok()) << suite.status().message();
  fc::RunOptions opt;
  opt.jobs = 2;
  auto r = fc::run_suite(*suite, opt);
  ASSERT_EQ(r.size(), 5u);
  EXPECT_EQ(r[0].verdict, fc::Verdict::kError) << r[0].message;  // there is no in.wrl
  EXPECT_NE(r[0].message.find("input: "), std::string::npos) << r[0].message;
  EXPECT_EQ(r[1].verdict, fc::Verdict::kSuccess) << r[1].message;
  EXPECT_EQ(r[2].verdict, fc::Verdict::kFail) << r[2].message;
  EXPECT_NE(r[2].message.find("names byte 4, expected byte 9"), std::string::npos) << r[2].message;
  EXPECT_EQ(r[3].verdict, fc::Verdict::kFail) << r[3].message;
  EXPECT_NE(r[3].message.find("accepted"), std::string::npos) << r[3].message;
  EXPECT_EQ(r[4].verdict, fc::Verdict::kError) << r[4].message;
  const fc::Summary s = fc::summarize(r, 0.5);
  EXPECT_FALSE(s.passed());
  EXPECT_EQ(s.not_supported, 0u);
  EXPECT_EQ(s.error, 2u);

  // JUnit: a <failure> a FAIL, an <error> an ERROR, <skipped> NOT_SUPPORTED.
  const std::string junit = fc::render_report(fc::ReportFormat::kJunit, *suite, r, s, "famc");
  pugi::xml_document doc;
  ASSERT_TRUE(doc.load_string(junit.c_str())) << junit;
  pugi::xml_node ts = doc.child("testsuites").child("testsuite");
  EXPECT_EQ(ts.attribute("tests").as_int(), 5);
  EXPECT_EQ(ts.attribute("failures").as_int(), 2);
  EXPECT_EQ(ts.attribute("errors").as_int(), 2);
  EXPECT_EQ(ts.attribute("skipped").as_int(), 0);
  EXPECT_TRUE(ts.find_child_by_attribute("testcase", "name", "enc").child("error"));
  EXPECT_TRUE(ts.find_child_by_attribute("testcase", "name", "cut-wrong").child("failure"));
  EXPECT_TRUE(ts.find_child_by_attribute("testcase", "name", "missing").child("error"));
  const std::string json = fc::render_report(fc::ReportFormat::kJson, *suite, r, s, "famc");
  EXPECT_NE(json.find("\"verdict\": \"ERROR\""), std::string::npos);
  const std::string md = fc::render_report(fc::ReportFormat::kMarkdown, *suite, r, s, "famc");
  EXPECT_NE(md.find("| cut-wrong | invalid | FAIL |"), std::string::npos) << md;
}

// Encoder cases: the built-in encoder's stream against the expected md5 (naming the first
// differing byte when a copy of the expected stream is there), then decoded and judged, and
// --generate fills them.
TEST(ConformanceRunner, EncoderCasesCompareTheStreamAndItsDecoding) {
  TempDir tmp;
  SyntheticOptions so;
  so.frames = 8;
  so.normals = true;
  auto anim = synthetic_animation("tube", so);
  ASSERT_TRUE(anim.ok()) << anim.status().message();
  ASSERT_TRUE(write_animation(tmp.file("tube.wrl"), *anim).ok());
  // The expected stream: the library's encoder on what the file reads back as.
  auto input = read_animation(tmp.file("tube.wrl"));
  ASSERT_TRUE(input.ok()) << input.status().message();
  encoder::EncodeOptions o;
  ASSERT_TRUE(encoder::apply_named_options(
                  {{"transform", "dct"}, {"segment-size", "4"}, {"clusters", "2"}}, o)
                  .ok());
  auto made = encoder::encode_animation(*input, o);
  ASSERT_TRUE(made.ok()) << made.status().message();
  ASSERT_GT(made->stream.size(), 20u);
  const std::string md5 = decoder::md5_hex(text_of(made->stream));
  write_bytes(tmp.file("tube.famc"), made->stream);
  std::vector<uint8_t> flipped = made->stream;
  flipped[10] ^= 0x40;
  write_bytes(tmp.file("flipped.famc"), flipped);
  const std::string flipped_md5 = decoder::md5_hex(text_of(flipped));

  const std::string options =
      "<input path='tube.wrl'/><encoder-options transform='dct' segment-size='4' clusters='2'/>";
  write(tmp.file("s.xml"),
        "<conformance-suite base='" + tmp.path() + "'>" + "<case name='ok' type='encode'>" +
            options + "<stream path='tube.famc' md5='" + md5 +
            "'/></case>"
            "<case name='wrong-md5' type='encode'>" +
            options + "<stream path='flipped.famc' md5='" + flipped_md5 +
            "'/></case>"
            "<case name='no-copy' type='encode'>" +
            options + "<stream md5='" + flipped_md5 +
            "'/></case>"
            "<case name='gen' type='encode'>" +
            options + "<stream path='gen.famc'/><decoded path='gen.txt'/></case>" +
            "<case name='bad-option' type='encode'><input path='tube.wrl'/>"
            "<encoder-options segment-size='0'/></case>"
            "</conformance-suite>");
  auto suite = fc::load_suite(tmp.file("s.xml"));
  ASSERT_TRUE(suite.ok()) << suite.status().message();
  fc::RunOptions opt;
  opt.jobs = 2;
  opt.only = {"ok", "wrong-md5", "no-copy", "bad-option"};
  auto r = fc::run_suite(*suite, opt);
  ASSERT_EQ(r.size(), 4u);
  EXPECT_EQ(r[0].verdict, fc::Verdict::kSuccess) << r[0].message;
  EXPECT_EQ(r[0].stream_md5, md5);
  for (const char* check : {"encoder", "stream-md5", "decoded", "reconstruction"})
    EXPECT_NE(std::find(r[0].checks.begin(), r[0].checks.end(), check), r[0].checks.end()) << check;
  EXPECT_EQ(r[1].verdict, fc::Verdict::kFail) << r[1].message;
  ASSERT_EQ(r[1].divergences.size(), 1u) << r[1].message;
  EXPECT_EQ(r[1].divergences[0].check, "stream-md5");
  EXPECT_EQ(r[1].divergences[0].byte, 10);
  EXPECT_NE(r[1].message.find("stream-md5: " + md5 + ", expected " + flipped_md5),
            std::string::npos)
      << r[1].message;
  EXPECT_NE(r[1].message.find("first differing byte 10"), std::string::npos) << r[1].message;
  EXPECT_EQ(r[2].verdict, fc::Verdict::kFail) << r[2].message;
  EXPECT_EQ(r[2].message.find("differing byte"), std::string::npos) << r[2].message;
  EXPECT_EQ(r[3].verdict, fc::Verdict::kError) << r[3].message;
  EXPECT_NE(r[3].message.find("segment-size takes an integer"), std::string::npos) << r[3].message;

  // --generate: the stream to <stream path>, its md5, the decoded text; then it conforms, with
  // the built-in decoder and with the command line's.
  opt.only = {"gen"};
  opt.keep_outputs = true;
  r = fc::run_suite(*suite, opt);
  ASSERT_EQ(r.size(), 1u);
  ASSERT_TRUE(fc::generate_suite(*suite, r, "", false, nullptr).ok());
  EXPECT_EQ(test::read_bytes(tmp.file("gen.famc")), made->stream);
  suite = fc::load_suite(tmp.file("s.xml"));
  ASSERT_TRUE(suite.ok()) << suite.status().message();
  const fc::Case& gen = suite->cases[3];
  EXPECT_EQ(gen.stream_md5, md5);
  ASSERT_TRUE(gen.decoded.has_value());
  EXPECT_EQ(gen.decoded->md5, decoder::md5_hex(test::read_text(tmp.file("gen.txt"))));
  opt.keep_outputs = false;
  r = fc::run_suite(*suite, opt);
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].verdict, fc::Verdict::kSuccess) << r[0].message;
  EXPECT_GT(r[0].stats.exact, 0u);
  EXPECT_EQ(r[0].stats.exact, r[0].stats.values);
  opt.decoder_cmd = std::string(FAMC_CLI) + " decode {stream} --static-mesh {mesh} -o {out}";
  r = fc::run_suite(*suite, opt);
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].verdict, fc::Verdict::kSuccess) << r[0].message;
}

TEST(ConformanceRunner, ExternalDecoderTimesOut) {
  TempDir tmp;
  write(tmp.file("s.xml"), "<conformance-suite base='" + demo_dir() +
                               "'><case name='slow' timeout='0.2'><stream path='demo.famc'/>"
                               "<mesh path='demo.static.wrl'/></case></conformance-suite>");
  auto suite = fc::load_suite(tmp.file("s.xml"));
  ASSERT_TRUE(suite.ok()) << suite.status().message();
  fc::RunOptions opt;
  opt.decoder_cmd = "sleep 30";
  const auto start = std::chrono::steady_clock::now();
  auto r = fc::run_suite(*suite, opt);
  const double secs =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].verdict, fc::Verdict::kTimeout) << r[0].message;
  EXPECT_LT(secs, 5.0);
  // A decoder that fails is a FAIL naming its exit code and last message.
  opt.decoder_cmd = "echo 'it broke' >&2; exit 3";
  write(tmp.file("s.xml"), "<conformance-suite base='" + demo_dir() +
                               "'><case name='bad'><stream path='demo.famc'/>"
                               "<mesh path='demo.static.wrl'/><decoded path='demo.famc' "
                               "coord-tolerance='0'/></case></conformance-suite>");
  suite = fc::load_suite(tmp.file("s.xml"));
  ASSERT_TRUE(suite.ok());
  r = fc::run_suite(*suite, opt);
  EXPECT_EQ(r[0].verdict, fc::Verdict::kError) << r[0].message;  // demo.famc is no decoded text
}

// ------------------------------------------------------------- the reference suite (../shared)

std::string reference_suite() {
  return std::string(FAMC_SOURCE_DIR) + "/conformance/suites/reference-software.xml";
}

class ReferenceSuite : public ::testing::Test {
 protected:
  void SetUp() override {
    if (test::shared_dir().empty()) GTEST_SKIP() << "../shared/conformance is not here";
    ::setenv("FAMC_SHARED", test::shared_dir().c_str(), 1);
    auto s = fc::load_suite(reference_suite());
    ASSERT_TRUE(s.ok()) << s.status().message();
    suite_ = *s;
  }
  const fc::Case& find(const std::string& name) {
    for (const fc::Case& c : suite_.cases)
      if (c.name == name) return c;
    ADD_FAILURE() << name;
    return suite_.cases.at(0);
  }
  // The suite with one case whose stream is `path` (expectations of the original).
  fc::Suite with_stream(const std::string& name, const std::string& path) {
    fc::Suite s = suite_;
    s.cases = {find(name)};
    s.cases[0].stream_reference = s.cases[0].stream;
    s.cases[0].stream = path;
    return s;
  }
  fc::Suite suite_;
};

TEST_F(ReferenceSuite, EveryCaseConformsAndTheJunitReportIsWritten) {
  EXPECT_EQ(suite_.cases.size(), test::conformance_cases().size());
  const auto start = std::chrono::steady_clock::now();
  auto r = fc::run_suite(suite_, fc::RunOptions{});
  const double secs =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const fc::Summary s = fc::summarize(r, secs);
  for (const fc::CaseResult& c : r) {
    EXPECT_EQ(c.verdict, fc::Verdict::kSuccess) << c.name << ": " << c.message;
    EXPECT_EQ(c.checks.size(), 4u) << c.name;  // stream-md5, roundtrip, trace, decoded
  }
  EXPECT_TRUE(s.passed());
  EXPECT_EQ(s.exact, s.values);  // bit-exact
  TempDir tmp;
  ASSERT_TRUE(
      fc::write_report(fc::ReportFormat::kJunit, tmp.file("j.xml"), suite_, r, s, "famc").ok());
  pugi::xml_document doc;
  ASSERT_TRUE(doc.load_file(tmp.file("j.xml").c_str()));
  EXPECT_EQ(doc.child("testsuites").attribute("tests").as_int(), 63);
  EXPECT_EQ(doc.child("testsuites").attribute("failures").as_int(), 0);
}

TEST_F(ReferenceSuite, FlippedHeaderByteFailsAtItsTraceLine) {
  // Byte 60 is the low byte of globalMotion.max[0] (f32): parsing goes on, the value differs.
  const fc::Case& c = find("dance_t1_q10");
  std::vector<uint8_t> bytes = test::read_bytes(c.stream);
  ASSERT_GT(bytes.size(), 100u);
  bytes[60] ^= 0x01;
  TempDir tmp;
  write_bytes(tmp.file("flip.famc"), bytes);
  auto r = fc::run_suite(with_stream(c.name, tmp.file("flip.famc")), fc::RunOptions{});
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].verdict, fc::Verdict::kFail);
  const fc::Divergence* trace = nullptr;
  for (const fc::Divergence& d : r[0].divergences) {
    if (d.check == "trace") trace = &d;
    if (d.check == "stream-md5") {
      EXPECT_EQ(d.byte, 60) << d.text;
    }
    EXPECT_NE(d.check, "roundtrip") << d.text;  // the flipped stream still writes back
  }
  ASSERT_NE(trace, nullptr) << r[0].message;
  EXPECT_EQ(trace->line, 9u);
  EXPECT_EQ(trace->offset, "60");
  EXPECT_EQ(trace->element, "globalMotion.max");
  EXPECT_EQ(trace->expected, "2523.38379 3141.74365 1583.89978");
  EXPECT_NE(trace->actual, trace->expected);
  EXPECT_EQ(trace->actual.substr(trace->actual.find(' ')), " 3141.74365 1583.89978");
}

// The first frame and vertex over tolerance, found the plain way.
struct Over {
  int64_t frame = -1, vertex = -1;
  float actual[3], expected[3];
};
Over first_over(const std::vector<float>& a, const std::vector<float>& e, size_t vertices,
                double tol) {
  Over o;
  for (size_t i = 0; i < e.size(); ++i) {
    if (std::fabs(double(a[i]) - double(e[i])) <= tol) continue;
    const size_t v = i / 3;
    o.frame = static_cast<int64_t>(v / vertices);
    o.vertex = static_cast<int64_t>(v % vertices);
    for (int k = 0; k < 3; ++k) {
      o.actual[k] = a[v * 3 + k];
      o.expected[k] = e[v * 3 + k];
    }
    return o;
  }
  return o;
}

TEST_F(ReferenceSuite, FlippedPayloadByteFailsAtItsFirstVertex) {
  for (const char* name : {"eagle_t2_L1_p1", "dance_t2_L1_p1"}) {
    SCOPED_TRACE(name);
    const fc::Case& c = find(name);
    const std::vector<uint8_t> original = test::read_bytes(c.stream);
    auto mesh = read_static_mesh(c.mesh);
    ASSERT_TRUE(mesh.ok());
    auto ref = fc::parse_decoded_text(test::read_text(c.decoded->path), "ref");
    ASSERT_TRUE(ref.ok());
    const double tol = c.decoded->coord_tolerance_bbox * *c.decoded->bbox_diag;
    // A payload byte late in the stream whose flip still decodes, to something else.
    bool tested = false;
    for (size_t pos = original.size() - 8; pos > original.size() / 2 && !tested; pos -= 37) {
      std::vector<uint8_t> bytes = original;
      bytes[pos] ^= 0x04;
      decoder::AnimationCollector frames;
      frames.mesh = &*mesh;
      auto res = decoder::decode_stream(bytes.data(), bytes.size(), *mesh, decoder::DecodeOptions{},
                                        frames);
      if (!res.ok() || frames.coords.size() != ref->coords.size()) continue;
      const Over o = first_over(frames.coords, ref->coords, ref->vertices, tol);
      if (o.frame < 0) continue;
      tested = true;
      TempDir tmp;
      write_bytes(tmp.file("flip.famc"), bytes);
      auto r = fc::run_suite(with_stream(c.name, tmp.file("flip.famc")), fc::RunOptions{});
      ASSERT_EQ(r.size(), 1u);
      EXPECT_EQ(r[0].verdict, fc::Verdict::kFail);
      const fc::Divergence* geo = nullptr;
      for (const fc::Divergence& d : r[0].divergences) {
        if (d.check == "coords") geo = &d;
        if (d.check == "stream-md5") {
          EXPECT_EQ(d.byte, static_cast<int64_t>(pos)) << d.text;
        }
      }
      ASSERT_NE(geo, nullptr) << r[0].message;
      EXPECT_EQ(geo->frame, o.frame) << geo->text;
      EXPECT_EQ(geo->index, o.vertex) << geo->text;
      for (int k = 0; k < 3; ++k) {
        EXPECT_EQ(geo->actual_xyz[k], o.actual[k]);
        EXPECT_EQ(geo->expected_xyz[k], o.expected[k]);
      }
      EXPECT_NE(geo->text.find("frame " + std::to_string(o.frame) + " vertex " +
                               std::to_string(o.vertex) + ": decoder ("),
                std::string::npos)
          << geo->text;
    }
    EXPECT_TRUE(tested) << "no flipped byte that still decodes";
  }
}

TEST_F(ReferenceSuite, TruncatedCopyFailsWhereTheStreamEnds) {
  const fc::Case& c = find("dance_t1_q10");
  std::vector<uint8_t> bytes = test::read_bytes(c.stream);
  bytes.resize(1000);
  TempDir tmp;
  write_bytes(tmp.file("cut.famc"), bytes);
  auto r = fc::run_suite(with_stream(c.name, tmp.file("cut.famc")), fc::RunOptions{});
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].verdict, fc::Verdict::kFail);
  std::map<std::string, const fc::Divergence*> by_check;
  for (const fc::Divergence& d : r[0].divergences) by_check[d.check] = &d;
  ASSERT_TRUE(by_check.count("stream-md5"));
  EXPECT_EQ(by_check["stream-md5"]->byte, 1000);  // a prefix: the shorter length
  ASSERT_TRUE(by_check.count("trace")) << r[0].message;
  // The segment size is read, then found to run past the end: the trace stops after it.
  const fc::Divergence& t = *by_check["trace"];
  EXPECT_EQ(t.line, 3u) << t.text;
  EXPECT_EQ(t.offset, "8");
  EXPECT_EQ(t.element, "staticMeshDecodingType");
  EXPECT_NE(t.text.find("run past byte 1000"), std::string::npos) << t.text;
  ASSERT_TRUE(by_check.count("roundtrip"));
  ASSERT_TRUE(by_check.count("decoder"));
  EXPECT_NE(by_check["decoder"]->text.find("(truncated)"), std::string::npos);

  // As an invalid case, the same copy is a SUCCESS.
  fc::Suite s = with_stream(c.name, tmp.file("cut.famc"));
  fc::Case& k = s.cases[0];
  k.type = fc::CaseType::kInvalid;
  k.stream_md5.clear();
  k.decoded.reset();
  k.trace.reset();
  k.roundtrip = false;
  k.error = fc::ErrorExpectation{"run past byte 1000", 4, "truncated"};
  r = fc::run_suite(s, fc::RunOptions{});
  EXPECT_EQ(r.at(0).verdict, fc::Verdict::kSuccess) << r[0].message;
}

TEST_F(ReferenceSuite, CommandTemplateJudgesAnotherDecoder) {
  fc::Suite s = suite_;
  s.cases = {find("dance_t1_q10"), find("eagle_t2_L1_p1"), find("dance_t0_seg4")};
  fc::RunOptions opt;
  opt.jobs = 2;
  opt.decoder_cmd = std::string(FAMC_CLI) +
                    " decode {stream} --static-mesh {mesh} -o {out} {options} && " + FAMC_CLI +
                    " trace {stream} --static-mesh {mesh} -o {trace}";
  auto r = fc::run_suite(s, opt);
  ASSERT_EQ(r.size(), 3u);
  for (const fc::CaseResult& c : r) {
    EXPECT_EQ(c.verdict, fc::Verdict::kSuccess) << c.name << ": " << c.message;
    EXPECT_EQ(c.stats.exact, c.stats.values);
    EXPECT_GT(c.stats.values, 0u);
  }
  // A decoder that writes the wrong frames fails at the first vertex.
  s.cases = {find("dance_t1_q10")};
  opt.decoder_cmd = "cp " + find("dance_t0_q10").decoded->path + " {out}";
  r = fc::run_suite(s, opt);
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].verdict, fc::Verdict::kFail);
  ASSERT_FALSE(r[0].divergences.empty());
  EXPECT_EQ(r[0].divergences[0].check, "coords") << r[0].message;
}

TEST_F(ReferenceSuite, GenerateFillsASuiteThatThenConforms) {
  TempDir tmp;
  std::string xml = "<conformance-suite name='gen' base='" + tmp.path() + "'>\n";
  for (const char* name : {"dance_t1_q10", "eagle_t4_L1_p1"}) {
    const fc::Case& c = find(name);
    fs::copy_file(c.stream, tmp.file(std::string(name) + ".famc"));
    fs::copy_file(c.mesh, tmp.file(std::string(name) + ".static.wrl"));
    xml += std::string("<case name='") + name + "'><stream path='" + name + ".famc'/><mesh path='" +
           name + ".static.wrl'/></case>\n";
  }
  std::vector<uint8_t> cut = test::read_bytes(find("dance_t1_q10").stream);
  cut.resize(500);
  write_bytes(tmp.file("cut.famc"), cut);
  xml += "<case name='cut' type='invalid'><stream path='cut.famc'/></case>\n";
  xml += "</conformance-suite>\n";
  write(tmp.file("gen.xml"), xml);
  auto suite = fc::load_suite(tmp.file("gen.xml"));
  ASSERT_TRUE(suite.ok()) << suite.status().message();
  fc::RunOptions opt;
  opt.keep_outputs = true;
  auto r = fc::run_suite(*suite, opt);
  std::vector<std::string> log;
  Status st = fc::generate_suite(*suite, r, "", false, &log);
  ASSERT_TRUE(st.ok()) << st.message();
  // The generated expectations are the reference ones.
  for (const char* name : {"dance_t1_q10", "eagle_t4_L1_p1"}) {
    const fc::Case& c = find(name);
    EXPECT_EQ(test::read_text(tmp.file(std::string(name) + ".decoded.txt")),
              test::read_text(c.decoded->path))
        << name;
    EXPECT_FALSE(fc::compare_traces(test::read_text(tmp.file(std::string(name) + ".trace.tsv")),
                                    test::read_text(*c.trace)))
        << name;
  }
  suite = fc::load_suite(tmp.file("gen.xml"));
  ASSERT_TRUE(suite.ok()) << suite.status().message();
  ASSERT_EQ(suite->cases.size(), 3u);
  EXPECT_EQ(suite->cases[0].stream_md5, find("dance_t1_q10").stream_md5);
  ASSERT_TRUE(suite->cases[0].decoded && suite->cases[0].trace);
  EXPECT_EQ(suite->cases[0].decoded->md5, find("dance_t1_q10").decoded->md5);
  ASSERT_TRUE(suite->cases[2].error);
  EXPECT_EQ(suite->cases[2].error->offset, 4);
  EXPECT_EQ(suite->cases[2].error->code, "truncated");
  r = fc::run_suite(*suite, fc::RunOptions{});
  for (const fc::CaseResult& c : r)
    EXPECT_EQ(c.verdict, fc::Verdict::kSuccess) << c.name << ": " << c.message;
  // A second run refuses to overwrite expectations that differ, unless forced.
  write(tmp.file("dance_t1_q10.decoded.txt"), "frames 0 vertices 0\n");
  opt.keep_outputs = true;
  r = fc::run_suite(*suite, opt);
  EXPECT_FALSE(fc::generate_suite(*suite, r, tmp.file("out.xml"), false, nullptr).ok());
  EXPECT_TRUE(fc::generate_suite(*suite, r, tmp.file("out.xml"), true, nullptr).ok());
}

}  // namespace
}  // namespace famc
