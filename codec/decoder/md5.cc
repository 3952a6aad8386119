#include "codec/decoder/md5.h"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif
#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#define FAMC_MD5_AVX2 1
#endif

#include <algorithm>
#include <cstring>
#include <utility>

namespace famc::decoder {

namespace {

// floor(2^32 |sin(i + 1)|)
constexpr uint32_t kSine[64] = {
    0xd76aa478, 0xe8c7b756, 0x242070db, 0xc1bdceee, 0xf57c0faf, 0x4787c62a, 0xa8304613, 0xfd469501,
    0x698098d8, 0x8b44f7af, 0xffff5bb1, 0x895cd7be, 0x6b901122, 0xfd987193, 0xa679438e, 0x49b40821,
    0xf61e2562, 0xc040b340, 0x265e5a51, 0xe9b6c7aa, 0xd62f105d, 0x02441453, 0xd8a1e681, 0xe7d3fbc8,
    0x21e1cde6, 0xc33707d6, 0xf4d50d87, 0x455a14ed, 0xa9e3e905, 0xfcefa3f8, 0x676f02d9, 0x8d2a4c8a,
    0xfffa3942, 0x8771f681, 0x6d9d6122, 0xfde5380c, 0xa4beea44, 0x4bdecfa9, 0xf6bb4b60, 0xbebfbc70,
    0x289b7ec6, 0xeaa127fa, 0xd4ef3085, 0x04881d05, 0xd9d4d039, 0xe6db99e5, 0x1fa27cf8, 0xc4ac5665,
    0xf4292244, 0x432aff97, 0xab9423a7, 0xfc93a039, 0x655b59c3, 0x8f0ccc92, 0xffeff47d, 0x85845dd1,
    0x6fa87e4f, 0xfe2ce6e0, 0xa3014314, 0x4e0811a1, 0xf7537e82, 0xbd3af235, 0x2ad7d2bb, 0xeb86d391};

// One step of round R (0..3) with message word w, sine constant k and shift S: a constant
// shift, so that the compiler emits a rotate by an immediate (the loop with the shifts in a
// table ran at a third of the speed).
template <int R, int S>
inline uint32_t step(uint32_t a, uint32_t b, uint32_t c, uint32_t d, uint32_t w, uint32_t k) {
  uint32_t f;
  if constexpr (R == 0)
    f = d ^ (b & (c ^ d));  // (b & c) | (~b & d)
  else if constexpr (R == 1)
    f = c ^ (d & (b ^ c));  // (d & b) | (~d & c)
  else if constexpr (R == 2)
    f = b ^ c ^ d;
  else
    f = c ^ (b | ~d);
  const uint32_t x = a + f + k + w;
  return b + ((x << S) | (x >> (32 - S)));
}

#if defined(__SSE2__)
// The four-lane step: as the one above, in each 32-bit lane.
template <int R, int S>
inline __m128i step(__m128i a, __m128i b, __m128i c, __m128i d, __m128i w, uint32_t k) {
  __m128i f;
  if constexpr (R == 0)
    f = _mm_xor_si128(d, _mm_and_si128(b, _mm_xor_si128(c, d)));
  else if constexpr (R == 1)
    f = _mm_xor_si128(c, _mm_and_si128(d, _mm_xor_si128(b, c)));
  else if constexpr (R == 2)
    f = _mm_xor_si128(_mm_xor_si128(b, c), d);
  else
    f = _mm_xor_si128(c, _mm_or_si128(b, _mm_xor_si128(d, _mm_set1_epi32(-1))));
  const __m128i x =
      _mm_add_epi32(_mm_add_epi32(a, f), _mm_add_epi32(_mm_set1_epi32(static_cast<int>(k)), w));
  return _mm_add_epi32(b, _mm_or_si128(_mm_slli_epi32(x, S), _mm_srli_epi32(x, 32 - S)));
}
#endif

// The 16 steps of round R: message word g(i) of step i = 16 R + j, shifts S0..S3 in turn; on
// one hash's words (uint32_t) or four's (__m128i).
constexpr int message_word(int r, int i) {
  return r == 0 ? i : r == 1 ? (5 * i + 1) & 15 : r == 2 ? (3 * i + 5) & 15 : (7 * i) & 15;
}
template <int R, int S0, int S1, int S2, int S3, class T, size_t... J>
inline void md5_round(T& a, T& b, T& c, T& d, const T* w, std::index_sequence<J...>) {
  constexpr auto g = [](int i) { return message_word(R, i); };
  // Four steps a time, the registers rotating as in RFC 1321.
  ((a = step<R, S0>(a, b, c, d, w[g(16 * R + 4 * J)], kSine[16 * R + 4 * J]),
    d = step<R, S1>(d, a, b, c, w[g(16 * R + 4 * J + 1)], kSine[16 * R + 4 * J + 1]),
    c = step<R, S2>(c, d, a, b, w[g(16 * R + 4 * J + 2)], kSine[16 * R + 4 * J + 2]),
    b = step<R, S3>(b, c, d, a, w[g(16 * R + 4 * J + 3)], kSine[16 * R + 4 * J + 3])),
   ...);
}

// One block into one hash's state.
void compress(uint32_t (&s)[4], const uint8_t* p) {
  uint32_t w[16];
  for (int i = 0; i < 16; ++i)
    w[i] = static_cast<uint32_t>(p[4 * i]) | static_cast<uint32_t>(p[4 * i + 1]) << 8 |
           static_cast<uint32_t>(p[4 * i + 2]) << 16 | static_cast<uint32_t>(p[4 * i + 3]) << 24;
  uint32_t a = s[0], b = s[1], c = s[2], d = s[3];
  constexpr auto four = std::make_index_sequence<4>();
  md5_round<0, 7, 12, 17, 22>(a, b, c, d, w, four);
  md5_round<1, 5, 9, 14, 20>(a, b, c, d, w, four);
  md5_round<2, 4, 11, 16, 23>(a, b, c, d, w, four);
  md5_round<3, 6, 10, 15, 21>(a, b, c, d, w, four);
  s[0] += a;
  s[1] += b;
  s[2] += c;
  s[3] += d;
}

}  // namespace

namespace {

// `blocks` consecutive 64-byte blocks of each lane's data, the state s[word][lane] updated.
#if defined(__SSE2__)
void md5_blocks_x4(uint32_t (*s)[16], const uint8_t* const* data, size_t blocks) {
  __m128i a = _mm_loadu_si128(reinterpret_cast<const __m128i*>(s[0])),
          b = _mm_loadu_si128(reinterpret_cast<const __m128i*>(s[1])),
          c = _mm_loadu_si128(reinterpret_cast<const __m128i*>(s[2])),
          d = _mm_loadu_si128(reinterpret_cast<const __m128i*>(s[3]));
  constexpr auto four = std::make_index_sequence<4>();
  for (size_t k = 0; k < blocks; ++k) {
    __m128i w[16];
    for (int i = 0; i < 16; ++i) {
      uint32_t lane[4];
      for (int m = 0; m < 4; ++m) std::memcpy(&lane[m], data[m] + 64 * k + 4 * i, 4);
      w[i] = _mm_set_epi32(static_cast<int>(lane[3]), static_cast<int>(lane[2]),
                           static_cast<int>(lane[1]), static_cast<int>(lane[0]));
    }
    const __m128i a0 = a, b0 = b, c0 = c, d0 = d;
    md5_round<0, 7, 12, 17, 22>(a, b, c, d, w, four);
    md5_round<1, 5, 9, 14, 20>(a, b, c, d, w, four);
    md5_round<2, 4, 11, 16, 23>(a, b, c, d, w, four);
    md5_round<3, 6, 10, 15, 21>(a, b, c, d, w, four);
    a = _mm_add_epi32(a, a0);
    b = _mm_add_epi32(b, b0);
    c = _mm_add_epi32(c, c0);
    d = _mm_add_epi32(d, d0);
  }
  _mm_storeu_si128(reinterpret_cast<__m128i*>(s[0]), a);
  _mm_storeu_si128(reinterpret_cast<__m128i*>(s[1]), b);
  _mm_storeu_si128(reinterpret_cast<__m128i*>(s[2]), c);
  _mm_storeu_si128(reinterpret_cast<__m128i*>(s[3]), d);
}
#else
void md5_blocks_x4(uint32_t (*s)[16], const uint8_t* const* data, size_t blocks) {
  for (int m = 0; m < 4; ++m) {
    uint32_t one[4] = {s[0][m], s[1][m], s[2][m], s[3][m]};
    for (size_t k = 0; k < blocks; ++k) compress(one, data[m] + 64 * k);
    for (int i = 0; i < 4; ++i) s[i][m] = one[i];
  }
}
#endif

#if FAMC_MD5_AVX2
// Eight lanes with AVX2, in a region of that target: md5_round and step for __m256i over
// again, since a template instantiated outside it would not take the target (nor inline).
#pragma GCC push_options
#pragma GCC target("avx2")
template <int R, int S>
inline __m256i step8(__m256i a, __m256i b, __m256i c, __m256i d, __m256i w, uint32_t k) {
  __m256i f;
  if constexpr (R == 0)
    f = _mm256_xor_si256(d, _mm256_and_si256(b, _mm256_xor_si256(c, d)));
  else if constexpr (R == 1)
    f = _mm256_xor_si256(c, _mm256_and_si256(d, _mm256_xor_si256(b, c)));
  else if constexpr (R == 2)
    f = _mm256_xor_si256(_mm256_xor_si256(b, c), d);
  else
    f = _mm256_xor_si256(c, _mm256_or_si256(b, _mm256_xor_si256(d, _mm256_set1_epi32(-1))));
  const __m256i x = _mm256_add_epi32(_mm256_add_epi32(a, f),
                                     _mm256_add_epi32(_mm256_set1_epi32(static_cast<int>(k)), w));
  return _mm256_add_epi32(b,
                          _mm256_or_si256(_mm256_slli_epi32(x, S), _mm256_srli_epi32(x, 32 - S)));
}

template <int R, int S0, int S1, int S2, int S3, size_t... J>
inline void round8(__m256i& a, __m256i& b, __m256i& c, __m256i& d, const __m256i* w,
                   std::index_sequence<J...>) {
  constexpr auto g = [](int i) { return message_word(R, i); };
  ((a = step8<R, S0>(a, b, c, d, w[g(16 * R + 4 * J)], kSine[16 * R + 4 * J]),
    d = step8<R, S1>(d, a, b, c, w[g(16 * R + 4 * J + 1)], kSine[16 * R + 4 * J + 1]),
    c = step8<R, S2>(c, d, a, b, w[g(16 * R + 4 * J + 2)], kSine[16 * R + 4 * J + 2]),
    b = step8<R, S3>(b, c, d, a, w[g(16 * R + 4 * J + 3)], kSine[16 * R + 4 * J + 3])),
   ...);
}

// The message words of block k of the eight lanes: w[i] holds word i of each lane, a
// transposition of the lanes' eight-word halves (loads and shuffles, not 128 single loads).
inline void message_words8(const uint8_t* const* data, size_t k, __m256i* w) {
  for (int half = 0; half < 2; ++half) {
    __m256i r[8];
    for (int m = 0; m < 8; ++m)
      r[m] = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(data[m] + 64 * k + 32 * half));
    __m256i t[8], u[8];
    for (int m = 0; m < 8; m += 2) {
      t[m] = _mm256_unpacklo_epi32(r[m], r[m + 1]);      // words 0 1 | 4 5 of lanes m, m+1
      t[m + 1] = _mm256_unpackhi_epi32(r[m], r[m + 1]);  // words 2 3 | 6 7
    }
    for (int g = 0; g < 8; g += 4) {                         // lanes g .. g+3
      u[g] = _mm256_unpacklo_epi64(t[g], t[g + 2]);          // word 0 | 4
      u[g + 1] = _mm256_unpackhi_epi64(t[g], t[g + 2]);      // word 1 | 5
      u[g + 2] = _mm256_unpacklo_epi64(t[g + 1], t[g + 3]);  // word 2 | 6
      u[g + 3] = _mm256_unpackhi_epi64(t[g + 1], t[g + 3]);  // word 3 | 7
    }
    __m256i* out = w + 8 * half;
    for (int i = 0; i < 4; ++i) {
      out[i] = _mm256_permute2x128_si256(u[i], u[4 + i], 0x20);
      out[i + 4] = _mm256_permute2x128_si256(u[i], u[4 + i], 0x31);
    }
  }
}

void md5_blocks_x8(uint32_t (*s)[16], const uint8_t* const* data, size_t blocks) {
  __m256i a = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(s[0])),
          b = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(s[1])),
          c = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(s[2])),
          d = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(s[3]));
  constexpr auto four = std::make_index_sequence<4>();
  for (size_t k = 0; k < blocks; ++k) {
    __m256i w[16];
    message_words8(data, k, w);
    const __m256i a0 = a, b0 = b, c0 = c, d0 = d;
    round8<0, 7, 12, 17, 22>(a, b, c, d, w, four);
    round8<1, 5, 9, 14, 20>(a, b, c, d, w, four);
    round8<2, 4, 11, 16, 23>(a, b, c, d, w, four);
    round8<3, 6, 10, 15, 21>(a, b, c, d, w, four);
    a = _mm256_add_epi32(a, a0);
    b = _mm256_add_epi32(b, b0);
    c = _mm256_add_epi32(c, c0);
    d = _mm256_add_epi32(d, d0);
  }
  _mm256_storeu_si256(reinterpret_cast<__m256i*>(s[0]), a);
  _mm256_storeu_si256(reinterpret_cast<__m256i*>(s[1]), b);
  _mm256_storeu_si256(reinterpret_cast<__m256i*>(s[2]), c);
  _mm256_storeu_si256(reinterpret_cast<__m256i*>(s[3]), d);
}
#pragma GCC pop_options

