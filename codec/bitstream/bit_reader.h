// Bounds-checked reading of bits (MSB first) and byte-aligned little/big-endian words.
// The caller checks bits_left() first; the reads themselves never run past the end.
#pragma once

#include <cstddef>
#include <cstdint>

namespace famc {

class BitReader {
 public:
  BitReader(const uint8_t* data, size_t size) : data_(data), size_bits_(size * 8) {}

  size_t bit_pos() const { return pos_; }
  size_t byte_pos() const { return pos_ >> 3; }
  size_t size_bits() const { return size_bits_; }
  bool byte_aligned() const { return (pos_ & 7) == 0; }
  const uint8_t* data() const { return data_; }

  // n <= 64 and n <= bits left.
  uint64_t read_bits(int n) {
    uint64_t v = 0;
    for (int i = 0; i < n; ++i) {
      const size_t p = pos_++;
      v = (v << 1) | ((data_[p >> 3] >> (7 - (p & 7))) & 1u);
    }
    return v;
  }

  // Byte-aligned, `bytes` <= 8 and <= bytes left.
  uint64_t read_le(int bytes) {
    const uint8_t* p = data_ + (pos_ >> 3);
    uint64_t v = 0;
    for (int i = bytes - 1; i >= 0; --i) v = (v << 8) | p[i];
    pos_ += 8 * static_cast<size_t>(bytes);
    return v;
  }
  uint64_t read_be(int bytes) {
    const uint8_t* p = data_ + (pos_ >> 3);
    uint64_t v = 0;
    for (int i = 0; i < bytes; ++i) v = (v << 8) | p[i];
    pos_ += 8 * static_cast<size_t>(bytes);
    return v;
  }

  void skip_bytes(size_t n) { pos_ += 8 * n; }

 private:
  const uint8_t* data_;
  size_t size_bits_;
  size_t pos_ = 0;
};

}  // namespace famc
