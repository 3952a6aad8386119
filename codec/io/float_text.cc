#include "codec/io/float_text.h"

#include "codec/io/float_text_paths.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#endif

namespace famc {

namespace {

__extension__ typedef unsigned __int128 u128;

constexpr uint32_t kPow10u32[10] = {1,      10,      100,      1000,      10000,
                                    100000, 1000000, 10000000, 100000000, 1000000000};
constexpr uint64_t kPow10u64[13] = {1,           10,           100,          1000,      10000,
                                    100000,      1000000,      10000000,     100000000, 1000000000,
                                    10000000000, 100000000000, 1000000000000};

u128 pow10_u128(int p) {  // 0 <= p <= 38
  u128 r = 1;
  for (int i = 0; i < p; ++i) r *= 10;
  return r;
}

struct Pow10Table {
  u128 v[39];
  Pow10Table() {
    for (int p = 0; p <= 38; ++p) v[p] = pow10_u128(p);
  }
};
const Pow10Table& pow10() {
  static const Pow10Table t;
  return t;
}

// Rounds m * 2^e * 10^p to an integer, half to even (printf's rounding of exact values).
// Returns false when the exact computation does not fit in 128 bits.
bool scaled_round(uint32_t m, int e, int p, uint64_t& out) {
  const Pow10Table& t = pow10();
  if (e >= 0) {
    const u128 v = static_cast<u128>(m) << e;  // e <= 104: fits
    if (p >= 0) {
      if (p > 38) return false;
      const u128 r = v * t.v[p];
      out = static_cast<uint64_t>(r);
      return true;
    }
    const int q = -p;
    if (q > 38) return false;
    const u128 div = t.v[q];
    u128 d = v / div;
    const u128 rem = v - d * div;
    const u128 twice = rem * 2;
    if (twice > div || (twice == div && (d & 1))) ++d;
    out = static_cast<uint64_t>(d);
    return true;
  }
  const int s = -e;
  if (p < 0 || p > 31 || s > 126) return false;
  const u128 n = static_cast<u128>(m) * t.v[p];  // < 2^24 * 10^31 < 2^128
  u128 d = n >> s;
  const u128 rem = n - (d << s);
  const u128 half = static_cast<u128>(1) << (s - 1);
  if (rem > half || (rem == half && (d & 1))) ++d;
  out = static_cast<uint64_t>(d);
  return true;
}

// For each biased exponent: the decimal exponent of the binade's smallest value, and the
// smallest mantissa (with its implicit bit) at which the value reaches the next power of ten
// (2^24 when none does; subnormals get their exponent from the mantissa's length instead).
struct ExponentTable {
  int8_t x[256];
  uint32_t threshold[256];
  ExponentTable() {
    for (int biased = 0; biased < 256; ++biased) {
      const int b = biased - 127;  // value in [2^b, 2^(b+1))
      x[biased] = static_cast<int8_t>(floor_log10_pow2(b));
      const double t = std::ceil(std::pow(10.0, x[biased] + 1) / std::ldexp(1.0, b - 23));
      threshold[biased] =
          biased == 0 || biased == 255 || t >= 16777216.0 ? 16777216u : static_cast<uint32_t>(t);
    }
  }
  static int floor_log10_pow2(int b) {  // floor(b log10 2) for |b| < 1700
    return (b >= 0) ? (b * 78913) >> 18 : -((-b * 78913 + (1 << 18) - 1) >> 18);
  }
};
const ExponentTable& exponent_table() {
  static const ExponentTable t;
  return t;
}

size_t fallback(float value, char* out) {
  char buf[64];
  const int n = std::snprintf(buf, sizeof buf, "%.9g", static_cast<double>(value));
  std::memcpy(out, buf, static_cast<size_t>(n));
  return static_cast<size_t>(n);
}

static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "the digit packing assumes little-endian");

// The 8 digits of lo < 10^8 as characters in one register, the first in the lowest byte (the
// host is little-endian), computed in lanes: halves of 4 digits, quarters of 2, then digits
// (the divisions by 100 and 10 as multiplications, exact for these ranges).
inline uint64_t eight_digits(uint32_t lo) {
  const uint64_t halves = (lo / 10000) | static_cast<uint64_t>(lo % 10000) << 32;
  const uint64_t hundreds = ((halves * 10486) >> 20) & 0x0000007F0000007Full;
  const uint64_t quarters = hundreds | (halves - hundreds * 100) << 16;
  const uint64_t tens = ((quarters * 103) >> 10) & 0x000F000F000F000Full;
  return (tens | (quarters - tens * 10) << 8) | 0x3030303030303030ull;
}

// Everything but the infinities and NaNs, which take the fallback.
__attribute__((always_inline)) inline size_t format_finite(float value, uint32_t bits, char* out) {
  const bool negative = bits >> 31;
  const uint32_t biased = (bits >> 23) & 0xFF;
  const uint32_t frac = bits & 0x7FFFFF;
  char* p = out;
  *p = '-';
  p += negative;
  if ((bits & 0x7FFFFFFF) == 0) {
    *p++ = '0';
    return static_cast<size_t>(p - out);
  }
  uint32_t m;
  int e, x;
  if (biased != 0) {
    m = frac | 0x800000u;
    e = static_cast<int>(biased) - 150;
    // The decimal exponent: the binade's, or one more from the threshold on.
    const ExponentTable& t = exponent_table();
    x = t.x[biased] + (m >= t.threshold[biased]);
  } else {
    m = frac;
    e = -149;
    x = ExponentTable::floor_log10_pow2(e + 31 - __builtin_clz(m));  // the checks correct it
  }
  uint64_t d;
  const int s = -e;
  const int p10 = 8 - x;
  if (s > 0 && s < 64 && p10 >= 0 && p10 <= 12) {
    // Common case in 64 bits: m * 10^p10 < 2^24 * 10^12 < 2^64. When the estimate is one
    // short, the value with one power of ten less is that product divided by 10, exactly.
    uint64_t n = m * kPow10u64[p10];
    d = n >> s;
    if (d >= kPow10u32[9]) {
      n /= 10;
      ++x;
      d = n >> s;
    } else if (d < kPow10u32[8] && p10 < 12) {
      n *= 10;
      --x;
      d = n >> s;
    }
    const uint64_t rem = n & ((uint64_t{1} << s) - 1);
    const uint64_t half = uint64_t{1} << (s - 1);
    d += (rem > half) | ((rem == half) & (d & 1));
    if (d >= kPow10u32[9]) {
      d /= 10;
      ++x;
    }
  } else if (!scaled_round(m, e, 8 - x, d)) {
    return fallback(value, out);
  } else if (d >= kPow10u32[9]) {
    ++x;
    if (!scaled_round(m, e, 8 - x, d)) return fallback(value, out);
    if (d >= kPow10u32[9]) {  // rounded up to a power of ten
      d /= 10;
      ++x;
    }
  } else if (d < kPow10u32[8]) {
    --x;
    if (!scaled_round(m, e, 8 - x, d)) return fallback(value, out);
  }
  const uint32_t d9 = static_cast<uint32_t>(d);
  const uint64_t first = '0' + d9 / 100000000;
  const uint64_t rest = eight_digits(d9 % 100000000);
  // Trailing zero digits: the high bytes of `rest` that are '0'.
  const uint64_t values = rest ^ 0x3030303030303030ull;
  const int last = values ? 8 - (__builtin_clzll(values) >> 3) : 0;  // last digit kept, 0..8
  if (x >= -4 && x < 9) {
    // Fixed notation, without a branch on the exponent (mispredicted in mixed data). The
    // digits D = d0 .. d8 are `lo` (d0 .. d7) and `hi` (d8); k = x + 1 integer digits. For
    // k >= 1: D, with the fraction d[k] .. stored over it after the '.'; for k <= 0: "0",
    // then the fraction: -k zeros and D. Whole-register stores: the caller's buffer has room.
    const uint64_t lo = first | rest << 8, hi = rest >> 56;
    const int k = x + 1;
    const int z = k < 0 ? -k : 0;  // zeros after the point when k <= 0
    const uint64_t zeros = ~(~uint64_t{0} << (8 * z)) & 0x3030303030303030ull;
    const bool integer = k >= 1;
    const uint64_t a_lo = integer ? lo : '0';
    const uint64_t b_lo = integer ? rest >> ((8 * (k - 1)) & 63) : lo << (8 * z) | zeros;
    const uint64_t b_hi = integer ? 0 : hi << (8 * z) | (lo >> 1) >> (63 - 8 * z);
    const int j = integer ? k : 1;  // characters before the point
    std::memcpy(p, &a_lo, 8);
    std::memcpy(p + 8, &hi, 8);
    std::memcpy(p + j + 1, &b_lo, 8);
    std::memcpy(p + j + 9, &b_hi, 8);
    p[j] = '.';
    const int fraction = last - k + 1;  // digits after the point, trailing zeros dropped
    p += fraction > 0 ? j + 1 + fraction : j;
    return static_cast<size_t>(p - out);
  }
  *p++ = static_cast<char>(first);
  if (last > 0) {
    *p++ = '.';
    std::memcpy(p, &rest, 8);
    p += last;
  }
  *p++ = 'e';
  int ex = x;
  if (ex < 0) {
    *p++ = '-';
    ex = -ex;
  } else {
    *p++ = '+';
  }
  *p++ = static_cast<char>('0' + ex / 10);
  *p++ = static_cast<char>('0' + ex % 10);
  return static_cast<size_t>(p - out);
}

__attribute__((always_inline)) inline size_t format_float(float value, char* out) {
  uint32_t bits;
  std::memcpy(&bits, &value, 4);
  if (((bits >> 23) & 0xFF) == 0xFF) return fallback(value, out);
  return format_finite(value, bits, out);
}

#if defined(__x86_64__) || defined(__i386__)
#define FAMC_FLOAT_TEXT_SSSE3 1

// Decoded coordinates are nearly all in fixed notation with a normal exponent: for them, a
// path with no branch on the layout. The digits d0 .. d8, '.' and '0' sit in one register
// and a byte shuffle for the count of integer digits k puts them in order ("d0 .. d(k-1) .
// d(k) .." or "0 . 0.. d0 .."), stored at once. Everything else takes format_finite.
// Binades 2^-13 .. 2^22: the value is in [1.2e-4, 8.4e6), fixed notation even once rounded
// up, the decimal exponent x in -4 .. 6, and 2^-s with s = 1 .. 36.
constexpr uint32_t kFastFirstBiased = 127 - 13, kFastBinades = 36;

// kFixedShuffle.m[k + 3]: output byte i takes register byte m[k + 3][i] (digits 0 .. 8,
// '.' 9, '0' 10; 0x80: zero, past the text), for k = -3 .. 7. Built at compile time: no
// guard to check in the loop.
struct FixedShuffle {
  alignas(16) uint8_t m[11][16];
};
constexpr FixedShuffle make_fixed_shuffle() {
  FixedShuffle t{};
  for (int k = -3; k <= 7; ++k) {
    uint8_t* row = t.m[k + 3];
    int i = 0;
    if (k >= 1) {
      for (int d = 0; d < k; ++d) row[i++] = static_cast<uint8_t>(d);
      row[i++] = 9;
      for (int d = k; d < 9; ++d) row[i++] = static_cast<uint8_t>(d);
    } else {
      row[i++] = 10;
      row[i++] = 9;
      for (int z = 0; z < -k; ++z) row[i++] = 10;
      for (int d = 0; d < 9; ++d) row[i++] = static_cast<uint8_t>(d);
    }
    while (i < 16) row[i++] = 0x80;
  }
  return t;
}
constexpr FixedShuffle kFixedShuffle = make_fixed_shuffle();

// `t`: exponent_table(), fetched once per loop (its static's guard costs a call per value
// where it is not inlined).
__attribute__((target("ssse3"), always_inline)) inline size_t format_float_ssse3(
    float value, char* out, const ExponentTable& t) {
  uint32_t bits;
  std::memcpy(&bits, &value, 4);
  const uint32_t biased = (bits >> 23) & 0xFF;
  if (__builtin_expect(biased - kFastFirstBiased >= kFastBinades, 0))
    return format_float(value, out);
  const uint32_t m = (bits & 0x7FFFFF) | 0x800000u;
  const int s = 150 - static_cast<int>(biased);
  int x = t.x[biased] + (m >= t.threshold[biased]);
  const uint64_t n = m * kPow10u64[8 - x];
  const uint64_t whole = n >> s;
  // The estimate of x is exact but at the table's rare rounding edges: those go the long way.
  if (__builtin_expect(whole - kPow10u32[8] >= kPow10u32[9] - kPow10u32[8], 0))
    return format_float(value, out);
  // Rounded half to even: the carry out of the fraction, with the last digit's parity.
  uint32_t d9 = static_cast<uint32_t>((n + (uint64_t{1} << (s - 1)) - 1 + (whole & 1)) >> s);
  if (d9 == kPow10u32[9]) {  // 999999999.5 rounds to the next power of ten
    d9 = kPow10u32[8];
    ++x;
  }
  char* p = out;
  *p = '-';
  p += bits >> 31;
  const uint32_t first = d9 / 100000000, rest = d9 - first * 100000000;
  // The eight digits of `rest` in 16-bit lanes: its halves abcd and efgh four times each,
  // divided by 1000, 100, 10 (multiplications by 2^-16-scaled inverses, then by 2^(16-s),
  // exact below 10^4), the fourth lane the half itself; less ten times the lane before it.
  const uint32_t abcd = rest / 10000, efgh = rest - abcd * 10000;
  __m128i v = _mm_cvtsi32_si128(static_cast<int>(abcd | efgh << 16));
  v = _mm_unpacklo_epi16(v, v);
  v = _mm_unpacklo_epi32(v, v);  // abcd x4, efgh x4
  __m128i q = _mm_mulhi_epu16(v, _mm_setr_epi16(8389, 5243, -13107, 0, 8389, 5243, -13107, 0));
  q = _mm_mulhi_epu16(q, _mm_setr_epi16(1 << 9, 1 << 13, 1 << 13, 0, 1 << 9, 1 << 13, 1 << 13, 0));
  q = _mm_or_si128(q, _mm_and_si128(v, _mm_setr_epi16(0, 0, 0, -1, 0, 0, 0, -1)));
  const __m128i tens = _mm_slli_epi64(_mm_mullo_epi16(q, _mm_set1_epi16(10)), 16);
  const __m128i digits8 = _mm_packus_epi16(_mm_sub_epi16(q, tens), _mm_setzero_si128());
  // The last digit kept (trailing zeros dropped), 0 .. 8, without a branch: the highest bit
  // of d1 .. d8 (bytes of 0 .. 9) shifted up by one is in byte last - 1 (bits 1 .. 4 of
  // it), and the bit added at 0 stands for d0 when they are all zero.
  const uint64_t values = static_cast<uint64_t>(_mm_cvtsi128_si64(digits8));
  const int last = (63 - __builtin_clzll(values << 1 | 1) + 7) >> 3;
  // d0 .. d8 as characters, '.', '0'.
  const __m128i digits = _mm_or_si128(
      _mm_or_si128(_mm_slli_si128(digits8, 1), _mm_cvtsi32_si128(static_cast<int>(first))),
      _mm_setr_epi8('0', '0', '0', '0', '0', '0', '0', '0', '0', '.', '0', 0, 0, 0, 0, 0));
  const int k = x + 1;  // integer digits, -3 .. 7
  const __m128i order = _mm_load_si128(reinterpret_cast<const __m128i*>(kFixedShuffle.m[k + 3]));
  _mm_storeu_si128(reinterpret_cast<__m128i*>(p), _mm_shuffle_epi8(digits, order));
  // Without a branch (mispredicted in mixed data): max(k, 1) characters before the point
  // ("0" when k <= 0), then the point and the fraction, when there is one: -k zeros and the
  // digits (k <= 0), or the digits d[k] .. d[last] (k >= 1), both last - k + 1 characters.
  int fraction = last - k + 1;
  fraction &= ~(fraction >> 31);  // max(fraction, 0), without a branch
  const int length = (k > 0 ? k : 1) + (fraction > 0) + fraction;
  return static_cast<size_t>(p - out) + static_cast<size_t>(length);
}
#endif

// The loops, for format_float and, where the processor has it, format_float_ssse3 (written
// out twice: a template would not take the target attribute).
size_t vectors_text_generic(const float* values, size_t count, char* out) {
  char* p = out;
  for (size_t i = 0; i < count; ++i) {
    p += format_float(values[3 * i], p);
    *p++ = ' ';
    p += format_float(values[3 * i + 1], p);
    *p++ = ' ';
    p += format_float(values[3 * i + 2], p);
    *p++ = '\n';
  }
  return static_cast<size_t>(p - out);
}

size_t values_lines_generic(const float* values, size_t count, char* out) {
  char* p = out;
  for (size_t i = 0; i < count; ++i) {
    p += format_float(values[i], p);
    *p++ = '\n';
  }
  return static_cast<size_t>(p - out);
}

#if FAMC_FLOAT_TEXT_SSSE3
__attribute__((target("ssse3"))) size_t vectors_text_ssse3(const float* values, size_t count,
                                                           char* out) {
  const ExponentTable& t = exponent_table();
  char* p = out;
  for (size_t i = 0; i < count; ++i) {
    p += format_float_ssse3(values[3 * i], p, t);
    *p++ = ' ';
    p += format_float_ssse3(values[3 * i + 1], p, t);
    *p++ = ' ';
    p += format_float_ssse3(values[3 * i + 2], p, t);
    *p++ = '\n';
  }
  return static_cast<size_t>(p - out);
}

__attribute__((target("ssse3"))) size_t values_lines_ssse3(const float* values, size_t count,
                                                           char* out) {
  const ExponentTable& t = exponent_table();
  char* p = out;
  for (size_t i = 0; i < count; ++i) {
    p += format_float_ssse3(values[i], p, t);
    *p++ = '\n';
  }
  return static_cast<size_t>(p - out);
}

__attribute__((target("ssse3"))) size_t float_ssse3(float value, char* out) {
  return format_float_ssse3(value, out, exponent_table());
}

bool has_ssse3() {
  static const bool yes = __builtin_cpu_supports("ssse3");
  return yes;
}

// ---- AVX-512: eight values a step in 64-bit lanes
//
// The fixed-notation path of format_float_ssse3 for eight values at once: exponent, product,
// rounding and digits in lanes, then each value's 16 bytes laid out by a byte shuffle whose
// control is computed from its point position, sign and length, and stored at its running
// offset (a prefix sum of the lengths); each text ends with its separator. In a step with
// values outside the fast binades those take format_float_ssse3 (and the others are copied).
#if defined(__GNUC__) && !defined(__clang__)
// GCC 12 takes the intrinsics' _mm512_undefined_epi32 () for uninitialized reads once inlined.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#endif
#define FAMC_AVX512_TARGET "avx512f,avx512bw,avx512dq,avx512vl,avx512cd"

// 10^(8 - x) (and 10^(7 - x), for values past 10^(x + 1)) for the binade's decimal exponent
// x = -4 .. 6, at x's low four bits: the two-table lane permute reads only those.
struct alignas(64) Pow10Lanes {
  uint64_t v[16];
};
constexpr Pow10Lanes make_pow10_lanes(int less) {
  Pow10Lanes t{};
  for (int x = -4; x <= 6; ++x) t.v[x & 15] = kPow10u64[8 - x - less];
  return t;
}
constexpr Pow10Lanes kPow10Lanes = make_pow10_lanes(0), kPow10LanesLess = make_pow10_lanes(1);

// Each value's bytes before the shuffle: '0' x4, d0 .. d8 (4 .. 12), '.' (13), its separator
// (14), '-' (15). The high halves' constant bits (the characters' '0' bits in 8 .. 12 and the
// three characters) for the separators of a step: lines, or vectors starting at each phase
// (value index mod 3) of "x y z\n".
struct alignas(64) SeparatorLanes {
  uint64_t v[8];
};
constexpr SeparatorLanes make_separator_lanes(bool vectors, int phase) {
  SeparatorLanes t{};
  for (int i = 0; i < 8; ++i) {
    const uint64_t sep = vectors && (phase + i) % 3 != 2 ? ' ' : '\n';
    t.v[i] = 0x3030303030ull | uint64_t{'.'} << 40 | sep << 48 | uint64_t{'-'} << 56;
  }
  return t;
}
constexpr SeparatorLanes kLineSeparators = make_separator_lanes(false, 0);
constexpr SeparatorLanes kVectorSeparators[3] = {
    make_separator_lanes(true, 0), make_separator_lanes(true, 1), make_separator_lanes(true, 2)};
constexpr char kVectorSeparatorChars[3] = {' ', ' ', '\n'};

__attribute__((target(FAMC_AVX512_TARGET), always_inline)) inline __m512i load_lanes(
    const uint64_t* v) {
  return _mm512_load_si512(reinterpret_cast<const void*>(v));
}

// `count` values one at a time, each followed by its separator, the first at `phase` (its
// index mod 3, for vectors): the steps' fallback and the tail. Rare: kept out of the loop.
__attribute__((target("ssse3"), noinline)) char* one_by_one(const float* values, size_t count,
                                                            bool vectors, int phase, char* p) {
  const ExponentTable& t = exponent_table();
  for (size_t j = 0; j < count; ++j) {
    p += format_float_ssse3(values[j], p, t);
    *p++ = vectors ? kVectorSeparatorChars[(phase + j) % 3] : '\n';
  }
  return p;
}

// A step with values of both kinds: the fast ones' texts (`texts`: the even values' four,
// then the odd ones'; `lengths`: a byte each) copied, the others formatted one at a time.
__attribute__((target("ssse3"), noinline)) char* mixed_step(const float* values, const char* texts,
                                                            uint64_t lengths, unsigned fast,
                                                            bool vectors, int phase, char* p) {
  const ExponentTable& t = exponent_table();
  for (int j = 0; j < 8; ++j) {
    if (fast >> j & 1) {
      std::memcpy(p, texts + (j & 1) * 64 + (j >> 1) * 16, 16);
      p += ((lengths >> (8 * j)) & 0xFF) + 1;
    } else {
      p += format_float_ssse3(values[j], p, t);
      *p++ = vectors ? kVectorSeparatorChars[(phase + j) % 3] : '\n';
    }
  }
  return p;
}

// The constants of the steps, in registers for the loop: made opaque to the compiler, which
// would otherwise build most of them again in every step (two instructions each) and turn
// some multiplications into shifts and adds.
struct Avx512Lanes {
  __m512i one, byte_mask, fast_first, fast_binades, fraction_mask, implicit_bit, s_base, log10_2,
      log10_2_bias, pow10_lo, pow10_hi, pow10_less_lo, pow10_less_hi, e9, e8, all_ones,
      half_shift_base, inverse_e8, inverse_e4, e4, inverse_100, hundreds_fold, inverse_10,
      tens_fold, last_base, four, ascii, half_b, iota, byte_one, byte_point, byte_separator,
      byte_minus;
};

__attribute__((target(FAMC_AVX512_TARGET), always_inline)) inline void make_opaque(__m512i& v) {
  __asm__("" : "+v"(v));
}

__attribute__((target(FAMC_AVX512_TARGET), always_inline)) inline Avx512Lanes avx512_lanes() {
  Avx512Lanes k;
  k.one = _mm512_set1_epi64(1);
  k.byte_mask = _mm512_set1_epi64(0xFF);
  k.fast_first = _mm512_set1_epi64(kFastFirstBiased);
  k.fast_binades = _mm512_set1_epi64(kFastBinades);
  k.fraction_mask = _mm512_set1_epi64(0x7FFFFF);
  k.implicit_bit = _mm512_set1_epi64(0x800000);
  k.s_base = _mm512_set1_epi64(150);
  k.log10_2 = _mm512_set1_epi64(78913);
  k.log10_2_bias = _mm512_set1_epi64(127 * 78913);
  k.pow10_lo = load_lanes(kPow10Lanes.v);
  k.pow10_hi = load_lanes(kPow10Lanes.v + 8);
  k.pow10_less_lo = load_lanes(kPow10LanesLess.v);
  k.pow10_less_hi = load_lanes(kPow10LanesLess.v + 8);
  k.e9 = _mm512_set1_epi64(kPow10u32[9]);
  k.e8 = _mm512_set1_epi64(kPow10u32[8]);
  k.all_ones = _mm512_set1_epi64(-1);
  k.half_shift_base = _mm512_set1_epi64(85);
  k.inverse_e8 = _mm512_set1_epi64(1441151881);
  k.inverse_e4 = _mm512_set1_epi64(3518437209u);
  k.e4 = _mm512_set1_epi64(10000);
  k.inverse_100 = _mm512_set1_epi32(5243);
  k.hundreds_fold = _mm512_set1_epi32(6553599);
  k.inverse_10 = _mm512_set1_epi16(6554);
  k.tens_fold = _mm512_set1_epi16(2559);
  k.last_base = _mm512_set1_epi64(71);
  k.four = _mm512_set1_epi64(4);
  k.ascii = _mm512_set1_epi64(0x3030303030303030);
  k.half_b = _mm512_set1_epi8(8);
  k.iota = _mm512_set4_epi32(0x0F0E0D0C, 0x0B0A0908, 0x07060504, 0x03020100);
  k.byte_one = _mm512_set1_epi8(1);
  k.byte_point = _mm512_set1_epi8(13);
  k.byte_separator = _mm512_set1_epi8(14);
  k.byte_minus = _mm512_set1_epi8(15);
  make_opaque(k.one);
  make_opaque(k.byte_mask);
  make_opaque(k.fast_first);
  make_opaque(k.fast_binades);
  make_opaque(k.fraction_mask);
  make_opaque(k.implicit_bit);
  make_opaque(k.s_base);
  make_opaque(k.log10_2);
  make_opaque(k.log10_2_bias);
  make_opaque(k.pow10_lo);
  make_opaque(k.pow10_hi);
  make_opaque(k.pow10_less_lo);
  make_opaque(k.pow10_less_hi);
  make_opaque(k.e9);
  make_opaque(k.e8);
  make_opaque(k.all_ones);
  make_opaque(k.half_shift_base);
  make_opaque(k.inverse_e8);
  make_opaque(k.inverse_e4);
  make_opaque(k.e4);
  make_opaque(k.inverse_100);
  make_opaque(k.hundreds_fold);
  make_opaque(k.inverse_10);
  make_opaque(k.tens_fold);
  make_opaque(k.last_base);
  make_opaque(k.four);
  make_opaque(k.ascii);
  make_opaque(k.half_b);
  make_opaque(k.iota);
  make_opaque(k.byte_one);
  make_opaque(k.byte_point);
  make_opaque(k.byte_separator);
  make_opaque(k.byte_minus);
  return k;
}

__attribute__((target(FAMC_AVX512_TARGET), always_inline)) inline void store16(char* at,
                                                                               __m128i v) {
  _mm_storeu_si128(reinterpret_cast<__m128i*>(at), v);
}

// 128-bit lane `lane` of `v` stored at `at`: a masked store of the whole register from `at`
// less the lane's offset (one instruction; the masked-off bytes are not touched).
__attribute__((target(FAMC_AVX512_TARGET), always_inline)) inline void store_lane(char* at,
                                                                                  int lane,
                                                                                  __m512i v) {
  _mm512_mask_storeu_epi8(
      reinterpret_cast<void*>(reinterpret_cast<uintptr_t>(at) - 16 * static_cast<unsigned>(lane)),
      __mmask64{0xFFFF} << (16 * lane), v);
}

// The shuffle control of four values (one a 128-bit lane) from their fields, each in the low
// byte of the lane's low (half 0) or high (half 8) quadword: output byte i takes register
// byte i + c - (i > point) ('0's, then digits), '.' at the point, the separator at the length,
// '-' before `negative`.
__attribute__((target(FAMC_AVX512_TARGET), always_inline)) inline __m512i layout_control(
    const Avx512Lanes& k, __m512i half, __m512i c, __m512i point, __m512i length,
    __m512i negative) {
  const __m512i iota = k.iota;
  const __m512i pc = _mm512_shuffle_epi8(point, half);
  __m512i t = _mm512_add_epi8(iota, _mm512_shuffle_epi8(c, half));
  t = _mm512_mask_sub_epi8(t, _mm512_cmpgt_epi8_mask(iota, pc), t, k.byte_one);
  t = _mm512_mask_mov_epi8(t, _mm512_cmpeq_epi8_mask(iota, pc), k.byte_point);
  t = _mm512_mask_mov_epi8(t, _mm512_cmplt_epi8_mask(iota, _mm512_shuffle_epi8(negative, half)),
                           k.byte_minus);
  return _mm512_mask_mov_epi8(t, _mm512_cmpeq_epi8_mask(iota, _mm512_shuffle_epi8(length, half)),
                              k.byte_separator);
}

// Formats values[0 .. 8) each followed by its separator at `p`; returns the end. `phase`: the
// first value's index mod 3, for vectors.
__attribute__((target(FAMC_AVX512_TARGET), always_inline)) inline char* step_avx512(
    const Avx512Lanes& k, const float* values, bool vectors, int phase, char* p) {
  const __m512i one = k.one;
  const __m512i bits =
      _mm512_cvtepu32_epi64(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(values)));
  const __m512i biased = _mm512_and_si512(_mm512_srli_epi64(bits, 23), k.byte_mask);
  const unsigned fast =
      _mm512_cmplt_epu64_mask(_mm512_sub_epi64(biased, k.fast_first), k.fast_binades);
  if (__builtin_expect(fast == 0, 0)) return one_by_one(values, 8, vectors, phase, p);
  // (bits & 0x7FFFFF) | 0x800000
  const __m512i m = _mm512_ternarylogic_epi64(bits, k.fraction_mask, k.implicit_bit, 0xEA);
  const __m512i s = _mm512_sub_epi64(k.s_base, biased);
  // The binade's decimal exponent floor((biased - 127) log10 2), then one more from 10^(x + 1)
  // on: exactly when the product with 10^(8 - x) reaches 10^9, which then takes 10^(7 - x).
  const __m512i x0 =
      _mm512_srai_epi64(_mm512_sub_epi64(_mm512_mul_epu32(biased, k.log10_2), k.log10_2_bias), 18);
  const __m512i na = _mm512_mullo_epi64(m, _mm512_permutex2var_epi64(k.pow10_lo, x0, k.pow10_hi));
  const __m512i nb =
      _mm512_mullo_epi64(m, _mm512_permutex2var_epi64(k.pow10_less_lo, x0, k.pow10_less_hi));
  const __mmask8 up = _mm512_cmpge_epu64_mask(_mm512_srlv_epi64(na, s), k.e9);
  const __m512i n = _mm512_mask_blend_epi64(up, na, nb);
  __m512i x = _mm512_mask_add_epi64(x0, up, x0, one);
  // Rounded half to even: + 2^(s - 1) - 1 (all ones >> (65 - s)) + the last digit's parity.
  const __m512i below_half =
      _mm512_srlv_epi64(k.all_ones, _mm512_sub_epi64(biased, k.half_shift_base));
  const __m512i parity = _mm512_and_si512(_mm512_srlv_epi64(n, s), one);
  __m512i d9 = _mm512_srlv_epi64(_mm512_add_epi64(_mm512_add_epi64(n, below_half), parity), s);
  const __mmask8 carry = _mm512_cmpeq_epi64_mask(d9, k.e9);
  d9 = _mm512_mask_mov_epi64(d9, carry, k.e8);
  x = _mm512_mask_add_epi64(x, carry, x, one);
  // The digits: d0 = d9 / 10^8, the rest's halves abcd, efgh (divisions as multiplications by
  // 2^-57- and 2^-45-scaled inverses, exact below 2^30), then as eight_digits does, in lanes.
  const __m512i first = _mm512_srli_epi64(_mm512_mul_epu32(d9, k.inverse_e8), 57);
  const __m512i rest = _mm512_sub_epi64(d9, _mm512_mul_epu32(first, k.e8));
  const __m512i abcd = _mm512_srli_epi64(_mm512_mul_epu32(rest, k.inverse_e4), 45);
  const __m512i efgh = _mm512_sub_epi64(rest, _mm512_mul_epu32(abcd, k.e4));
  const __m512i halves = _mm512_or_si512(abcd, _mm512_slli_epi64(efgh, 32));
  // quarters = hundreds | (halves - 100 hundreds) << 16 = halves << 16 - hundreds (100 << 16
  // less 1), then digits = tens | (quarters - 10 tens) << 8 = quarters << 8 - tens (10 << 8 less
  // 1): one multiplication each (hundreds by 2^-19-scaled 5243, tens by 2^-16-scaled 6554).
  const __m512i hundreds = _mm512_srli_epi16(_mm512_mulhi_epu16(halves, k.inverse_100), 3);
  const __m512i quarters = _mm512_sub_epi32(_mm512_slli_epi32(halves, 16),
                                            _mm512_mullo_epi32(hundreds, k.hundreds_fold));
  const __m512i tens = _mm512_mulhi_epu16(quarters, k.inverse_10);
  const __m512i digits =
      _mm512_sub_epi16(_mm512_slli_epi16(quarters, 8), _mm512_mullo_epi16(tens, k.tens_fold));
  // The last digit kept, 0 .. 8: the byte of d1 .. d8's highest set bit, plus one (0 if none).
  const __m512i last =
      _mm512_srli_epi64(_mm512_sub_epi64(k.last_base, _mm512_lzcnt_epi64(digits)), 3);
  // The layout's fields: `point`, where the '.' goes (after the sign and max(k, 1) = max(x, 0)
  // + 1 characters); `length` (with the point only when there is a fraction); c, the register
  // byte output byte 0 takes: d0 (4) for k >= 1, else "0" and -k zeros come first, less the
  // sign's byte.
  const __m512i zero = _mm512_setzero_si512();
  const __m512i negative = _mm512_srli_epi64(bits, 31);
  const __m512i fraction = _mm512_max_epi64(_mm512_sub_epi64(last, x), zero);
  const __m512i point =
      _mm512_add_epi64(_mm512_add_epi64(_mm512_max_epi64(x, zero), negative), one);
  const __m512i length =
      _mm512_add_epi64(_mm512_add_epi64(point, fraction), _mm512_min_epi64(fraction, one));
  const __m512i c = _mm512_sub_epi64(_mm512_add_epi64(_mm512_min_epi64(x, zero), k.four), negative);
  // Each value's 16 bytes: lo = '0' x4, d0, d1 .. d3; hi = d4 .. d8, '.', separator, '-'.
  const __m512i lo = _mm512_ternarylogic_epi64(_mm512_slli_epi64(first, 32),
                                               _mm512_slli_epi64(digits, 40), k.ascii, 0xFE);
  const __m512i hi =
      _mm512_or_si512(_mm512_srli_epi64(digits, 24),
                      load_lanes(vectors ? kVectorSeparators[phase].v : kLineSeparators.v));
  // Even values in `a`'s lanes, odd ones in `b`'s.
  const __m512i half_a = _mm512_setzero_si512(), half_b = k.half_b;
  const __m512i a = _mm512_shuffle_epi8(_mm512_unpacklo_epi64(lo, hi),
                                        layout_control(k, half_a, c, point, length, negative));
  const __m512i b = _mm512_shuffle_epi8(_mm512_unpackhi_epi64(lo, hi),
                                        layout_control(k, half_b, c, point, length, negative));
  const uint64_t lengths = static_cast<uint64_t>(_mm_cvtsi128_si64(_mm512_cvtepi64_epi8(length)));
  if (__builtin_expect(fast != 0xFF, 0)) {
    alignas(64) char texts[128];
    _mm512_store_si512(texts, a);
    _mm512_store_si512(texts + 64, b);
    return mixed_step(values, texts, lengths, fast, vectors, phase, p);
  }
  // Where each text starts: the bytes of the lengths (with their separators) summed up by a
  // multiplication (at most 8 x 16 < 256 a byte).
  const uint64_t ends = (lengths + 0x0101010101010101ull) * 0x0101010101010101ull;
  store16(p, _mm512_castsi512_si128(a));
  store16(p + (ends & 0xFF), _mm512_castsi512_si128(b));
  for (int j = 1; j < 4; ++j) {
    store_lane(p + ((ends >> (16 * j - 8)) & 0xFF), j, a);
    store_lane(p + ((ends >> (16 * j)) & 0xFF), j, b);
  }
  return p + (ends >> 56);
}

