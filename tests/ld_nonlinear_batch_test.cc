// The vector kernel of the non-linear LD predictor (codec/ld/ld_nonlinear_batch.h) against the
// scalar predictor, to the bit: one batch at a time with terms worked out here, and whole
// reconstructions with the kernel on and off.

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include "codec/ld/ld_nonlinear_batch.h"
#include "codec/ld/local_frame.h"

namespace famc {
namespace {

using ld::kBatchLanes;

// Equal to the bit, or both NaN (a NaN's payload depends on operand order, which the compiler
// may swap in commutative scalar operations).
bool same(double a, double b) {
  if (std::isnan(a) && std::isnan(b)) return true;
  return std::memcmp(&a, &b, sizeof a) == 0;
}
bool same(const Vec3d& a, const Vec3d& b) {
  return same(a[0], b[0]) && same(a[1], b[1]) && same(a[2], b[2]);
}

// Values that take every way through the predictor: ordinary points, points that coincide
// (a zero cross product), a neighbourhood whose local frame is exactly the canonical one,
// and values so large that the norms overflow.
struct Scene {
  static constexpr size_t kVertices = 64;
  LDSignal rec;
  std::vector<std::vector<int32_t>> from;  // per vertex
  Scene(uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-2, 2);
    rec.frames = 3;
    rec.vertices = kVertices;
    rec.values.resize(3 * kVertices);
    for (Vec3d& v : rec.values) v = {u(rng), u(rng), u(rng)};
    for (int f = 0; f < 3; ++f) {
      rec.at(f, 1) = rec.at(f, 0);  // 0 and 1 coincide
      rec.at(f, 2) = {3, 0, 0};     // 2, 3, 4: mean 0, canonical frame
      rec.at(f, 3) = {0, 3, 0};
      rec.at(f, 4) = {-3, -3, 0};
      rec.at(f, 5) = {1e200, -1e200, 3e200};  // 5, 6: norms overflow
      rec.at(f, 6) = {-2e200, 1e200, 1e200};
      rec.at(f, 7) = {rec.at(f, 8)[0], 0, 0};  // collinear with 8 through the mean
      rec.at(f, 13) = {std::numeric_limits<double>::infinity(), 1, 2};  // NaN norms
      rec.at(f, 14) = {1, -std::numeric_limits<double>::infinity(), 0};
    }
    std::uniform_int_distribution<int> count(0, 9), pick(0, kVertices - 1);
    from.resize(kVertices);
    for (size_t v = 0; v < kVertices; ++v) {
      const int n = count(rng);
      for (int k = 0; k < n; ++k) from[v].push_back(pick(rng));
    }
    // Fixed neighbourhoods for the special cases (vertices 40..47).
    from[40] = {0, 1, 9};
    from[41] = {2, 3, 4};
    from[42] = {5, 6, 10};
    from[43] = {5, 6, 11, 12};
    from[44] = {8, 7, 8};
    from[45] = {2, 3};
    from[46] = {};
    from[47] = {0, 0, 0};
    from[48] = {13, 15, 16};
    from[49] = {15, 13, 14};
    from[50] = {14, 16, 17, 18};
  }
};

// A vertex's terms in frame r as the scalar predictor defines them (Predictors::complete and
// keep): the mean of its 'from' vertices and, with 3 of them, the offset of its value x from
// that mean in r's local basis.
void reference_terms(const LDSignal& rec, int r, const std::vector<int32_t>& from, const Vec3d& x,
                     ld::ReferenceTerms& t, uint8_t& state) {
  Vec3d m{0, 0, 0};
  for (int32_t u : from) m = ld::add(m, rec.at(r, static_cast<size_t>(u)));
  if (!from.empty()) {
    const double n = static_cast<double>(from.size());
    m = {m[0] / n, m[1] / n, m[2] / n};
  }
  t.mean = m;
  state = ld::kMeanTerm;
  if (from.size() < 3) return;
  const ld::LocalBasis b = ld::local_basis(m, rec.at(r, static_cast<size_t>(from[0])),
                                           rec.at(r, static_cast<size_t>(from[1])));
  const Vec3d off = ld::sub(x, m);
  if (b.canonical) {
    t.local = off;
    state = ld::kOffsetTerm;
  } else {
    t.local = {ld::dot(off, b.x), ld::dot(off, b.y), ld::dot(off, b.z)};
    state = ld::kLocalTerm;
  }
}

TEST(LdNonLinearBatch, KernelGivesTheScalarPredictionToTheBit) {
  if (!ld::nonlinear_batch_supported()) GTEST_SKIP() << "no AVX-512 F on this processor";
  size_t batches = 0;
  for (uint32_t seed = 1; seed <= 40; ++seed) {
    const Scene s(seed);
    const size_t V = Scene::kVertices;
    // Frame 0 is decoded, 1 and 2 its references; the batch takes vertices 40.. (special
    // neighbourhoods first), then others, each with its own 'from' list.
    std::vector<ld::ReferenceTerms> terms[2] = {std::vector<ld::ReferenceTerms>(V),
                                                std::vector<ld::ReferenceTerms>(V)};
    std::vector<uint8_t> states[2] = {std::vector<uint8_t>(V), std::vector<uint8_t>(V)};
    for (int r = 0; r < 2; ++r)
      for (size_t v = 0; v < V; ++v)
        reference_terms(s.rec, r + 1, s.from[v], s.rec.at(r + 1, v), terms[r][v], states[r][v]);
    std::mt19937 rng(seed);
    std::uniform_int_distribution<int32_t> q(-40, 40);
    for (int type = 0; type <= 2; ++type)
      for (int lossless = 0; lossless <= 1; ++lossless)
        for (int lanes = 1; lanes <= kBatchLanes; lanes += 3 + (lanes == 7)) {
          const int32_t first = seed % 4 == 1   ? 40
                                : seed % 4 == 3 ? 44
                                                : static_cast<int32_t>(seed % (V - kBatchLanes));
          ld::VertexBatch b;
          b.lanes = lanes;
          std::vector<int32_t> residuals(3 * kBatchLanes);
          for (int32_t& x : residuals) x = q(rng);
          for (int k = 0; k < kBatchLanes; ++k) {
            const int32_t v = first + (k < lanes ? k : 0);
            b.to[k] = v;
            b.index[k] = k;
            b.at[k] = v;  // terms kept by vertex here
            b.count[k] =
                k < lanes ? static_cast<int32_t>(s.from[static_cast<size_t>(v)].size()) : 0;
            b.slots = std::max(b.slots, b.count[k]);
          }
          std::vector<int32_t> from;
          for (int32_t j = 0; j < b.slots; ++j)
            for (int k = 0; k < kBatchLanes; ++k)
              from.push_back(j < b.count[k] ? s.from[static_cast<size_t>(b.to[k])][j] : b.to[0]);
          LDSignal out = s.rec;  // the kernel writes frame 0 of this copy
          std::vector<const Vec3d*> frames = {&out.values[0], &out.values[V], &out.values[2 * V]};
          std::vector<ld::ReferenceTerms> own(V);
          std::vector<uint8_t> own_state(V, ld::kNoTerms);
          ld::BatchFrame a;
          a.frames = frames.data();
          a.f = 0;
          a.type = type;
          a.r0 = 1;
          a.r1 = 2;
          a.terms0 = terms[0].data();
          a.state0 = states[0].data();
          a.terms1 = terms[1].data();
          a.state1 = states[1].data();
          a.own_terms = own.data();
          a.own_state = own_state.data();
          a.residuals = residuals.data();
          a.from = from.data();
          a.step = seed % 3 == 0 ? 1e150 : 0.0625;
          a.lossless = lossless != 0;
          a.out = &out.values[0];
          ASSERT_TRUE(ld::decode_nonlinear_batch(a, b));
          ++batches;
          for (int k = 0; k < lanes; ++k) {
            const int32_t v = b.to[k];
            const std::vector<int32_t>& fv = s.from[static_cast<size_t>(v)];
            const Vec3d pred = ld_predict(s.rec, fv, v, 2, type, 0, 1, 2);
            const Vec3d x =
                ld_reconstruct(pred, &residuals[3 * static_cast<size_t>(k)], a.step, a.lossless);
            EXPECT_TRUE(same(out.at(0, static_cast<size_t>(v)), x))
                << "seed " << seed << " type " << type << " lossless " << lossless << " vertex "
                << v << " (" << fv.size() << " from)";
            // The terms kept of frame 0: its mean, and where its basis was made (a P or B
            // frame, 3 'from' vertices) the offset of x in it, both as predicted (before the
            // batch's values were written).
            ld::ReferenceTerms t;
            uint8_t state;
            reference_terms(s.rec, 0, fv, x, t, state);
            if (type == 0 || fv.size() < 3) state = ld::kMeanTerm;
            EXPECT_EQ(own_state[static_cast<size_t>(v)], state)
                << "seed " << seed << " vertex " << v;
            EXPECT_TRUE(same(own[static_cast<size_t>(v)].mean, t.mean));
            if (state != ld::kMeanTerm) {
              EXPECT_TRUE(same(own[static_cast<size_t>(v)].local, t.local));
            }
          }
          // Lanes past the batch are not written.
          for (size_t v = 0; v < V; ++v) {
            bool in = false;
            for (int k = 0; k < lanes; ++k) in = in || b.to[k] == static_cast<int32_t>(v);
            if (!in) {
              EXPECT_TRUE(same(out.at(0, v), s.rec.at(0, v)));
            }
          }
        }
  }
  EXPECT_GT(batches, 100u);
}

TEST(LdNonLinearBatch, KernelDeclinesWhereAReferenceTermIsMissing) {
  if (!ld::nonlinear_batch_supported()) GTEST_SKIP() << "no AVX-512 F on this processor";
  const Scene s(7);
  const size_t V = Scene::kVertices;
  std::vector<ld::ReferenceTerms> terms(V);
  std::vector<uint8_t> states(V);
  for (size_t v = 0; v < V; ++v)
    reference_terms(s.rec, 1, s.from[v], s.rec.at(1, v), terms[v], states[v]);
  ld::VertexBatch b;
  b.lanes = 2;
  for (int k = 0; k < kBatchLanes; ++k) {
    b.to[k] = b.at[k] = 20 + (k < 2 ? k : 0);
    b.index[k] = k;
    b.count[k] = k < 2 ? static_cast<int32_t>(s.from[static_cast<size_t>(b.to[k])].size()) : 0;
    b.slots = std::max(b.slots, b.count[k]);
  }
  std::vector<int32_t> from;
  for (int32_t j = 0; j < b.slots; ++j)
    for (int k = 0; k < kBatchLanes; ++k)
      from.push_back(j < b.count[k] ? s.from[static_cast<size_t>(b.to[k])][j] : b.to[0]);
  std::vector<int32_t> residuals(3 * kBatchLanes, 1);
  LDSignal out = s.rec;
  std::vector<const Vec3d*> frames = {&out.values[0], &out.values[V], &out.values[2 * V]};
  ld::BatchFrame a;
  a.frames = frames.data();
  a.type = 1;
  a.r0 = 1;
  a.terms0 = terms.data();
  a.state0 = states.data();
  a.residuals = residuals.data();
  a.from = from.data();
  a.step = 1;
  a.out = &out.values[0];
  states[21] = ld::kNoTerms;  // the second lane's mean is not kept
  EXPECT_FALSE(ld::decode_nonlinear_batch(a, b));
  EXPECT_TRUE(same(out.at(0, 20), s.rec.at(0, 20)));  // nothing written
  states[21] = ld::kMeanTerm;
  a.terms0 = nullptr;  // no terms kept of the reference at all
  EXPECT_FALSE(ld::decode_nonlinear_batch(a, b));
  a.terms0 = terms.data();
  reference_terms(s.rec, 1, s.from[21], s.rec.at(1, 21), terms[21], states[21]);
  EXPECT_TRUE(ld::decode_nonlinear_batch(a, b));
}

syntax::LDFrame frame(int8_t offset, uint8_t type, uint8_t ref0, uint8_t ref1) {
  syntax::LDFrame f;
  f.frameNumberOffsetDis = offset;
  f.frameType = type;
  f.refFrameNumberOffsetDec0 = ref0;
  f.refFrameNumberOffsetDec1 = ref1;
  f.coordPredMode = 2;
  return f;
}

// A decomposition of `n` vertices in three layers: the base layer predicted from vertices
// before it (chains), the others from the layers below, a few from a layer above (not decoded
// yet: zeros) or from nothing.
LayeredDecomposition random_decomposition(size_t n, std::mt19937& rng) {
  LayeredDecomposition d;
  d.vertexLayer.assign(n, 0);
  d.layers.resize(3);
  std::vector<int32_t> order(n);
  for (size_t v = 0; v < n; ++v) order[v] = static_cast<int32_t>(v);
  std::shuffle(order.begin(), order.end(), rng);
  const size_t ends[3] = {n / 2, 3 * n / 4, n};
  std::uniform_int_distribution<int> count(0, 8);
  for (size_t i = 0, l = 0; i < n; ++i) {
    while (i >= ends[l]) ++l;
    const int32_t v = order[i];
    d.vertexLayer[static_cast<size_t>(v)] = static_cast<int32_t>(l);
    d.layers[l].vertices.push_back(v);
    std::vector<int32_t> from;
    const int k = i == 0 ? 0 : count(rng);
    for (int j = 0; j < k; ++j) {
      // Mostly vertices decoded before (in this layer only for the base layer), sometimes
      // one of a later layer.
      const size_t below = l == 0 ? i : ends[l - 1];
      const bool later = l < 2 && rng() % 16 == 0;
      const size_t p = later ? ends[l] + rng() % (n - ends[l]) : rng() % std::max<size_t>(below, 1);
      from.push_back(order[p]);
    }
    d.layers[l].from.push_back(from);
  }
  return d;
}

TEST(LdNonLinearBatch, ReconstructionIsTheSameWithAndWithoutTheKernel) {
  if (!ld::nonlinear_batch_supported()) GTEST_SKIP() << "no AVX-512 F on this processor";
  // I P B B B P B B B (display 0 4 2 1 3 8 6 5 7), and a P chain.
  syntax::LDSegment hierarchy, chain;
  hierarchy.frame = {frame(0, 0, 0, 0),  frame(4, 1, 1, 0),  frame(-2, 2, 1, 2),
                     frame(-1, 2, 1, 3), frame(2, 2, 2, 3),  frame(5, 1, 4, 0),
                     frame(-2, 2, 1, 5), frame(-1, 2, 1, 2), frame(2, 2, 2, 3)};
  chain.frame = {frame(0, 0, 0, 0), frame(1, 1, 1, 0), frame(1, 1, 1, 0), frame(1, 1, 2, 0)};
  int compared = 0;
  for (uint32_t seed = 1; seed <= 6; ++seed) {
    std::mt19937 rng(seed);
    const size_t n = 1500 + 97 * seed;
    const LayeredDecomposition d = random_decomposition(n, rng);
    for (const syntax::LDSegment* ld : {&hierarchy, &chain}) {
      std::vector<LDFrameContent> contents(ld->frame.size());
      std::uniform_int_distribution<int32_t> q(-30, 30);
      for (LDFrameContent& c : contents)
        for (const LDLayer& layer : d.layers) {
          LDAttributeResiduals r;
          r.r.resize(3 * layer.vertices.size());
          // Zero residuals now and then, so that predicted points coincide.
          for (int32_t& x : r.r) x = rng() % 4 == 0 ? 0 : q(rng);
          c.coord.push_back(std::move(r));
        }
      for (int lossless = 0; lossless <= 1; ++lossless)
        for (int threads : {1, 2}) {
          const double step = seed == 3 ? 1e140 : 0.01;
          ld::enable_nonlinear_batch(false);
          auto scalar = reconstruct_ld_attribute(*ld, contents, d, n, LDAttribute::kCoord, step,
                                                 lossless != 0, -1, threads);
          ld::enable_nonlinear_batch(true);
          auto vector = reconstruct_ld_attribute(*ld, contents, d, n, LDAttribute::kCoord, step,
                                                 lossless != 0, -1, threads);
          ASSERT_TRUE(scalar.ok()) << scalar.status().message();
          ASSERT_TRUE(vector.ok()) << vector.status().message();
          ASSERT_EQ(scalar->values.size(), vector->values.size());
          size_t differ = 0;
          for (size_t i = 0; i < scalar->values.size(); ++i)
            differ += same(scalar->values[i], vector->values[i]) ? 0 : 1;
          EXPECT_EQ(differ, 0u) << "seed " << seed << " frames " << ld->frame.size() << " lossless "
                                << lossless << " threads " << threads;
          ++compared;
        }
    }
  }
  EXPECT_EQ(compared, 6 * 2 * 2 * 2);
}

}  // namespace
}  // namespace famc
