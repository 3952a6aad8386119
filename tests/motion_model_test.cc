// The encoder's motion model: motion-based segmentation, per-cluster affine fits, cluster
// adjacency and animation weights, on a synthetic bending tube and on the chicken sequence.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <numeric>

#include "codec/decoder/global_motion.h"
#include "codec/decoder/skinning_model.h"
#include "codec/encoder/animation_weights.h"
#include "codec/encoder/motion_segmentation.h"
#include "codec/entropy/weights_coder.h"
#include "codec/mesh/mesh_io.h"
#include "tests/test_util.h"

namespace famc {
namespace {

using encoder::AffineFit;

// A segment as the encoder sees it: x0c and the targets y_f = x_f - g_f, f = 1..F.
struct Segment {
  std::vector<Vec3f> x0c;
  std::vector<float> y;  // F x V x 3
  std::vector<Face> faces;
  int frames = 0;
};

// frames[0] is frame 0 (the static mesh), then F frames.
Segment make_segment(const std::vector<std::vector<Vec3f>>& frames, std::vector<Face> faces) {
  Segment s;
  s.x0c = decoder::centred(frames[0], decoder::barycentre(frames[0]));
  s.frames = static_cast<int>(frames.size()) - 1;
  s.faces = std::move(faces);
  for (size_t f = 1; f < frames.size(); ++f) {
    const Vec3f g = decoder::barycentre(frames[f]);
    for (const Vec3f& p : frames[f])
      for (int c = 0; c < 3; ++c) s.y.push_back(p[c] - g[c]);
  }
  return s;
}

// Rigid motion as 3x4 rows, double.
using Rigid = std::array<double, 12>;

Rigid compose(const Rigid& a, const Rigid& b) {  // a * b
  Rigid r{};
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 4; ++j) {
      double s = j == 3 ? a[4 * i + 3] : 0.0;
      for (int k = 0; k < 3; ++k) s += a[4 * i + k] * b[4 * k + j];
      r[4 * i + j] = s;
    }
  }
  return r;
}

// Rotation by `angle` about the axis through `centre` along unit `axis`.
Rigid rotation(const std::array<double, 3>& centre, std::array<double, 3> axis, double angle) {
  const double n = std::sqrt(axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]);
  for (double& a : axis) a /= n;
  const double c = std::cos(angle), s = std::sin(angle), t = 1.0 - c;
  const double x = axis[0], y = axis[1], z = axis[2];
  const double r[9] = {t * x * x + c,     t * x * y - s * z, t * x * z + s * y,
                       t * x * y + s * z, t * y * y + c,     t * y * z - s * x,
                       t * x * z - s * y, t * y * z + s * x, t * z * z + c};
  Rigid out{};
  for (int i = 0; i < 3; ++i) {
    double tr = centre[static_cast<size_t>(i)];
    for (int k = 0; k < 3; ++k) {
      out[4 * i + k] = r[3 * i + k];
      tr -= r[3 * i + k] * centre[static_cast<size_t>(k)];
    }
    out[4 * i + 3] = tr;
  }
  return out;
}

std::array<double, 3> transform_point(const Rigid& m, const Vec3f& p) {
  std::array<double, 3> q{};
  for (int i = 0; i < 3; ++i)
    q[static_cast<size_t>(i)] =
        m[4 * i] * p[0] + m[4 * i + 1] * p[1] + m[4 * i + 2] * p[2] + m[4 * i + 3];
  return q;
}

// A tube along x from 0 to 3 made of three bones, [0,1), [1,2), [2,3), bent at x = 1 and
// x = 2. `blend` > 0 skins the vertices within that distance of a joint linearly between the
// two bones (a soft joint); 0 keeps every bone rigid.
struct Tube {
  std::vector<std::vector<Vec3f>> frames;
  std::vector<Face> faces;
  std::vector<int32_t> bone;  // ground truth, by rest position
};