// Sixteen lanes with AVX-512F: each round's function in one three-input logic instruction
// (truth tables over (b, c, d) as (A, B, C): F = b ? c : d, G = d ? b : c, H = b ^ c ^ d,
// I = c ^ (b | ~d)) and rotates; the message words transposed eight lanes at a time (on
// this machine as fast as gathers, which would need the lanes at 32-bit offsets).
#pragma GCC push_options
#pragma GCC target("avx512f")
// GCC 12's own intrinsics (their _mm512_undefined_epi32 operand) set off this warning.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
template <int R, int S>
inline __m512i step16(__m512i a, __m512i b, __m512i c, __m512i d, __m512i w, uint32_t k) {
  __m512i f;
  if constexpr (R == 0)
    f = _mm512_ternarylogic_epi32(b, c, d, 0xCA);
  else if constexpr (R == 1)
    f = _mm512_ternarylogic_epi32(d, b, c, 0xCA);
  else if constexpr (R == 2)
    f = _mm512_ternarylogic_epi32(b, c, d, 0x96);
  else
    f = _mm512_ternarylogic_epi32(b, c, d, 0x39);
  const __m512i x = _mm512_add_epi32(_mm512_add_epi32(a, f),
                                     _mm512_add_epi32(_mm512_set1_epi32(static_cast<int>(k)), w));
  return _mm512_add_epi32(b, _mm512_rol_epi32(x, S));
}

