// The directions the generated visit functions are instantiated for:
//   SyntaxReader  bytes -> structs (strict: ranges, fixed values, extents, checks),
//                 optionally reporting every element to a TraceSink;
//   SyntaxWriter  structs -> bytes, checking every rule before writing;
//   SyntaxSizer   the encoded size of structs, optionally filling size fields;
//   SyntaxCoverage which syntax coverage points parsed structs reach (famc coverage).
// Generated code calls the same members on each; `kReads` tells it which way data flows.
#pragma once

#include <array>
#include <cstring>
#include <functional>
#include <initializer_list>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "codec/bitstream/bit_reader.h"
#include "codec/bitstream/bit_writer.h"
#include "codec/status.h"
#include "codec/syntax/descriptors.h"

namespace famc::syntax_rt {

// What a visitor returns from a call that cannot fail (the sizer's and the coverage walker's
// elements): FAMC_VISIT_TRY compiles no error path behind such a call.
struct NoError {};

// Returns the Status of a visitor call from the enclosing visit body when it is an error.
#define FAMC_VISIT_TRY(expr)                                                   \
  do {                                                                         \
    auto&& famc_visit_result_ = (expr);                                        \
    if constexpr (!std::is_same_v<std::decay_t<decltype(famc_visit_result_)>,  \
                                  ::famc::syntax_rt::NoError>) {               \
      if (!famc_visit_result_.ok()) return ::famc::Status(famc_visit_result_); \
    }                                                                          \
  } while (0)

// Receives the trace: one call per syntax element, in stream order.
class TraceSink {
 public:
  virtual ~TraceSink() = default;
  virtual void element(size_t byte_offset, std::string_view name, std::string_view value,
                       std::string_view comment) = 0;
  // The same, with the element's bits [begin_bit, end_bit) in the stream (the reader and the
  // stream parser call this one); sinks that want only the line take the default.
  virtual void element_bits(size_t begin_bit, size_t end_bit, std::string_view name,
                            std::string_view value, std::string_view comment) {
    (void)end_bit;
    element(begin_bit / 8, name, value, comment);
  }
  virtual void mark(std::string_view text) = 0;
};

// Where the visitor is in the syntax tree: "LD", "frame", ... Names are static strings.
class ElementPath {
 public:
  void push(const char* name, int64_t index) { pieces_.push_back({name, index}); }
  void pop() { pieces_.pop_back(); }
  // "globalMotion.layer[0].cabac_size" for leaf "cabac_size".
  std::string join(const char* leaf) const;
  size_t depth() const { return pieces_.size(); }

 private:
  struct Piece {
    const char* name;
    int64_t index;  // -1: not indexed
  };
  std::vector<Piece> pieces_;
};

// Text of a value as the canonical trace prints it.
std::string format_integer(const FieldDesc& d, int64_t v);
std::string format_unsigned(const FieldDesc& d, uint64_t v);
std::string format_float(const FieldDesc& d, double v);

// Shared by the three directions: the element path and error messages that name
// element, position, value and rule.
class VisitorBase {
 public:
  void enter(const char* name, int64_t index = -1) { path_.push(name, index); }
  void leave() { path_.pop(); }
  const ElementPath& path() const { return path_; }

 protected:
  Status error(StatusCode code, const char* leaf, size_t bit_pos, const std::string& what) const;
  Status range_error(const FieldDesc& d, const char* leaf, size_t bit_pos, const std::string& value,
                     int64_t lo, int64_t hi, const char* lo_expr, const char* hi_expr) const;
  Status check_failed_at(const CheckDesc& c, size_t bit_pos,
                         std::initializer_list<NamedValue> values) const;
  // Range and fixed-value rules of an integer field.
  Status check_int(const FieldDesc& d, int64_t v, bool is_unsigned_big, Bounds b,
                   size_t bit_pos) const;
  Status check_bits(const FieldDesc& d, const uint64_t* parts, size_t bit_pos) const;

