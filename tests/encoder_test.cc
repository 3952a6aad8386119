// The encoder: closed loop (its reconstruction is what the decoder outputs from its stream,
// bit for bit) in every mode, with one and several clusters and segments, normals and
// colours; rate control keeps its promise; the same input gives the same bytes; bad input
// and bad options are refused with a reason.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>

#include "codec/decoder/decoder.h"
#include "codec/encoder/encoder.h"
#include "codec/encoder/segment_encoder.h"
#include "codec/famc_stream.h"
#include "codec/io/file_io.h"
#include "codec/mesh/animation_io.h"
#include "codec/mesh/mesh_io.h"
#include "codec/mesh/synthetic_animation.h"
#include "codec/metrics/metrics.h"
#include "codec/validate/validator.h"
#include "tests/test_util.h"

namespace famc {
namespace {

// famc synth's `shape`: its small size, or about `vertices` vertices.
Animation synthetic(const std::string& shape, size_t frames, bool normals = false,
                    bool colors = false, size_t vertices = 0) {
  SyntheticOptions o;
  o.frames = frames;
  o.vertices = vertices;
  o.normals = normals;
  o.colors = colors;
  auto a = synthetic_animation(shape, o);
  EXPECT_TRUE(a.ok()) << a.status().message();
  return a.ok() ? std::move(*a) : Animation();
}

double max_abs_diff(const std::vector<float>& a, const float* b) {
  double e = 0;
  for (size_t i = 0; i < a.size(); ++i) e = std::max(e, std::fabs(double(a[i]) - double(b[i])));
  return e;
}

// Decodes `r.stream` against the animation's static mesh and checks that every output value
// equals the encoder's reconstruction, bit for bit.
void expect_closed_loop(const Animation& a, const encoder::EncodeResult& r) {
  decoder::AnimationCollector frames;
  frames.mesh = &a.mesh;
  auto report = decoder::decode_stream(r.stream.data(), r.stream.size(), a.mesh, {}, frames);
  ASSERT_TRUE(report.ok()) << report.status().message();
  ASSERT_EQ(frames.coords.size(), a.coords.size());
  ASSERT_EQ(r.coords.size(), frames.coords.size());
  EXPECT_EQ(0, std::memcmp(r.coords.data(), frames.coords.data(), r.coords.size() * 4));
  if (!a.normals.empty()) {
    ASSERT_EQ(r.normals.size(), frames.normals.size());
    EXPECT_EQ(0, std::memcmp(r.normals.data(), frames.normals.data(), r.normals.size() * 4));
  }
  if (!a.colors.empty()) {
    ASSERT_EQ(r.colors.size(), frames.colors.size());
    EXPECT_EQ(0, std::memcmp(r.colors.data(), frames.colors.data(), r.colors.size() * 4));
  }
  EXPECT_EQ(r.max_error, max_abs_diff(r.coords, a.coords.data()));
  // And the stream conforms.
  const ValidationReport v = validate_stream(r.stream.data(), r.stream.size(), &a.mesh);
  EXPECT_TRUE(v.conforms()) << (v.violations.empty() ? "" : v.violations.front().message);
}

// `a` encoded with `o` on 1 and 2 threads: the same bytes, within the bound, and decoded to
// the encoder's reconstruction; the 2-thread result (its stream empty if either failed).
encoder::EncodeResult encode_on_1_and_2_threads(const Animation& a, encoder::EncodeOptions o,
                                                const std::string& what) {
  o.threads = 1;
  auto one = encoder::encode_animation(a, o);
  o.threads = 2;
  auto two = encoder::encode_animation(a, o);
  EXPECT_TRUE(one.ok() && two.ok()) << what;
  if (!one.ok() || !two.ok()) return encoder::EncodeResult();
  EXPECT_EQ(one->stream, two->stream) << what;
  EXPECT_LE(two->max_error, o.max_error) << what;
  expect_closed_loop(a, *two);
  return std::move(*two);
}

struct ModeCase {
  int transform;
  int clusters;
  int segment_size;
  int ld_layers;
  bool normals, colors;
};

class EncoderClosedLoop : public ::testing::TestWithParam<ModeCase> {};

TEST_P(EncoderClosedLoop, ReconstructionEqualsTheDecodersOutput) {
  const ModeCase c = GetParam();
  const Animation a = synthetic("tube", 13, c.normals, c.colors);
  encoder::EncodeOptions o;
  o.transform = c.transform;
  o.clusters = c.clusters;
  o.segment_size = c.segment_size;
  o.ld_layers = c.ld_layers;
  o.ld_b = 1;
  o.normal_pred = c.normals ? 3 : 1;
  auto r = encoder::encode_animation(a, o);
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_EQ(r->transform, c.transform);
  EXPECT_EQ(r->segments, (13 + size_t(c.segment_size) - 1) / size_t(c.segment_size));
  expect_closed_loop(a, *r);
}

INSTANTIATE_TEST_SUITE_P(
    EveryMode, EncoderClosedLoop,
    ::testing::Values(ModeCase{0, 1, 64, 1, false, false}, ModeCase{1, 1, 64, 1, false, false},
                      ModeCase{2, 1, 64, 1, false, false}, ModeCase{3, 1, 64, 1, false, false},
                      ModeCase{4, 1, 64, 1, false, false}, ModeCase{0, 3, 5, 1, true, true},
                      ModeCase{1, 3, 5, 1, true, true}, ModeCase{2, 3, 5, 3, true, true},
                      ModeCase{3, 3, 6, 3, true, false}, ModeCase{4, 4, 7, 2, true, true},
                      ModeCase{1, 0, 8, 1, true, false}, ModeCase{2, 0, 8, 0, false, true}),
    [](const ::testing::TestParamInfo<ModeCase>& i) {
      const ModeCase& c = i.param;
      return "t" + std::to_string(c.transform) + "_K" + std::to_string(c.clusters) + "_seg" +
             std::to_string(c.segment_size) + "_L" + std::to_string(c.ld_layers) +
             (c.normals ? "_normals" : "") + (c.colors ? "_colors" : "");
    });

TEST(Encoder, MaxErrorHoldsInEveryMode) {
  const Animation a = synthetic("twist", 12, false, false);
  for (int t = 0; t <= 4; ++t)
    for (double e : {0.01, 0.002}) {
      encoder::EncodeOptions o;
      o.transform = t;
      o.max_error = e;
      auto r = encoder::encode_animation(a, o);
      ASSERT_TRUE(r.ok()) << r.status().message();
      EXPECT_LE(r->max_error, e) << "transform " << t;
      expect_closed_loop(a, *r);
    }
}

TEST(Encoder, SmallerErrorCostsMoreBytes) {
  const Animation a = synthetic("blob", 12, false, false);
  for (int t : {0, 1, 2}) {
    size_t previous = 0;
    for (double e : {0.02, 0.005, 0.001}) {
      encoder::EncodeOptions o;
      o.transform = t;
      o.max_error = e;
      auto r = encoder::encode_animation(a, o);
      ASSERT_TRUE(r.ok());
      EXPECT_GT(r->stream.size(), previous) << "transform " << t << " error " << e;
      previous = r->stream.size();
    }
  }
}

TEST(Encoder, TargetBpvfIsMet) {
  const Animation a = synthetic("flag", 12, false, false);
  for (double bpvf : {16.0, 32.0}) {
    encoder::EncodeOptions o;
    o.transform = 1;
    o.target_bpvf = bpvf;
    auto r = encoder::encode_animation(a, o);
    ASSERT_TRUE(r.ok()) << r.status().message();
    const double got = 8.0 * double(r->stream.size()) / double(a.vertices() * a.frames);
    EXPECT_LE(got, bpvf);
    EXPECT_GT(got, 0.5 * bpvf);  // the search gets close, not just under
    expect_closed_loop(a, *r);
  }
}

TEST(Encoder, AutoModeIsNoLargerThanEachMode) {
  const Animation a = synthetic("tube", 12, false, false);
  encoder::EncodeOptions o;
  o.max_error = 0.005;
  o.transform = -1;
  auto best = encoder::encode_animation(a, o);
  ASSERT_TRUE(best.ok());
  expect_closed_loop(a, *best);
  for (int t = 0; t <= 4; ++t) {
    o.transform = t;
    auto r = encoder::encode_animation(a, o);
    ASSERT_TRUE(r.ok());
    EXPECT_LE(best->stream.size(), r->stream.size()) << "transform " << t;
  }
}

TEST(Encoder, SameInputSameBytesWhateverTheThreads) {
  const Animation a = synthetic("blob", 10, true, false);
  encoder::EncodeOptions o;
  o.max_error = 0.003;
  o.threads = 1;
  auto one = encoder::encode_animation(a, o);
  o.threads = 2;
  auto two = encoder::encode_animation(a, o);
  auto again = encoder::encode_animation(a, o);
  ASSERT_TRUE(one.ok() && two.ok() && again.ok());
  EXPECT_EQ(one->stream, two->stream);
  EXPECT_EQ(two->stream, again->stream);
}

TEST(Encoder, SameBytesWhateverTheThreadsWithTheModelSearch) {
  // DCT and lifting within an error bound, clusters chosen: the one-cluster model's search
  // runs on a second thread beside the segmentation; the stream must not depend on it.
  const Animation a = synthetic("tube", 12, false, false);
  for (int t : {0, 1, -1}) {
    encoder::EncodeOptions o;
    o.transform = t;
    o.max_error = 0.004;
    o.threads = 1;
    auto one = encoder::encode_animation(a, o);
    o.threads = 2;
    auto two = encoder::encode_animation(a, o);
    ASSERT_TRUE(one.ok() && two.ok()) << "transform " << t;
    EXPECT_EQ(one->stream, two->stream) << "transform " << t;
    expect_closed_loop(a, *two);
  }
}

TEST(Encoder, SameBytesWhateverTheThreadsWithTheLdSearch) {
  // LD within an error bound, clusters chosen, on a mesh large enough for the 16-cluster model
  // and segments long enough for the quick trials' window (40 frames, two segments): the side
  // models' trials run beside the segmentation, each stage's trials side by side, a lone
  // coding's trial modes side by side; the stream must not depend on any of it.
  const Animation a = synthetic("tube", 40, false, false, 600);
  ASSERT_GT(a.frames, 0u);
  encoder::EncodeOptions o;
  o.transform = 2;
  o.segment_size = 36;
  o.max_error = 0.002;
  std::vector<std::vector<uint8_t>> streams;
  for (int threads : {1, 2, 1}) {
    o.threads = threads;
    auto r = encoder::encode_animation(a, o);
    ASSERT_TRUE(r.ok()) << r.status().message();
    EXPECT_LE(r->max_error, o.max_error);
    streams.push_back(r->stream);
    if (threads == 2) expect_closed_loop(a, *r);
  }
  EXPECT_EQ(streams[0], streams[1]);
  EXPECT_EQ(streams[0], streams[2]);
}

TEST(Encoder, LdSearchOnAShortAnimationCodesEachModelInFull) {
  // A short animation (one segment of 12 frames, which the quick trials code whole): the LD
  // search runs for each motion model on its own, 8 clusters among them, and codes each
  // one's best configuration in full; the smallest is kept. The bound holds, the decoder
  // outputs the encoder's reconstruction, the stream does not depend on the threads, and it
  // is no larger than the one of each count given alone.
  for (const char* name : {"tube", "twist"}) {
    const Animation a = synthetic(name, 12, false, false, 600);
    ASSERT_GT(a.frames, 0u);
    encoder::EncodeOptions o;
    o.transform = 2;
    o.max_error = 1e-3 * encoder::bounding_box_diagonal(a.mesh.coords);
    const encoder::EncodeResult searched = encode_on_1_and_2_threads(a, o, name);
    ASSERT_FALSE(searched.stream.empty()) << name;
    for (int k : {8, 16}) {
      o.clusters = k;
      auto given = encoder::encode_animation(a, o);
      ASSERT_TRUE(given.ok()) << name;
      EXPECT_LE(searched.stream.size(), given->stream.size()) << name << ", " << k << " clusters";
    }
  }
}

TEST(Encoder, LdSearchCodesASmoothSegmentAsOneGroupOfBFrames) {
  // A soft body (famc synth's jelly) in one 48-frame segment: the LD search's whole-segment
  // group of B frames (coded in full after the quick trials) wins; the bound holds, the
  // decoder outputs the encoder's reconstruction, and the stream does not depend on the
  // threads.
  const Animation a = synthetic("jelly", 48, false, false, 500);
  ASSERT_GT(a.frames, 0u);
  encoder::EncodeOptions o;
  o.transform = 2;
  o.max_error = 5e-4 * encoder::bounding_box_diagonal(a.mesh.coords);
  const encoder::EncodeResult two = encode_on_1_and_2_threads(a, o, "jelly");
  ASSERT_FALSE(two.stream.empty());
  auto stream = read_stream(two.stream.data(), two.stream.size());
  ASSERT_TRUE(stream.ok()) << stream.status().message();
  ASSERT_EQ(stream->segments.size(), 1u);
  const syntax::LDSegment& ld = stream->segments[0].LD;
  ASSERT_EQ(ld.frame.size(), 48u);
  EXPECT_EQ(ld.frame[1].frameType, 1);
  EXPECT_EQ(ld.frame[1].frameNumberOffsetDis, 47);  // P on the last frame, B frames between
  for (size_t j = 2; j < ld.frame.size(); ++j) EXPECT_EQ(ld.frame[j].frameType, 2) << j;
}

TEST(Encoder, BoundedQuantisationClosedLoopAndSameBytesWhateverTheThreads) {
  // Shapes without a skeleton, where the levels chosen within the bound (DCT at coarser
  // spacings, lifting at a finer one) win: the bound holds, the decoder outputs the encoder's
  // reconstruction, and the stream does not depend on the threads.
  for (const char* name : {"cloth", "noise"})
    for (int t : {1, 0}) {
      const Animation a = synthetic(name, 40, false, false, 400);
      ASSERT_GT(a.frames, 0u);
      encoder::EncodeOptions o;
      o.transform = t;
      o.max_error = 1e-3 * encoder::bounding_box_diagonal(a.mesh.coords);
      encode_on_1_and_2_threads(a, o, std::string(name) + " t" + std::to_string(t));
    }
}

TEST(Encoder, SmoothMotionIsCodedInSeveralBands) {
  // famc synth's noise (a soft deformation, no skeleton) in lifting and DCT: with the band
  // count left to the encoder (the default), the residuals are coded in several frequency
  // bands, every one coded; the stream is smaller than in one band, at the same levels (the
  // same reconstruction, bit for bit), and decodes to the encoder's reconstruction.
  const Animation a = synthetic("noise", 64, false, false, 400);
  ASSERT_GT(a.frames, 0u);
  for (int t : {0, 1}) {
    encoder::EncodeOptions o;
    o.transform = t;
    o.q_coord = 11;  // a fixed quantisation: the levels do not depend on the bands
    o.threads = 2;
    auto banded = encoder::encode_animation(a, o);
    o.snr_layers = 1;
    auto single = encoder::encode_animation(a, o);
    ASSERT_TRUE(banded.ok() && single.ok()) << t;
    EXPECT_LT(banded->stream.size(), single->stream.size()) << t;
    EXPECT_EQ(banded->coords, single->coords) << t;
    expect_closed_loop(a, *banded);
    auto stream = read_stream(banded->stream.data(), banded->stream.size());
    ASSERT_TRUE(stream.ok()) << stream.status().message();
    const syntax::ScalableResiduals& h = stream->segments[0].coordResiduals;
    EXPECT_GT(h.NMaxLayers, 1) << t;
    EXPECT_EQ(h.NLayers, h.NMaxLayers) << t;
  }
  // Articulated motion (the tube's bones) and short clips stay in one band, where more cost.
  encoder::EncodeOptions o;
  o.transform = 0;
  o.q_coord = 11;
  const Animation tube = synthetic("tube", 10, false, false);
  auto r = encoder::encode_animation(tube, o);
  ASSERT_TRUE(r.ok()) << r.status().message();
  auto stream = read_stream(r->stream.data(), r->stream.size());
  ASSERT_TRUE(stream.ok());
  EXPECT_EQ(stream->segments[0].coordResiduals.NMaxLayers, 1);
}

TEST(Encoder, AnimationsOfUpTo128KeysAreAlsoTriedInOneSegment) {
  // 100 keys of a smooth deformation: with the segment length left to the encoder, they are
  // also coded in one segment, kept when smaller than two of 64 (in DCT and lifting it is).
  const Animation a = synthetic("noise", 100, false, false, 300);
  ASSERT_GT(a.frames, 0u);
  for (int t : {1, 0, 2}) {
    encoder::EncodeOptions o;
    o.transform = t;
    o.max_error = 1e-3 * encoder::bounding_box_diagonal(a.mesh.coords);
    auto chosen = encoder::encode_animation(a, o);
    o.segment_size = 64;
    auto fixed = encoder::encode_animation(a, o);
    ASSERT_TRUE(chosen.ok() && fixed.ok()) << t;
    EXPECT_EQ(fixed->segments, 2u);
    EXPECT_LE(chosen->stream.size(), fixed->stream.size()) << t;
    if (t != 2) {
      EXPECT_EQ(chosen->segments, 1u) << t;
      EXPECT_LT(chosen->stream.size(), fixed->stream.size()) << t;
    }
    EXPECT_LE(chosen->max_error, o.max_error);
    expect_closed_loop(a, *chosen);
  }
}

TEST(SegmentEncoder, RateControlErrorIsTheReconstructionsError) {
  // residual_error computes the DCT reconstruction's error without building it (predictions
  // kept from the model): it must be exactly the error of what encode() reconstructs.
  for (const char* shape : {"tube", "twist"}) {
    const Animation a = synthetic(shape, 12, false, false);
    encoder::EncodeOptions o;
    o.clusters = 3;
    encoder::SegmentEncoder se(a, o, 0, static_cast<int>(a.frames));
    ASSERT_TRUE(se.design_motion_model({}).ok());
    for (double quantum : {0.0005, 0.002, 0.01})
      for (double deadzone : {0.0, 0.18}) {
        encoder::CoordQuantisation q;
        q.quantum = quantum;
        q.deadzone = deadzone;
        auto s = se.encode(1, q, StreamState(), nullptr);
        ASSERT_TRUE(s.ok()) << s.status().message();
        EXPECT_EQ(se.residual_error(1, q), s->max_error) << shape << " " << quantum;
      }
  }
}

TEST(SegmentEncoder, ChosenLdPatchesAreTransmittedAndDecodeToTheReconstruction) {
  // Mode 2 with 3 layers whose patches the encoder chooses for the motion: the stream carries
  // the decomposition, decodes to the encoder's reconstruction and conforms; the same bytes on
  // 1 and 2 threads.
  const Animation a = synthetic("cloth", 11);
  std::vector<uint8_t> first;
  for (int threads : {1, 2}) {
    encoder::EncodeOptions o;
    o.threads = threads;
    encoder::SegmentEncoder se(a, o, 0, static_cast<int>(a.frames));
    ASSERT_TRUE(se.design_motion_model({}).ok());
    encoder::CoordQuantisation q;
    q.ld_layers = 3;
    q.ld_affine_step_fraction = 0.5;
    q.ld_chosen_patches = true;
    auto s = se.encode(2, q, StreamState(), nullptr);
    ASSERT_TRUE(s.ok()) << s.status().message();
    EXPECT_EQ(s->seg.LD.layeredDecompositionIsEncoded, 1);
    EXPECT_EQ(s->seg.LD.numberOfDecomposedLayers, 3u);
    q.ld_chosen_patches = false;
    auto derived = se.encode(2, q, StreamState(), nullptr);
    ASSERT_TRUE(derived.ok()) << derived.status().message();
    EXPECT_EQ(derived->seg.LD.layeredDecompositionIsEncoded, 0);
    std::vector<uint8_t> stream;
    ASSERT_TRUE(write_segment(s->seg, StreamState(), stream).ok());
    decoder::AnimationCollector frames;
    frames.mesh = &a.mesh;
    auto report = decoder::decode_stream(stream.data(), stream.size(), a.mesh, {}, frames);
    ASSERT_TRUE(report.ok()) << report.status().message();
    ASSERT_EQ(frames.coords.size(), s->coords.size());
    EXPECT_EQ(0, std::memcmp(s->coords.data(), frames.coords.data(), s->coords.size() * 4));
    const ValidationReport v = validate_stream(stream.data(), stream.size(), &a.mesh);
    EXPECT_TRUE(v.conforms()) << (v.violations.empty() ? "" : v.violations.front().message);
    if (threads == 1)
      first = stream;
    else
      EXPECT_EQ(stream, first);
  }
}

TEST(Encoder, MaxErrorNeverLosesToTheReferenceRuleAtItsOwnError) {
  // The reference's rule (q_coord bits over each axis's largest coefficient) reaches some
  // error E; rate control within E must not come out larger. On the bench animation the
  // maximum error is far from monotone in the level spacing, and the bisection alone lands
  // 20% above the rule's 10-bit point (which rate control now tries too).
  const std::string dir = test::shared_dir();
  if (dir.empty()) GTEST_SKIP() << "no ../shared";
  auto mesh = read_static_mesh(dir + "/bench/bigarm.static.wrl");
  auto bytes = read_file(dir + "/bench/bigarm_t1.famc");
  if (!mesh.ok() || !bytes.ok()) GTEST_SKIP() << "no ../shared/bench";
  auto a = metrics::decode_animation(bytes->data(), bytes->size(), *mesh, 0);
  ASSERT_TRUE(a.ok()) << a.status().message();
  encoder::EncodeOptions o;
  o.transform = 1;
  o.clusters = 1;
  o.q_affine = 12;
  o.q_coord = 10;
  auto rule = encoder::encode_animation(*a, o);
  ASSERT_TRUE(rule.ok()) << rule.status().message();
  o.max_error = rule->max_error;
  auto within = encoder::encode_animation(*a, o);
  ASSERT_TRUE(within.ok()) << within.status().message();
  EXPECT_LE(within->max_error, rule->max_error);
  EXPECT_LE(within->stream.size(), rule->stream.size());
}

TEST(Encoder, ReferenceArgsMatchTheReferenceStreamsLayout) {
  encoder::EncodeOptions o;
  ASSERT_TRUE(encoder::apply_reference_args("64 2 0 1.0 12 10 8 8 8 0 3 2 -1 1 2 1 1 3", o).ok());
  EXPECT_EQ(o.segment_size, 64);
  EXPECT_EQ(o.transform, 2);
  EXPECT_EQ(o.clusters, 1);
  EXPECT_EQ(o.ld_layers, 3);
  EXPECT_EQ(o.ld_coded_layers, 2);
  EXPECT_EQ(o.ld_b, 1);
  EXPECT_EQ(o.ld_pred, 2);
  EXPECT_EQ(o.normal_pred, 3);
  for (const char* bad : {"64 1 0", "64 7 0 1.0 12 10 8 8 8 0 1 1 -1 3 1 1 1 1",
                          "64 1 0 1.0 12 10 8 8 8 0 1 1 -1 3 x 1 1 1"}) {
    encoder::EncodeOptions p;
    const Status st = encoder::apply_reference_args(bad, p);
    EXPECT_FALSE(st.ok()) << bad;
    EXPECT_NE(st.message().find("--ref-args"), std::string::npos) << st.message();
  }
}

TEST(Encoder, RefusesBadInput) {
  Animation a = synthetic("flag", 6, false, false);
  encoder::EncodeOptions o;
  {
    Animation b = a;
    b.coords.pop_back();
    const auto r = encoder::encode_animation(b, o);
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.status().message().find("coordinates"), std::string::npos);
  }
  {
    Animation b = a;
    b.coords[7] = std::nanf("");
    EXPECT_FALSE(encoder::encode_animation(b, o).ok());
  }
  {
    encoder::EncodeOptions p;
    p.partition.assign(a.vertices(), 0);
    p.partition[3] = 2;  // cluster 1 unused
    const auto r = encoder::encode_animation(a, p);
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.status().message().find("cluster 1"), std::string::npos);
  }
  {
    encoder::EncodeOptions p;
    p.partition.assign(3, 0);
    EXPECT_FALSE(encoder::encode_animation(a, p).ok());
  }
  {
    Animation b = a;  // normals that are not one per vertex: the LD modes refuse them
    b.mesh.normals.assign(a.vertices() + 1, Vec3f{0, 0, 1});
    b.normals.assign((a.vertices() + 1) * 3 * a.frames, 0.5f);
    encoder::EncodeOptions p;
    p.transform = 2;
    const auto r = encoder::encode_animation(b, p);
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.status().message().find("normal"), std::string::npos);
  }
}