Tube make_tube(int frame_count, double blend) {
  constexpr int kRings = 90, kAround = 12;
  constexpr double kRadius = 0.25;
  Tube t;
  std::vector<Vec3f> rest;
  for (int i = 0; i < kRings; ++i) {
    const double x = (i + 0.5) * 3.0 / kRings;
    for (int j = 0; j < kAround; ++j) {
      const double a = 2.0 * 3.14159265358979323846 * j / kAround;
      rest.push_back({static_cast<float>(x), static_cast<float>(kRadius * std::cos(a)),
                      static_cast<float>(kRadius * std::sin(a))});
      t.bone.push_back(std::min(2, static_cast<int>(x)));
    }
  }
  for (int i = 0; i + 1 < kRings; ++i)
    for (int j = 0; j < kAround; ++j) {
      const int a = i * kAround + j, b = i * kAround + (j + 1) % kAround;
      const int c = a + kAround, d = b + kAround;
      t.faces.push_back({a, b, d});
      t.faces.push_back({a, d, c});
    }
  t.frames.push_back(rest);
  for (int f = 1; f <= frame_count; ++f) {
    const double s = static_cast<double>(f) / frame_count;
    // The root moves and turns a little; the joints bend about different axes.
    Rigid root = rotation({0.0, 0.0, 0.0}, {0.2, 1.0, 0.1}, 0.3 * std::sin(2.0 * s));
    root[3] += 0.4 * s;
    root[7] -= 0.2 * s * s;
    const Rigid b1 =
        compose(root, rotation({1.0, 0.0, 0.0}, {0.0, 0.0, 1.0}, 0.9 * std::sin(3.0 * s)));
    const Rigid b2 =
        compose(b1, rotation({2.0, 0.0, 0.0}, {0.0, 1.0, 0.3}, -1.1 * std::sin(2.5 * s + 0.3)));
    const Rigid bones[3] = {root, b1, b2};
    std::vector<Vec3f> frame;
    for (size_t v = 0; v < rest.size(); ++v) {
      const double x = rest[v][0];
      int lo = t.bone[v], hi = t.bone[v];
      double w = 0.0;  // weight of `hi`
      if (blend > 0.0) {
        for (int joint = 1; joint <= 2; ++joint)
          if (std::fabs(x - joint) < blend) {
            lo = joint - 1;
            hi = joint;
            w = 0.5 + 0.5 * (x - joint) / blend;
          }
      }
      const std::array<double, 3> p = transform_point(bones[lo], rest[v]),
                                  q = transform_point(bones[hi], rest[v]);
      frame.push_back({static_cast<float>((1.0 - w) * p[0] + w * q[0]),
                       static_cast<float>((1.0 - w) * p[1] + w * q[1]),
                       static_cast<float>((1.0 - w) * p[2] + w * q[2])});
    }
    t.frames.push_back(std::move(frame));
  }
  return t;
}

// Share of vertices whose label matches `truth` under the best one-to-one relabelling.
double agreement(const std::vector<int32_t>& labels, const std::vector<int32_t>& truth, int k) {
  std::vector<int> perm(static_cast<size_t>(k));
  std::iota(perm.begin(), perm.end(), 0);
  size_t best = 0;
  do {
    size_t same = 0;
    for (size_t v = 0; v < labels.size(); ++v)
      if (perm[static_cast<size_t>(labels[v])] == truth[v]) ++same;
    best = std::max(best, same);
  } while (std::next_permutation(perm.begin(), perm.end()));
  return static_cast<double>(best) / static_cast<double>(labels.size());
}

double energy(const Segment& s, const std::vector<int32_t>& labels, int k) {
  auto fits = encoder::fit_cluster_affines(s.x0c, s.y.data(), s.frames, labels, k);
  EXPECT_TRUE(fits.ok()) << fits.status().message();
  return encoder::motion_residual_energy(s.x0c, s.y.data(), s.frames, labels, k, *fits);
}

