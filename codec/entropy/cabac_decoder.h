// The H.264/AVC arithmetic decoding engine (ITU-T H.264 clause 9.3.3.2) as FAMC uses it.
// The number of bits consumed is exact (9 at the start, then one per renormalisation shift
// and bypass bin, whatever was read ahead): LD frame buffers hold CABAC streams back to back
// with no lengths, and the next stream starts at ceil(bits consumed / 8).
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

// The engine alone, without an observer: a small value. Block decoders copy it (and their
// contexts) into locals for their loops, where the compiler keeps it in registers; as a
// member of a Decoder it would be reloaded after every byte store, which may alias it.
class Engine {
 public:
  Engine(const uint8_t* data, size_t size) : data_(data), size_(size) {
    refill();
    lookahead_ -= 9;  // the offset's first 9 bits
  }

  int decision(Context& c) {
    if (lookahead_ < kMaxShift) refill();
    const uint32_t lps = kRangeTabLps[c.state][(range_ >> 6) & 3];
    const uint32_t mps_range = range_ - lps;
    const uint64_t scaled = static_cast<uint64_t>(mps_range) << lookahead_;
    // Without branches on the bin, which the data decides (masks, not selects, which the
    // compiler may turn back into a branch); then one renormalisation by the range's leading
    // zeros (0 or 1 bit after an MPS, up to 6 after an LPS).
    const uint32_t lps_bin = value_ >= scaled;
    const uint64_t mask = 0 - static_cast<uint64_t>(lps_bin);
    value_ -= scaled & mask;
    const uint32_t range = mps_range ^ ((mps_range ^ lps) & static_cast<uint32_t>(mask));
    const int bin = c.mps ^ static_cast<int>(lps_bin);
    c.mps = static_cast<uint8_t>(c.mps ^ (lps_bin & (c.state == 0)));
    c.state = kTransIdx[lps_bin][c.state];
    const int shift = __builtin_clz(range) - 23;
    range_ = range << shift;
    lookahead_ -= shift;
    return bin;
  }

  int bypass() {
    if (lookahead_ < 1) refill();
    --lookahead_;
    const uint64_t scaled = static_cast<uint64_t>(range_) << lookahead_;
    const bool bin = value_ >= scaled;
    value_ -= bin ? scaled : 0;
    return bin;
  }

  // Fixed-length bypass value, MSB first.
  uint32_t bypass_bits(int n) {
    uint32_t v = 0;
    for (int i = 0; i < n; ++i) v = (v << 1) | static_cast<uint32_t>(bypass());
    return v;
  }

  int terminate() {
    if (lookahead_ < 1) refill();
    range_ -= 2;
    if (value_ >= static_cast<uint64_t>(range_) << lookahead_) return 1;
    if (range_ < 256) {
      range_ <<= 1;
      --lookahead_;
    }
    return 0;
  }

  // Bits read so far: 9 at the start plus one per renormalisation shift and bypass bin.
  size_t bits_consumed() const { return 8 * pos_ - static_cast<size_t>(lookahead_); }
  size_t bytes_consumed() const { return (bits_consumed() + 7) / 8; }
  // True once the engine needed bits beyond the data (they read as 0).
  bool overrun() const { return bits_consumed() > 8 * size_; }
  uint32_t range() const { return range_; }
  uint32_t offset() const { return static_cast<uint32_t>(value_ >> lookahead_); }

 private:
  // The offset is kept with the stream's next bits below it: value_ = offset * 2^lookahead_ +
  // those bits, so that a renormalisation only moves the boundary (lookahead_ -= shift) and
  // the stream is read 32 bits at a time. A decision shifts by at most 7 bits (an LPS in
  // state 63, range 2, which init values 0 and 127 give; 6 from the other states), a bypass
  // or terminate bin by 1.
  static constexpr int kMaxShift = 7;

  // 32 more bits below the offset (9 bits) and the lookahead (fewer than 7): 47 of the 64.
  // Past the end the stream reads as zero bytes, counted in pos_, so that bits_consumed()
  // and overrun() tell.
  void refill() {
    if (pos_ + 4 <= size_) {
      const uint8_t* b = data_ + pos_;
      value_ = value_ << 32 | static_cast<uint64_t>(b[0]) << 24 |
               static_cast<uint64_t>(b[1]) << 16 | static_cast<uint64_t>(b[2]) << 8 | b[3];
      pos_ += 4;
    } else {
      for (int i = 0; i < 4; ++i, ++pos_) value_ = value_ << 8 | (pos_ < size_ ? data_[pos_] : 0);
    }
    lookahead_ += 32;
  }

  const uint8_t* data_;
  size_t size_;
  size_t pos_ = 0;      // bytes moved into value_ (beyond size_: zeros)
  uint64_t value_ = 0;  // offset and lookahead bits
  int lookahead_ = 0;   // stream bits in value_ below the offset
  uint32_t range_ = 510;
};

// The engine with an optional observer, which sees every bin.
class Decoder {
 public:
  Decoder(const uint8_t* data, size_t size) : e_(data, size) {}

  int decision(Context& c) {
    if (observer_) return observed(BinKind::kDecision, &c);
    return e_.decision(c);
  }
  int bypass() {
    if (observer_) return observed(BinKind::kBypass, nullptr);
    return e_.bypass();
  }
  uint32_t bypass_bits(int n) {
    uint32_t v = 0;
    for (int i = 0; i < n; ++i) v = (v << 1) | static_cast<uint32_t>(bypass());
    return v;
  }
  int terminate() {
    if (observer_) return observed(BinKind::kTerminate, nullptr);
    return e_.terminate();
  }

  size_t bits_consumed() const { return e_.bits_consumed(); }
  size_t bytes_consumed() const { return e_.bytes_consumed(); }
  bool overrun() const { return e_.overrun(); }
  uint32_t range() const { return e_.range(); }
  uint32_t offset() const { return e_.offset(); }
  void set_observer(BinObserver* o) { observer_ = o; }
  BinObserver* observer() const { return observer_; }
  void name_context(const Context& c, const char* name, int index = -1) {
    if (observer_) observer_->name_context(&c, name, index);
  }
  // For loops without an observer (see Engine).
  Engine& engine() { return e_; }

 private:
  // The observer sees the engine state before the bin.
  int observed(BinKind kind, Context* c) {
    const Context before = c ? *c : Context{};
    const uint32_t range0 = e_.range(), offset0 = e_.offset();
    const size_t bits0 = e_.bits_consumed();
    const int bin = kind == BinKind::kDecision ? e_.decision(*c)
                    : kind == BinKind::kBypass ? e_.bypass()
                                               : e_.terminate();
    observer_->on_bin(kind, c, before, range0, offset0, bits0, bin);
    return bin;
  }

  Engine e_;
  BinObserver* observer_ = nullptr;
};

// Runs fn(bins, contexts) on the decoder and `contexts` (a Context or a struct of them) when
// the decoder has an observer, else on local copies of its engine and of the contexts
// (written back afterwards), where fn's loops run at full speed. fn is generic: it is
// instantiated for both.
template <class Contexts, class Fn>
auto with_bins(Decoder& d, Contexts& contexts, Fn&& fn) {
  if (d.observer()) return fn(d, contexts);
  Engine e = d.engine();
  Contexts local = contexts;
  auto result = fn(e, local);
  d.engine() = e;
  contexts = local;
  return result;
}

}  // namespace famc::cabac