// Against the reference encoder on a conformance input: same parameters, about the same size.
TEST(Encoder, ReferenceParametersGiveAStreamLikeTheReferences) {
  if (test::shared_dir().empty()) GTEST_SKIP() << "no ../shared";
  auto a = read_animation(test::shared_dir() + "/conformance/inputs/dance.wrl");
  ASSERT_TRUE(a.ok()) << a.status().message();
  encoder::EncodeOptions o;
  ASSERT_TRUE(encoder::apply_reference_args("64 1 0 0.0 12 10 8 8 8 0 1 1 -1 3 1 1 1 1", o).ok());
  auto r = encoder::encode_animation(*a, o);
  ASSERT_TRUE(r.ok());
  expect_closed_loop(*a, *r);
  const auto cases = test::conformance_cases();
  const double bytes = std::stod(cases.at("dance_t1_q10").at("stream_bytes"));
  const double error = std::stod(cases.at("dance_t1_q10").at("max_abs_err_vs_input"));
  EXPECT_LT(std::fabs(double(r->stream.size()) / bytes - 1), 0.1);
  EXPECT_LT(std::fabs(r->max_error / error - 1), 0.05);
  // With the same error allowed and the encoder's own choices, it is smaller.
  encoder::EncodeOptions own;
  own.transform = 1;
  own.max_error = error;
  auto ours = encoder::encode_animation(*a, own);
  ASSERT_TRUE(ours.ok());
  EXPECT_LE(ours->max_error, error);
  EXPECT_LT(double(ours->stream.size()), 0.85 * bytes);
}

