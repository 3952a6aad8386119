// The LD encoder: the frame order of spec §4.5 (against the reference streams' headers), the
// context initialisation chain of the reference encoder, and whole LD segments over every
// prediction mode, frame order, layer count, coded layers, LD_auto and the lossless path:
// written, parsed back and decoded by the decoder's own functions (and by the whole decoder
// for colour-only streams), the decoder's values must equal the encoder's reconstruction
// exactly and stay within half a step of the signal.

#include "codec/encoder/ld_encoder.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <random>
#include <string>

#include "codec/decoder/decoder.h"
#include "codec/entropy/vx3_coder.h"
#include "codec/famc_stream.h"
#include "codec/ld/layered_decomposition.h"
#include "codec/ld/ld_frame_buffer.h"
#include "codec/mesh/mesh_io.h"
#include "codec/syntax/visitors.h"
#include "tests/test_util.h"

namespace famc {
namespace {

using encoder::LDAttributeInput;
using encoder::LDEncoded;
using encoder::LDEncodeOptions;

// ---------------------------------------------------------------- test material

// A closed, consistently oriented icosphere: 12, 42, 162, 642 vertices for 0..3 subdivisions.
StaticMesh icosphere(int subdivisions) {
  const float t = (1.0f + std::sqrt(5.0f)) / 2.0f;
  StaticMesh m;
  m.coords = {{-1, t, 0},  {1, t, 0},  {-1, -t, 0}, {1, -t, 0}, {0, -1, t},  {0, 1, t},
              {0, -1, -t}, {0, 1, -t}, {t, 0, -1},  {t, 0, 1},  {-t, 0, -1}, {-t, 0, 1}};
  m.faces = {{0, 11, 5},  {0, 5, 1},  {0, 1, 7},  {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
             {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
             {3, 8, 9},   {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  for (int s = 0; s < subdivisions; ++s) {
    std::map<std::pair<int32_t, int32_t>, int32_t> mid;
    auto midpoint = [&](int32_t a, int32_t b) {
      const auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      Vec3f p;
      for (size_t c = 0; c < 3; ++c)
        p[c] = (m.coords[static_cast<size_t>(a)][c] + m.coords[static_cast<size_t>(b)][c]) / 2;
      m.coords.push_back(p);
      return mid[key] = static_cast<int32_t>(m.coords.size() - 1);
    };
    std::vector<Face> faces;
    for (const Face& f : m.faces) {
      const int32_t a = midpoint(f[0], f[1]), b = midpoint(f[1], f[2]), c = midpoint(f[2], f[0]);
      faces.push_back({f[0], a, c});
      faces.push_back({f[1], b, a});
      faces.push_back({f[2], c, b});
      faces.push_back({a, b, c});
    }
    m.faces = std::move(faces);
  }
  for (Vec3f& p : m.coords) {
    const float n = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
    for (float& c : p) c /= n;
  }
  return m;
}

// A smooth motion over the mesh: waves travelling over the surface, one phase per attribute.
// `scale` sets the amplitude; `integer` rounds the values (the lossless path).
std::vector<Vec3d> smooth_signal(const StaticMesh& mesh, int frames, double scale, int phase,
                                 bool integer) {
  std::vector<Vec3d> s;
  for (int f = 0; f < frames; ++f)
    for (const Vec3f& p : mesh.coords) {
      const double t = 0.35 * f + phase;
      Vec3d x{scale * std::sin(t + 2.0 * p[0] + p[1]), scale * std::cos(0.7 * t + 3.0 * p[1]),
              scale * 0.5 * std::sin(1.3 * t + p[2] - p[0])};
      if (integer)
        for (double& c : x) c = std::round(c);
      s.push_back(x);
    }
  return s;
}

struct Signals {
  std::vector<Vec3d> v[3];
  double step[3] = {0, 0, 0};
  LDAttributeInput in[3];
};

Signals signals(const StaticMesh& mesh, int frames, bool lossless, bool all = true) {
  Signals s;
  const double scale[3] = {0.2, 0.05, 0.1};
  const double step[3] = {1e-3, 1.0 / 256, 1.0 / 128};
  for (size_t a = 0; a < 3; ++a) {
    if (!all && a != 0) continue;
    s.v[a] = smooth_signal(mesh, frames, lossless ? 300 * scale[a] : scale[a], static_cast<int>(a),
                           lossless);
    s.step[a] = lossless ? 1.0 : step[a];
    s.in[a] = {&s.v[a], s.step[a]};
  }
  return s;
}

// ---------------------------------------------------------------- the decoder's side

// Writes the LD segment as the syntax table says, reads it back, and decodes it with the
// decoder's functions: the decomposition, every frame buffer, every attribute.
struct Decoded {
  syntax::LDSegment ld;
  SharedDecomposition decomposition;
  LDSignal rec[3];
  size_t bytes = 0;  // the whole LD segment
};

StatusOr<Decoded> write_and_decode(const StaticMesh& mesh, const LDEncoded& enc, const Signals& s,
                                   bool lossless, const SharedDecomposition& previous) {
  const bool on[3] = {s.in[0].values != nullptr, s.in[1].values != nullptr,
                      s.in[2].values != nullptr};
  const int64_t frames = static_cast<int64_t>(enc.ld.frame.size());
  const int64_t inherited = previous ? static_cast<int64_t>(previous->layers.size()) : 0;
  syntax::LDSegment ld = enc.ld;
  syntax_rt::SyntaxSizer sizer(true);
  FAMC_TRY(syntax::visit(sizer, ld, on[0], on[1], on[2], frames, inherited));
  std::vector<uint8_t> bytes;
  syntax_rt::SyntaxWriter writer(bytes);
  FAMC_TRY(syntax::visit(writer, ld, on[0], on[1], on[2], frames, inherited));
  Decoded d;
  d.bytes = bytes.size();
  syntax_rt::SyntaxReader reader(bytes.data(), bytes.size());
  FAMC_TRY(syntax::visit(reader, d.ld, on[0], on[1], on[2], frames, inherited));
  if (reader.byte_pos() != bytes.size())
    return Status(StatusCode::kInvalidStream, "the LD segment is not read to its end");
  FAMC_ASSIGN_OR_RETURN(d.decomposition, ld_segment_decomposition(d.ld, mesh, previous));
  const std::vector<size_t> sizes = ld_layer_sizes(*d.decomposition);
  std::vector<LDFrameContent> contents;
  for (const syntax::LDFrame& f : d.ld.frame) {
    FAMC_ASSIGN_OR_RETURN(LDFrameContent c,
                          parse_ld_frame_buffer(f, 0, sizes, d.ld.numberOfEncodedLayers,
                                                {on[0], on[1], on[2]}, nullptr));
    contents.push_back(std::move(c));
  }
  const LDAttribute attr[3] = {LDAttribute::kCoord, LDAttribute::kNormal, LDAttribute::kColor};
  const double steps[3] = {d.ld.coordsQuantizationStep, d.ld.normalsQuantizationStep,
                           d.ld.colorsQuantizationStep};
  for (size_t a = 0; a < 3; ++a) {
    if (!on[a]) continue;
    FAMC_ASSIGN_OR_RETURN(
        d.rec[a], reconstruct_ld_attribute(d.ld, contents, *d.decomposition, mesh.num_vertices(),
                                           attr[a], steps[a], lossless));
  }
  return d;
}

// The vertices the segment codes: those of its first numberOfEncodedLayers layers.
std::vector<bool> coded_vertices(const LayeredDecomposition& d, uint32_t coded, size_t V) {
  std::vector<bool> in(V, false);
  for (size_t l = 0; l < coded && l < d.layers.size(); ++l)
    for (int32_t v : d.layers[l].vertices) in[static_cast<size_t>(v)] = true;
  return in;
}

const LDSignal& reconstruction(const LDEncoded& e, size_t a) {
  return a == 0 ? e.coord : a == 1 ? e.normal : e.color;
}

// Decoder == encoder exactly; |reconstruction - signal| <= step/2 on the coded vertices (== when
// lossless), and 0 elsewhere. Returns the LD segment's bytes.
size_t check_segment(const StaticMesh& mesh, const LDEncoded& enc, const Signals& s, bool lossless,
                     const std::string& what, const SharedDecomposition& previous = nullptr) {
  auto dec = write_and_decode(mesh, enc, s, lossless, previous);
  EXPECT_TRUE(dec.ok()) << what << ": " << dec.status().message();
  if (!dec.ok()) return 0;
  EXPECT_EQ(dec->decomposition->vertexLayer, enc.decomposition->vertexLayer) << what;
  const size_t V = mesh.num_vertices();
  const std::vector<bool> coded =
      coded_vertices(*enc.decomposition, enc.ld.numberOfEncodedLayers, V);
  for (size_t a = 0; a < 3; ++a) {
    if (!s.in[a].values) continue;
    const LDSignal& rec = reconstruction(enc, a);
    EXPECT_TRUE(dec->rec[a].values == rec.values) << what << ", attribute " << a;
    double worst = 0;
    for (size_t i = 0; i < rec.values.size(); ++i)
      for (size_t c = 0; c < 3; ++c) {
        const double x = coded[i % V] ? s.v[a][i][c] : 0.0;
        worst = std::max(worst, std::fabs(rec.values[i][c] - x));
      }
    if (lossless)
      EXPECT_EQ(worst, 0.0) << what << ", attribute " << a;
    else
      EXPECT_LE(worst, s.step[a] * (0.5 + 1e-9)) << what << ", attribute " << a;
  }
  return dec->bytes;
}

// ---------------------------------------------------------------- frame order

struct Order {
  std::vector<int> display, type;
};
Order order_of(const std::vector<syntax::LDFrame>& frames) {
  Order o;
  int d = 0;
  for (const syntax::LDFrame& f : frames) {
    d += f.frameNumberOffsetDis;
    o.display.push_back(d);
    o.type.push_back(f.frameType);
  }
  return o;
}

TEST(LdFrameOrder, HierarchicalBFramesThenTrailingP) {
  auto f = encoder::ld_frame_order(11, -1, 3);
  ASSERT_TRUE(f.ok()) << f.status().message();
  const Order o = order_of(*f);
  EXPECT_EQ(o.display, (std::vector<int>{0, 4, 2, 1, 3, 8, 6, 5, 7, 9, 10}));
  EXPECT_EQ(o.type, (std::vector<int>{0, 1, 2, 2, 2, 1, 2, 2, 2, 1, 1}));
  // B at display 1 (coding 3): references display 0 (coding 0) and display 2 (coding 2).
  EXPECT_EQ((*f)[3].refFrameNumberOffsetDec0, 3);
  EXPECT_EQ((*f)[3].refFrameNumberOffsetDec1, 1);
  // The trailing P at display 10 refers to display 9, the frame before it.
  EXPECT_EQ((*f)[10].refFrameNumberOffsetDec0, 1);
  ASSERT_TRUE(ld_display_order([&] {
                syntax::LDSegment ld;
                ld.frame = *f;
                return ld;
              }())
                  .ok());
}

TEST(LdFrameOrder, ClosedTailEndsOnAPAnchorWithBFramesBetween) {
  // LD_B 7 over 11 frames: the group 0..8, then a P anchor on frame 10 and a B frame at 9.
  auto f = encoder::ld_frame_order(11, -1, 7, true);
  ASSERT_TRUE(f.ok()) << f.status().message();
  const Order o = order_of(*f);
  EXPECT_EQ(o.display, (std::vector<int>{0, 8, 4, 2, 6, 1, 3, 5, 7, 10, 9}));
  EXPECT_EQ(o.type, (std::vector<int>{0, 1, 2, 2, 2, 2, 2, 2, 2, 1, 2}));
  const auto refs = encoder::ld_frame_refs(*f);
  EXPECT_EQ(refs[9].r0, 8);
  EXPECT_EQ(refs[10].r0, 8);
  EXPECT_EQ(refs[10].r1, 10);
  // Without a full group the tail is halved unevenly: 0, then P 6 from 0, B 3 (0, 6), ...
  auto g = encoder::ld_frame_order(7, -1, 15, true);
  ASSERT_TRUE(g.ok());
  EXPECT_EQ(order_of(*g).display, (std::vector<int>{0, 6, 3, 1, 4, 2, 5}));
  for (int frames = 1; frames <= 40; ++frames) {
    auto h = encoder::ld_frame_order(frames, -1, 3, true);
    ASSERT_TRUE(h.ok());
    syntax::LDSegment ld;
    ld.frame = *h;
    auto display = ld_display_order(ld);
    ASSERT_TRUE(display.ok()) << frames << ": " << display.status().message();
    std::vector<int> sorted = *display;
    std::sort(sorted.begin(), sorted.end());
    for (int d = 0; d < frames; ++d) EXPECT_EQ(sorted[static_cast<size_t>(d)], d) << frames;
  }
}

TEST(LdFrameOrder, LargestLdBMakesASegmentOneGroupOfBFrames) {
  // LD_B 63 with the tail closed (the LD search's whole-segment trial): I at 0, a P anchor on
  // the last frame from it, every other frame a B frame between, for any segment of up to 64
  // frames; each reference offset fits its field.
  for (int frames : {11, 31, 64}) {
    auto f = encoder::ld_frame_order(frames, -1, 63, true);
    ASSERT_TRUE(f.ok()) << frames << ": " << f.status().message();
    const Order o = order_of(*f);
    ASSERT_EQ(o.display.size(), static_cast<size_t>(frames));
    EXPECT_EQ(o.display[0], 0);
    EXPECT_EQ(o.type[0], 0);
    EXPECT_EQ(o.display[1], frames - 1) << frames;
    EXPECT_EQ(o.type[1], 1);
    const auto refs = encoder::ld_frame_refs(*f);
    EXPECT_EQ(refs[1].r0, 0);
    for (size_t j = 2; j < o.type.size(); ++j) {
      EXPECT_EQ(o.type[j], 2) << frames << " coding " << j;
      EXPECT_LT(refs[j].r0, refs[j].display);
      EXPECT_GT(refs[j].r1, refs[j].display);
    }
  }
  // B frames at the midpoint of their references: the first level halves the whole segment.
  auto f = encoder::ld_frame_order(11, -1, 63, true);
  ASSERT_TRUE(f.ok());
  EXPECT_EQ(order_of(*f).display, (std::vector<int>{0, 10, 5, 2, 7, 1, 3, 6, 8, 4, 9}));
}

TEST(LdEncoder, OneGroupOfBFramesDecodesToTheEncodersValues) {
  // The whole-segment group (LD_B 63 over 21 frames), lossy and lossless, with the choice
  // per frame and a fixed mode: the decoder reconstructs the encoder's values.
  const StaticMesh mesh = icosphere(2);
  const int frames = 21;
  for (bool lossless : {false, true}) {
    const Signals s = signals(mesh, frames, lossless);
    for (int pred : {-1, 1}) {
      LDEncodeOptions o;
      o.layers = 3;
      o.b_frames = 63;
      o.close_tail = true;
      o.pred = pred;
      o.lossless = lossless;
      auto enc = encoder::encode_ld_segment(mesh, frames, s.in, o);
      ASSERT_TRUE(enc.ok()) << enc.status().message();
      ASSERT_EQ(enc->ld.frame.size(), static_cast<size_t>(frames));
      EXPECT_EQ(enc->ld.frame[1].frameNumberOffsetDis, frames - 1);
      check_segment(
          mesh, *enc, s, lossless,
          "one group, lossless " + std::to_string(lossless) + " pred " + std::to_string(pred));
    }
  }
}

TEST(LdFrameOrder, PeriodicIFramesEveryPeriod) {
  // LD_P 1, LD_B 1: an I frame every 4 frames, P frames at the other anchors.
  auto f = encoder::ld_frame_order(17, 1, 1);
  ASSERT_TRUE(f.ok());
  const Order o = order_of(*f);
  for (size_t j = 0; j < o.display.size(); ++j) {
    const int d = o.display[j];
    const int expected = d % 4 == 0 ? 0 : d % 2 == 0 ? 1 : 2;
    EXPECT_EQ(o.type[j], expected) << "display " << d;
  }
}

TEST(LdFrameOrder, FallsBackToFewerBFramesWhenOffsetsDoNotFit) {
  // 128-frame groups would need display jumps of 128 and references 128 frames back.
  auto f = encoder::ld_frame_order(300, -1, 127);
  ASSERT_TRUE(f.ok()) << f.status().message();
  syntax::LDSegment ld;
  ld.frame = *f;
  auto display = ld_display_order(ld);
  ASSERT_TRUE(display.ok()) << display.status().message();
  EXPECT_EQ(display->size(), 300u);
  EXPECT_EQ((*display)[1], 64);  // groups of 64, the largest that fits
  for (size_t j = 0; j < f->size(); ++j) {
    const syntax::LDFrame& fr = (*f)[j];
    const size_t r0 = fr.refFrameNumberOffsetDec0, r1 = fr.refFrameNumberOffsetDec1;
    EXPECT_TRUE(fr.frameType == 0 || (r0 >= 1 && r0 <= j)) << j;
    EXPECT_TRUE(fr.frameType != 2 || (r1 >= 1 && r1 <= j)) << j;
  }
  EXPECT_FALSE(encoder::ld_frame_order(10, -1, 2).ok());  // LD_B + 1 not a power of 2
  EXPECT_FALSE(encoder::ld_frame_order(0, -1, 1).ok());
}

// The headers of the reference encoder's streams (LD_B 0, 1, 3 over 10 frames): identical.
TEST(LdFrameOrder, MatchesTheReferenceStreams) {
  if (test::shared_dir().empty()) GTEST_SKIP() << "no shared material";
  const std::pair<const char*, int> cases[] = {
      {"dance_t2_L1_p1", 3}, {"dance_t2_L1_p1_B1", 1}, {"dance_t2_L1_p1_B0", 0}};
  for (const auto& [name, b] : cases) {
    const auto bytes =
        test::read_bytes(test::shared_dir() + "/conformance/streams/" + name + ".famc");
    auto stream = read_stream(bytes.data(), bytes.size());
    ASSERT_TRUE(stream.ok()) << name << ": " << stream.status().message();
    const syntax::LDSegment& ref = stream->segments[0].LD;
    auto ours = encoder::ld_frame_order(static_cast<int>(ref.frame.size()), -1, b);
    ASSERT_TRUE(ours.ok());
    ASSERT_EQ(ours->size(), ref.frame.size());
    for (size_t j = 0; j < ref.frame.size(); ++j) {
      EXPECT_EQ((*ours)[j].frameNumberOffsetDis, ref.frame[j].frameNumberOffsetDis) << name << j;
      EXPECT_EQ((*ours)[j].frameType, ref.frame[j].frameType) << name << j;
      EXPECT_EQ((*ours)[j].refFrameNumberOffsetDec0, ref.frame[j].refFrameNumberOffsetDec0)
          << name << j;
      EXPECT_EQ((*ours)[j].refFrameNumberOffsetDec1, ref.frame[j].refFrameNumberOffsetDec1)
          << name << j;
    }
  }
}

// Every prediction `p` (prepared for `fr`) gives of frame fr.display's vertices, against
// ld_predict's.
void expect_predicts_as_the_decoder(const encoder::LDFramePredictor& p, const LDSignal& rec,
                                    const LayeredDecomposition& d, const encoder::LDFrameRef& fr,
                                    unsigned wanted) {
  const Vec3d* cur = &rec.values[static_cast<size_t>(fr.display) * rec.vertices];
  size_t k = 0;
  for (const LDLayer& layer : d.layers)
    for (size_t i = 0; i < layer.vertices.size(); ++i, ++k) {
      Vec3d got[3];
      p.predict(k, wanted, cur, got);
      for (int predictor = 0; predictor < 3; ++predictor) {
        if (!(wanted & (1u << predictor))) continue;
        const Vec3d want = ld_predict(rec, layer.from[i], layer.vertices[i], predictor, fr.type,
                                      fr.display, fr.r0, fr.r1);
        ASSERT_EQ(got[predictor], want) << "frame " << fr.display << " type " << fr.type
                                        << " predictor " << predictor << " vertex " << k;
      }
    }
}

// The reference encoder starts every Vx3 stream from the final context state of the previous
// stream of the same kind, across layers, attributes and frames: re-encoding the decoded
// residuals of a three-layer reference stream reproduces its bytes and each next init value.
// The encoder's per-frame predictor gives ld_predict's values bit for bit, for every frame
// type and predictor, over smooth values, random ones, and values that make the local frames
// degenerate (coincident points, zeros, points on the axes: canonical bases).
TEST(LdFramePrediction, MatchesTheDecodersPredictor) {
  const StaticMesh mesh = icosphere(2);
  const size_t V = mesh.num_vertices();
  auto d = decompose_from_connectivity(mesh, 3);
  ASSERT_TRUE(d.ok()) << d.status().message();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int kind = 0; kind < 3; ++kind) {
    SCOPED_TRACE("values " + std::to_string(kind));
    LDSignal rec;
    rec.frames = 4;
    rec.vertices = V;
    rec.values = smooth_signal(mesh, 4, 0.3, 1, false);
    for (size_t i = 0; i < rec.values.size(); ++i) {
      Vec3d& x = rec.values[i];
      if (kind == 1) x = {u(rng), u(rng), u(rng)};
      // Degenerate neighbourhoods: a third of the values collapse to a few points.
      if (kind == 2 && i % 3 == 0) x = {0, 0, 0};
      if (kind == 2 && i % 3 == 1) x = {static_cast<double>(i % 2), 0, 0};
    }
    const encoder::LDFrameRef refs[] = {{3, 0, 0, 0}, {3, 1, 1, 0}, {3, 2, 0, 2}};
    for (const encoder::LDFrameRef& fr : refs) {
      for (unsigned wanted = 1; wanted < 8; ++wanted) {
        encoder::LDFramePredictor p;
        p.prepare(rec, *d, d->layers.size(), fr, wanted);
        expect_predicts_as_the_decoder(p, rec, *d, fr, wanted);
      }
    }
  }
}

// With the references kept over a coding order (each reference frame's part computed once,
// dropped after the last frame that uses it), every frame of the order still predicts as
// ld_predict does: a dyadic order of B frames, where anchors serve several frames.
TEST(LdFramePrediction, KeptReferencesMatchTheDecodersPredictor) {
  const StaticMesh mesh = icosphere(2);
  const size_t V = mesh.num_vertices();
  auto d = decompose_from_connectivity(mesh, 3);
  ASSERT_TRUE(d.ok()) << d.status().message();
  auto headers = encoder::ld_frame_order(13, -1, 3, true);
  ASSERT_TRUE(headers.ok()) << headers.status().message();
  const std::vector<encoder::LDFrameRef> order = encoder::ld_frame_refs(*headers);
  LDSignal rec;
  rec.frames = 13;
  rec.vertices = V;
  rec.values = smooth_signal(mesh, 13, 0.3, 1, false);
  const unsigned all = encoder::kLDDelta | encoder::kLDLinear | encoder::kLDNonLinear;
  for (unsigned wanted : {encoder::kLDDelta | 0u, encoder::kLDLinear | 0u, all}) {
    encoder::LDFramePredictor p;
    p.keep_references(order);
    size_t b_frames = 0;
    for (const encoder::LDFrameRef& fr : order) {
      b_frames += fr.type == 2;
      p.prepare(rec, *d, d->layers.size(), fr, wanted);
      expect_predicts_as_the_decoder(p, rec, *d, fr, wanted);
    }
    EXPECT_GE(b_frames, 8u);
  }
}

TEST(LdEncoder, InitValuesChainLikeTheReference) {
  if (test::shared_dir().empty()) GTEST_SKIP() << "no shared material";
  const std::string base = test::shared_dir() + "/conformance/streams/dance_t2_L3_p2";
  const auto bytes = test::read_bytes(base + ".famc");
  auto stream = read_stream(bytes.data(), bytes.size());
  ASSERT_TRUE(stream.ok()) << stream.status().message();
  auto mesh = read_static_mesh(base + ".static.wrl");
  ASSERT_TRUE(mesh.ok()) << mesh.status().message();
  const syntax::LDSegment& ld = stream->segments[0].LD;
  auto d = ld_segment_decomposition(ld, *mesh, nullptr);
  ASSERT_TRUE(d.ok());
  int sig = 61, abs = 61, blocks = 0;
  for (const syntax::LDFrame& f : ld.frame) {
    auto c = parse_ld_frame_buffer(f, 0, ld_layer_sizes(**d), ld.numberOfEncodedLayers,
                                   {true, false, false}, nullptr);
    ASSERT_TRUE(c.ok()) << c.status().message();
    for (size_t l = 0; l < c->layers.size(); ++l) {
      const syntax::Vx3Block& b = c->layers[l].coord;
      EXPECT_EQ(b.sigMapInitProb, sig) << "block " << blocks;
      EXPECT_EQ(b.absInitProb, abs) << "block " << blocks;
      const auto s = cabac::encode_vx3(c->coord[l].r, b.sigMapInitProb, b.absInitProb, nullptr, 0);
      EXPECT_EQ(s.sig_map_and_signs, b.sigMapAndSigns);
      EXPECT_EQ(s.abs_values, b.absValuesMinusOne);
      sig = s.sig_final_init;
      abs = s.abs_final_init;
      ++blocks;
    }
  }
  EXPECT_EQ(blocks, 3 * static_cast<int>(ld.frame.size()));
}

// ---------------------------------------------------------------- whole segments

TEST(LdEncoder, EveryModeOrderAndLayeringDecodesToTheEncodersValues) {
  const StaticMesh mesh = icosphere(2);  // 162 vertices
  const int frames = 13;
  for (bool lossless : {false, true}) {
    const Signals s = signals(mesh, frames, lossless);
    for (int b : {0, 1, 3})
      for (auto [layers, coded] : {std::pair<int, int>{1, -1}, {3, -1}, {3, 2}, {3, 1}})
        for (bool transmit : {false, true}) {
          size_t fixed_min = SIZE_MAX, automatic = 0;
          for (int pred = -1; pred <= 4; ++pred) {
            LDEncodeOptions o;
            o.layers = layers;
            o.coded_layers = coded;
            o.transmit = transmit;
            o.b_frames = b;
            o.pred = pred;
            o.lossless = lossless;
            const std::string what = "lossless " + std::to_string(lossless) + " LD_B " +
                                     std::to_string(b) + " LD_L " + std::to_string(layers) +
                                     " LD_l " + std::to_string(coded) + " auto " +
                                     std::to_string(transmit) + " pred " + std::to_string(pred);
            auto enc = encoder::encode_ld_segment(mesh, frames, s.in, o);
            ASSERT_TRUE(enc.ok()) << what << ": " << enc.status().message();
            // With one layer there is nothing to transmit: the decoder derives the base layer.
            EXPECT_EQ(enc->ld.layeredDecompositionIsEncoded, transmit && layers > 1 ? 1 : 0);
            EXPECT_EQ(enc->ld.numberOfEncodedLayers,
                      static_cast<uint32_t>(coded < 0 ? layers : coded));
            for (const syntax::LDFrame& f : enc->ld.frame)
              if (pred >= 0) {
                EXPECT_EQ(f.coordPredMode, pred);
                EXPECT_EQ(f.colorPredMode, pred);
              }
            const size_t bytes = check_segment(mesh, *enc, s, lossless, what);
            if (pred < 0)
              automatic = bytes;
            else
              fixed_min = std::min(fixed_min, bytes);
          }
          // The automatic choice also codes the segment with delta prediction and with the
          // mode it takes most throughout: here never worse than any fixed mode.
          EXPECT_LE(automatic, fixed_min) << "LD_B " << b << " LD_L " << layers << " LD_l " << coded
                                          << " lossless " << lossless;
        }
  }
}

TEST(LdEncoder, ChosenPatchesDecodeToTheEncodersValuesOnOneAndTwoThreads) {
  // A transmitted decomposition of the encoder's choosing (here: the vertices whose signal
  // strays least from their ring's mean removed first): the decoder rebuilds it from the
  // layer ids and modes, and decodes to the encoder's values; the same bytes on any threads.
  const StaticMesh mesh = icosphere(2);
  const int frames = 13;
  const size_t V = mesh.num_vertices();
  const Signals s = signals(mesh, frames, false);
  const std::vector<Vec3d>& x = s.v[0];
  const PatchCost cost = [&](int32_t v, const std::vector<int32_t>& ring) {
    double e = 0;
    for (size_t f = 0; f < static_cast<size_t>(frames); ++f)
      for (size_t c = 0; c < 3; ++c) {
        double m = 0;
        for (int32_t w : ring) m += x[f * V + static_cast<size_t>(w)][c];
        const double d = x[f * V + static_cast<size_t>(v)][c] - m / double(ring.size());
        e += d * d;
      }
    return e;
  };
  auto derived = derive_transmitted_decomposition(mesh, 3);
  ASSERT_TRUE(derived.ok());
  for (double fraction : {1.0, 0.5}) {
    std::vector<uint8_t> first;
    for (int threads : {1, 2}) {
      LDEncodeOptions o;
      o.layers = 3;
      o.transmit = true;
      o.patch_cost = cost;
      o.patch_fraction = fraction;
      o.threads = threads;
      const std::string what =
          "fraction " + std::to_string(fraction) + ", threads " + std::to_string(threads);
      auto enc = encoder::encode_ld_segment(mesh, frames, s.in, o);
      ASSERT_TRUE(enc.ok()) << what << ": " << enc.status().message();
      EXPECT_EQ(enc->ld.layeredDecompositionIsEncoded, 1);
      EXPECT_NE(enc->decomposition->vertexLayer, derived->vertexLayer) << what;
      check_segment(mesh, *enc, s, false, what);
      // The whole LD segment as written.
      syntax::LDSegment ld = enc->ld;
      syntax_rt::SyntaxSizer sizer(true);
      ASSERT_TRUE(syntax::visit(sizer, ld, true, true, true, frames, 0).ok());
      std::vector<uint8_t> bytes;
      syntax_rt::SyntaxWriter writer(bytes);
      ASSERT_TRUE(syntax::visit(writer, ld, true, true, true, frames, 0).ok());
      if (threads == 1)
        first = bytes;
      else
        EXPECT_EQ(bytes, first) << what;
    }
  }
}

TEST(LdEncoder, QuickChoiceDecodesAndIsNeverSmaller) {
  // Without the fixed-mode passes (the encoder's configuration search) the segment still
  // decodes to the encoder's values, and the full choice is never larger.
  const StaticMesh mesh = icosphere(2);
  const int frames = 13;
  for (bool lossless : {false, true}) {
    const Signals s = signals(mesh, frames, lossless);
    for (bool close_tail : {false, true}) {
      LDEncodeOptions o;
      o.layers = 3;
      o.lossless = lossless;
      o.close_tail = close_tail;
      auto full = encoder::encode_ld_segment(mesh, frames, s.in, o);
      o.fixed_mode_passes = false;
      auto quick = encoder::encode_ld_segment(mesh, frames, s.in, o);
      ASSERT_TRUE(full.ok() && quick.ok());
      const std::string what = std::string("quick, lossless ") + (lossless ? "1" : "0") +
                               ", tail " + (close_tail ? "closed" : "chain");
      const size_t q = check_segment(mesh, *quick, s, lossless, what);
      EXPECT_LE(check_segment(mesh, *full, s, lossless, what), q) << what;
    }
  }
}

TEST(LdEncoder, SameSegmentOnOneAndTwoThreads) {
  // Two threads code a frame's trial modes side by side (automatic choice), or write the
  // buffers beside the predictions (one mode): the segment must not change.
  const StaticMesh mesh = icosphere(2);
  const int frames = 11;
  for (bool all : {false, true}) {
    const Signals s = signals(mesh, frames, false, all);
    for (int pred : {-1, 0, 2, 3}) {
      LDEncodeOptions o;
      o.layers = 3;
      o.pred = pred;
      auto one = encoder::encode_ld_segment(mesh, frames, s.in, o);
      o.threads = 2;
      auto two = encoder::encode_ld_segment(mesh, frames, s.in, o);
      ASSERT_TRUE(one.ok() && two.ok());
      const std::string what = "pred " + std::to_string(pred) + (all ? ", every attribute" : "");
      ASSERT_EQ(one->ld.frame.size(), two->ld.frame.size()) << what;
      for (size_t j = 0; j < one->ld.frame.size(); ++j) {
        const syntax::LDFrame &a = one->ld.frame[j], &b = two->ld.frame[j];
        EXPECT_EQ(a.buffer, b.buffer) << what << ", frame " << j;
        EXPECT_EQ(a.coordPredMode, b.coordPredMode) << what;
        EXPECT_EQ(a.normalPredMode, b.normalPredMode) << what;
        EXPECT_EQ(a.colorPredMode, b.colorPredMode) << what;
      }
      EXPECT_EQ(one->coord.values, two->coord.values) << what;
      check_segment(mesh, *two, s, false, what);
    }
  }
}

TEST(LdEncoder, SizedOnlyGivesTheCodedSizes) {
  // The encoder's comparisons size the frame buffers without coding them: the same sizes,
  // modes and reconstruction as the coded segment.
  const StaticMesh mesh = icosphere(2);
  const int frames = 11;
  const Signals s = signals(mesh, frames, false);
  for (int pred : {-1, 3}) {
    LDEncodeOptions o;
    o.layers = 3;
    o.pred = pred;
    auto coded = encoder::encode_ld_segment(mesh, frames, s.in, o);
    o.sized_only = true;
    auto sized = encoder::encode_ld_segment(mesh, frames, s.in, o);
    ASSERT_TRUE(coded.ok() && sized.ok());
    ASSERT_EQ(coded->ld.frame.size(), sized->ld.frame.size());
    for (size_t j = 0; j < coded->ld.frame.size(); ++j) {
      const syntax::LDFrame &c = coded->ld.frame[j], &z = sized->ld.frame[j];
      EXPECT_EQ(c.buffer.size(), z.buffer.size()) << "frame " << j;
      EXPECT_EQ(c.bufSize, z.bufSize);
      EXPECT_EQ(c.coordPredMode, z.coordPredMode);
      EXPECT_EQ(c.normalPredMode, z.normalPredMode);
      EXPECT_EQ(c.colorPredMode, z.colorPredMode);
    }
    EXPECT_EQ(coded->coord.values, sized->coord.values);
    EXPECT_EQ(coded->normal.values, sized->normal.values);
  }
}

TEST(LdEncoder, AWindowOfWholeGroupsCodesThePrefixOfTheWholeSegment) {
  // The encoder's quick trials of long segments code the first 17 frames only: with up to 7
  // B frames a group, those frames are coded exactly as the whole segment's coding starts.
  const StaticMesh mesh = icosphere(2);
  const int frames = 40, window = 17;
  const Signals s = signals(mesh, frames, false, false);
  for (int b : {1, 3, 7}) {
    LDEncodeOptions o;
    o.layers = 3;
    o.b_frames = b;
    o.close_tail = true;
    o.fixed_mode_passes = false;
    auto whole = encoder::encode_ld_segment(mesh, frames, s.in, o);
    std::vector<Vec3d> first(s.v[0].begin(),
                             s.v[0].begin() + window * static_cast<ptrdiff_t>(mesh.num_vertices()));
    LDAttributeInput in[3] = {{&first, s.step[0]}, {}, {}};
    auto part = encoder::encode_ld_segment(mesh, window, in, o);
    ASSERT_TRUE(whole.ok() && part.ok());
    ASSERT_EQ(part->ld.frame.size(), static_cast<size_t>(window));
    for (size_t j = 0; j < part->ld.frame.size(); ++j) {
      const syntax::LDFrame &w = whole->ld.frame[j], &p = part->ld.frame[j];
      EXPECT_EQ(w.frameNumberOffsetDis, p.frameNumberOffsetDis) << "B " << b << ", frame " << j;
      EXPECT_EQ(w.frameType, p.frameType);
      EXPECT_EQ(w.buffer, p.buffer) << "B " << b << ", frame " << j;
    }
  }
}

TEST(LdEncoder, PeriodicIAndReusedDecomposition) {
  const StaticMesh mesh = icosphere(2);
  const int frames = 17;
  const Signals s = signals(mesh, frames, false);
  LDEncodeOptions o;
  o.layers = 3;
  o.transmit = true;
  o.periodic_i = 1;
  o.b_frames = 1;
  auto first = encoder::encode_ld_segment(mesh, frames, s.in, o);
  ASSERT_TRUE(first.ok()) << first.status().message();
  check_segment(mesh, *first, s, false, "periodic I");
  int i_frames = 0;
  for (const syntax::LDFrame& f : first->ld.frame) i_frames += f.frameType == 0;
  EXPECT_EQ(i_frames, 5);  // displays 0, 4, 8, 12, 16
  o.reuse_previous = true;
  o.coded_layers = 2;
  auto second = encoder::encode_ld_segment(mesh, frames, s.in, o, first->decomposition);
  ASSERT_TRUE(second.ok()) << second.status().message();
  EXPECT_EQ(second->ld.newLayeredDecompositionNeeded, 0);
  EXPECT_EQ(second->decomposition, first->decomposition);
  check_segment(mesh, *second, s, false, "reused", first->decomposition);
  EXPECT_FALSE(encoder::encode_ld_segment(mesh, frames, s.in, o).ok());  // nothing to reuse
}

TEST(LdEncoder, RejectsWhatCannotBeCoded) {
  const StaticMesh mesh = icosphere(1);
  Signals s = signals(mesh, 5, false);
  LDEncodeOptions o;
  o.layers = 17;
  EXPECT_FALSE(encoder::encode_ld_segment(mesh, 5, s.in, o).ok());
  o.layers = 2;
  o.coded_layers = 3;
  EXPECT_FALSE(encoder::encode_ld_segment(mesh, 5, s.in, o).ok());
  o.coded_layers = -1;
  EXPECT_FALSE(encoder::encode_ld_segment(mesh, 6, s.in, o).ok());  // wrong value count
  o.lossless = true;                                                // values not integers
  EXPECT_FALSE(encoder::encode_ld_segment(mesh, 5, s.in, o).ok());
  o.lossless = false;
  s.in[0].step = 1e-12;  // residuals beyond a Vx3 block
  EXPECT_FALSE(encoder::encode_ld_segment(mesh, 5, s.in, o).ok());
  s.in[0].step = 0;
  EXPECT_FALSE(encoder::encode_ld_segment(mesh, 5, s.in, o).ok());
}

// A whole stream of two colour-animated LD segments (the second keeps the decomposition),
// through the writer and the complete decoder: the decoded colours are the encoder's
// reconstruction plus the static colours, in float, exactly.
TEST(LdEncoder, WholeStreamThroughTheDecoder) {
  StaticMesh mesh = icosphere(2);
  for (const Vec3f& p : mesh.coords) mesh.colors.push_back({0.5f + 0.4f * p[0], 0.5f, 0.5f});
  const int frames = 10;
  std::vector<Vec3d> colours = smooth_signal(mesh, frames, 0.1, 2, false);
  LDAttributeInput in[3] = {{}, {}, {&colours, 1.0 / 128}};
  Stream stream;
  std::vector<LDEncoded> encoded;
  SharedDecomposition previous;
  for (int seg = 0; seg < 2; ++seg) {
    LDEncodeOptions o;
    o.layers = 3;
    o.coded_layers = seg == 0 ? -1 : 2;
    o.reuse_previous = seg == 1;
    auto enc = encoder::encode_ld_segment(mesh, frames, in, o, previous);
    ASSERT_TRUE(enc.ok()) << enc.status().message();
    previous = enc->decomposition;
    syntax::AnimationSegment a;
    a.isColorAnimated = 1;
    a.transformType = 2;
    a.numberOfFrames = static_cast<uint32_t>(frames + 1);
    for (int f = 1; f <= frames; ++f) a.timeFrame.push_back(static_cast<uint32_t>(40 * f));
    a.LD = enc->ld;
    stream.segments.push_back(std::move(a));
    encoded.push_back(std::move(*enc));
  }
  ASSERT_TRUE(finalize_sizes(stream).ok());
  std::vector<uint8_t> bytes;
  ASSERT_TRUE(write_stream(stream, bytes).ok());
  decoder::AnimationCollector out;
  out.mesh = &mesh;
  auto report = decoder::decode_stream(bytes.data(), bytes.size(), mesh, {}, out);
  ASSERT_TRUE(report.ok()) << report.status().message();
  const size_t V = mesh.num_vertices();
  ASSERT_EQ(out.colors.size(), 2 * static_cast<size_t>(frames) * V * 3);
  size_t mismatches = 0;
  for (size_t seg = 0; seg < 2; ++seg)
    for (size_t k = 0; k < static_cast<size_t>(frames); ++k)
      for (size_t v = 0; v < V; ++v)
        for (size_t c = 0; c < 3; ++c) {
          const float expected =
              static_cast<float>(encoded[seg].color.at(static_cast<int>(k), v)[c]) +
              mesh.colors[v][c];
          mismatches +=
              out.colors[((seg * static_cast<size_t>(frames) + k) * V + v) * 3 + c] != expected;
        }
  EXPECT_EQ(mismatches, 0u);
}

// The dance mesh of the reference streams (1502 vertices) with a synthetic motion: every mode,
// one and three layers; the coded bytes per mode are printed.
TEST(LdEncoder, DanceMeshEveryMode) {
  if (test::shared_dir().empty()) GTEST_SKIP() << "no shared material";
  auto mesh =
      read_static_mesh(test::shared_dir() + "/conformance/streams/dance_t2_L1_p1.static.wrl");
  ASSERT_TRUE(mesh.ok()) << mesh.status().message();
  const int frames = 10;
  // A motion of the mesh's size: a travelling wave over the body, 2% of the extent.
  float lo = mesh->coords[0][1], hi = lo;
  for (const Vec3f& p : mesh->coords) lo = std::min(lo, p[1]), hi = std::max(hi, p[1]);
  const double extent = hi - lo;
  std::vector<Vec3d> coords;
  for (int f = 0; f < frames; ++f)
    for (const Vec3f& p : mesh->coords) {
      const double u = (p[1] - lo) / extent, t = 0.4 * f;
      coords.push_back({0.02 * extent * std::sin(6 * u + t), 0.01 * extent * std::cos(4 * u - t),
                        0.015 * extent * std::sin(3 * u + 2 * t + p[0] / extent)});
    }
  Signals s;
  s.v[0] = coords;
  s.step[0] = 2173.05 / 1024;  // bounding-box diagonal / 2^qCoord, qCoord 10
  s.in[0] = {&s.v[0], s.step[0]};
  for (int layers : {1, 3}) {
    std::string line = "dance, LD_L " + std::to_string(layers) + ", LD bytes per LD_Pred:";
    size_t fixed_min = SIZE_MAX, automatic = 0;
    for (int pred = -1; pred <= 4; ++pred) {
      LDEncodeOptions o;
      o.layers = layers;
      o.pred = pred;
      auto enc = encoder::encode_ld_segment(*mesh, frames, s.in, o);
      ASSERT_TRUE(enc.ok()) << enc.status().message();
      const size_t bytes =
          check_segment(*mesh, *enc, s, false, "dance pred " + std::to_string(pred));
      line += " " + (pred < 0 ? std::string("auto") : std::to_string(pred)) + "=" +
              std::to_string(bytes);
      if (pred < 0)
        automatic = bytes;
      else
        fixed_min = std::min(fixed_min, bytes);
    }
    EXPECT_LE(automatic, fixed_min);
    std::printf("%s\n", line.c_str());
  }
}

}  // namespace
}  // namespace famc
