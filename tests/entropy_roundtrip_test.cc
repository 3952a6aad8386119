// Encoder -> decoder round trips of every binarisation and block coder over random
// symbols, many seeds: the decoder gives back exactly what was encoded and consumes
// exactly the encoded bytes.

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "codec/entropy/binarization.h"
#include "codec/entropy/cabac_encoder.h"
#include "codec/entropy/ld_side_info_coder.h"
#include "codec/entropy/normal_predictor_coder.h"
#include "codec/entropy/partition_coder.h"
#include "codec/entropy/residual_coder.h"
#include "codec/entropy/vx3_coder.h"
#include "codec/entropy/weights_coder.h"

namespace famc::cabac {
namespace {

class Seeded : public ::testing::TestWithParam<uint32_t> {
 protected:
  std::mt19937 rng{GetParam()};
  uint32_t next() { return static_cast<uint32_t>(rng()); }
  uint32_t below(uint32_t n) { return n ? next() % n : 0; }
  // Mostly small, sometimes huge: both ends of the Exp-Golomb codes.
  uint32_t magnitude() {
    const uint32_t r = below(100);
    if (r < 60) return below(4);
    if (r < 90) return below(40);
    if (r < 98) return below(5000);
    return next() >> below(8);
  }
};

TEST_P(Seeded, ExpGolombAndFixedLength) {
  std::vector<uint32_t> ueg, egk, fixed;
  std::vector<int> ks, widths;
  Encoder e;
  Context c = Context::from_init(static_cast<int>(below(128)));
  const Context c0 = c;
  for (int i = 0; i < 20000; ++i) {
    switch (below(3)) {
      case 0:
        ueg.push_back(std::min(magnitude(), UINT32_MAX - 2));
        encode_ueg2(e, c, ueg.back());
        ks.push_back(-1);
        widths.push_back(-1);
        break;
      case 1: {
        const int k = static_cast<int>(below(9));
        egk.push_back(magnitude() >> 1);
        encode_eg_bypass(e, egk.back(), k);
        ks.push_back(k);
        widths.push_back(-1);
        break;
      }
      default: {
        const int w = 1 + static_cast<int>(below(31));
        fixed.push_back(next() & ((1u << w) - 1));
        e.bypass_bits(fixed.back(), w);
        ks.push_back(-1);
        widths.push_back(w);
      }
    }
  }
  e.terminate(1);
  const auto bytes = e.take();
  Decoder d(bytes.data(), bytes.size());
  Context dc = c0;
  size_t iu = 0, ie = 0, ifx = 0;
  bool overflow = false;
  for (size_t i = 0; i < ks.size(); ++i) {
    if (widths[i] > 0)
      ASSERT_EQ(d.bypass_bits(widths[i]), fixed[ifx++]);
    else if (ks[i] >= 0)
      ASSERT_EQ(decode_eg_bypass(d, ks[i], overflow), egk[ie++]);
    else
      ASSERT_EQ(decode_ueg2(d, dc, overflow), ueg[iu++]);
  }
  EXPECT_FALSE(overflow);
  EXPECT_EQ(dc, c);
  EXPECT_EQ(d.terminate(), 1);
  EXPECT_EQ(d.bytes_consumed(), bytes.size());
}

TEST_P(Seeded, ResidualBlock) {
  for (int round = 0; round < 6; ++round) {
    ResidualBlock b;
    b.nbr = 1 + static_cast<int>(below(60));
    b.len = 1 + static_cast<int>(
                    below(round % 2 ? 200 : 20));  // > 64 uses cells of several coefficients
    const size_t n = static_cast<size_t>(b.nbr) * static_cast<size_t>(b.len) * 3;
    b.residual.assign(n, 0);
    const uint32_t density = 1 + below(100);
    for (int32_t& r : b.residual)
      if (below(100) < density) {
        const int32_t m = 1 + static_cast<int32_t>(std::min<uint32_t>(magnitude(), 1u << 24));
        r = below(2) ? -m : m;
      }
    b.gol_par = 1 + static_cast<int>(below(8));
    b.cut_off = 1 + static_cast<int>(below(2));
    b.pred.assign(static_cast<size_t>(b.nbr) * 3, 0);
    b.dim.assign(b.pred.size(), 0);
    int prev[3] = {1, 1, 1};
    for (int v = 1; v < b.nbr; ++v)
      for (int c = 0; c < 3; ++c) {
        const size_t at = static_cast<size_t>(v) * 3 + static_cast<size_t>(c);
        if (below(3) == 0) {  // repeat the previous vector's choice (coded as skip)
          b.pred[at] = b.pred[at - 3];
          b.dim[at] = b.pred[at] ? b.dim[at - 3] : 0;
          if (b.pred[at] &&
              b.dim[at] != prev[c]) {  // a skip does not move prevDim: only code it if reachable
            b.pred[at] = 0;
            b.dim[at] = 0;
          }
        } else {
          b.pred[at] = static_cast<int>(below(static_cast<uint32_t>(std::min(v, 63)) + 1));
          if (b.pred[at]) {
            std::vector<int> dims;
            for (int d = prev[c] % 4; d < b.len + 4; d += 4) dims.push_back(d);
            b.dim[at] = dims[below(static_cast<uint32_t>(dims.size()))];
            prev[c] = b.dim[at];
          }
        }
      }
    const auto bytes = encode_residual_block(b);
    auto got = decode_residual_block(bytes.data(), bytes.size(), b.nbr, b.len);
    ASSERT_TRUE(got.ok()) << got.status().message();
    ASSERT_EQ(got->residual, b.residual);
    ASSERT_EQ(got->pred, b.pred);
    ASSERT_EQ(got->dim, b.dim);
    EXPECT_EQ(got->gol_par, b.gol_par);
    EXPECT_EQ(got->cut_off, b.cut_off);
    // The prediction, applied independently.
    std::vector<int32_t> values = b.residual;
    for (int v = 1; v < b.nbr; ++v)
      for (int c = 0; c < 3; ++c) {
        const size_t at = static_cast<size_t>(v) * 3 + static_cast<size_t>(c);
        for (int k = 0; b.pred[at] && k < std::min(b.len, b.dim[at]); ++k)
          values[b.index(v, k, c)] += values[b.index(v - b.pred[at], k, c)];
      }
    EXPECT_EQ(got->values, values);
  }
}

TEST_P(Seeded, PartitionWeightsAndNormalPredictors) {
  const int32_t k = 1 + static_cast<int32_t>(below(40));
  const size_t v = 1 + below(3000);
  std::vector<int32_t> labels(v);
  for (size_t i = 0; i < v;) {
    const int32_t id = static_cast<int32_t>(below(static_cast<uint32_t>(k)));
    for (size_t run = 1 + below(below(2) ? 4 : 400); run-- && i < v;) labels[i++] = id;
  }
  const auto pb = encode_partition(labels, k);
  auto p = decode_partition(pb.data(), pb.size(), k, v);
  ASSERT_TRUE(p.ok()) << p.status().message();
  EXPECT_EQ(p->labels, labels);

  DecodedWeights w;
  const int nbits = 1 + static_cast<int>(below(16));
  w.filter.resize(v);
  for (auto& f : w.filter) f = below(4) == 0;
  w.adjacency.resize(static_cast<size_t>(k));
  for (int32_t c = 0; c < k; ++c) {
    w.adjacency[static_cast<size_t>(c)].push_back(c);
    for (uint32_t n = below(static_cast<uint32_t>(std::min(k - 1, 5)) + 1); n--;)
      w.adjacency[static_cast<size_t>(c)].push_back(
          static_cast<int32_t>(below(static_cast<uint32_t>(k))));
  }
  for (size_t i = 0; i < v; ++i)
    if (w.filter[i])
      for (size_t e = 0; e < w.adjacency[static_cast<size_t>(labels[i])].size(); ++e)
        w.q.push_back(next() & ((1u << nbits) - 1));
  const auto wb = encode_weights(w, nbits);
  auto got = decode_weights(wb.data(), wb.size(), nbits, labels, k);
  ASSERT_TRUE(got.ok()) << got.status().message();
  EXPECT_EQ(got->filter, w.filter);
  EXPECT_EQ(got->adjacency, w.adjacency);
  EXPECT_EQ(got->q, w.q);

  std::vector<int32_t> preds(below(2000));
  for (auto& x : preds) x = static_cast<int32_t>(below(3));
  const auto nb = encode_normal_predictors(preds);
  auto np = decode_normal_predictors(nb.data(), nb.size(), preds.size());
  ASSERT_TRUE(np.ok()) << np.status().message();
  EXPECT_EQ(*np, preds);
}

TEST_P(Seeded, Vx3BlocksBackToBack) {
  std::vector<uint8_t> buffer;
  struct Block {
    std::vector<int32_t> r;
    std::vector<uint8_t> pred;
    int sig, abs, bits, planes;
    bool has_pred;
  };
  std::vector<Block> blocks(1 + below(8));
  for (Block& b : blocks) {
    const size_t n = below(500);
    b.r.assign(3 * n, 0);
    const uint32_t density = below(101);
    for (auto& r : b.r)
      if (below(100) < density) {
        const int32_t m = 1 + static_cast<int32_t>(std::min<uint32_t>(magnitude(), 1u << 20));
        r = below(2) ? -m : m;
      }
    b.sig = static_cast<int>(below(128));
    b.abs = static_cast<int>(below(128));
    b.bits = static_cast<int>(below(128));
    b.has_pred = below(2) != 0;
    if (b.has_pred) {
      b.pred.resize(n);
      for (auto& x : b.pred) x = below(2) != 0;
    }
    const Vx3Streams s = encode_vx3(b.r, b.sig, b.abs, b.has_pred ? &b.pred : nullptr, b.bits);
    EXPECT_EQ(s.pred_bits.empty(), !b.has_pred);
    b.planes = s.number_of_abs_values_bit_planes;
    for (const auto* part : {&s.sig_map_and_signs, &s.abs_values, &s.pred_bits})
      buffer.insert(buffer.end(), part->begin(), part->end());
  }
  size_t at = 0;
  for (const Block& b : blocks) {
    Vx3Decoder d;
    const int64_t n = static_cast<int64_t>(b.r.size() / 3);
    auto used = d.decode_sig_map_and_signs(buffer.data() + at, buffer.size() - at, n, b.sig);
    ASSERT_TRUE(used.ok()) << used.status().message();
    at += *used;
    used = d.decode_abs_values(buffer.data() + at, buffer.size() - at, b.abs, b.planes);
    ASSERT_TRUE(used.ok()) << used.status().message();
    at += *used;
    EXPECT_EQ(d.residuals(), b.r);
    if (b.has_pred) {
      used = d.decode_pred_bits(buffer.data() + at, buffer.size() - at, n, b.bits);
      ASSERT_TRUE(used.ok()) << used.status().message();
      at += *used;
      EXPECT_EQ(d.pred_bits(), b.pred);
    }
  }
  EXPECT_EQ(at, buffer.size());
}

// The size counter is exact: the bytes and final states of an Encoder fed the same bins,
// whatever the mix of decisions (skewed or not), bypass bins and terminate(0) bins.
TEST_P(Seeded, SizeCounterMatchesTheEncoder) {
  for (int trial = 0; trial < 20; ++trial) {
    Encoder e;
    SizeCounter n;
    Context ce = Context::from_init(static_cast<int>(below(128))), cn = ce;
    const size_t bins = below(trial < 5 ? 20 : 5000);
    const uint32_t p1 = below(101);
    for (size_t i = 0; i < bins; ++i) {
      const uint32_t kind = below(100);
      const int bin = below(100) < p1 ? 1 : 0;
      if (kind < 85) {
        e.decision(ce, bin);
        n.decision(cn, bin);
      } else if (kind < 98) {
        e.bypass(bin);
        n.bypass(bin);
      } else {
        e.terminate(0);
        n.terminate(0);
      }
    }
    e.terminate(1);
    n.terminate(1);
    EXPECT_EQ(n.bytes(), e.bytes().size()) << "trial " << trial << ", " << bins << " bins";
    EXPECT_EQ(cn, ce);
  }
}

TEST_P(Seeded, Vx3SizesMatchTheStreams) {
  for (int trial = 0; trial < 10; ++trial) {
    std::vector<int32_t> r(3 * below(700), 0);
    const uint32_t density = below(101);
    for (auto& x : r)
      if (below(100) < density) {
        const int32_t m = 1 + static_cast<int32_t>(std::min<uint32_t>(magnitude(), 1u << 20));
        x = below(2) ? -m : m;
      }
    std::vector<uint8_t> pred(r.size() / 3);
    for (auto& x : pred) x = below(4) != 0;
    const bool has_pred = below(2) != 0, fewest = below(2) != 0;
    const int sig = static_cast<int>(below(128)), abs = static_cast<int>(below(128)),
              bits = static_cast<int>(below(128));
    const Vx3Streams s = encode_vx3(r, sig, abs, has_pred ? &pred : nullptr, bits, fewest);
    const Vx3Sizes z = vx3_sizes(r, sig, abs, has_pred ? &pred : nullptr, bits, fewest);
    EXPECT_EQ(z.sig_map_and_signs, s.sig_map_and_signs.size());
    EXPECT_EQ(z.abs_values, s.abs_values.size());
    EXPECT_EQ(z.pred_bits, s.pred_bits.size());
    EXPECT_EQ(z.number_of_abs_values_bit_planes, s.number_of_abs_values_bit_planes);
    EXPECT_EQ(z.sig_final_init, s.sig_final_init);
    EXPECT_EQ(z.abs_final_init, s.abs_final_init);
    if (has_pred) {
      EXPECT_EQ(z.pred_final_init, s.pred_final_init);
    }
  }
}

TEST_P(Seeded, TransmittedDecomposition) {
  const int32_t layers = 2 + static_cast<int32_t>(below(15));
  std::vector<int32_t> vl(1 + below(2000));
  for (auto& l : vl) l = static_cast<int32_t>(below(static_cast<uint32_t>(layers)));
  const auto vb = encode_vertex_layers(vl, layers);
  auto got = decode_vertex_layers(vb.data(), vb.size(), layers, vl.size());
  ASSERT_TRUE(got.ok()) << got.status().message();
  EXPECT_EQ(*got, vl);
  std::vector<std::vector<int32_t>> modes(static_cast<size_t>(layers));
  const auto sizes = layer_sizes(vl, layers);
  for (size_t l = 1; l < modes.size(); ++l)
    for (size_t i = 0; i < sizes[l]; ++i) modes[l].push_back(static_cast<int32_t>(below(8)));
  const auto mb = encode_simplification_modes(modes);
  auto m = decode_simplification_modes(mb.data(), mb.size(), vl, layers);
  ASSERT_TRUE(m.ok()) << m.status().message();
  EXPECT_EQ(*m, modes);
}

INSTANTIATE_TEST_SUITE_P(Seeds, Seeded, ::testing::Range(1u, 21u));

// Truncated or corrupted blocks end in a clean error, never a crash or a hang.
TEST(EntropyBlocks, EveryTruncationOfAResidualBlockIsRejected) {
  std::mt19937 rng(5);
  ResidualBlock b;
  b.nbr = 40;
  b.len = 11;
  b.residual.resize(static_cast<size_t>(b.nbr * b.len * 3));
  for (auto& r : b.residual) r = static_cast<int32_t>(rng() % 9) - 4;
  b.pred.assign(static_cast<size_t>(b.nbr) * 3, 0);
  b.dim = b.pred;
  const auto bytes = encode_residual_block(b);
  for (size_t n = 0; n < bytes.size(); ++n) {
    auto got = decode_residual_block(bytes.data(), n, b.nbr, b.len);
    EXPECT_FALSE(got.ok()) << n;
  }
  for (size_t i = 0; i < bytes.size(); ++i) {
    auto copy = bytes;
    copy[i] ^= static_cast<uint8_t>(1u << (rng() % 8));
    auto got = decode_residual_block(copy.data(), copy.size(), b.nbr, b.len);
    if (got.ok()) {
      EXPECT_EQ(got->residual.size(), b.residual.size());  // a flip may still decode
    }
  }
}

}  // namespace
}  // namespace famc::cabac