template <int R, int S0, int S1, int S2, int S3, size_t... J>
inline void round16(__m512i& a, __m512i& b, __m512i& c, __m512i& d, const __m512i* w,
                    std::index_sequence<J...>) {
  constexpr auto g = [](int i) { return message_word(R, i); };
  ((a = step16<R, S0>(a, b, c, d, w[g(16 * R + 4 * J)], kSine[16 * R + 4 * J]),
    d = step16<R, S1>(d, a, b, c, w[g(16 * R + 4 * J + 1)], kSine[16 * R + 4 * J + 1]),
    c = step16<R, S2>(c, d, a, b, w[g(16 * R + 4 * J + 2)], kSine[16 * R + 4 * J + 2]),
    b = step16<R, S3>(b, c, d, a, w[g(16 * R + 4 * J + 3)], kSine[16 * R + 4 * J + 3])),
   ...);
}

void md5_blocks_x16(uint32_t (*s)[16], const uint8_t* const* data, size_t blocks) {
  __m512i a = _mm512_loadu_si512(s[0]), b = _mm512_loadu_si512(s[1]), c = _mm512_loadu_si512(s[2]),
          d = _mm512_loadu_si512(s[3]);
  constexpr auto four = std::make_index_sequence<4>();
  for (size_t k = 0; k < blocks; ++k) {
    __m512i w[16];
    __m256i lo[16], hi[16];
    message_words8(data, k, lo);
    message_words8(data + 8, k, hi);
    for (int i = 0; i < 16; ++i) w[i] = _mm512_inserti64x4(_mm512_castsi256_si512(lo[i]), hi[i], 1);
    const __m512i a0 = a, b0 = b, c0 = c, d0 = d;
    round16<0, 7, 12, 17, 22>(a, b, c, d, w, four);
    round16<1, 5, 9, 14, 20>(a, b, c, d, w, four);
    round16<2, 4, 11, 16, 23>(a, b, c, d, w, four);
    round16<3, 6, 10, 15, 21>(a, b, c, d, w, four);
    a = _mm512_add_epi32(a, a0);
    b = _mm512_add_epi32(b, b0);
    c = _mm512_add_epi32(c, c0);
    d = _mm512_add_epi32(d, d0);
  }
  _mm512_storeu_si512(s[0], a);
  _mm512_storeu_si512(s[1], b);
  _mm512_storeu_si512(s[2], c);
  _mm512_storeu_si512(s[3], d);
}
#pragma GCC diagnostic pop
#pragma GCC pop_options
#endif