// `count` values each followed by its separator: "x y z\n" (vectors) or "v\n". For vectors,
// three steps a round (8 vectors), so that each step's separators are a constant.
__attribute__((target(FAMC_AVX512_TARGET), always_inline)) inline size_t text_avx512(
    const float* values, size_t count, char* out, bool vectors) {
  const Avx512Lanes k = avx512_lanes();
  char* p = out;
  size_t i = 0;
  const size_t round = vectors ? 24 : 8;
  for (; i + round <= count; i += round) {
    p = step_avx512(k, values + i, vectors, 0, p);
    if (vectors) {
      p = step_avx512(k, values + i + 8, true, 2, p);
      p = step_avx512(k, values + i + 16, true, 1, p);
    }
  }
  p = one_by_one(values + i, count - i, vectors, 0, p);
  return static_cast<size_t>(p - out);
}

__attribute__((target(FAMC_AVX512_TARGET))) size_t vectors_text_avx512(const float* values,
                                                                       size_t count, char* out) {
  return text_avx512(values, 3 * count, out, true);
}

__attribute__((target(FAMC_AVX512_TARGET))) size_t values_lines_avx512(const float* values,
                                                                       size_t count, char* out) {
  return text_avx512(values, count, out, false);
}

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

bool has_avx512() {
  static const bool yes = __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
                          __builtin_cpu_supports("avx512dq") &&
                          __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("avx512cd");
  return yes;
}
#endif

}  // namespace