// The decoded transforms the encoder would have, without quantisation of the control
// points: the fits' control points in float, through the decoder's transforms_from_points.
decoder::SkinningModel decoded_model(const Segment& s, const std::vector<int32_t>& labels, int k) {
  auto fits = encoder::fit_cluster_affines(s.x0c, s.y.data(), s.frames, labels, k);
  EXPECT_TRUE(fits.ok());
  auto rest = decoder::cluster_rest(s.x0c, labels, k);
  EXPECT_TRUE(rest.ok());
  decoder::SkinningModel model(labels, k, s.frames);
  for (int f = 1; f <= s.frames; ++f) {
    std::vector<float> points;
    for (int c = 0; c < k; ++c) {
      const decoder::ClusterRest& r = (*rest)[static_cast<size_t>(c)];
      const Vec3f cp[4] = {r.c0,
                           {r.c0[0] + r.dx, r.c0[1], r.c0[2]},
                           {r.c0[0], r.c0[1] + r.dy, r.c0[2]},
                           {r.c0[0], r.c0[1], r.c0[2] + r.dz}};
      const double* m = (*fits)[static_cast<size_t>((f - 1) * k + c)].m;
      for (const Vec3f& p : cp)
        for (int row = 0; row < 3; ++row)
          points.push_back(static_cast<float>(m[4 * row] * p[0] + m[4 * row + 1] * p[1] +
                                              m[4 * row + 2] * p[2] + m[4 * row + 3]));
    }
    model.set_transforms(f, decoder::transforms_from_points(points.data(), *rest));
  }
  return model;
}

TEST(MotionSegmentation, RecoversRigidBones) {
  const Tube tube = make_tube(24, 0.0);
  const Segment s = make_segment(tube.frames, tube.faces);
  auto labels = encoder::segment_by_motion(s.x0c, s.y.data(), s.frames, s.faces, 3);
  ASSERT_TRUE(labels.ok()) << labels.status().message();
  EXPECT_GT(agreement(*labels, tube.bone, 3), 0.95);

  // The fits of the true bones reproduce them to float precision.
  auto fits = encoder::fit_cluster_affines(s.x0c, s.y.data(), s.frames, tube.bone, 3);
  ASSERT_TRUE(fits.ok());
  const size_t V = s.x0c.size();
  double worst = 0.0;
  for (int f = 0; f < s.frames; ++f)
    for (size_t v = 0; v < V; ++v) {
      const double* m = (*fits)[static_cast<size_t>(f * 3 + tube.bone[v])].m;
      for (int r = 0; r < 3; ++r) {
        const double p = m[4 * r] * s.x0c[v][0] + m[4 * r + 1] * s.x0c[v][1] +
                         m[4 * r + 2] * s.x0c[v][2] + m[4 * r + 3];
        worst = std::max(worst, std::fabs(p - s.y[(static_cast<size_t>(f) * V + v) * 3 + r]));
      }
    }
  EXPECT_LT(worst, 2e-6);
  EXPECT_LT(energy(s, *labels, 3), 1e-3 * energy(s, std::vector<int32_t>(V, 0), 1));
}

TEST(MotionSegmentation, Deterministic) {
  const Tube tube = make_tube(16, 0.15);
  const Segment s = make_segment(tube.frames, tube.faces);
  auto a = encoder::segment_by_motion(s.x0c, s.y.data(), s.frames, s.faces, 5);
  auto b = encoder::segment_by_motion(s.x0c, s.y.data(), s.frames, s.faces, 5);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(*a, *b);
  std::vector<size_t> count(5, 0);
  for (int32_t l : *a) {
    ASSERT_GE(l, 0);
    ASSERT_LT(l, 5);
    ++count[static_cast<size_t>(l)];
  }
  for (size_t c : count) EXPECT_GT(c, 0u);
}

// choose_cluster_count's final segmentation goes on from its shorter trial of the count
// chosen, its trials of K and 2K side by side, and a memo shares it: the labels are those of
// segment_by_motion from scratch on one thread, on one thread or two, through a memo or not.
TEST(ClusterCount, ChosenLabelsAreTheFullSegmentation) {
  for (double noise : {0.0, 0.15}) {
    const Tube tube = make_tube(24, noise);
    const Segment s = make_segment(tube.frames, tube.faces);
    for (int threads : {1, 2}) {
      encoder::SegmentationMemo memo;
      for (encoder::SegmentationMemo* m :
           {static_cast<encoder::SegmentationMemo*>(nullptr), &memo}) {
        encoder::ClusterCountOptions o;
        o.threads = threads;
        o.segmentation.threads = threads;  // its per-vertex and per-frame steps split too
        o.memo = m;
        auto choice = encoder::choose_cluster_count(s.x0c, s.y.data(), s.frames, s.faces, o);
        ASSERT_TRUE(choice.ok()) << choice.status().message();
        ASSERT_GT(choice->clusters, 1);
        auto scratch =
            encoder::segment_by_motion(s.x0c, s.y.data(), s.frames, s.faces, choice->clusters);
        ASSERT_TRUE(scratch.ok());
        EXPECT_EQ(choice->labels, *scratch) << "noise " << noise << " threads " << threads;
        auto again = memo.segment(s.x0c, s.y.data(), s.frames, s.faces, choice->clusters);
        ASSERT_TRUE(again.ok());
        EXPECT_EQ(*again, *scratch);
      }
    }
  }
}