  ElementPath path_;
  size_t base_bits_ = 0;  // where the visited data starts in the stream
  // A broken rule is the stream's fault when reading, the caller's when writing.
  StatusCode violation_ = StatusCode::kInvalidStream;
  size_t last_start_ = 0;  // bit position of the last element visited: where checks report
};

namespace detail {
template <class T>
uint64_t to_raw(T v) {
  if constexpr (std::is_same_v<T, float>) {
    uint32_t u;
    std::memcpy(&u, &v, 4);
    return u;
  } else if constexpr (std::is_same_v<T, double>) {
    uint64_t u;
    std::memcpy(&u, &v, 8);
    return u;
  } else {
    return static_cast<uint64_t>(v);
  }
}
template <class T>
T from_raw(uint64_t raw) {
  if constexpr (std::is_same_v<T, float>) {
    const uint32_t u = static_cast<uint32_t>(raw);
    float v;
    std::memcpy(&v, &u, 4);
    return v;
  } else if constexpr (std::is_same_v<T, double>) {
    double v;
    std::memcpy(&v, &raw, 8);
    return v;
  } else {
    return static_cast<T>(raw);  // two's complement truncation: sign comes back for signed T
  }
}
}  // namespace detail

class SyntaxReader : public VisitorBase {
 public:
  static constexpr bool kReads = true;
  static constexpr bool kMayFixSizes = false;
  static constexpr bool kCovers = false;
  static constexpr bool kChecksRules = true;
  // Finds the length of a payload that carries none (a CABAC stream inside an LD buffer).
  // `path`: the element ("LD.coord.sigMapAndSigns"); `args`: the values the table lists in
  // the element's `args`.
  using Measurer = std::function<StatusOr<size_t>(const std::string& path, const PayloadDesc&,
                                                  const uint8_t* data, size_t avail,
                                                  const int64_t* args, size_t nargs)>;

  // `base_byte`: where `data` starts in the stream, for the offsets of traces and errors.
  SyntaxReader(const uint8_t* data, size_t size, TraceSink* sink = nullptr, size_t base_byte = 0);

  void set_measurer(Measurer m) { measurer_ = std::move(m); }
  // Told where every payload with a size element starts in the stream, its element path
  // ("partition.bytes") and its length.
  using PayloadObserver =
      std::function<void(const std::string& path, size_t byte_offset, size_t size)>;
  void set_payload_observer(PayloadObserver o) { payload_observer_ = std::move(o); }
  bool tracing() const { return sink_ != nullptr; }
  bool fixes_sizes() const { return false; }
  size_t bit_pos() const { return br_.bit_pos(); }
  size_t byte_pos() const { return br_.byte_pos(); }
  size_t bits_left() const { return limits_.back().end_bit - br_.bit_pos(); }

  template <class T>
  Status scalar(const FieldDesc& d, T& value, Bounds b) {
    const size_t at = last_start_ = br_.bit_pos();
    uint64_t raw = 0;
    FAMC_TRY(read_raw(d, raw));
    value = detail::from_raw<T>(raw);
    if constexpr (std::is_floating_point_v<T>) {
      if (sink_) trace_line(d, at, format_float(d, value), "");
    } else {
      FAMC_TRY(check_int(d, static_cast<int64_t>(value),
                         std::is_unsigned_v<T> && sizeof(T) == 8 && raw > INT64_MAX, b, at));
      if (sink_) trace_line(d, at, text_of(d, value), "");
    }
    return Status();
  }

  template <class T, size_t N>
  Status array(const FieldDesc& d, std::array<T, N>& a, Bounds b) {
    return read_elements(d, a.data(), N, b);
  }
  template <class T>
  Status array(const FieldDesc& d, std::vector<T>& a, int64_t count, Bounds b) {
    FAMC_TRY(check_count(d.name, count, min_bits_of(d)));
    a.assign(static_cast<size_t>(count), T{});
    return read_elements(d, a.data(), a.size(), b);
  }

  // A packed field: parts[i] receives the value of d.bits[i].
  Status packed(const FieldDesc& d, uint64_t* parts);

