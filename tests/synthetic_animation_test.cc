// The synthetic animations of the encoder's regression suite: deterministic, valid (faces in
// range, manifold, outward, closed shapes without boundary, open ones with), moving, with unit
// normals and colours in [0, 1] when asked for, and unchanged through VRML text; and the
// encoder's streams of them do not depend on the thread count.

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "codec/encoder/encoder.h"
#include "codec/encoder/named_options.h"
#include "codec/mesh/animation_io.h"
#include "codec/mesh/mesh_io.h"
#include "codec/mesh/synthetic_animation.h"

namespace famc {
namespace {

Animation make(const std::string& shape, size_t frames, bool normals, bool colors) {
  SyntheticOptions o;
  o.frames = frames;
  o.normals = normals;
  o.colors = colors;
  auto a = synthetic_animation(shape, o);
  EXPECT_TRUE(a.ok()) << shape << ": " << a.status().message();
  return a.ok() ? *a : Animation{};
}

// Six times the enclosed volume: positive when the faces wind counter-clockwise seen from
// outside.
double signed_volume6(const std::vector<Vec3f>& p, const std::vector<Face>& faces) {
  double v = 0;
  for (const Face& f : faces) {
    const Vec3f &a = p[static_cast<size_t>(f[0])], &b = p[static_cast<size_t>(f[1])],
                &c = p[static_cast<size_t>(f[2])];
    v += double(a[0]) * (double(b[1]) * c[2] - double(b[2]) * c[1]) -
         double(a[1]) * (double(b[0]) * c[2] - double(b[2]) * c[0]) +
         double(a[2]) * (double(b[0]) * c[1] - double(b[1]) * c[0]);
  }
  return v;
}

TEST(SyntheticAnimation, EveryShapeIsValid) {
  ASSERT_EQ(synthetic_shapes().size(), 8u);
  for (const SyntheticShape& s : synthetic_shapes()) {
    SCOPED_TRACE(s.name);
    const Animation a = make(s.name, 9, true, true);
    EXPECT_TRUE(validate_animation(a).ok()) << validate_animation(a).message();
    EXPECT_TRUE(validate_static_mesh(a.mesh).ok()) << validate_static_mesh(a.mesh).message();
    const size_t V = a.vertices();
    EXPECT_GE(V, 50u);
    EXPECT_LE(V, 100u);  // small: the suite's text files stay small
    EXPECT_EQ(a.frames, 9u);
    EXPECT_EQ(a.coords.size(), 9 * V * 3);
    // Frame 0 is the static mesh.
    for (size_t v = 0; v < V; ++v)
      for (size_t c = 0; c < 3; ++c) EXPECT_EQ(a.coords[3 * v + c], a.mesh.coords[v][c]);

    // Faces: in range, three distinct vertices, each edge used once or twice, the same way
    // round at most once (consistent winding).
    std::map<std::pair<int32_t, int32_t>, int> directed;
    for (const Face& f : a.mesh.faces) {
      for (int32_t v : f) {
        EXPECT_GE(v, 0);
        EXPECT_LT(v, static_cast<int32_t>(V));
      }
      EXPECT_TRUE(f[0] != f[1] && f[1] != f[2] && f[0] != f[2]);
      for (size_t k = 0; k < 3; ++k) ++directed[{f[k], f[(k + 1) % 3]}];
    }
    for (const auto& [edge, uses] : directed)
      EXPECT_EQ(uses, 1) << edge.first << "-" << edge.second;
    std::set<int32_t> used;
    for (const Face& f : a.mesh.faces) used.insert(f.begin(), f.end());
    EXPECT_EQ(used.size(), V) << "every vertex is in a face";
    if (s.closed) {
      EXPECT_EQ(boundary_edge_count(a.mesh.faces), 0u);
      EXPECT_GT(signed_volume6(a.mesh.coords, a.mesh.faces), 0) << "faces wind outwards";
    } else {
      EXPECT_GT(boundary_edge_count(a.mesh.faces), 0u);
    }
    // Outwards, seen from the normals: away from the middle of the closed shapes and the
    // twisting cylinder's axis, up for the flag (which starts in the z = 0 plane).
    Vec3f centre = {0, 0, 0};
    for (const Vec3f& p : a.mesh.coords)
      for (size_t c = 0; c < 3; ++c) centre[c] += p[c] / static_cast<float>(V);
    size_t outwards = 0;
    for (size_t v = 0; v < V; ++v) {
      Vec3f d = {a.mesh.coords[v][0] - centre[0], a.mesh.coords[v][1] - centre[1],
                 a.mesh.coords[v][2] - centre[2]};
      if (std::string(s.name) == "twist") d[1] = 0;
      // The sheets start in the z = 0 plane, facing +z.
      for (const char* sheet : {"flag", "cloth", "waves"})
        if (std::string(s.name) == sheet) d = {0, 0, 1};
      const Vec3f& n = a.mesh.normals[v];
      outwards += n[0] * d[0] + n[1] * d[1] + n[2] * d[2] > 0;
    }
    EXPECT_GT(outwards, V * 3 / 4);

    // It moves (the motion is periodic: to the middle frame), and no vertex jumps.
    double moved = 0;
    for (size_t i = 0; i < V * 3; ++i)
      moved = std::max(moved, double(std::fabs(a.coords[4 * V * 3 + i] - a.coords[i])));
    EXPECT_GT(moved, 0.05);
    EXPECT_LT(moved, 2.0);

    // One unit normal and one colour a vertex, every frame.
    ASSERT_EQ(a.mesh.normals.size(), V);
    ASSERT_EQ(a.mesh.colors.size(), V);
    ASSERT_EQ(a.normals.size(), a.coords.size());
    ASSERT_EQ(a.colors.size(), a.coords.size());
    for (size_t i = 0; i < a.normals.size(); i += 3) {
      const double len = std::sqrt(double(a.normals[i]) * a.normals[i] +
                                   double(a.normals[i + 1]) * a.normals[i + 1] +
                                   double(a.normals[i + 2]) * a.normals[i + 2]);
      EXPECT_NEAR(len, 1.0, 1e-5);
    }
    for (float c : a.colors) {
      EXPECT_GE(c, 0.0f);
      EXPECT_LE(c, 1.0f);
    }
    const std::vector<float> first(a.normals.begin(), a.normals.begin() + V * 3),
        middle(a.normals.begin() + 4 * V * 3, a.normals.begin() + 5 * V * 3);
    EXPECT_NE(first, middle) << "the normals are animated";
  }
}

TEST(SyntheticAnimation, IsDeterministicAndSurvivesVrmlText) {
  for (const SyntheticShape& s : synthetic_shapes()) {
    SCOPED_TRACE(s.name);
    const Animation a = make(s.name, 10, true, true), b = make(s.name, 10, true, true);
    EXPECT_EQ(a.coords, b.coords);
    EXPECT_EQ(a.normals, b.normals);
    EXPECT_EQ(a.colors, b.colors);
    EXPECT_EQ(a.mesh.faces, b.mesh.faces);
    auto text = encode_animation(AnimationFormat::kVrml, a);
    auto again = encode_animation(AnimationFormat::kVrml, b);
    ASSERT_TRUE(text.ok() && again.ok());
    EXPECT_EQ(*text, *again);
    auto read =
        parse_animation(AnimationFormat::kVrml, text->data(), text->size(), "synthetic", nullptr);
    ASSERT_TRUE(read.ok()) << read.status().message();
    EXPECT_EQ(read->coords, a.coords);
    EXPECT_EQ(read->normals, a.normals);
    EXPECT_EQ(read->colors, a.colors);
    EXPECT_EQ(read->mesh.faces, a.mesh.faces);
    EXPECT_EQ(read->frames, a.frames);

    // The plain variant has the same coordinates and no attribute.
    const Animation plain = make(s.name, 10, false, false);
    EXPECT_EQ(plain.coords, a.coords);
    EXPECT_TRUE(plain.normals.empty() && plain.mesh.normals.empty());
    EXPECT_TRUE(plain.colors.empty() && plain.mesh.colors.empty());
  }
}

TEST(SyntheticAnimation, VerticesScaleTheGrid) {
  for (const SyntheticShape& s : synthetic_shapes()) {
    SCOPED_TRACE(s.name);
    SyntheticOptions o;
    o.frames = 3;
    o.vertices = 3000;
    auto a = synthetic_animation(s.name, o);
    ASSERT_TRUE(a.ok()) << a.status().message();
    EXPECT_TRUE(validate_static_mesh(a->mesh).ok()) << validate_static_mesh(a->mesh).message();
    EXPECT_NEAR(double(a->vertices()), 3000.0, 150.0);
    EXPECT_EQ(boundary_edge_count(a->mesh.faces) == 0, s.closed);
    std::set<int32_t> used;
    for (const Face& f : a->mesh.faces) used.insert(f.begin(), f.end());
    EXPECT_EQ(used.size(), a->vertices());
    // The same motion, sampled finer: the bounding box hardly changes.
    const Animation small = make(s.name, 3, false, false);
    const double d0 = std::fabs(double(small.mesh.coords.back()[0] - small.mesh.coords[0][0]));
    const double d1 = std::fabs(double(a->mesh.coords.back()[0] - a->mesh.coords[0][0]));
    EXPECT_NEAR(d0, d1, 0.35 * std::max(d0, 1.0));
  }
  SyntheticOptions o;
  o.vertices = 10;  // fewer than the default grid
  EXPECT_FALSE(synthetic_animation("tube", o).ok());
  o.vertices = kMaxSyntheticVertices;
  o.frames = 1000;  // too many values
  EXPECT_FALSE(synthetic_animation("tube", o).ok());
}

TEST(SyntheticAnimation, RejectsUnknownShapesAndTooFewFrames) {
  SyntheticOptions o;
  auto bad = synthetic_animation("cube", o);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(bad.status().message().find("blob, flag, tube, twist, cloth, waves, jelly, noise"),
            std::string::npos);
  o.frames = 1;
  EXPECT_FALSE(synthetic_animation("blob", o).ok());
}

TEST(SyntheticAnimation, EncoderOutputDoesNotDependOnTheThreadCount) {
  const std::vector<std::vector<std::pair<std::string, std::string>>> option_sets = {
      {{"transform", "lift"}, {"segment-size", "4"}},
      {{"transform", "dct"}, {"clusters", "3"}, {"snr-layers", "2"}, {"snr-coded-layers", "2"}},
      {{"transform", "ld"}, {"ld-layers", "3"}, {"segment-size", "5"}},
      {{"transform", "lift+ld"}, {"ld-layers", "1"}},
      {{"transform", "dct"}, {"max-error", "0.5%"}},
      {{"transform", "dct+ld"}, {"clusters", "2"}},
  };
  for (const char* shape : {"flag", "tube"}) {
    const Animation a = make(shape, 10, true, true);
    for (const auto& named : option_sets) {
      SCOPED_TRACE(std::string(shape) + " " + named[0].second);
      std::vector<std::vector<uint8_t>> streams;
      for (int threads : {1, 2, 1}) {
        encoder::EncodeOptions o;
        auto parsed = encoder::apply_named_options(named, o);
        ASSERT_TRUE(parsed.ok()) << parsed.status().message();
        encoder::resolve_relative_error(*parsed, a.mesh.coords, o);
        o.threads = threads;
        auto r = encoder::encode_animation(a, o);
        ASSERT_TRUE(r.ok()) << r.status().message();
        streams.push_back(r->stream);
      }
      EXPECT_EQ(streams[0], streams[1]);
      EXPECT_EQ(streams[0], streams[2]);
    }
  }
}

TEST(EncoderNamedOptions, MapToTheEncodeOptions) {
  encoder::EncodeOptions o;
  auto r = encoder::apply_named_options({{"transform", "dct+ld"},
                                         {"segment-size", "8"},
                                         {"clusters", "4"},
                                         {"ld-layers", "3"},
                                         {"ld-auto", "1"},
                                         {"ld-pred", "auto"},
                                         {"snr-layers", "2"},
                                         {"max-error", "2%"}},
                                        o);
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_EQ(o.transform, 4);
  EXPECT_EQ(o.segment_size, 8);
  EXPECT_EQ(o.clusters, 4);
  EXPECT_EQ(o.ld_layers, 3);
  EXPECT_TRUE(o.ld_auto);
  EXPECT_EQ(o.ld_pred, -1);
  EXPECT_EQ(o.snr_layers, 2);
  EXPECT_TRUE(r->relative_max_error);
  encoder::resolve_relative_error(*r, {{0, 0, 0}, {3, 4, 0}}, o);
  EXPECT_DOUBLE_EQ(o.max_error, 0.1);  // 2% of a diagonal of 5

  encoder::EncodeOptions p;
  auto bad = encoder::apply_named_options({{"segment-size", "x"}}, p, "--");
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.status().message(), "--segment-size takes an integer in [1, 1048576]");
  bad = encoder::apply_named_options({{"sizeAnimSeg", "8"}}, p);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("unknown encoder option 'sizeAnimSeg'"), std::string::npos);
  bad = encoder::apply_named_options({{"max-error", "0.1"}, {"target-bpvf", "3"}}, p);
  EXPECT_FALSE(bad.ok());
  EXPECT_TRUE(encoder::is_named_option("ref-args"));
  EXPECT_FALSE(encoder::is_named_option("static-format"));  // a file of the command line only
}

}  // namespace
}  // namespace famc