TEST(MotionSegmentation, EveryClusterNonEmptyAndErrors) {
  const Tube tube = make_tube(4, 0.0);
  const Segment s = make_segment(tube.frames, tube.faces);
  // More clusters than rigid parts: still all non-empty.
  auto labels = encoder::segment_by_motion(s.x0c, s.y.data(), s.frames, s.faces, 40);
  ASSERT_TRUE(labels.ok());
  std::vector<size_t> count(40, 0);
  for (int32_t l : *labels) ++count[static_cast<size_t>(l)];
  for (size_t c : count) EXPECT_GT(c, 0u);
  EXPECT_FALSE(encoder::segment_by_motion(s.x0c, s.y.data(), s.frames, s.faces, 0).ok());
  EXPECT_FALSE(encoder::segment_by_motion(s.x0c, s.y.data(), 0, s.faces, 2).ok());
  EXPECT_FALSE(encoder::segment_by_motion(s.x0c, s.y.data(), s.frames, s.faces,
                                          static_cast<int>(s.x0c.size()) + 1)
                   .ok());
  std::vector<int32_t> bad(s.x0c.size(), 0);
  EXPECT_FALSE(encoder::fit_cluster_affines(s.x0c, s.y.data(), s.frames, bad, 2).ok());  // empty
  bad[0] = 7;
  EXPECT_FALSE(encoder::fit_cluster_affines(s.x0c, s.y.data(), s.frames, bad, 2).ok());
}

TEST(MotionSegmentation, DegenerateClustersStayFinite) {
  // A flat cluster (one ring) and single vertices: the regularised fit keeps the identity
  // along the missing directions and still reproduces the members.
  const Tube tube = make_tube(3, 0.0);
  const Segment s = make_segment(tube.frames, tube.faces);
  std::vector<int32_t> labels(s.x0c.size(), 0);
  for (size_t v = 0; v < 12; ++v) labels[v] = 1;  // the first ring: planar
  labels[500] = 2;                                // a single vertex
  auto fits = encoder::fit_cluster_affines(s.x0c, s.y.data(), s.frames, labels, 3);
  ASSERT_TRUE(fits.ok());
  for (const AffineFit& a : *fits)
    for (double m : a.m) EXPECT_TRUE(std::isfinite(m));
  std::vector<double> e;
  encoder::motion_residual_energy(s.x0c, s.y.data(), s.frames, labels, 3, *fits, &e);
  for (size_t v = 0; v < 12; ++v) EXPECT_LT(e[v], 1e-10);
  EXPECT_LT(e[500], 1e-10);
}

TEST(ClusterAdjacency, SelfThenEdgeNeighbours) {
  const Tube tube = make_tube(1, 0.0);
  auto adj = encoder::cluster_adjacency(tube.faces, tube.bone, 3);
  ASSERT_TRUE(adj.ok());
  EXPECT_EQ((*adj)[0], (std::vector<int32_t>{0, 1}));
  EXPECT_EQ((*adj)[1], (std::vector<int32_t>{1, 0, 2}));
  EXPECT_EQ((*adj)[2], (std::vector<int32_t>{2, 1}));
  EXPECT_FALSE(encoder::cluster_adjacency(tube.faces, tube.bone, 2).ok());
}

// The decoder's dequantisation (segment_decoder.cc) of decoded weights.
std::vector<float> decoder_weights(const cabac::DecodedWeights& w,
                                   const std::vector<int32_t>& labels, int k, int nbits, float minw,
                                   float maxw) {
  decoder::SkinningModel model(labels, k, 1);
  const float range = maxw - minw;
  const float step = range != 0.0f ? static_cast<float>(1u << (nbits - 1)) / range : 1.0f;
  size_t pos = 0;
  for (size_t v = 0; v < labels.size(); ++v) {
    if (!w.filter[v]) continue;
    for (int32_t c : w.adjacency[static_cast<size_t>(labels[v])])
      model.set_weight(v, c, static_cast<float>(w.q[pos++]) / step + minw);
  }
  return model.weights();
}

