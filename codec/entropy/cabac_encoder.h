// The H.264/AVC arithmetic encoding engine (ITU-T H.264 clause 9.3.4), producing the
// bytes the FAMC reference encoder produces: the first bit is dropped, outstanding bits
// resolve at the next decided bit, and the final flush writes bit 9, bit 8, a 1, then zeros
// to the byte boundary.
#pragma once

#include <cstdint>
#include <vector>

#include "codec/entropy/cabac_context.h"
#include "codec/entropy/cabac_tables.h"

namespace famc::cabac {

// One decision's interval subdivision and context update (9.3.4.2): `range` becomes the
// sub-range of `bin`; returns what the low end moves by (the MPS sub-range when `bin` is the
// LPS, else 0).
inline uint32_t subdivide(Context& c, int bin, uint32_t& range) {
  const uint32_t lps = kRangeTabLps[c.state][(range >> 6) & 3];
  range -= lps;
  if (bin != c.mps) {
    const uint32_t mps_range = range;
    range = lps;
    if (c.state == 0) c.mps = static_cast<uint8_t>(1 - c.mps);
    c.state = kTransIdxLps[c.state];
    return mps_range;
  }
  c.state = kTransIdxMps[c.state];
  return 0;
}

class Encoder {
 public:
  void decision(Context& c, int bin) {
    low_ += subdivide(c, bin, range_);
    renorm();
  }

  void bypass(int bin) {
    low_ <<= 1;
    if (bin) low_ += range_;
    if (low_ >= 1024) {
      put_bit(1);
      low_ -= 1024;
    } else if (low_ < 512) {
      put_bit(0);
    } else {
      low_ -= 512;
      ++outstanding_;
    }
  }

  void bypass_bits(uint32_t v, int n) {
    for (int i = n - 1; i >= 0; --i) bypass(static_cast<int>((v >> i) & 1));
  }

  // A terminate bin; 1 ends the stream (flush).
  void terminate(int bin) {
    range_ -= 2;
    if (bin) {
      low_ += range_;
      range_ = 2;
      renorm();
      put_bit((low_ >> 9) & 1);
      write_bit((low_ >> 8) & 1);
      write_bit(1);
      while (nbits_ != 0) write_bit(0);
      finished_ = true;
    } else {
      renorm();
    }
  }

  bool finished() const { return finished_; }
  const std::vector<uint8_t>& bytes() const { return out_; }
  std::vector<uint8_t> take() { return std::move(out_); }
  uint32_t low() const { return low_; }
  uint32_t range() const { return range_; }
  uint32_t outstanding() const { return outstanding_; }

 private:
  void renorm() {
    while (range_ < 256) {
      if (low_ < 256) {
        put_bit(0);
      } else if (low_ >= 512) {
        low_ -= 512;
        put_bit(1);
      } else {
        low_ -= 256;
        ++outstanding_;
      }
      range_ <<= 1;
      low_ <<= 1;
    }
  }
  void put_bit(uint32_t b) {
    if (first_) {
      first_ = false;
    } else {
      write_bit(b);
    }
    for (; outstanding_ > 0; --outstanding_) write_bit(1 - b);
  }
  void write_bit(uint32_t b) {
    acc_ = (acc_ << 1) | b;
    if (++nbits_ == 8) {
      out_.push_back(static_cast<uint8_t>(acc_));
      acc_ = 0;
      nbits_ = 0;
    }
  }

  uint32_t low_ = 0;
  uint32_t range_ = 510;
  uint32_t outstanding_ = 0;
  bool first_ = true;
  bool finished_ = false;
  uint32_t acc_ = 0;
  int nbits_ = 0;
  std::vector<uint8_t> out_;
};

// What an Encoder fed the same bins would produce, sized without producing it: every
// renormalisation doubling and every bypass bin puts out exactly one bit (at once or as an
// outstanding bit), the final flush nine more and the first bit is dropped, so the size
// follows from the range alone. Several times cheaper than coding, for choosing between
// codings of the same data; exact (the tests hold it to Encoder).
class SizeCounter {
 public:
  void decision(Context& c, int bin) {
    subdivide(c, bin, range_);
    if (range_ < 256) {
      // range_ >= 2: the doublings that bring it to 256..511.
      const int shift = __builtin_clz(range_) - 23;
      range_ <<= shift;
      bits_ += static_cast<size_t>(shift);
    }
  }
  void bypass(int /*bin*/) { ++bits_; }
  void bypass_bins(size_t n) { bits_ += n; }  // n bypass bins, whatever their values
  void terminate(int bin) {
    range_ -= 2;
    if (bin) {
      // Range 2 renormalises in 7 doublings; the flush adds 3 bits; the first bit is dropped.
      bits_ += 7 + 3 - 1;
      finished_ = true;
    } else if (range_ < 256) {
      range_ <<= 1;
      ++bits_;
    }
  }
  bool finished() const { return finished_; }
  // Bytes of the stream once terminated (the flush pads to a byte).
  size_t bytes() const { return (bits_ + 7) / 8; }

 private:
  uint32_t range_ = 510;
  size_t bits_ = 0;
  bool finished_ = false;
};

}  // namespace famc::cabac
