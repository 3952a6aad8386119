// The arithmetic coding engine: hand-worked known answers, and encoder -> decoder round trips
// over random bin sequences that compare the whole engine state (range, context state and
// MPS) after every bin, and the exact byte count at the end.

#include <gtest/gtest.h>

#include <random>

#include "codec/entropy/cabac_decoder.h"
#include "codec/entropy/cabac_encoder.h"

namespace famc::cabac {
namespace {

TEST(CabacContext, InitValueMapping) {
  EXPECT_EQ(Context::from_init(64), (Context{0, 1}));
  EXPECT_EQ(Context::from_init(61), (Context{2, 0}));
  EXPECT_EQ(Context::from_init(2), (Context{61, 0}));
  EXPECT_EQ(Context::from_init(127), (Context{63, 1}));
  EXPECT_EQ(Context::from_init(0), (Context{63, 0}));
  for (int ini = 0; ini < 128; ++ini) EXPECT_EQ(Context::from_init(ini).init_value(), ini);
}

// Worked by hand from ITU-T H.264 9.3.4: terminate(1) right away leaves low = 0 after seven
// outstanding bits; the first bit is dropped, so the stream is 1111111, then bit 8 (0), a 1,
// and zero padding.
TEST(CabacKnownAnswer, TerminateOnly) {
  Encoder e;
  e.terminate(1);
  EXPECT_EQ(e.bytes(), (std::vector<uint8_t>{0xFE, 0x80}));
  Decoder d(e.bytes().data(), e.bytes().size());
  EXPECT_EQ(d.offset(), 509u);  // the first 9 bits
  EXPECT_EQ(d.terminate(), 1);
  EXPECT_EQ(d.bits_consumed(), 9u);
  EXPECT_EQ(d.bytes_consumed(), 2u);
}

// bypass(1): low 510 puts the (dropped) first 0; terminate then puts seven 1s, 0, 1, 1.
TEST(CabacKnownAnswer, OneBypassBin) {
  Encoder e;
  e.bypass(1);
  e.terminate(1);
  EXPECT_EQ(e.bytes(), (std::vector<uint8_t>{0xFE, 0xC0}));
  Decoder d(e.bytes().data(), e.bytes().size());
  EXPECT_EQ(d.bypass(), 1);
  EXPECT_EQ(d.terminate(), 1);
  EXPECT_EQ(d.bits_consumed(), 10u);
}

// One MPS decision from state 0: range 510 -> 270 (rangeTabLPS[0][3] = 240), no
// renormalisation; the terminate then gives 1 0000 11 0 1 after the dropped bit.
TEST(CabacKnownAnswer, OneMpsDecision) {
  Encoder e;
  Context c = Context::from_init(64);
  e.decision(c, 1);
  EXPECT_EQ(c, (Context{1, 1}));
  EXPECT_EQ(e.range(), 270u);
  e.terminate(1);
  EXPECT_EQ(e.bytes(), (std::vector<uint8_t>{0x86, 0x80}));
  Decoder d(e.bytes().data(), e.bytes().size());
  Context dc = Context::from_init(64);
  EXPECT_EQ(d.decision(dc), 1);
  EXPECT_EQ(d.range(), 270u);
  EXPECT_EQ(dc, (Context{1, 1}));
  EXPECT_EQ(d.terminate(), 1);
  EXPECT_EQ(d.bytes_consumed(), 2u);
}

TEST(CabacDecoder, ReadsPastTheEndAsZerosAndTells) {
  const uint8_t one = 0xFF;
  Decoder d(&one, 1);  // 9 bits needed, 8 present
  EXPECT_TRUE(d.overrun());
  EXPECT_EQ(d.offset(), 0x1FEu);
}

struct Op {
  enum Kind { kDecision, kBypass, kTerminate0 } kind;
  int ctx;
  int bin;
};

// A random mix with skewed probabilities per context, so that states move over the whole
// table, and LPS runs, outstanding bits and long renormalisations all occur.
std::vector<Op> random_ops(uint32_t seed, size_t n, int contexts) {
  std::mt19937 rng(seed);
  std::vector<double> p1(static_cast<size_t>(contexts));
  std::uniform_real_distribution<double> u(0, 1);
  for (double& p : p1) {
    const double x = u(rng);
    p = x < 0.3 ? 0.01 : x < 0.6 ? 0.99 : u(rng);
  }
  std::vector<Op> ops(n);
  for (Op& op : ops) {
    const double r = u(rng);
    if (r < 0.15) {
      op = {Op::kBypass, 0, static_cast<int>(rng() & 1)};
    } else if (r < 0.16) {
      op = {Op::kTerminate0, 0, 0};
    } else {
      const int c = static_cast<int>(rng() % static_cast<uint32_t>(contexts));
      op = {Op::kDecision, c, u(rng) < p1[static_cast<size_t>(c)] ? 1 : 0};
    }
  }
  return ops;
}

class CabacRoundTrip : public ::testing::TestWithParam<uint32_t> {};

TEST_P(CabacRoundTrip, WholeStateAgreesAfterEveryBin) {
  const uint32_t seed = GetParam();
  const int contexts = 1 + static_cast<int>(seed % 24);
  const auto ops = random_ops(seed, 200000, contexts);
  std::mt19937 rng(seed * 7 + 1);
  std::vector<Context> enc_ctx(static_cast<size_t>(contexts)), dec_ctx;
  for (Context& c : enc_ctx) c = Context::from_init(static_cast<int>(rng() % 128));
  dec_ctx = enc_ctx;

  Encoder e;
  std::vector<uint32_t> ranges;
  ranges.reserve(ops.size());
  for (const Op& op : ops) {
    if (op.kind == Op::kDecision)
      e.decision(enc_ctx[static_cast<size_t>(op.ctx)], op.bin);
    else if (op.kind == Op::kBypass)
      e.bypass(op.bin);
    else
      e.terminate(0);
    ranges.push_back(e.range());
  }
  e.terminate(1);
  const std::vector<uint8_t> bytes = e.take();

  std::vector<Context> replay = dec_ctx;  // the encoder's context states, replayed
  Encoder shadow;
  Decoder d(bytes.data(), bytes.size());
  for (size_t i = 0; i < ops.size(); ++i) {
    const Op& op = ops[i];
    int bin;
    if (op.kind == Op::kDecision) {
      bin = d.decision(dec_ctx[static_cast<size_t>(op.ctx)]);
      shadow.decision(replay[static_cast<size_t>(op.ctx)], op.bin);
      ASSERT_EQ(dec_ctx[static_cast<size_t>(op.ctx)], replay[static_cast<size_t>(op.ctx)])
          << "bin " << i;
    } else if (op.kind == Op::kBypass) {
      bin = d.bypass();
    } else {
      bin = d.terminate();
    }
    ASSERT_EQ(bin, op.bin) << "bin " << i;
    // The encoder's range and the decoder's agree at every step (H.264 9.3.1.2 / 9.3.4).
    ASSERT_EQ(d.range(), ranges[i]) << "bin " << i;
    ASSERT_LT(d.offset(), d.range()) << "bin " << i;
  }
  EXPECT_EQ(d.terminate(), 1);
  EXPECT_FALSE(d.overrun());
  EXPECT_EQ(d.bytes_consumed(), bytes.size());
  EXPECT_EQ(dec_ctx, enc_ctx);
}

INSTANTIATE_TEST_SUITE_P(Seeds, CabacRoundTrip, ::testing::Range(1u, 13u));

// State 63 (init values 0 and 127) stays 63, and an LPS there leaves range 2: a
// renormalisation of 7 bits, the longest. Runs of them, mixed with MPS bins and bypass bins.
TEST(CabacRoundTrip, LpsRunsInTheLastState) {
  for (int init : {0, 127}) {
    std::mt19937 rng(static_cast<uint32_t>(init) + 5);
    std::vector<int> bins(5000), kinds(bins.size());
    Encoder e;
    Context c = Context::from_init(init);
    for (size_t i = 0; i < bins.size(); ++i) {
      kinds[i] = rng() % 4 == 0;  // 1: bypass
      bins[i] = rng() % 3 != 0 ? !c.mps : c.mps;
      if (kinds[i])
        e.bypass(bins[i]);
      else
        e.decision(c, bins[i]);
    }
    e.terminate(1);
    const auto bytes = e.take();
    Decoder d(bytes.data(), bytes.size());
    Context dc = Context::from_init(init);
    for (size_t i = 0; i < bins.size(); ++i) {
      ASSERT_EQ(kinds[i] ? d.bypass() : d.decision(dc), bins[i]) << "init " << init << " bin " << i;
      ASSERT_EQ(dc.state, 63);
    }
    EXPECT_EQ(d.terminate(), 1);
    EXPECT_FALSE(d.overrun());
    EXPECT_EQ(d.bytes_consumed(), bytes.size());
  }
}

// Streams back to back, as in LD frame buffers: each decoder, started where the previous
// one's consumption ends, finds its own stream.
TEST(CabacConcatenated, ConsumptionFindsTheNextStream) {
  std::mt19937 rng(99);
  std::vector<uint8_t> all;
  std::vector<std::vector<int>> bins(40);
  for (auto& b : bins) {
    Encoder e;
    Context c = Context::from_init(static_cast<int>(rng() % 128));
    b.resize(rng() % 300);
    for (int& x : b) {
      x = (rng() % 5) == 0;
      e.decision(c, x);
    }
    e.terminate(1);
    const auto bytes = e.take();
    all.insert(all.end(), bytes.begin(), bytes.end());
  }
  std::mt19937 replay(99);
  size_t at = 0;
  for (const auto& b : bins) {
    Context c = Context::from_init(static_cast<int>(replay() % 128));
    replay();
    for (size_t i = 0; i < b.size(); ++i) replay();
    Decoder d(all.data() + at, all.size() - at);
    for (int x : b) ASSERT_EQ(d.decision(c), x);
    ASSERT_EQ(d.terminate(), 1);
    at += d.bytes_consumed();
  }
  EXPECT_EQ(at, all.size());
}

}  // namespace
}  // namespace famc::cabac
