#include "codec/io/float_text.h"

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
#endif

}  // namespace

size_t format_float_g9(float value, char* out) {
#if FAMC_FLOAT_TEXT_SSSE3
  if (has_ssse3()) return float_ssse3(value, out);
#endif
  return format_float(value, out);
}

size_t format_vectors_text(const float* values, size_t count, char* out) {
#if FAMC_FLOAT_TEXT_SSSE3
  if (has_ssse3()) return vectors_text_ssse3(values, count, out);
#endif
  return vectors_text_generic(values, count, out);
}

size_t format_values_lines(const float* values, size_t count, char* out) {
#if FAMC_FLOAT_TEXT_SSSE3
  if (has_ssse3()) return values_lines_ssse3(values, count, out);
#endif
  return values_lines_generic(values, count, out);
}

void append_vectors_text(const float* values, size_t count, std::string& out) {
  const size_t start = out.size();
  out.resize(start + vectors_text_capacity(count));
  out.resize(start + format_vectors_text(values, count, out.data() + start));
}

}  // namespace famc