size_t format_float_g9(float value, char* out) {
#if FAMC_FLOAT_TEXT_SSSE3
  if (has_ssse3()) return float_ssse3(value, out);
#endif
  return format_float(value, out);
}

namespace float_text {

bool path_supported(Path path) {
  switch (path) {
    case Path::kGeneric: return true;
#if FAMC_FLOAT_TEXT_SSSE3
    case Path::kSsse3: return has_ssse3();
    case Path::kAvx512: return has_avx512();
#else
    case Path::kSsse3:
    case Path::kAvx512: return false;
#endif
  }
  return false;
}

Path best_path() {
  if (path_supported(Path::kAvx512)) return Path::kAvx512;
  if (path_supported(Path::kSsse3)) return Path::kSsse3;
  return Path::kGeneric;
}

size_t format_vectors_text(Path path, const float* values, size_t count, char* out) {
  switch (path) {
#if FAMC_FLOAT_TEXT_SSSE3
    case Path::kAvx512: return vectors_text_avx512(values, count, out);
    case Path::kSsse3: return vectors_text_ssse3(values, count, out);
#endif
    default: return vectors_text_generic(values, count, out);
  }
}

size_t format_values_lines(Path path, const float* values, size_t count, char* out) {
  switch (path) {
#if FAMC_FLOAT_TEXT_SSSE3
    case Path::kAvx512: return values_lines_avx512(values, count, out);
    case Path::kSsse3: return values_lines_ssse3(values, count, out);
#endif
    default: return values_lines_generic(values, count, out);
  }
}

}  // namespace float_text

namespace {
// Chosen once: the processor does not change.
const float_text::Path& chosen_path() {
  static const float_text::Path path = float_text::best_path();
  return path;
}
}  // namespace

size_t format_vectors_text(const float* values, size_t count, char* out) {
  return float_text::format_vectors_text(chosen_path(), values, count, out);
}

size_t format_values_lines(const float* values, size_t count, char* out) {
  return float_text::format_values_lines(chosen_path(), values, count, out);
}

void append_vectors_text(const float* values, size_t count, std::string& out) {
  const size_t start = out.size();
  out.resize(start + vectors_text_capacity(count));
  out.resize(start + format_vectors_text(values, count, out.data() + start));
}

}  // namespace famc
