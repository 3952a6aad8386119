// Coverage points, their measurement and the coverage suite (codec/coverage,
// conformance/coverage_report, streams/coverage).

#include <gtest/gtest.h>

#include <algorithm>
#include <set>
#include <string>
#include <vector>

#include "codec/coverage/coverage.h"
#include "codec/coverage/stream_coverage.h"
#include "codec/decoder/decoder.h"
#include "codec/mesh/mesh_io.h"
#include "codec/syntax/famc_syntax.h"
#include "conformance/coverage_report.h"
#include "conformance/coverage_streams.h"
#include "conformance/manifest.h"
#include "tests/test_util.h"

namespace famc {
namespace {

namespace fc = famc::conformance;

const std::string kCoverageSuite =
    std::string(FAMC_SOURCE_DIR) + "/conformance/suites/famc-coverage.xml";

int point(const std::string& id) {
  return coverage::find_point(id);
}

TEST(CoveragePoints, AreUniqueAndEveryCategoryHasSome) {
  std::set<std::string> ids;
  size_t per[3] = {0, 0, 0};
  for (const coverage::Point& p : coverage::points()) {
    EXPECT_TRUE(ids.insert(p.id).second) << p.id;
    EXPECT_FALSE(p.description.empty()) << p.id;
    EXPECT_FALSE(p.place.empty()) << p.id;
    ++per[static_cast<int>(p.category)];
  }
  EXPECT_EQ(per[0], syntax::kSyntaxCoveragePointCount);
  EXPECT_EQ(per[1], static_cast<size_t>(coverage::DecodingPoint::kCount));
  EXPECT_GT(per[2], 100u);  // 64 significance and 64 last contexts alone
}

TEST(CoveragePoints, SyntaxPointsComeFromTheTable) {
  // An enumerated field: one point per value of its `values`.
  for (int t = 0; t <= 4; ++t)
    EXPECT_GE(point("syntax.transformType=" + std::to_string(t)), 0) << t;
  EXPECT_LT(point("syntax.transformType=5"), 0);
  // A cond, both ways, named after the first element it guards.
  EXPECT_GE(point("syntax.normalPredictors.present"), 0);
  EXPECT_GE(point("syntax.normalPredictors.absent"), 0);
  // Declared bounds, literal and expression, and the inside.
  EXPECT_GE(point("syntax.weights.nbits=min"), 0);
  EXPECT_GE(point("syntax.weights.nbits=max"), 0);
  EXPECT_GE(point("syntax.coordResiduals.NLayers=max"), 0);
  EXPECT_GE(point("syntax.LD.numberOfEncodedLayers.between"), 0);
  // A counted list, empty and not.
  EXPECT_GE(point("syntax.LD.frame.nonempty"), 0);
  // A literal argument rules points out: residual units never carry inline layers.
  EXPECT_LT(point("syntax.coordResiduals.layer.nonempty"), 0);
  EXPECT_GE(point("syntax.globalMotion.layer.nonempty"), 0);
  // A root struct's points start at its path.
  EXPECT_GE(point("syntax.LD.frame.layer.color.bitsInitProb=max"), 0);
}

TEST(CoveragePoints, TheUnreachableListNamesOnlyPoints) {
  EXPECT_TRUE(coverage::stale_unreachable_patterns().empty());
  EXPECT_NE(coverage::unreachable_reason("syntax.timeFrame.empty"), nullptr);
  EXPECT_NE(coverage::unreachable_reason("syntax.weights.coded.cabac_size=min"), nullptr);
  EXPECT_EQ(coverage::unreachable_reason("syntax.weights.nbits=min"), nullptr);
}

TEST(CoverageRecorder, MarksNothingWithoutAScope) {
  coverage::Recorder r;
  EXPECT_EQ(coverage::active(), nullptr);
  EXPECT_FALSE(coverage::enabled());
  FAMC_COVER(kStreamOneSegment);
  {
    coverage::Scope scope(&r);
    EXPECT_TRUE(coverage::enabled());
    FAMC_COVER(kStreamSeveralSegments);
  }
  FAMC_COVER(kStreamOneSegment);
  EXPECT_FALSE(r.reached(static_cast<size_t>(point("decoding.stream.segments.one"))));
  EXPECT_TRUE(r.reached(static_cast<size_t>(point("decoding.stream.segments.several"))));
}

// The first stream of the suite reaching each point, and how many reach it.
fc::CoverageRun suite_run(const std::vector<fc::CoverageStream>& streams) {
  return fc::run_coverage(streams, 2);
}

TEST(CoverageSuite, ReachesEveryReachablePoint) {
  auto suite = fc::load_suite(kCoverageSuite);
  ASSERT_TRUE(suite.ok()) << suite.status().message();
  const fc::CoverageRun run = suite_run(fc::coverage_streams(*suite));
  for (const std::string& e : run.errors) EXPECT_EQ(e, "");
  EXPECT_TRUE(fc::coverage_complete(run)) << fc::coverage_text(run, false);
  for (coverage::Category c : coverage::kCategories) {
    const fc::CoverageTotals t = fc::coverage_totals(run, c);
    EXPECT_EQ(t.hit, t.reachable()) << coverage::category_name(c);
  }
  // No point the list calls unreachable is reached (the list would be wrong).
  const auto& points = coverage::points();
  for (size_t p = 0; p < points.size(); ++p)
    if (coverage::unreachable_reason(points[p].id)) {
      EXPECT_LT(run.first[p], 0) << points[p].id;
    }
}

TEST(CoverageSuite, DroppingAStreamReportsItsPointsMissed) {
  auto suite = fc::load_suite(kCoverageSuite);
  ASSERT_TRUE(suite.ok()) << suite.status().message();
  std::vector<fc::CoverageStream> all = fc::coverage_streams(*suite);
  const fc::CoverageRun full = suite_run(all);
  // The stream that alone reaches the most points.
  const auto& points = coverage::points();
  std::vector<size_t> only(all.size(), 0);
  for (size_t p = 0; p < points.size(); ++p)
    if (full.count[p] == 1) ++only[static_cast<size_t>(full.first[p])];
  const size_t drop =
      static_cast<size_t>(std::max_element(only.begin(), only.end()) - only.begin());
  ASSERT_GT(only[drop], 0u) << "every point is reached by two streams or more";
  std::vector<fc::CoverageStream> rest = all;
  rest.erase(rest.begin() + static_cast<ptrdiff_t>(drop));
  const fc::CoverageRun partial = suite_run(rest);
  EXPECT_FALSE(fc::coverage_complete(partial));
  const std::string text = fc::coverage_text(partial, false);
  for (size_t p = 0; p < points.size(); ++p) {
    if (full.count[p] != 1 || full.first[p] != static_cast<int>(drop)) continue;
    EXPECT_LT(partial.first[p], 0) << points[p].id;
    EXPECT_NE(text.find(points[p].id), std::string::npos) << points[p].id;
  }
  const std::string json = fc::coverage_json(partial);
  EXPECT_NE(json.find("\"complete\": false"), std::string::npos);
}

// Recording changes nothing the decoder outputs.
TEST(CoverageSuite, DecodingWithCoverageOnGivesTheSameOutput) {
  auto suite = fc::load_suite(kCoverageSuite);
  ASSERT_TRUE(suite.ok()) << suite.status().message();
  for (const fc::CoverageStream& s : fc::coverage_streams(*suite)) {
    const std::vector<uint8_t> bytes = test::read_bytes(s.stream);
    auto mesh = read_static_mesh(s.mesh);
    ASSERT_TRUE(mesh.ok()) << s.mesh;
    decoder::AnimationCollector off, on;
    ASSERT_TRUE(decoder::decode_stream(bytes.data(), bytes.size(), *mesh, {}, off).ok()) << s.name;
    coverage::Recorder r;
    {
      coverage::Scope scope(&r);
      ASSERT_TRUE(decoder::decode_stream(bytes.data(), bytes.size(), *mesh, {}, on).ok()) << s.name;
    }
    EXPECT_EQ(off.coords, on.coords) << s.name;
    EXPECT_EQ(off.normals, on.normals) << s.name;
    EXPECT_EQ(off.colors, on.colors) << s.name;
    const std::vector<uint8_t> reached = r.reached();
    EXPECT_GT(std::count(reached.begin(), reached.end(), 1), 50) << s.name;
  }
}

TEST(CoverageStreams, AreWhatTheCodeMakes) {
  // streams/coverage holds exactly what conformance/coverage_streams.cc writes today.
  auto made = fc::make_coverage_streams();
  ASSERT_TRUE(made.ok()) << made.status().message();
  for (const fc::MadeStream& s : *made) {
    const std::string path = std::string(FAMC_SOURCE_DIR) + "/streams/coverage/" + s.name + ".famc";
    EXPECT_EQ(test::read_bytes(path), s.bytes)
        << s.name << ": regenerate with conformance/suites/make_famc_coverage_suite.py";
  }
}

TEST(StreamCoverage, WithoutAMeshOnlyTheSyntaxIsMeasured) {
  const std::string dir = std::string(FAMC_SOURCE_DIR) + "/streams/coverage/";
  const std::vector<uint8_t> bytes = test::read_bytes(dir + "ld-frames.famc");
  const coverage::StreamCoverage syntax_only =
      coverage::measure_stream(bytes.data(), bytes.size(), nullptr);
  EXPECT_TRUE(syntax_only.status.ok()) << syntax_only.status.message();
  EXPECT_FALSE(syntax_only.decoded);
  const auto& points = coverage::points();
  size_t syntax = 0;
  for (size_t p = 0; p < points.size(); ++p) {
    if (!syntax_only.reached[p]) continue;
    EXPECT_EQ(points[p].category, coverage::Category::kSyntax) << points[p].id;
    ++syntax;
  }
  EXPECT_GT(syntax, 30u);
  EXPECT_TRUE(syntax_only.reached[static_cast<size_t>(point("syntax.transformType=2"))]);
  // The frame buffers' syntax needs the decomposition: the mesh.
  EXPECT_FALSE(
      syntax_only.reached[static_cast<size_t>(point("syntax.LD.frame.layer.coord.present"))]);
  auto mesh = read_static_mesh(dir + "ld-frames.static.wrl");
  ASSERT_TRUE(mesh.ok());
  const coverage::StreamCoverage full =
      coverage::measure_stream(bytes.data(), bytes.size(), &*mesh);
  EXPECT_TRUE(full.reached[static_cast<size_t>(point("syntax.LD.frame.layer.coord.present"))]);
  EXPECT_TRUE(full.reached[static_cast<size_t>(point("decoding.ld.refs.b-same"))]);
  EXPECT_TRUE(full.reached[static_cast<size_t>(point("cabac.vx3.predBits.vx3"))]);
}

TEST(StreamCoverage, AnInvalidStreamCountsWhatItReachedBeforeItBroke) {
  const std::string dir = std::string(FAMC_SOURCE_DIR) + "/streams/coverage/";
  std::vector<uint8_t> bytes = test::read_bytes(dir + "reuse-across-dct.famc");
  bytes.resize(bytes.size() - 7);  // the last segment cut
  auto mesh = read_static_mesh(dir + "reuse-across-dct.static.wrl");
  ASSERT_TRUE(mesh.ok());
  const coverage::StreamCoverage c = coverage::measure_stream(bytes.data(), bytes.size(), &*mesh);
  EXPECT_FALSE(c.status.ok());
  EXPECT_TRUE(c.reached[static_cast<size_t>(point("syntax.transformType=1"))]);
}

}  // namespace
}  // namespace famc
