// The H.264/AVC arithmetic decoding engine (ITU-T H.264 clause 9.3.3.2) as FAMC uses it.
// Bits are fetched lazily, one renormalisation at a time (9 at the start), so that the
// number of bytes consumed is exact: LD frame buffers hold CABAC streams back to back with
// no lengths, and the next stream starts at ceil(bits consumed / 8).
#pragma once

#include <cstddef>
#include <cstdint>

#include "codec/entropy/cabac_context.h"
#include "codec/entropy/cabac_tables.h"

namespace famc::cabac {

enum class BinKind : uint8_t { kDecision, kBypass, kTerminate };

// Sees every bin with the engine state before it (for `famc trace --level bins` and tests).
class BinObserver {
 public:
  virtual ~BinObserver() = default;
  // `bits`: bits the decoder had read before this bin.
  virtual void on_bin(BinKind kind, const Context* ctx, Context before, uint32_t range,
                      uint32_t offset, size_t bits, int bin) = 0;
  // Block decoders name their contexts, so that a bin trace can say which one a bin used.
  virtual void name_context(const Context* /*ctx*/, const char* /*name*/, int /*index*/) {}
};

class Decoder {
 public:
  Decoder(const uint8_t* data, size_t size) : data_(data), size_(size) { offset_ = read_bits(9); }

  int decision(Context& c) {
    const Context before = c;
    const uint32_t range0 = range_, offset0 = offset_;
    const size_t bits0 = bits_;
    const uint32_t lps = kRangeTabLps[c.state][(range_ >> 6) & 3];
    range_ -= lps;
    int bin;
    if (offset_ < range_) {
      bin = c.mps;
      c.state = kTransIdxMps[c.state];
      if (range_ < 256) renorm();
    } else {
      offset_ -= range_;
      range_ = lps;
      bin = !c.mps;
      if (c.state == 0) c.mps = static_cast<uint8_t>(1 - c.mps);
      c.state = kTransIdxLps[c.state];
      renorm();
    }
    if (observer_) observer_->on_bin(BinKind::kDecision, &c, before, range0, offset0, bits0, bin);
    return bin;
  }

  int bypass() {
    const uint32_t offset0 = offset_;
    const size_t bits0 = bits_;
    offset_ = (offset_ << 1) | read_bits(1);
    int bin = 0;
    if (offset_ >= range_) {
      offset_ -= range_;
      bin = 1;
    }
    if (observer_)
      observer_->on_bin(BinKind::kBypass, nullptr, Context{}, range_, offset0, bits0, bin);
    return bin;
  }

  // Fixed-length bypass value, MSB first.
  uint32_t bypass_bits(int n) {
    uint32_t v = 0;
    for (int i = 0; i < n; ++i) v = (v << 1) | static_cast<uint32_t>(bypass());
    return v;
  }

  int terminate() {
    const uint32_t range0 = range_, offset0 = offset_;
    const size_t bits0 = bits_;
    range_ -= 2;
    int bin = 1;
    if (offset_ < range_) {
      bin = 0;
      if (range_ < 256) renorm();
    }
    if (observer_)
      observer_->on_bin(BinKind::kTerminate, nullptr, Context{}, range0, offset0, bits0, bin);
    return bin;
  }

  // Bits read so far: 9 at the start plus one per renormalisation shift and bypass bin.
  size_t bits_consumed() const { return bits_; }
  size_t bytes_consumed() const { return (bits_ + 7) / 8; }
  // True once the engine needed bits beyond the data (they read as 0).
  bool overrun() const { return bits_ > 8 * size_; }
  uint32_t range() const { return range_; }
  uint32_t offset() const { return offset_; }
  void set_observer(BinObserver* o) { observer_ = o; }
  BinObserver* observer() const { return observer_; }
  void name_context(const Context& c, const char* name, int index = -1) {
    if (observer_) observer_->name_context(&c, name, index);
  }

 private:
  void renorm() {
    // Shift until range >= 256: range has its top bit at 31 - clz, it must reach bit 8.
    const int n = __builtin_clz(range_) - 23;
    range_ <<= n;
    offset_ = (offset_ << n) | read_bits(n);
  }

  uint32_t read_bits(int n) {  // 1 <= n <= 9
    if (cache_bits_ < n) refill();
    uint32_t v;
    if (cache_bits_ >= n) {
      v = static_cast<uint32_t>(cache_ >> (64 - n));
      cache_ <<= n;
      cache_bits_ -= n;
    } else {
      // Past the end: the missing bits read as zeros, and overrun() tells.
      v = static_cast<uint32_t>(cache_ >> (64 - n));
      cache_ = 0;
      cache_bits_ = 0;
    }
    bits_ += static_cast<size_t>(n);
    return v;
  }

  void refill() {
    while (cache_bits_ <= 56 && pos_ < size_) {
      cache_ |= static_cast<uint64_t>(data_[pos_++]) << (56 - cache_bits_);
      cache_bits_ += 8;
    }
  }

  const uint8_t* data_;
  size_t size_;
  size_t pos_ = 0;      // next byte to move into the cache
  uint64_t cache_ = 0;  // unread bits, top-aligned
  int cache_bits_ = 0;
  size_t bits_ = 0;
  uint32_t range_ = 510;
  uint32_t offset_ = 0;
  BinObserver* observer_ = nullptr;
};

}  // namespace famc::cabac
