#include "codec/syntax/visitors.h"

#include <cinttypes>
#include <cstdio>
#include <limits>

namespace famc::syntax_rt {

namespace {

std::string position_text(size_t bit_pos) {
  std::string s = "byte " + std::to_string(bit_pos / 8);
  if (bit_pos % 8) s += " bit " + std::to_string(bit_pos % 8);
  return s;
}

int ue_length(uint64_t v) {  // bits of ue(v) for value v
  int n = 0;
  for (uint64_t x = v + 1; x > 1; x >>= 1) ++n;
  return 2 * n + 1;
}

}  // namespace

std::string ElementPath::join(const char* leaf) const {
  std::string s;
  for (const Piece& p : pieces_) {
    s += p.name;
    if (p.index >= 0) {
      s += '[';
      s += std::to_string(p.index);
      s += ']';
    }
    s += '.';
  }
  s += leaf;
  return s;
}

std::string format_unsigned(const FieldDesc& d, uint64_t v) {
  char buf[32];
  switch (d.format) {
    case ValueFormat::kHex2: std::snprintf(buf, sizeof buf, "0x%02" PRIX64, v); break;
    case ValueFormat::kHex4: std::snprintf(buf, sizeof buf, "0x%04" PRIX64, v); break;
    case ValueFormat::kHex8: std::snprintf(buf, sizeof buf, "0x%08" PRIX64, v); break;
    default: std::snprintf(buf, sizeof buf, "%" PRIu64, v); break;
  }
  return buf;
}

std::string format_integer(const FieldDesc& d, int64_t v) {
  if (d.format != ValueFormat::kDecimal) {
    // Hex shows the field's own bits, not the sign extension.
    const int w = d.bit_width ? d.bit_width : 64;
    const uint64_t mask = w >= 64 ? ~uint64_t{0} : (uint64_t{1} << w) - 1;
    return format_unsigned(d, static_cast<uint64_t>(v) & mask);
  }
  return std::to_string(v);
}

std::string format_float(const FieldDesc& d, double v) {
  // printf's %g, as the reference trace: 9 significant digits for f32, 17 for f64.
  char buf[40];
  std::snprintf(buf, sizeof buf, d.type == FieldType::kF32 ? "%.9g" : "%.17g", v);
  return buf;
}

Status VisitorBase::error(StatusCode code, const char* leaf, size_t bit_pos,
                          const std::string& what) const {
  return Status(code,
                path_.join(leaf) + " at " + position_text(base_bits_ + bit_pos) + ": " + what);
}

Status VisitorBase::range_error(const FieldDesc&, const char* leaf, size_t bit_pos,
                                const std::string& value, int64_t lo, int64_t hi,
                                const char* lo_expr, const char* hi_expr) const {
  std::string range = "[" + std::to_string(lo);
  if (lo_expr) range += std::string(" (") + lo_expr + ")";
  range += ", " + std::to_string(hi);
  if (hi_expr) range += std::string(" (") + hi_expr + ")";
  range += "]";
  return error(violation_, leaf, bit_pos, value + " is out of range " + range);
}

Status VisitorBase::check_int(const FieldDesc& d, int64_t v, bool is_unsigned_big, Bounds b,
                              size_t bit_pos) const {
  if (d.has_fixed) {
    if (is_unsigned_big || static_cast<uint64_t>(v) != d.fixed)
      return error(violation_, d.name, bit_pos,
                   format_integer(d, v) + " is not " + format_unsigned(d, d.fixed));
    return Status();
  }
  if (!b.active) return Status();
  if (is_unsigned_big || v < b.lo || v > b.hi)
    return range_error(
        d, d.name, bit_pos,
        is_unsigned_big ? format_unsigned(d, static_cast<uint64_t>(v)) : format_integer(d, v), b.lo,
        b.hi, d.min_expr, d.max_expr);
  return Status();
}

Status VisitorBase::check_bits(const FieldDesc& d, const uint64_t* parts, size_t bit_pos) const {
  for (int i = 0; i < d.num_bits; ++i) {
    const BitFieldDesc& b = d.bits[i];
    if (b.has_range && (parts[i] < b.min || parts[i] > b.max)) {
      std::string leaf = std::string(d.name) + "." + b.name;
      return error(violation_, leaf.c_str(), bit_pos,
                   std::to_string(parts[i]) + " is out of range [" + std::to_string(b.min) + ", " +
                       std::to_string(b.max) + "]");
    }
    if (parts[i] >> b.width) {
      std::string leaf = std::string(d.name) + "." + b.name;
      return error(
          StatusCode::kInvalidArgument, leaf.c_str(), bit_pos,
          std::to_string(parts[i]) + " does not fit in " + std::to_string(b.width) + " bits");
    }
  }
  return Status();
}

Status VisitorBase::check_failed_at(const CheckDesc& c, size_t bit_pos,
                                    std::initializer_list<NamedValue> values) const {
  std::string what = c.rule;
  if (values.size()) {
    what += " (";
    bool first = true;
    for (const NamedValue& nv : values) {
      if (!first) what += ", ";
      first = false;
      what += nv.name;
      what += '=';
      what += std::to_string(nv.value);
    }
    what += ")";
  }
  what += std::string(" [rule ") + c.id + "]";
  return error(violation_, c.element, bit_pos, what);
}

// ---------------------------------------------------------------------------- reader

SyntaxReader::SyntaxReader(const uint8_t* data, size_t size, TraceSink* sink, size_t base_byte)
    : br_(data, size), sink_(sink) {
  base_bits_ = 8 * base_byte;
  limits_.push_back({size * 8, nullptr});
}

Status SyntaxReader::need(const char* leaf, size_t bits, size_t at) const {
  const Limit& lim = limits_.back();
  const size_t left = lim.end_bit - br_.bit_pos();
  if (bits <= left) return Status();
  auto amount = [](size_t b) {
    return b % 8 ? std::to_string(b) + " bits" : std::to_string(b / 8) + " bytes";
  };
  if (lim.by == nullptr)
    return error(StatusCode::kTruncated, leaf, at,
                 "the data ends at byte " + std::to_string((base_bits_ + lim.end_bit) / 8) +
                     ": needs " + amount(bits) + ", " + amount(left) + " left");
  return error(StatusCode::kInvalidStream, leaf, at,
               "needs " + amount(bits) + ", but only " + amount(left) + " are left before byte " +
                   std::to_string((base_bits_ + lim.end_bit) / 8) + ", the end that " + lim.by +
                   " declares");
}

Status SyntaxReader::read_raw(const FieldDesc& d, uint64_t& raw) {
  const size_t at = br_.bit_pos();
  if (is_byte_aligned_type(d.type)) {
    if (!br_.byte_aligned())
      return error(StatusCode::kInvalidStream, d.name, at, "a byte-aligned element is not aligned");
    const int n = byte_width(d.type);
    FAMC_TRY(need(d.name, 8 * static_cast<size_t>(n), at));
    raw = d.endian == Endian::kLittle ? br_.read_le(n) : br_.read_be(n);
    // Sign-extend signed types so that from_raw<T> and int64 comparisons agree.
    switch (d.type) {
      case FieldType::kI8:
        raw = static_cast<uint64_t>(static_cast<int64_t>(static_cast<int8_t>(raw)));
        break;
      case FieldType::kI16:
        raw = static_cast<uint64_t>(static_cast<int64_t>(static_cast<int16_t>(raw)));
        break;
      case FieldType::kI32:
        raw = static_cast<uint64_t>(static_cast<int64_t>(static_cast<int32_t>(raw)));
        break;
      default: break;
    }
    return Status();
  }
  if (d.type == FieldType::kBits) {
    FAMC_TRY(need(d.name, d.bit_width, at));
    raw = br_.read_bits(d.bit_width);
    return Status();
  }
  // Exp-Golomb: leading zeros, a 1, then as many info bits. 31 zeros at most (values < 2^32 - 1,
  // the writer's limit): 32 zeros would give 2^32 - 1 .. 2^33 - 2, which 32-bit fields cannot hold.
  int zeros = 0;
  for (;;) {
    FAMC_TRY(need(d.name, 1, at));
    if (br_.read_bits(1)) break;
    if (++zeros > 31)
      return error(StatusCode::kInvalidStream, d.name, at,
                   "Exp-Golomb code with more than 31 leading zeros");
  }
  FAMC_TRY(need(d.name, static_cast<size_t>(zeros), at));
  const uint64_t code = ((uint64_t{1} << zeros) | br_.read_bits(zeros)) - 1;
  if (d.type == FieldType::kUe) {
    raw = code;
  } else {
    const int64_t mag = static_cast<int64_t>((code + 1) / 2);
    raw = static_cast<uint64_t>(code & 1 ? mag : -mag);
  }
  return Status();
}

Status SyntaxReader::check_count(const char* name, int64_t count, uint64_t min_bits_each) const {
  if (count < 0)
    return error(StatusCode::kInvalidStream, name, br_.bit_pos(),
                 "negative element count " + std::to_string(count));
  // Allocation is bounded by the bytes present: each element takes at least min_bits_each.
  const uint64_t left = bits_left();
  const uint64_t cap = min_bits_each ? left / min_bits_each : (uint64_t{1} << 16);
  if (static_cast<uint64_t>(count) > cap) {
    if (min_bits_each)
      return error(limits_.back().by ? StatusCode::kInvalidStream : StatusCode::kTruncated, name,
                   br_.bit_pos(),
                   std::to_string(count) + " elements of at least " +
                       std::to_string(min_bits_each) + " bits each do not fit in the " +
                       std::to_string(left / 8) + " bytes left");
    return error(
        StatusCode::kInvalidStream, name, br_.bit_pos(),
        std::to_string(count) + " elements is more than the " + std::to_string(cap) + " allowed");
  }
  return Status();
}

Status SyntaxReader::packed(const FieldDesc& d, uint64_t* parts) {
  const size_t at = last_start_ = br_.bit_pos();
  uint64_t raw = 0;
  FAMC_TRY(read_raw(d, raw));
  for (int i = 0; i < d.num_bits; ++i) {
    const BitFieldDesc& b = d.bits[i];
    parts[i] = (raw >> b.pos) & ((uint64_t{1} << b.width) - 1);
  }
  if (sink_) {
    std::string comment;
    for (int i = 0; i < d.num_bits; ++i) {
      if (!*d.bits[i].label) continue;
      if (!comment.empty()) comment += ' ';
      comment += d.bits[i].label;
      comment += '=';
      comment += std::to_string(parts[i]);
    }
    trace_line(d, at, format_unsigned(d, raw), comment);
  }
  return check_bits(d, parts, at);
}

Status SyntaxReader::payload(const PayloadDesc& d, Bytes& bytes, int64_t size) {
  const size_t at = br_.bit_pos();
  if (!br_.byte_aligned())
    return error(StatusCode::kInvalidStream, d.name, at, "payload is not byte-aligned");
  if (size < 0)
    return error(StatusCode::kInvalidStream, d.name, at,
                 "negative payload size " + std::to_string(size));
  // A size beyond SIZE_MAX / 8 would wrap 8 * size: ask for more bits than any buffer holds.
  const uint64_t usize = static_cast<uint64_t>(size);
  FAMC_TRY(need(d.name, usize > SIZE_MAX / 8 ? SIZE_MAX : 8 * static_cast<size_t>(usize), at));
  const uint8_t* p = br_.data() + br_.byte_pos();
  bytes.assign(p, p + size);
  br_.skip_bytes(static_cast<size_t>(size));
  if (payload_observer_)
    payload_observer_(path_.join(d.name), (base_bits_ + at) / 8, static_cast<size_t>(size));
  return Status();
}

Status SyntaxReader::unsized(const PayloadDesc& d, Bytes& bytes,
                             std::initializer_list<int64_t> args) {
  const size_t at = br_.bit_pos();
  if (!br_.byte_aligned())
    return error(StatusCode::kInvalidStream, d.name, at, "payload is not byte-aligned");
  if (!measurer_)
    return error(StatusCode::kUnsupported, d.name, at,
                 "this CABAC stream carries no length and no decoder was given to measure it");
  const size_t avail = bits_left() / 8;
  auto n = measurer_(path_.join(d.name), d, br_.data() + br_.byte_pos(), avail, args.begin(),
                     args.size());
  if (!n.ok()) return error(n.status().code(), d.name, at, n.status().message());
  if (*n > avail)
    return error(StatusCode::kInvalidStream, d.name, at,
                 "the decoded stream needs " + std::to_string(*n) + " bytes, " +
                     std::to_string(avail) + " are left");
  const uint8_t* p = br_.data() + br_.byte_pos();
  bytes.assign(p, p + *n);
  br_.skip_bytes(*n);
  if (sink_ && *d.trace_name) {
    sink_->element_bits(base_bits_ + at, base_bits_ + br_.bit_pos(), path_.join(d.trace_name),
                        std::to_string(*n), "");
  }
  return Status();
}

Status SyntaxReader::push_extent(const FieldDesc& d, uint64_t bytes, size_t start_bit) {
  const Limit& lim = limits_.back();
  const size_t at = br_.bit_pos() - d.bit_width;
  // Compared before multiplying, so that no size wraps around.
  const bool past = start_bit > lim.end_bit || bytes > (lim.end_bit - start_bit) / 8;
  const uint64_t end = past ? 0 : start_bit + 8 * bytes;
  if (past) {
    std::string what = std::to_string(bytes) + " bytes from byte " +
                       std::to_string((base_bits_ + start_bit) / 8) + " run past byte " +
                       std::to_string((base_bits_ + lim.end_bit) / 8);
    if (lim.by == nullptr)
      return error(StatusCode::kTruncated, d.name, at, what + ", the end of the stream");
    return error(StatusCode::kInvalidStream, d.name, at,
                 what + ", the end that " + lim.by + " declares");
  }
  if (end < br_.bit_pos())
    return error(StatusCode::kInvalidStream, d.name, at,
                 std::to_string(bytes) + " bytes end before this element does");
  limits_.push_back({static_cast<size_t>(end), d.name});
  return Status();
}

Status SyntaxReader::pop_extent(const FieldDesc& d, uint64_t bytes, size_t start_bit) {
  const size_t end = limits_.back().end_bit;
  limits_.pop_back();
  if (br_.bit_pos() != end)
    return error(StatusCode::kInvalidStream, d.name, start_bit,
                 "declares " + std::to_string(bytes) + " bytes, but its elements end at byte " +
                     std::to_string((base_bits_ + br_.bit_pos()) / 8) + ", leaving " +
                     std::to_string((end - br_.bit_pos()) / 8) + " bytes unparsed before byte " +
                     std::to_string((base_bits_ + end) / 8));
  return Status();
}

void SyntaxReader::trace_line(const FieldDesc& d, size_t at_bit, const std::string& value,
                              const std::string& comment) {
  sink_->element_bits(base_bits_ + at_bit, base_bits_ + br_.bit_pos(), path_.join(d.name), value,
                      comment);
}

// ---------------------------------------------------------------------------- writer

Status SyntaxWriter::write_raw(const FieldDesc& d, uint64_t raw) {
  if (is_byte_aligned_type(d.type)) {
    if (!bw_.byte_aligned())
      return error(StatusCode::kInvalidArgument, d.name, bw_.bit_pos(),
                   "a byte-aligned element is not aligned");
    const int n = byte_width(d.type);
    if (d.endian == Endian::kLittle)
      bw_.write_le(raw, n);
    else
      bw_.write_be(raw, n);
    return Status();
  }
  if (d.type == FieldType::kBits) {
    if (d.bit_width < 64 && (raw >> d.bit_width))
      return error(
          StatusCode::kInvalidArgument, d.name, bw_.bit_pos(),
          std::to_string(raw) + " does not fit in " + std::to_string(d.bit_width) + " bits");
    bw_.write_bits(raw, d.bit_width);
    return Status();
  }
  uint64_t code = raw;
  if (d.type == FieldType::kSe) {
    const int64_t v = static_cast<int64_t>(raw);
    code = v > 0 ? 2 * static_cast<uint64_t>(v) - 1 : 2 * static_cast<uint64_t>(-v);
  }
  if (code >= UINT32_MAX)
    return error(StatusCode::kInvalidArgument, d.name, bw_.bit_pos(),
                 "too large for an Exp-Golomb code of at most 32 leading zeros");
  const int len = ue_length(code);
  const int zeros = len / 2;
  bw_.write_bits(0, zeros);
  bw_.write_bits(code + 1, zeros + 1);
  return Status();
}

Status SyntaxWriter::packed(const FieldDesc& d, uint64_t* parts) {
  last_start_ = bw_.bit_pos();
  FAMC_TRY(check_bits(d, parts, bw_.bit_pos()));
  uint64_t raw = 0;
  for (int i = 0; i < d.num_bits; ++i) raw |= parts[i] << d.bits[i].pos;
  return write_raw(d, raw);
}

Status SyntaxWriter::payload(const PayloadDesc& d, Bytes& bytes, int64_t size) {
  if (size < 0 || static_cast<uint64_t>(size) != bytes.size())
    return error(StatusCode::kInvalidArgument, d.name, bw_.bit_pos(),
                 "holds " + std::to_string(bytes.size()) + " bytes, but its size element says " +
                     std::to_string(size));
  if (!bw_.byte_aligned())
    return error(StatusCode::kInvalidArgument, d.name, bw_.bit_pos(),
                 "payload is not byte-aligned");
  bw_.write_bytes(bytes.data(), bytes.size());
  return Status();
}

Status SyntaxWriter::unsized(const PayloadDesc& d, Bytes& bytes, std::initializer_list<int64_t>) {
  if (!bw_.byte_aligned())
    return error(StatusCode::kInvalidArgument, d.name, bw_.bit_pos(),
                 "payload is not byte-aligned");
  bw_.write_bytes(bytes.data(), bytes.size());
  return Status();
}

Status SyntaxWriter::check_size(const char* name, size_t have, int64_t count) const {
  if (count < 0 || static_cast<uint64_t>(count) != have)
    return error(StatusCode::kInvalidArgument, name, bw_.bit_pos(),
                 "holds " + std::to_string(have) + " elements, but the syntax asks for " +
                     std::to_string(count));
  return Status();
}

Status SyntaxWriter::check_extent(const FieldDesc& d, uint64_t bytes, size_t start_bit) const {
  const uint64_t bits = bw_.bit_pos() - start_bit;
  const uint64_t actual = (bits + 7) / 8;
  if (bits % 8 != 0)
    return error(StatusCode::kInvalidArgument, d.name, start_bit,
                 "the struct it measures does not end on a byte boundary");
  if (actual != bytes)
    return error(StatusCode::kInvalidArgument, d.name, start_bit,
                 "says " + std::to_string(bytes) + " bytes, but " + std::to_string(actual) +
                     " were written");
  return Status();
}

// ---------------------------------------------------------------------------- sizer

size_t SyntaxSizer::bits_for(const FieldDesc& d, uint64_t raw) {
  if (d.type == FieldType::kUe) return static_cast<size_t>(ue_length(raw));
  if (d.type == FieldType::kSe) {
    const int64_t v = static_cast<int64_t>(raw);
    return static_cast<size_t>(
        ue_length(v > 0 ? 2 * static_cast<uint64_t>(v) - 1 : 2 * static_cast<uint64_t>(-v)));
  }
  return d.bit_width;
}

// ---------------------------------------------------------------------------- coverage

std::string SyntaxCoverage::prefix(const char* element) const {
  std::string s;
  for (const std::string& m : members_) {
    s += m;
    s += '.';
  }
  return s + element;
}

void SyntaxCoverage::value_points(const std::string& at, int64_t v, Bounds b) {
  hit_(at + "=" + std::to_string(v));  // enumerated fields
  if (!b.active) return;
  if (v == b.lo) hit_(at + "=min");
  if (v == b.hi) hit_(at + "=max");
  if (v > b.lo && v < b.hi) hit_(at + ".between");
}

NoError SyntaxCoverage::packed(const FieldDesc& d, uint64_t* parts) {
  for (int i = 0; i < d.num_bits; ++i) {
    const BitFieldDesc& bits = d.bits[i];
    const uint64_t top = bits.width >= 63 ? INT64_MAX : (uint64_t{1} << bits.width) - 1;
    const Bounds range{static_cast<int64_t>(bits.has_range ? bits.min : 0),
                       static_cast<int64_t>(bits.has_range ? bits.max : top), bits.has_range};
    value_points(prefix(bits.name), static_cast<int64_t>(parts[i]), range);
  }
  return {};
}

}  // namespace famc::syntax_rt
