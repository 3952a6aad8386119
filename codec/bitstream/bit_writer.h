// Appends bits (MSB first) and byte-aligned little/big-endian words to a byte vector.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace famc {

class BitWriter {
 public:
  explicit BitWriter(std::vector<uint8_t>& out) : out_(out), pos_(out.size() * 8) {}

  size_t bit_pos() const { return pos_; }
  size_t byte_pos() const { return pos_ >> 3; }
  bool byte_aligned() const { return (pos_ & 7) == 0; }

  void write_bits(uint64_t v, int n) {
    for (int i = n - 1; i >= 0; --i) {
      if ((pos_ & 7) == 0) out_.push_back(0);
      if ((v >> i) & 1u) out_.back() |= static_cast<uint8_t>(0x80u >> (pos_ & 7));
      ++pos_;
    }
  }
  void write_le(uint64_t v, int bytes) {
    for (int i = 0; i < bytes; ++i) out_.push_back(static_cast<uint8_t>(v >> (8 * i)));
    pos_ += 8 * static_cast<size_t>(bytes);
  }
  void write_be(uint64_t v, int bytes) {
    for (int i = bytes - 1; i >= 0; --i) out_.push_back(static_cast<uint8_t>(v >> (8 * i)));
    pos_ += 8 * static_cast<size_t>(bytes);
  }
  void write_bytes(const uint8_t* p, size_t n) {
    out_.insert(out_.end(), p, p + n);
    pos_ += 8 * n;
  }

 private:
  std::vector<uint8_t>& out_;
  size_t pos_;
};

}  // namespace famc