// Blocks a call hashes at most: a lane with none left reads as many from kZeros.
constexpr size_t kBatch = 64;
const uint8_t kZeros[64 * kBatch] = {};

}  // namespace

std::vector<std::string> md5_hex_pieces(size_t texts, size_t piece,
                                        const std::function<size_t(size_t, char*)>& next,
                                        int lanes) {
#if FAMC_MD5_AVX2
  static const bool avx2 = __builtin_cpu_supports("avx2");
  static const bool avx512 = __builtin_cpu_supports("avx512f");
#else
  constexpr bool avx2 = false, avx512 = false;
#endif
  const bool sixteen = avx512 && lanes == 0;
  const bool eight = !sixteen && avx2 && lanes != 4;
  const size_t width = sixteen ? 16 : eight ? 8 : 4;
  std::vector<std::string> out(texts);
  struct Lane {
    std::vector<uint8_t> buf;
    size_t start = 0, end = 0;  // the bytes not hashed yet
    uint64_t hashed = 0;
    bool more = true;
  };
  std::vector<Lane> lane(width);
  for (Lane& l : lane) l.buf.resize(63 + piece);
  for (size_t first = 0; first < texts; first += width) {
    const size_t n = std::min(width, texts - first);
    uint32_t s[4][16];
    for (size_t m = 0; m < 16; ++m) {
      s[0][m] = 0x67452301;
      s[1][m] = 0xefcdab89;
      s[2][m] = 0x98badcfe;
      s[3][m] = 0x10325476;
    }
    for (size_t m = 0; m < width; ++m) lane[m] = {std::move(lane[m].buf), 0, 0, 0, m < n};
    for (;;) {
      // Every lane with less than a block gets its next pieces, its rest moved first.
      size_t blocks = kBatch;
      bool any = false;
      for (size_t m = 0; m < n; ++m) {
        Lane& l = lane[m];
        while (l.more && l.end - l.start < 64) {
          const size_t rest = l.end - l.start;
          std::memmove(l.buf.data(), l.buf.data() + l.start, rest);
          const size_t got = next(first + m, reinterpret_cast<char*>(l.buf.data()) + rest);
          l.start = 0;
          l.end = rest + got;
          l.more = got > 0;
        }
        if (l.end - l.start >= 64) {
          blocks = std::min(blocks, (l.end - l.start) / 64);
          any = true;
        }
      }
      if (!any) break;
      // The lanes with less than a block hash zeros, their state kept aside.
      const uint8_t* data[16];
      uint32_t kept[4][16];
      std::memcpy(kept, s, sizeof s);
      for (size_t m = 0; m < width; ++m) {
        const Lane& l = lane[m];
        data[m] = m < n && l.end - l.start >= 64 ? l.buf.data() + l.start : kZeros;
      }
#if FAMC_MD5_AVX2
      if (sixteen) {
        md5_blocks_x16(s, data, blocks);
      } else if (eight) {
        md5_blocks_x8(s, data, blocks);
      } else
#endif
        md5_blocks_x4(s, data, blocks);
      for (size_t m = 0; m < width; ++m) {
        Lane& l = lane[m];
        if (data[m] == kZeros) {
          for (int i = 0; i < 4; ++i) s[i][m] = kept[i][m];
          continue;
        }
        l.start += 64 * blocks;
        l.hashed += 64 * blocks;
      }
    }
    for (size_t m = 0; m < n; ++m) {
      const Lane& l = lane[m];
      Md5 rest({s[0][m], s[1][m], s[2][m], s[3][m]}, l.hashed);
      rest.update(l.buf.data() + l.start, l.end - l.start);
      out[first + m] = rest.hex();
    }
  }
  return out;
}