  Status payload(const PayloadDesc& d, Bytes& bytes, int64_t size);
  Status unsized(const PayloadDesc& d, Bytes& bytes, std::initializer_list<int64_t> args);

  template <class T>
  Status elements(const char* name, std::vector<T>& v, int64_t count, uint64_t min_bits_each) {
    FAMC_TRY(check_count(name, count, min_bits_each));
    v.assign(static_cast<size_t>(count), T{});
    return Status();
  }

  template <class T>
  Status begin_extent(const FieldDesc& d, T& value, size_t start_bit) {
    return push_extent(d, static_cast<uint64_t>(value), start_bit);
  }
  template <class T>
  Status end_extent(const FieldDesc& d, T& value, size_t start_bit) {
    return pop_extent(d, static_cast<uint64_t>(value), start_bit);
  }

  // Reported at the start of the element read last (the check's element, usually).
  Status check_failed(const CheckDesc& c, std::initializer_list<NamedValue> values) const {
    return check_failed_at(c, last_start_, values);
  }
  void mark(std::string_view text) {
    if (sink_) sink_->mark(text);
  }

 private:
  struct Limit {
    size_t end_bit;
    const char* by;  // nullptr: the end of the data
  };
  Status need(const char* leaf, size_t bits, size_t at) const;
  Status read_raw(const FieldDesc& d, uint64_t& raw);
  Status check_count(const char* name, int64_t count, uint64_t min_bits_each) const;
  Status push_extent(const FieldDesc& d, uint64_t bytes, size_t start_bit);
  Status pop_extent(const FieldDesc& d, uint64_t bytes, size_t start_bit);
  static uint64_t min_bits_of(const FieldDesc& d) {
    return d.type == FieldType::kUe || d.type == FieldType::kSe ? 1 : d.bit_width;
  }
  template <class T>
  std::string text_of(const FieldDesc& d, T v) const {
    if constexpr (std::is_signed_v<T>)
      return format_integer(d, static_cast<int64_t>(v));
    else
      return format_unsigned(d, static_cast<uint64_t>(v));
  }
  template <class T>
  Status read_elements(const FieldDesc& d, T* a, size_t n, Bounds b) {
    const size_t at = br_.bit_pos();
    FAMC_TRY(need(d.name, n * min_bits_of(d), at));
    std::string text;
    for (size_t i = 0; i < n; ++i) {
      uint64_t raw = 0;
      FAMC_TRY(read_raw(d, raw));
      a[i] = detail::from_raw<T>(raw);
      if constexpr (!std::is_floating_point_v<T>) {
        FAMC_TRY(check_int(d, static_cast<int64_t>(a[i]), false, b, at));
      }
      if (sink_) {
        if (i) text += ' ';
        if constexpr (std::is_floating_point_v<T>)
          text += format_float(d, a[i]);
        else
          text += text_of(d, a[i]);
      }
    }
    if (sink_) trace_line(d, at, text, "");
    return Status();
  }
  void trace_line(const FieldDesc& d, size_t at_bit, const std::string& value,
                  const std::string& comment);

  BitReader br_;
  TraceSink* sink_;
  Measurer measurer_;
  PayloadObserver payload_observer_;
  std::vector<Limit> limits_;
};

class SyntaxWriter : public VisitorBase {
 public:
  static constexpr bool kReads = false;
  static constexpr bool kMayFixSizes = false;
  static constexpr bool kCovers = false;
  static constexpr bool kChecksRules = true;

  explicit SyntaxWriter(std::vector<uint8_t>& out) : bw_(out) {
    violation_ = StatusCode::kInvalidArgument;
  }

  bool tracing() const { return false; }
  bool fixes_sizes() const { return false; }
  size_t bit_pos() const { return bw_.bit_pos(); }