// Small and degenerate animations: one frame, one triangle, no motion at all, a vertex that no
// face uses, a mesh without faces. Every mode either encodes them (closed loop) or refuses
// with a reason; none crashes. (Today every mode encodes all of them.)
TEST(Encoder, DegenerateAnimationsEncodeOrAreRefused) {
  auto make = [](size_t V, size_t F, bool faces) {
    Animation a;
    for (size_t v = 0; v < V; ++v)
      a.mesh.coords.push_back({float(v % 3), float(v / 3), float(v % 2) * 0.5f});
    if (faces)
      for (size_t v = 0; v + 2 < V; v += 3)
        a.mesh.faces.push_back({int32_t(v), int32_t(v + 1), int32_t(v + 2)});
    a.frames = F;
    for (size_t f = 0; f < F; ++f)
      for (size_t v = 0; v < V; ++v)
        for (int c = 0; c < 3; ++c)
          a.coords.push_back(a.mesh.coords[v][size_t(c)] + 0.01f * float(f * (c + 1)));
    a.keys = uniform_keys(F);
    return a;
  };
  std::vector<Animation> cases = {make(3, 1, true), make(3, 5, true), make(7, 4, true),
                                  make(6, 3, false)};
  Animation still = make(9, 6, true);  // no motion at all
  for (size_t f = 0; f < still.frames; ++f)
    for (size_t v = 0; v < still.vertices(); ++v)
      for (int c = 0; c < 3; ++c)
        still.coords[(f * still.vertices() + v) * 3 + size_t(c)] = still.mesh.coords[v][size_t(c)];
  cases.push_back(still);
  for (const Animation& a : cases)
    for (int t = 0; t <= 4; ++t)
      for (double e : {0.0, 0.001}) {
        encoder::EncodeOptions o;
        o.transform = t;
        o.max_error = e;
        auto r = encoder::encode_animation(a, o);
        if (!r.ok()) {
          EXPECT_FALSE(r.status().message().empty());
          continue;
        }
        expect_closed_loop(a, *r);
        if (e > 0) {
          EXPECT_LE(r->max_error, e) << "V " << a.vertices() << " F " << a.frames << " t " << t;
        }
      }
}

}  // namespace
}  // namespace famc
