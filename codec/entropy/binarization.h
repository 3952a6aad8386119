// The binarisations FAMC uses on top of the arithmetic coder, decoder and encoder side.
// Decoding of hostile data stays bounded: an Exp-Golomb prefix longer than 31 bins sets
// `overflow` and yields 0; the caller turns that into an error.
#pragma once

#include <cstdint>

#include "codec/coverage/coverage.h"
#include "codec/entropy/cabac_decoder.h"
#include "codec/entropy/cabac_encoder.h"

namespace famc::cabac {

// The decoders take a Decoder or an Engine (cabac_decoder.h: with_bins).

// k-th order Exp-Golomb in bypass bins: a 1 per prefix step (adding 2^k, then k+1), a 0,
// then k bits MSB first.
template <class Bins>
uint32_t decode_eg_bypass(Bins& d, int k, bool& overflow) {
  uint64_t value = 0;
  int steps = 0;
  while (d.bypass()) {
    value += uint64_t{1} << k;
    ++k;
    if (++steps > 31 || k > 32) {
      overflow = true;
      return 0;
    }
  }
  uint64_t suffix = 0;
  for (int i = k - 1; i >= 0; --i) suffix |= static_cast<uint64_t>(d.bypass()) << i;
  value += suffix;
  if (value > UINT32_MAX) {
    overflow = true;
    return 0;
  }
  return static_cast<uint32_t>(value);
}

inline void encode_eg_bypass(Encoder& e, uint32_t v, int k) {
  uint64_t value = v;
  while (value >= (uint64_t{1} << k)) {
    e.bypass(1);
    value -= uint64_t{1} << k;
    ++k;
  }
  e.bypass(0);
  for (int i = k - 1; i >= 0; --i) e.bypass(static_cast<int>((value >> i) & 1));
}

// unary_exp_golomb with exp_start 2 and one context for both unary bins:
// 0 -> "0", 1 -> "10", v >= 2 -> "11" then EG0(v - 2) in bypass bins.
template <class Bins>
uint32_t decode_ueg2(Bins& d, Context& c, bool& overflow) {
  if (!d.decision(c)) {
    FAMC_COVER(kUeg2Zero);
    return 0;
  }
  if (!d.decision(c)) {
    FAMC_COVER(kUeg2One);
    return 1;
  }
  const uint32_t rest = decode_eg_bypass(d, 0, overflow);
  FAMC_COVER(kUeg2Escape);
  if (rest > 0) FAMC_COVER(kUeg2EscapeLong);
  if (rest > UINT32_MAX - 2) {
    overflow = true;
    return 0;
  }
  return rest + 2;
}

inline void encode_ueg2(Encoder& e, Context& c, uint32_t v) {
  e.decision(c, v != 0);
  if (v == 0) return;
  e.decision(c, v != 1);
  if (v == 1) return;
  encode_eg_bypass(e, v - 2, 0);
}

// Number of bits of the binary representation of v (0 for 0), the reference's nBinaryBits.
inline int binary_bits(uint32_t v) {
  return v ? 32 - __builtin_clz(v) : 0;
}

}  // namespace famc::cabac