  template <class T>
  Status scalar(const FieldDesc& d, T& value, Bounds b) {
    last_start_ = bw_.bit_pos();
    if constexpr (!std::is_floating_point_v<T>) {
      FAMC_TRY(check_int(
          d, static_cast<int64_t>(value),
          std::is_unsigned_v<T> && sizeof(T) == 8 && static_cast<uint64_t>(value) > INT64_MAX, b,
          bw_.bit_pos()));
    }
    return write_raw(d, detail::to_raw(value));
  }
  template <class T, size_t N>
  Status array(const FieldDesc& d, std::array<T, N>& a, Bounds b) {
    for (auto& x : a) FAMC_TRY(scalar(d, x, b));
    return Status();
  }
  template <class T>
  Status array(const FieldDesc& d, std::vector<T>& a, int64_t count, Bounds b) {
    FAMC_TRY(check_size(d.name, a.size(), count));
    for (auto& x : a) FAMC_TRY(scalar(d, x, b));
    return Status();
  }
  Status packed(const FieldDesc& d, uint64_t* parts);
  Status payload(const PayloadDesc& d, Bytes& bytes, int64_t size);
  Status unsized(const PayloadDesc& d, Bytes& bytes, std::initializer_list<int64_t> args);
  template <class T>
  Status elements(const char* name, std::vector<T>& v, int64_t count, uint64_t) {
    return check_size(name, v.size(), count);
  }
  template <class T>
  Status begin_extent(const FieldDesc&, T&, size_t) {
    return Status();
  }
  template <class T>
  Status end_extent(const FieldDesc& d, T& value, size_t start_bit) {
    return check_extent(d, static_cast<uint64_t>(value), start_bit);
  }
  Status check_failed(const CheckDesc& c, std::initializer_list<NamedValue> values) const {
    return check_failed_at(c, last_start_, values);
  }
  void mark(std::string_view) {}

 private:
  Status write_raw(const FieldDesc& d, uint64_t raw);
  Status check_size(const char* name, size_t have, int64_t count) const;
  Status check_extent(const FieldDesc& d, uint64_t bytes, size_t start_bit) const;

  BitWriter bw_;
};

// Counts the bits the writer would produce. With fix_sizes, it first sets every size
// element from what it measures (payload lengths, extents), so that an encoder can
// fill a struct and leave the size fields to it.
class SyntaxSizer : public VisitorBase {
 public:
  static constexpr bool kReads = false;
  static constexpr bool kMayFixSizes = true;
  static constexpr bool kCovers = false;
  static constexpr bool kChecksRules = false;  // rules are the writer's business

  explicit SyntaxSizer(bool fix_sizes = false) : fix_(fix_sizes) {}

  bool tracing() const { return false; }
  bool fixes_sizes() const { return fix_; }
  size_t bit_pos() const { return bits_; }
  size_t bits() const { return bits_; }
  size_t bytes() const { return (bits_ + 7) / 8; }

  template <class T>
  NoError scalar(const FieldDesc& d, T& value, Bounds) {
    bits_ += bits_for(d, detail::to_raw(value));
    return {};
  }
  template <class T, size_t N>
  NoError array(const FieldDesc& d, std::array<T, N>& a, Bounds) {
    for (auto& x : a) bits_ += bits_for(d, detail::to_raw(x));
    return {};
  }
  template <class T>
  NoError array(const FieldDesc& d, std::vector<T>& a, int64_t, Bounds) {
    for (auto& x : a) bits_ += bits_for(d, detail::to_raw(x));
    return {};
  }
  NoError packed(const FieldDesc& d, uint64_t*) {
    bits_ += d.bit_width;
    return {};
  }
  NoError payload(const PayloadDesc&, Bytes& bytes, int64_t) {
    bits_ += 8 * bytes.size();
    return {};
  }
  NoError unsized(const PayloadDesc&, Bytes& bytes, std::initializer_list<int64_t>) {
    bits_ += 8 * bytes.size();
    return {};
  }
  template <class T>
  Status elements(const char* name, std::vector<T>& v, int64_t count, uint64_t) {
    // Fixing up, a list of structs takes the length the syntax asks for (new entries are
    // defaults: typically absent layers); scalar arrays stay the caller's business.
    if (fix_ && count >= 0 && count <= (int64_t{1} << 20)) v.resize(static_cast<size_t>(count));
    if (static_cast<int64_t>(v.size()) != count)
      return error(StatusCode::kInvalidArgument, name, bits_,
                   "holds " + std::to_string(v.size()) + " elements, the syntax asks for " +
                       std::to_string(count));
    return Status();
  }
  template <class T>
  NoError begin_extent(const FieldDesc&, T&, size_t) {
    return {};
  }
  template <class T>
  NoError end_extent(const FieldDesc&, T& value, size_t start_bit) {
    if (fix_) value = static_cast<T>((bits_ - start_bit + 7) / 8);
    return {};
  }
  void mark(std::string_view) {}

