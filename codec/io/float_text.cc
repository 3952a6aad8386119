#include "codec/io/float_text.h"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>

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

// For each biased exponent of a normal float, the smallest mantissa (with its implicit bit)
// at which the value reaches the next power of ten of its binade; 2^24 when none does.
struct ExponentTable {
  uint32_t threshold[256];
  ExponentTable() {
    for (int biased = 1; biased < 255; ++biased) {
      const int b = biased - 127;  // value in [2^b, 2^(b+1))
      const int x = (b >= 0) ? (b * 78913) >> 18 : -((-b * 78913 + (1 << 18) - 1) >> 18);
      const double t = std::ceil(std::pow(10.0, x + 1) / std::ldexp(1.0, b - 23));
      threshold[biased] = t >= 16777216.0 ? 16777216u : static_cast<uint32_t>(t);
    }
    threshold[0] = threshold[255] = 16777216u;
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

constexpr char kDigitPairs[] =
    "00010203040506070809101112131415161718192021222324252627282930313233343536373839"
    "40414243444546474849505152535455565758596061626364656667686970717273747576777879"
    "8081828384858687888990919293949596979899";

static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "the digit packing assumes little-endian");

uint64_t pair(uint32_t v) {
  uint16_t p;
  std::memcpy(&p, kDigitPairs + 2 * v, 2);
  return p;
}

// The last 8 of the 9 digits of d as characters in one register (first character in the lowest
// byte, the host being little-endian), so that they are stored whole: byte-wise stores
// followed by a wide load would stall on store forwarding.
uint64_t low8_digits(uint32_t lo) {
  const uint32_t hi4 = lo / 10000, lo4 = lo % 10000;
  return pair(hi4 / 100) | pair(hi4 % 100) << 16 | pair(lo4 / 100) << 32 | pair(lo4 % 100) << 48;
}

}  // namespace

size_t format_float_g9(float value, char* out) {
  uint32_t bits;
  std::memcpy(&bits, &value, 4);
  const bool negative = bits >> 31;
  const uint32_t biased = (bits >> 23) & 0xFF;
  const uint32_t frac = bits & 0x7FFFFF;
  if (biased == 0xFF) return fallback(value, out);
  char* p = out;
  *p = '-';
  p += negative;
  if (biased == 0 && frac == 0) {
    *p++ = '0';
    return static_cast<size_t>(p - out);
  }
  uint32_t m;
  int e;
  if (biased == 0) {
    m = frac;
    e = -149;
  } else {
    m = frac | 0x800000u;
    e = static_cast<int>(biased) - 150;
  }
  // value in [2^b, 2^(b+1)): its decimal exponent is floor(b log10 2) or one more, one more
  // when the mantissa reaches the binade's power of ten (table; the checks below correct it).
  const int b = e + 31 - __builtin_clz(m);
  int x = (b >= 0) ? (b * 78913) >> 18 : -((-b * 78913 + (1 << 18) - 1) >> 18);
  if (biased != 0) x += m >= exponent_table().threshold[biased];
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
  const char first = static_cast<char>('0' + d9 / 100000000);
  const uint64_t rest = low8_digits(d9 % 100000000);
  // Trailing zero digits: the high bytes of `rest` that are '0'.
  const uint64_t values = rest ^ 0x3030303030303030ull;
  const int last = values ? 8 - (__builtin_clzll(values) >> 3) : 0;  // last digit kept, 0..8
  if (x >= 0 && x < 9) {
    // Fixed notation: whole-register stores (the caller's buffer has room), then the length.
    *p = first;
    std::memcpy(p + 1, &rest, 8);
    if (last > x) {
      const uint64_t fraction = rest >> (8 * x);
      std::memcpy(p + x + 2, &fraction, 8);
      p[x + 1] = '.';
      p += last + 2;
    } else {
      p += x + 1;
    }
  } else if (x < 0 && x >= -4) {
    std::memcpy(p, "0.000000", 8);
    p += 1 - x;
    *p = first;
    std::memcpy(p + 1, &rest, 8);
    p += last + 1;
  } else {
    *p++ = first;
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
  }
  return static_cast<size_t>(p - out);
}

size_t format_vectors_text(const float* values, size_t count, char* out) {
  char* p = out;
  for (size_t i = 0; i < count; ++i) {
    p += format_float_g9(values[3 * i], p);
    *p++ = ' ';
    p += format_float_g9(values[3 * i + 1], p);
    *p++ = ' ';
    p += format_float_g9(values[3 * i + 2], p);
    *p++ = '\n';
  }
  return static_cast<size_t>(p - out);
}

void append_vectors_text(const float* values, size_t count, std::string& out) {
  const size_t start = out.size();
  out.resize(start + vectors_text_capacity(count));
  out.resize(start + format_vectors_text(values, count, out.data() + start));
}

}  // namespace famc