TEST(AnimationWeights, BlendedJointsAndExactDequantisation) {
  const Tube tube = make_tube(20, 0.3);
  const Segment s = make_segment(tube.frames, tube.faces);
  const int K = 3;
  auto labels = encoder::segment_by_motion(s.x0c, s.y.data(), s.frames, s.faces, K);
  ASSERT_TRUE(labels.ok());
  EXPECT_GT(agreement(*labels, tube.bone, K), 0.9);
  decoder::SkinningModel model = decoded_model(s, *labels, K);
  auto adj = encoder::cluster_adjacency(s.faces, *labels, K);
  ASSERT_TRUE(adj.ok());
  for (auto mode : {encoder::WeightConstraint::kFree, encoder::WeightConstraint::kSumToOne,
                    encoder::WeightConstraint::kAuto}) {
    encoder::WeightOptions opt;
    opt.ratio = 0.4;
    opt.constraint = mode;
    auto w = encoder::compute_animation_weights(model, s.x0c, s.y.data(), *adj, opt);
    ASSERT_TRUE(w.ok()) << w.status().message();
    const size_t V = s.x0c.size();
    EXPECT_GT(w->explicit_vertices, 0u);
    EXPECT_LE(w->explicit_vertices, static_cast<size_t>(0.4 * static_cast<double>(V)));
    // The soft joints are what the weights model: the error drops a lot (less with the sum
    // constraint: the cluster fits are not the true bones, which the free blend makes up for).
    const double bound = mode == encoder::WeightConstraint::kSumToOne ? 0.5 : 0.2;
    EXPECT_LT(w->error, bound * w->partition_error)
        << "mode " << static_cast<int>(mode) << ": " << w->error << " vs " << w->partition_error;
    std::printf("tube, %s: %zu explicit of %zu, error %.6g -> %.6g\n",
                w->sum_to_one ? "sum 1" : "free", w->explicit_vertices, V, w->partition_error,
                w->error);

    // Through the entropy coder and the decoder's dequantisation: the very same floats.
    const std::vector<uint8_t> bytes = cabac::encode_weights(w->coded, w->nbits);
    auto decoded = cabac::decode_weights(bytes.data(), bytes.size(), w->nbits, *labels, K);
    ASSERT_TRUE(decoded.ok()) << decoded.status().message();
    EXPECT_EQ(decoded->filter, w->coded.filter);
    EXPECT_EQ(decoded->adjacency, w->coded.adjacency);
    EXPECT_EQ(decoded->q, w->coded.q);
    const std::vector<float> dq = decoder_weights(*decoded, *labels, K, w->nbits, w->minw, w->maxw);
    ASSERT_EQ(dq.size(), w->weights.size());
    EXPECT_EQ(0, std::memcmp(dq.data(), w->weights.data(), dq.size() * sizeof(float)));

    // The model with these weights predicts with exactly the reported error.
    decoder::SkinningModel m = model;
    ASSERT_TRUE(encoder::apply_weights(*w, m).ok());
    double e = 0.0;
    for (int f = 1; f <= s.frames; ++f)
      for (size_t v = 0; v < V; ++v) {
        const Vec3f p = m.predict(s.x0c[v], v, f);
        for (int c = 0; c < 3; ++c) {
          const double d = static_cast<double>(p[static_cast<size_t>(c)]) -
                           s.y[(static_cast<size_t>(f - 1) * V + v) * 3 + static_cast<size_t>(c)];
          e += d * d;
        }
      }
    EXPECT_NEAR(e, w->error, 1e-12 * w->error);  // the same terms, summed in another order
  }
}

