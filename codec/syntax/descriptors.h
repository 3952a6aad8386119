// Static descriptions of syntax elements, emitted by the generator from the XML
// table and consumed by the visitors (reader, writer, sizer).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace famc::syntax_rt {

enum class FieldType : uint8_t {
  kU8,
  kI8,
  kU16,
  kI16,
  kU32,
  kI32,
  kU64,
  kI64,
  kF32,
  kF64,   // byte-aligned, fixed width
  kBits,  // u(n): n bits, MSB first
  kUe,    // ue(v): unsigned Exp-Golomb
  kSe,    // se(v): signed Exp-Golomb
};

enum class Endian : uint8_t { kLittle, kBig };
enum class ValueFormat : uint8_t { kDecimal, kHex2, kHex4, kHex8 };

// One sub-field of a packed field (a bit field inside a byte or word).
struct BitFieldDesc {
  const char* name;
  const char* label;  // name in the trace comment; "" keeps it out of the comment
  uint8_t pos;        // least significant bit, counted from bit 0
  uint8_t width;
  bool has_range;
  uint64_t min;
  uint64_t max;
};

struct FieldDesc {
  const char* name;
  FieldType type;
  Endian endian;
  uint8_t bit_width;  // kBits: n; fixed-width types: 8 * bytes; Exp-Golomb: 0
  ValueFormat format;
  bool has_fixed;
  uint64_t fixed;
  const char* min_expr;  // the table's text of an expression bound, for messages (nullptr: literal)
  const char* max_expr;
  const BitFieldDesc* bits;  // packed fields: the sub-fields, else nullptr
  uint8_t num_bits;
};

// A byte payload: length given by an earlier element, or found by decoding (CABAC in LD buffers).
struct PayloadDesc {
  const char* name;
  const char* trace_name;  // name of the trace line, "" for none
};

// A semantic rule of the table that is not a range.
struct CheckDesc {
  const char* element;  // the element it is reported against
  const char* rule;
  const char* id;
};

// One syntax coverage point: the name SyntaxCoverage reports, what it means, and the element of
// the table ("Struct.element") it belongs to.
struct CoveragePointDesc {
  const char* id;
  const char* description;
  const char* element;
};

// Inclusive integer range; a side that the table leaves open takes the type's limit.
struct Bounds {
  int64_t lo;
  int64_t hi;
  bool active;  // false: no range in the table, the type's own range applies
};

struct NamedValue {
  const char* name;
  int64_t value;
};

// min() and max() of the table's expressions.
constexpr int64_t min_of(int64_t a, int64_t b) {
  return a < b ? a : b;
}
constexpr int64_t max_of(int64_t a, int64_t b) {
  return a < b ? b : a;
}

// Payload bytes as the structs hold them.
using Bytes = std::vector<uint8_t>;

inline bool is_byte_aligned_type(FieldType t) {
  return t <= FieldType::kF64;
}
inline int byte_width(FieldType t) {
  switch (t) {
    case FieldType::kU8:
    case FieldType::kI8: return 1;
    case FieldType::kU16:
    case FieldType::kI16: return 2;
    case FieldType::kU32:
    case FieldType::kI32:
    case FieldType::kF32: return 4;
    case FieldType::kU64:
    case FieldType::kI64:
    case FieldType::kF64: return 8;
    default: return 0;
  }
}

}  // namespace famc::syntax_rt