 private:
  static size_t bits_for(const FieldDesc& d, uint64_t raw);
  bool fix_;
  size_t bits_ = 0;
};

// Walks structs that a reader filled and names the syntax coverage points they reach, in the
// form the generator lists them (kSyntaxCoveragePoints): "<member path>.<element><suffix>",
// where the member path is the chain of member names from the root, without indices, and the
// suffix is "=V" (a value of an enumerated field), "=min", "=max", ".between" (strictly inside
// the declared range), ".present" / ".absent" (an element's cond) or ".empty" / ".nonempty"
// (a counted list). It reports candidates; the caller ignores the names that are not points.
class SyntaxCoverage : public VisitorBase {
 public:
  static constexpr bool kReads = false;
  static constexpr bool kMayFixSizes = false;
  static constexpr bool kCovers = true;
  static constexpr bool kChecksRules = false;  // a read struct kept them
  using Hit = std::function<void(const std::string& point)>;

  // `root`: the member path the visited struct sits at ("" for AnimationSegment).
  SyntaxCoverage(Hit hit, std::string root = "") : hit_(std::move(hit)) {
    if (!root.empty()) members_.push_back(std::move(root));
  }

  bool tracing() const { return false; }
  bool fixes_sizes() const { return false; }
  size_t bit_pos() const { return 0; }

  // Generated code: the member path, and the outcome of each cond.
  void enter_member(const char* name) { members_.emplace_back(name); }
  void leave_member() { members_.pop_back(); }
  void branch(const char* element, bool taken) {
    hit_(prefix(element) + (taken ? ".present" : ".absent"));
  }

  template <class T>
  NoError scalar(const FieldDesc& d, T& value, Bounds b) {
    if constexpr (!std::is_floating_point_v<T>) {
      if (!d.has_fixed) value_points(prefix(d.name), static_cast<int64_t>(value), b);
    }
    return {};
  }
  template <class T, size_t N>
  NoError array(const FieldDesc&, std::array<T, N>&, Bounds) {
    return {};
  }
  template <class T>
  NoError array(const FieldDesc& d, std::vector<T>&, int64_t count, Bounds) {
    hit_(prefix(d.name) + (count > 0 ? ".nonempty" : ".empty"));
    return {};
  }
  NoError packed(const FieldDesc& d, uint64_t* parts);
  NoError payload(const PayloadDesc&, Bytes&, int64_t) { return {}; }
  NoError unsized(const PayloadDesc&, Bytes&, std::initializer_list<int64_t>) { return {}; }
  template <class T>
  Status elements(const char* name, std::vector<T>& v, int64_t count, uint64_t) {
    if (static_cast<int64_t>(v.size()) != count)
      return error(StatusCode::kInvalidArgument, name, 0,
                   "holds " + std::to_string(v.size()) + " elements, the syntax asks for " +
                       std::to_string(count));
    hit_(prefix(name) + (count > 0 ? ".nonempty" : ".empty"));
    return Status();
  }
  template <class T>
  NoError begin_extent(const FieldDesc&, T&, size_t) {
    return {};
  }
  template <class T>
  NoError end_extent(const FieldDesc&, T&, size_t) {
    return {};
  }
  void mark(std::string_view) {}

 private:
  std::string prefix(const char* element) const;
  void value_points(const std::string& at, int64_t v, Bounds b);

  Hit hit_;
  std::vector<std::string> members_;
};

}  // namespace famc::syntax_rt