Md5::Md5() : s_{0x67452301, 0xefcdab89, 0x98badcfe, 0x10325476} {}

Md5::Md5(const std::array<uint32_t, 4>& state, uint64_t length)
    : s_{state[0], state[1], state[2], state[3]}, length_(length) {}

void Md5::block(const uint8_t* p) {
  compress(s_, p);
}

void Md5::update(const void* data, size_t size) {
  const uint8_t* p = static_cast<const uint8_t*>(data);
  length_ += size;
  if (fill_) {
    const size_t take = std::min(size, sizeof buf_ - fill_);
    std::memcpy(buf_ + fill_, p, take);
    fill_ += take;
    p += take;
    size -= take;
    if (fill_ < sizeof buf_) return;
    block(buf_);
    fill_ = 0;
  }
  for (; size >= 64; p += 64, size -= 64) block(p);
  std::memcpy(buf_, p, size);
  fill_ = size;
}

std::array<uint8_t, 16> Md5::digest() {
  const uint64_t bits = length_ * 8;
  const uint8_t pad = 0x80;
  update(&pad, 1);
  const uint8_t zero[64] = {};
  update(zero, (fill_ <= 56) ? 56 - fill_ : 120 - fill_);
  uint8_t len[8];
  for (int i = 0; i < 8; ++i) len[i] = static_cast<uint8_t>(bits >> (8 * i));
  update(len, 8);
  std::array<uint8_t, 16> out;
  for (int i = 0; i < 16; ++i) out[i] = static_cast<uint8_t>(s_[i / 4] >> (8 * (i % 4)));
  return out;
}

std::string Md5::hex() {
  static const char kHex[] = "0123456789abcdef";
  std::string s;
  for (uint8_t b : digest()) {
    s += kHex[b >> 4];
    s += kHex[b & 15];
  }
  return s;
}

std::string md5_hex(std::string_view text) {
  Md5 m;
  m.update(text.data(), text.size());
  return m.hex();
}

}  // namespace famc::decoder
