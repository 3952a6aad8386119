// Quantisation under a max-error bound (codec/encoder/bounded_quantisation.h): the lifting
// samples stay within their reach and follow the lifting's predictions; the DCT levels of a
// segment stay within the bound at spacings coarser than rounding allows, rate control sees
// the error encode() reconstructs, and the levels chosen cost fewer bytes than rounding's.
// (The encoder's closed loop and threads with them: encoder_test.)
#include "codec/encoder/bounded_quantisation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "codec/decoder/integer_lifting.h"
#include "codec/encoder/encoder.h"
#include "codec/encoder/segment_encoder.h"
#include "codec/famc_stream.h"
#include "codec/mesh/synthetic_animation.h"

namespace famc {
namespace {

TEST(BoundedLiftingSamples, StayWithinReachAndZeroTheDetailsOfARamp) {
  // A ramp: the wider the reach, the more odd samples sit on the line the evens draw (their
  // detail coefficient zero); with two levels either side, all but the ends' one-sided
  // predictions.
  const int len = 40;
  std::vector<double> y(len);
  for (int k = 0; k < len; ++k) y[size_t(k)] = 100.3 + 2.71 * k;
  const std::vector<int> levels = decoder::lifting_levels(len);
  const int low = levels.back() - levels.back() / 2;  // the coarsest band's samples
  std::vector<int64_t> out(len), scratch;
  auto details = [&](const std::vector<int64_t>& samples) {
    std::vector<int64_t> c = samples;
    decoder::forward_integer_lifting(c.data(), len, scratch);
    int nonzero = 0;
    for (int k = low; k < len; ++k) nonzero += c[size_t(k)] != 0;
    return nonzero;
  };
  for (int k = 0; k < len; ++k) out[size_t(k)] = std::llround(y[size_t(k)]);
  int previous = details(out);
  for (double reach : {0.6, 1.0, 2.0}) {
    encoder::bounded_lifting_samples(y.data(), len, reach, 1000, out.data());
    for (int k = 0; k < len; ++k)
      EXPECT_LE(std::fabs(double(out[size_t(k)]) - y[size_t(k)]), reach);
    const int nonzero = details(out);
    EXPECT_LT(nonzero, previous) << "reach " << reach;
    previous = nonzero;
  }
  EXPECT_LE(previous, 2);

  // A wiggly signal: every sample within reach and the range; a reach under half a level
  // gives the rounding.
  for (int k = 0; k < len; ++k) y[size_t(k)] = 20 + 15 * std::sin(0.7 * k) + 3 * std::cos(2.3 * k);
  for (double reach : {0.5, 1.5, 4.0}) {
    encoder::bounded_lifting_samples(y.data(), len, reach, 30, out.data());
    for (int k = 0; k < len; ++k) {
      const double v = double(out[size_t(k)]);
      EXPECT_GE(v, 0);
      EXPECT_LE(v, 30);
      if (y[size_t(k)] >= reach && y[size_t(k)] <= 30 - reach) {
        EXPECT_LE(std::fabs(v - y[size_t(k)]), reach) << "sample " << k << " reach " << reach;
      }
    }
  }
  encoder::bounded_lifting_samples(y.data(), len, 0.3, 1000, out.data());
  for (int k = 0; k < len; ++k) EXPECT_EQ(out[size_t(k)], std::llround(y[size_t(k)]));
}

Animation shape(const std::string& name, size_t vertices, size_t frames) {
  SyntheticOptions o;
  o.vertices = vertices;
  o.frames = frames;
  auto a = synthetic_animation(name, o);
  EXPECT_TRUE(a.ok()) << a.status().message();
  return std::move(*a);
}

TEST(BoundedDctLevels, HoldTheBoundAtCoarserSpacingsForFewerBytes) {
  for (const char* name : {"cloth", "waves", "jelly", "noise"}) {
    const Animation a = shape(name, 300, 24);
    encoder::EncodeOptions o;
    o.clusters = 1;
    encoder::SegmentEncoder se(a, o, 0, static_cast<int>(a.frames));
    ASSERT_TRUE(se.design_motion_model({}).ok());
    // The bound: what rounding reaches at this spacing.
    encoder::CoordQuantisation plain;
    plain.quantum = 2e-3 * se.diagonal();
    const double bound = se.residual_error(1, plain);
    auto rounded = se.encode(1, plain, StreamState(), nullptr);
    ASSERT_TRUE(rounded.ok()) << rounded.status().message();
    size_t smallest = rounded->bytes;
    for (double f : {1.0, 1.5, 2.0}) {
      encoder::CoordQuantisation q = plain;
      q.quantum = plain.quantum * f;
      q.bound = bound;
      auto s = se.encode(1, q, StreamState(), nullptr);
      ASSERT_TRUE(s.ok()) << s.status().message();
      // The rate control's error is the reconstruction's, bounded levels or not.
      EXPECT_EQ(se.residual_error(1, q), s->max_error) << name << " x" << f;
      // At the rounding's own spacing the bound always holds (at worst, the rounding).
      if (f == 1.0) {
        EXPECT_LE(s->max_error, bound) << name;
      }
      if (s->max_error <= bound) smallest = std::min(smallest, s->bytes);
      // Deterministic.
      auto again = se.encode(1, q, StreamState(), nullptr);
      ASSERT_TRUE(again.ok());
      EXPECT_EQ(again->bytes, s->bytes);
      EXPECT_EQ(again->coords, s->coords);
    }
    EXPECT_LT(double(smallest), 0.95 * double(rounded->bytes)) << name;
  }
}

}  // namespace
}  // namespace famc