TEST(AnimationWeights, RatioZeroAndTransformsOverload) {
  const Tube tube = make_tube(6, 0.3);
  const Segment s = make_segment(tube.frames, tube.faces);
  decoder::SkinningModel model = decoded_model(s, tube.bone, 3);
  auto adj = encoder::cluster_adjacency(s.faces, tube.bone, 3);
  ASSERT_TRUE(adj.ok());
  auto none = encoder::compute_animation_weights(model, s.x0c, s.y.data(), *adj, {});
  ASSERT_TRUE(none.ok());
  EXPECT_EQ(none->explicit_vertices, 0u);
  EXPECT_TRUE(none->coded.q.empty());
  EXPECT_EQ(none->error, none->partition_error);

  std::vector<decoder::Affine> t;
  for (int f = 1; f <= s.frames; ++f)
    for (int k = 0; k < 3; ++k) t.push_back(model.transform(f, k));
  encoder::WeightOptions opt;
  opt.ratio = 0.25;
  opt.nbits = 12;
  auto a = encoder::compute_animation_weights(model, s.x0c, s.y.data(), *adj, opt);
  auto b =
      encoder::compute_animation_weights(t, s.frames, tube.bone, 3, s.x0c, s.y.data(), *adj, opt);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->coded.q, b->coded.q);
  EXPECT_EQ(a->weights, b->weights);
  for (uint32_t q : a->coded.q) EXPECT_LE(q, 1u << 11);
  opt.nbits = 0;
  EXPECT_FALSE(encoder::compute_animation_weights(model, s.x0c, s.y.data(), *adj, opt).ok());
}

// First `samples` samples of a point cache (format: ../shared/data/README.md).
std::vector<std::vector<Vec3f>> read_pc2(const std::string& path, int samples) {
  std::ifstream in(path, std::ios::binary);
  char magic[12];
  int32_t version = 0, points = 0, count = 0;
  float start = 0, rate = 0;
  in.read(magic, 12);
  in.read(reinterpret_cast<char*>(&version), 4);
  in.read(reinterpret_cast<char*>(&points), 4);
  in.read(reinterpret_cast<char*>(&start), 4);
  in.read(reinterpret_cast<char*>(&rate), 4);
  in.read(reinterpret_cast<char*>(&count), 4);
  std::vector<std::vector<Vec3f>> out;
  if (!in || std::memcmp(magic, "POINTCACHE2", 12) != 0) return out;
  for (int s = 0; s < std::min(samples, count); ++s) {
    std::vector<Vec3f> frame(static_cast<size_t>(points));
    in.read(reinterpret_cast<char*>(frame.data()),
            static_cast<std::streamsize>(frame.size() * sizeof(Vec3f)));
    if (!in) break;
    out.push_back(std::move(frame));
  }
  return out;
}

