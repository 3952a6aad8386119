#include "tests/symbols_util.h"

#include <cstdio>
#include <fstream>
#include <sstream>

namespace famc::test {

namespace {

// MD5 (RFC 1321).
class Md5 {
 public:
  void update(const uint8_t* p, size_t n) {
    for (size_t i = 0; i < n; ++i) {
      block_[fill_++] = p[i];
      if (fill_ == 64) {
        transform();
        fill_ = 0;
      }
    }
    length_ += n;
  }
  std::string hex() {
    const uint64_t bits = length_ * 8;
    const uint8_t one = 0x80, zero = 0;
    update(&one, 1);
    while (fill_ != 56) update(&zero, 1);
    for (int i = 0; i < 8; ++i) {
      const uint8_t b = static_cast<uint8_t>(bits >> (8 * i));
      update(&b, 1);
    }
    std::string out;
    char buf[3];
    for (uint32_t w : h_)
      for (int i = 0; i < 4; ++i) {
        std::snprintf(buf, sizeof buf, "%02x", (w >> (8 * i)) & 0xFF);
        out += buf;
      }
    return out;
  }

 private:
  static uint32_t rotl(uint32_t x, int c) { return (x << c) | (x >> (32 - c)); }
  void transform() {
    static const uint32_t k[64] = {
        0xd76aa478, 0xe8c7b756, 0x242070db, 0xc1bdceee, 0xf57c0faf, 0x4787c62a, 0xa8304613,
        0xfd469501, 0x698098d8, 0x8b44f7af, 0xffff5bb1, 0x895cd7be, 0x6b901122, 0xfd987193,
        0xa679438e, 0x49b40821, 0xf61e2562, 0xc040b340, 0x265e5a51, 0xe9b6c7aa, 0xd62f105d,
        0x02441453, 0xd8a1e681, 0xe7d3fbc8, 0x21e1cde6, 0xc33707d6, 0xf4d50d87, 0x455a14ed,
        0xa9e3e905, 0xfcefa3f8, 0x676f02d9, 0x8d2a4c8a, 0xfffa3942, 0x8771f681, 0x6d9d6122,
        0xfde5380c, 0xa4beea44, 0x4bdecfa9, 0xf6bb4b60, 0xbebfbc70, 0x289b7ec6, 0xeaa127fa,
        0xd4ef3085, 0x04881d05, 0xd9d4d039, 0xe6db99e5, 0x1fa27cf8, 0xc4ac5665, 0xf4292244,
        0x432aff97, 0xab9423a7, 0xfc93a039, 0x655b59c3, 0x8f0ccc92, 0xffeff47d, 0x85845dd1,
        0x6fa87e4f, 0xfe2ce6e0, 0xa3014314, 0x4e0811a1, 0xf7537e82, 0xbd3af235, 0x2ad7d2bb,
        0xeb86d391};
    static const int r[64] = {7, 12, 17, 22, 7, 12, 17, 22, 7, 12, 17, 22, 7, 12, 17, 22,
                              5, 9,  14, 20, 5, 9,  14, 20, 5, 9,  14, 20, 5, 9,  14, 20,
                              4, 11, 16, 23, 4, 11, 16, 23, 4, 11, 16, 23, 4, 11, 16, 23,
                              6, 10, 15, 21, 6, 10, 15, 21, 6, 10, 15, 21, 6, 10, 15, 21};
    uint32_t m[16];
    for (int i = 0; i < 16; ++i)
      m[i] = static_cast<uint32_t>(block_[4 * i]) | static_cast<uint32_t>(block_[4 * i + 1]) << 8 |
             static_cast<uint32_t>(block_[4 * i + 2]) << 16 |
             static_cast<uint32_t>(block_[4 * i + 3]) << 24;
    uint32_t a = h_[0], b = h_[1], c = h_[2], d = h_[3];
    for (int i = 0; i < 64; ++i) {
      uint32_t f;
      int g;
      if (i < 16) {
        f = (b & c) | (~b & d);
        g = i;
      } else if (i < 32) {
        f = (d & b) | (~d & c);
        g = (5 * i + 1) % 16;
      } else if (i < 48) {
        f = b ^ c ^ d;
        g = (3 * i + 5) % 16;
      } else {
        f = c ^ (b | ~d);
        g = (7 * i) % 16;
      }
      const uint32_t t = d;
      d = c;
      c = b;
      b = b + rotl(a + f + k[i] + m[g], r[i]);
      a = t;
    }
    h_[0] += a;
    h_[1] += b;
    h_[2] += c;
    h_[3] += d;
  }

  uint32_t h_[4] = {0x67452301, 0xefcdab89, 0x98badcfe, 0x10325476};
  uint8_t block_[64] = {};
  size_t fill_ = 0;
  uint64_t length_ = 0;
};

}  // namespace

std::string md5_hex(const std::string& text) {
  Md5 m;
  m.update(reinterpret_cast<const uint8_t*>(text.data()), text.size());
  return m.hex();
}

std::map<std::string, SymbolLine> read_symbols(const std::string& path) {
  std::map<std::string, SymbolLine> out;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ss(line);
    std::string name, count, md5;
    if (!std::getline(ss, name, '\t') || !std::getline(ss, count, '\t') ||
        !std::getline(ss, md5, '\t'))
      continue;
    SymbolLine s;
    s.count = std::stoul(count);
    s.md5 = md5;
    std::getline(ss, s.first);
    out[name] = s;
  }
  return out;
}

std::string symbol_text(const std::vector<int32_t>& values) {
  std::string s;
  for (int32_t v : values) s += std::to_string(v) + '\n';
  return s;
}

std::string symbol_text(const std::vector<int64_t>& values) {
  std::string s;
  for (int64_t v : values) s += std::to_string(v) + '\n';
  return s;
}

std::string symbol_text(const std::vector<float>& values) {
  std::string s;
  char buf[40];
  for (float v : values) {
    std::snprintf(buf, sizeof buf, "%.9g\n", static_cast<double>(v));
    s += buf;
  }
  return s;
}

}  // namespace famc::test