// Frame 0 = the static OBJ, then the first `samples` samples of the cache; with
// `skip_first`, sample 0 (equal to the OBJ) is not repeated as frame 1.
Segment real_segment(const std::string& name, int samples, bool skip_first) {
  const std::string dir = test::shared_dir() + "/data/";
  auto mesh = read_static_mesh(dir + name + ".static.obj");
  EXPECT_TRUE(mesh.ok()) << mesh.status().message();
  std::vector<std::vector<Vec3f>> frames = read_pc2(dir + name + ".pc2", samples);
  EXPECT_EQ(frames.size(), static_cast<size_t>(samples));
  EXPECT_EQ(frames[0].size(), mesh->coords.size());
  if (skip_first)
    frames[0] = mesh->coords;
  else
    frames.insert(frames.begin(), mesh->coords);
  return make_segment(frames, mesh->faces);
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

TEST(MotionModelRealData, ChickenFirstSegment) {
  if (test::shared_dir().empty()) GTEST_SKIP() << "no ../shared";
  const Segment s = real_segment("chicken", 65, true);
  ASSERT_EQ(s.frames, 64);
  double e1 = 0.0, e16 = 0.0;
  for (int k : {1, 2, 4, 8, 16, 32}) {
    const auto t0 = std::chrono::steady_clock::now();
    auto labels = encoder::segment_by_motion(s.x0c, s.y.data(), s.frames, s.faces, k);
    const double secs = seconds_since(t0);
    ASSERT_TRUE(labels.ok());
    const double e = energy(s, *labels, k);
    size_t runs = 1;
    for (size_t v = 1; v < labels->size(); ++v) runs += (*labels)[v] != (*labels)[v - 1];
    std::printf("chicken V=%zu F=%d K=%2d: residual energy %.6g, %zu runs, %.3f s\n", s.x0c.size(),
                s.frames, k, e, runs, secs);
    if (k == 1) e1 = e;
    if (k == 16) e16 = e;
  }
  EXPECT_LT(3.0 * e16, e1);
  auto again = encoder::segment_by_motion(s.x0c, s.y.data(), s.frames, s.faces, 16);
  auto first = encoder::segment_by_motion(s.x0c, s.y.data(), s.frames, s.faces, 16);
  ASSERT_TRUE(again.ok() && first.ok());
  EXPECT_EQ(*first, *again);

  const auto t0 = std::chrono::steady_clock::now();
  auto choice = encoder::choose_cluster_count(s.x0c, s.y.data(), s.frames, s.faces);
  ASSERT_TRUE(choice.ok());
  for (const auto& t : choice->trials)
    std::printf("  auto: K=%2d energy %.6g bits: residual %.0f motion %.0f partition %.0f = %.0f\n",
                t.clusters, t.energy, t.residual_bits, t.motion_bits, t.partition_bits,
                t.total_bits());
  std::printf("  auto chose K=%d in %.3f s\n", choice->clusters, seconds_since(t0));
  // Its final segmentation went on from the trial of that count: the same labels as afresh.
  auto afresh = encoder::segment_by_motion(s.x0c, s.y.data(), s.frames, s.faces, choice->clusters);
  ASSERT_TRUE(afresh.ok());
  EXPECT_EQ(choice->labels, *afresh);

  // Weights on top of K = 16.
  auto labels = encoder::segment_by_motion(s.x0c, s.y.data(), s.frames, s.faces, 16);
  ASSERT_TRUE(labels.ok());
  decoder::SkinningModel model = decoded_model(s, *labels, 16);
  auto adj = encoder::cluster_adjacency(s.faces, *labels, 16);
  ASSERT_TRUE(adj.ok());
  encoder::WeightOptions opt;
  opt.ratio = 0.2;
  const auto t1 = std::chrono::steady_clock::now();
  auto w = encoder::compute_animation_weights(model, s.x0c, s.y.data(), *adj, opt);
  ASSERT_TRUE(w.ok());
  std::printf("  weights (ratio 0.2, %s): %zu explicit, error %.6g -> %.6g, [%g, %g], %.3f s\n",
              w->sum_to_one ? "sum 1" : "free", w->explicit_vertices, w->partition_error, w->error,
              static_cast<double>(w->minw), static_cast<double>(w->maxw), seconds_since(t1));
  EXPECT_LT(w->error, w->partition_error);

  // Paying for the weights: fewer vertices, each worth its 16 bits per entry.
  opt.residual_step = 0.001;
  auto paid = encoder::compute_animation_weights(model, s.x0c, s.y.data(), *adj, opt);
  ASSERT_TRUE(paid.ok());
  std::printf("  weights with step %g: %zu explicit, error %.6g\n", opt.residual_step,
              paid->explicit_vertices, paid->error);
  EXPECT_LE(paid->explicit_vertices, w->explicit_vertices);
}

TEST(MotionModelRealData, HorseClustersTakeMostOfTheMotion) {
  if (test::shared_dir().empty()) GTEST_SKIP() << "no ../shared";
  const Segment s = real_segment("horse", 48, false);
  ASSERT_EQ(s.frames, 48);
  double e1 = 0.0;
  for (int k : {1, 4, 16, 32}) {
    const auto t0 = std::chrono::steady_clock::now();
    auto labels = encoder::segment_by_motion(s.x0c, s.y.data(), s.frames, s.faces, k);
    const double secs = seconds_since(t0);
    ASSERT_TRUE(labels.ok());
    const double e = energy(s, *labels, k);
    if (k == 1) e1 = e;
    std::printf("horse V=%zu F=%d K=%2d: residual energy %.6g (%.3g of K=1), %.3f s\n",
                s.x0c.size(), s.frames, k, e, e / e1, secs);
    if (k == 32) {
      EXPECT_LT(e, 0.01 * e1);  // one affine map a limb: 1e-3 of K=1 measured
    }
  }
}

}  // namespace
}  // namespace famc
