#include "codec/mesh/mesh_io.h"

#include <draco/compression/decode.h>
#include <draco/compression/encode.h>
#include <draco/core/decoder_buffer.h>
#include <draco/core/encoder_buffer.h>
#include <draco/mesh/mesh.h>
#include <draco/point_cloud/point_cloud.h>
#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <limits>
#include <memory>
#include <optional>
#include <string_view>

#include "codec/io/file_io.h"
#include "codec/mesh/text_numbers.h"
#include "codec/mesh/vrml_reader.h"

namespace famc {

namespace {

using Tokens = std::vector<std::string_view>;

// ---------------------------------------------------------------------------------------------
// Text helpers

using mesh_text::parse_float;
using mesh_text::parse_int;

std::string quote(std::string_view s) {
  constexpr size_t kMax = 40;
  if (s.size() > kMax) return fmt::format("'{}...'", s.substr(0, kMax));
  return fmt::format("'{}'", s);
}

Status line_error(const std::string& name, int line, StatusCode code, const std::string& msg) {
  return Status(code, fmt::format("{}:{}: {}", name, line, msg));
}

Status byte_error(const std::string& name, size_t offset, StatusCode code, const std::string& msg) {
  return Status(code, fmt::format("{}: byte {}: {}", name, offset, msg));
}

// Iterates over the lines holding at least one token, split at blanks ('\r' is a blank).
class Lines {
 public:
  Lines(const char* begin, const char* end, bool hash_comments, int first_line = 1)
      : p_(begin),
        end_(end),
        hash_comments_(hash_comments),
        next_line_(first_line),
        first_line_(first_line) {}

  bool next(Tokens& tok) {
    while (p_ < end_) {
      tok.clear();
      line_ = next_line_++;
      const char* e = static_cast<const char*>(std::memchr(p_, '\n', size_t(end_ - p_)));
      if (!e) e = end_;
      const char* q = p_;
      while (q < e) {
        const char c = *q;
        if (c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v') {
          ++q;
          continue;
        }
        if (c == '#' && hash_comments_) break;
        const char* w = q;
        while (q < e && *q != ' ' && *q != '\t' && *q != '\r' && *q != '\f' && *q != '\v' &&
               !(*q == '#' && hash_comments_))
          ++q;
        tok.emplace_back(w, size_t(q - w));
      }
      p_ = e < end_ ? e + 1 : end_;
      if (!tok.empty()) return true;
    }
    line_ = std::max(first_line_, next_line_ - 1);  // the last line of the file
    return false;
  }

  int line() const { return line_; }
  const char* pos() const { return p_; }
  size_t remaining() const { return size_t(end_ - p_); }

 private:
  const char* p_;
  const char* end_;
  bool hash_comments_;
  int next_line_;
  int first_line_;
  int line_ = 0;
};

void put_float(std::string& out, float v, const char* format = "%.9g") {
  char buf[48];
  const int n = std::snprintf(buf, sizeof buf, format, static_cast<double>(v));
  out.append(buf, static_cast<size_t>(n));
}

void put_int(std::string& out, int64_t v) {
  char buf[24];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

void put_vec3(std::string& out, const Vec3f& v, const char* sep = " ",
              const char* format = "%.9g") {
  for (int k = 0; k < 3; ++k) {
    if (k > 0) out += sep;
    put_float(out, v[k], format);
  }
}

void fan(const std::vector<int32_t>& polygon, std::vector<Face>& faces) {
  for (size_t k = 1; k + 1 < polygon.size(); ++k)
    faces.push_back({polygon[0], polygon[k], polygon[k + 1]});
}

// Formats keeping one attribute value a vertex need as many normals (colours) as vertices.
Status check_per_vertex(const StaticMesh& m, const char* format) {
  if (!m.normals.empty() && m.normals.size() != m.coords.size())
    return Status(StatusCode::kInvalidArgument,
                  fmt::format("{} holds one normal a vertex: the mesh has {} normals for {} "
                              "vertices",
                              format, m.normals.size(), m.coords.size()));
  if (!m.colors.empty() && m.colors.size() != m.coords.size())
    return Status(StatusCode::kInvalidArgument,
                  fmt::format("{} holds one colour a vertex: the mesh has {} colours for {} "
                              "vertices",
                              format, m.colors.size(), m.coords.size()));
  return Status();
}

std::vector<uint8_t> to_bytes(const std::string& s) {
  return {s.begin(), s.end()};
}

// ---------------------------------------------------------------------------------------------
// OFF

StatusOr<StaticMesh> parse_off(const char* b, const char* e, const std::string& name) {
  Lines lines(b, e, true);
  Tokens tok;
  if (!lines.next(tok))
    return line_error(name, lines.line(), StatusCode::kTruncated, "empty file: no OFF header");
  // [ST][C][N]OFF: texture coordinates, colours and normals after x y z (in the order N C ST).
  const std::string_view header = tok[0];
  bool has_c = false, has_n = false;
  size_t k = 0;
  if (header.size() < 3 || header.substr(header.size() - 3) != "OFF")
    return line_error(name, lines.line(), StatusCode::kInvalidStream,
                      fmt::format("expected an OFF header, found {}", quote(header)));
  const std::string_view prefix = header.substr(0, header.size() - 3);
  if (prefix.substr(0, 2) == "ST") k = 2;  // texture coordinates come last: ignored
  if (k < prefix.size() && prefix[k] == 'C') has_c = true, ++k;
  if (k < prefix.size() && prefix[k] == 'N') has_n = true, ++k;
  if (k != prefix.size())
    return line_error(name, lines.line(), StatusCode::kUnsupported,
                      fmt::format("the OFF variant {} is not supported", quote(header)));
  size_t first = 1;
  if (tok.size() > 1 && tok[1] == "BINARY")
    return line_error(name, lines.line(), StatusCode::kUnsupported, "binary OFF is not supported");
  if (tok.size() < 3) {  // the counts are on the next line, unless they follow the header
    if (!lines.next(tok))
      return line_error(name, lines.line(), StatusCode::kTruncated,
                        "expected the vertex and face counts, found end of file");
    first = 0;
  }
  int64_t nv = 0, nf = 0;
  if (tok.size() < first + 2 || !parse_int(tok[first], nv) || !parse_int(tok[first + 1], nf) ||
      nv < 0 || nf < 0 || nv > kMaxVertices || nf > kMaxVertices)
    return line_error(name, lines.line(), StatusCode::kInvalidStream,
                      "expected the vertex and face counts (two integers in [0, 2^31))");

  StaticMesh m;
  // Never reserve more than the bytes left could hold ("0 0 0\n" is 6 bytes a vertex).
  m.coords.reserve(std::min<size_t>(size_t(nv), lines.remaining() / 6));
  if (has_n) m.normals.reserve(m.coords.capacity());
  if (has_c) m.colors.reserve(m.coords.capacity());
  for (int64_t i = 0; i < nv; ++i) {
    if (!lines.next(tok))
      return line_error(name, lines.line(), StatusCode::kTruncated,
                        fmt::format("expected vertex {} of {}, found end of file", i + 1, nv));
    auto read3 = [&](size_t at, const char* what, Vec3f& v) -> Status {
      if (tok.size() < at + 3)
        return line_error(
            name, lines.line(), StatusCode::kInvalidStream,
            fmt::format("expected 3 {}, found {}", what, tok.size() > at ? tok.size() - at : 0));
      for (size_t j = 0; j < 3; ++j)
        if (!parse_float(tok[at + j], v[j]))
          return line_error(name, lines.line(), StatusCode::kInvalidStream,
                            fmt::format("bad number {}", quote(tok[at + j])));
      return Status();
    };
    Vec3f v{};
    FAMC_TRY(read3(0, "coordinates", v));
    m.coords.push_back(v);
    size_t at = 3;
    if (has_n) {
      FAMC_TRY(read3(at, "normal components", v));
      m.normals.push_back(v);
      at += 3;
    }
    if (has_c) {
      FAMC_TRY(read3(at, "colour components", v));
      // Integer colours are 0..255, others 0..1 (Geomview); alpha, if any, is dropped.
      bool integers = true;
      for (size_t j = 0; j < 3; ++j)
        integers = integers && tok[at + j].find_first_of(".eE") == std::string_view::npos;
      if (integers)
        for (float& c : v) c /= 255.0f;
      m.colors.push_back(v);
    }
  }
  m.faces.reserve(std::min<size_t>(size_t(nf), lines.remaining() / 8));
  std::vector<int32_t> polygon;
  for (int64_t i = 0; i < nf; ++i) {
    if (!lines.next(tok))
      return line_error(name, lines.line(), StatusCode::kTruncated,
                        fmt::format("expected face {} of {}, found end of file", i + 1, nf));
    int64_t n = 0;
    if (!parse_int(tok[0], n))
      return line_error(name, lines.line(), StatusCode::kInvalidStream,
                        fmt::format("bad vertex count {}", quote(tok[0])));
    if (n < 3)
      return line_error(name, lines.line(), StatusCode::kInvalidStream,
                        fmt::format("a face with {} vertices (at least 3 needed)", n));
    if (int64_t(tok.size()) - 1 < n)
      return line_error(name, lines.line(), StatusCode::kInvalidStream,
                        fmt::format("expected {} vertex indices, found {}", n, tok.size() - 1));
    polygon.clear();
    for (int64_t j = 1; j <= n; ++j) {  // anything after the indices is the face colour
      int64_t v = 0;
      if (!parse_int(tok[size_t(j)], v))
        return line_error(name, lines.line(), StatusCode::kInvalidStream,
                          fmt::format("bad vertex index {}", quote(tok[size_t(j)])));
      if (v < 0 || v >= nv)
        return line_error(
            name, lines.line(), StatusCode::kInvalidStream,
            fmt::format("vertex index {} is out of range: the file has {} vertices", v, nv));
      polygon.push_back(int32_t(v));
    }
    fan(polygon, m.faces);
  }
  return m;
}

std::string format_off(const StaticMesh& m) {
  const bool has_n = !m.normals.empty(), has_c = !m.colors.empty();
  std::string out;
  out.reserve(m.coords.size() * (has_n ? 80 : 40) + m.faces.size() * 24 + 64);
  out += has_c ? "C" : "";
  out += has_n ? "NOFF\n" : "OFF\n";
  out += fmt::format("{} {} 0\n", m.coords.size(), m.faces.size());
  for (size_t i = 0; i < m.coords.size(); ++i) {
    put_vec3(out, m.coords[i]);
    if (has_n) {
      out += ' ';
      put_vec3(out, m.normals[i]);
    }
    if (has_c) {
      // %#.9g keeps the decimal point, so the reader does not take 1 and 0 for 0..255 values.
      out += ' ';
      put_vec3(out, m.colors[i], " ", "%#.9g");
      out += " 1.0";
    }
    out += '\n';
  }
  for (const Face& f : m.faces) {
    out += "3 ";
    put_int(out, f[0]);
    out += ' ';
    put_int(out, f[1]);
    out += ' ';
    put_int(out, f[2]);
    out += '\n';
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// OBJ

StatusOr<StaticMesh> parse_obj(const char* b, const char* e, const std::string& name) {
  Lines lines(b, e, true);
  Tokens tok;
  StaticMesh m;
  std::vector<Vec3f> normals;
  bool all_colored = true;
  int64_t max_index = -1;
  int max_index_line = 0;
  std::vector<int32_t> polygon;
  auto bad_number = [&](std::string_view t) {
    return line_error(name, lines.line(), StatusCode::kInvalidStream,
                      fmt::format("bad number {}", quote(t)));
  };
  auto read3 = [&](size_t at, const char* what, Vec3f& v) -> Status {
    if (tok.size() < at + 3)
      return line_error(name, lines.line(), StatusCode::kInvalidStream,
                        fmt::format("expected 3 {}, found {}", what, tok.size() - at));
    for (size_t j = 0; j < 3; ++j)
      if (!parse_float(tok[at + j], v[j])) return bad_number(tok[at + j]);
    return Status();
  };
  while (lines.next(tok)) {
    const std::string_view key = tok[0];
    if (key == "v") {
      if (m.coords.size() >= size_t(kMaxVertices))
        return line_error(name, lines.line(), StatusCode::kUnsupported, "too many vertices");
      Vec3f v{};
      FAMC_TRY(read3(1, "coordinates", v));
      m.coords.push_back(v);
      // "v x y z r g b" (a common extension); "v x y z w" has a weight, ignored.
      if (tok.size() >= 7 && all_colored) {
        FAMC_TRY(read3(4, "colour components", v));
        m.colors.push_back(v);
      } else {
        all_colored = false;
      }
    } else if (key == "vn") {
      Vec3f v{};
      FAMC_TRY(read3(1, "normal components", v));
      normals.push_back(v);
    } else if (key == "f") {
      if (tok.size() < 4)
        return line_error(
            name, lines.line(), StatusCode::kInvalidStream,
            fmt::format("a face with {} vertices (at least 3 needed)", tok.size() - 1));
      polygon.clear();
      for (size_t j = 1; j < tok.size(); ++j) {
        // v, v/vt, v//vn, v/vt/vn: only the vertex index matters here.
        const std::string_view ref = tok[j];
        const size_t slash = ref.find('/');
        int64_t v = 0;
        if (!parse_int(ref.substr(0, slash), v))
          return line_error(name, lines.line(), StatusCode::kInvalidStream,
                            fmt::format("bad vertex reference {}", quote(ref)));
        if (v == 0)
          return line_error(name, lines.line(), StatusCode::kInvalidStream,
                            "vertex index 0 (OBJ indices start at 1)");
        if (v < 0) {  // relative to the vertices read so far
          v += int64_t(m.coords.size());
          if (v < 0)
            return line_error(name, lines.line(), StatusCode::kInvalidStream,
                              fmt::format("vertex index {} is out of range: {} vertices so far",
                                          quote(ref.substr(0, slash)), m.coords.size()));
        } else {
          --v;
          if (v >= kMaxVertices)
            return line_error(name, lines.line(), StatusCode::kInvalidStream,
                              fmt::format("vertex index {} is out of range", v + 1));
        }
        if (v > max_index) max_index = v, max_index_line = lines.line();
        polygon.push_back(int32_t(v));
      }
      fan(polygon, m.faces);
    }
    // vt, o, g, s, usemtl, mtllib, l, p, ...: not part of the static mesh.
  }
  if (max_index >= int64_t(m.coords.size()))
    return line_error(name, max_index_line, StatusCode::kInvalidStream,
                      fmt::format("vertex index {} is out of range: the file has {} vertices",
                                  max_index + 1, m.coords.size()));
  if (!all_colored) m.colors.clear();
  // Normals are per vertex only when they pair with the vertices one to one.
  if (normals.size() == m.coords.size()) m.normals = std::move(normals);
  return m;
}

std::string format_obj(const StaticMesh& m) {
  const bool has_n = !m.normals.empty(), has_c = !m.colors.empty();
  std::string out;
  out.reserve(m.coords.size() * (has_n ? 80 : 40) + m.faces.size() * 40 + 64);
  out += fmt::format("# famc static mesh: {} vertices, {} triangles\n", m.coords.size(),
                     m.faces.size());
  for (size_t i = 0; i < m.coords.size(); ++i) {
    out += "v ";
    put_vec3(out, m.coords[i]);
    if (has_c) {
      out += ' ';
      put_vec3(out, m.colors[i]);
    }
    out += '\n';
  }
  for (const Vec3f& n : m.normals) {
    out += "vn ";
    put_vec3(out, n);
    out += '\n';
  }
  for (const Face& f : m.faces) {
    out += 'f';
    for (int32_t v : f) {
      out += ' ';
      put_int(out, int64_t(v) + 1);
      if (has_n) {
        out += "//";
        put_int(out, int64_t(v) + 1);
      }
    }
    out += '\n';
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// PLY

enum class PlyType { kI8, kU8, kI16, kU16, kI32, kU32, kF32, kF64 };

bool ply_type_from_name(std::string_view s, PlyType& t) {
  static constexpr std::pair<std::string_view, PlyType> kNames[] = {
      {"char", PlyType::kI8},    {"int8", PlyType::kI8},     {"uchar", PlyType::kU8},
      {"uint8", PlyType::kU8},   {"short", PlyType::kI16},   {"int16", PlyType::kI16},
      {"ushort", PlyType::kU16}, {"uint16", PlyType::kU16},  {"int", PlyType::kI32},
      {"int32", PlyType::kI32},  {"uint", PlyType::kU32},    {"uint32", PlyType::kU32},
      {"float", PlyType::kF32},  {"float32", PlyType::kF32}, {"double", PlyType::kF64},
      {"float64", PlyType::kF64}};
  for (const auto& [n, type] : kNames)
    if (n == s) {
      t = type;
      return true;
    }
  return false;
}

size_t ply_size(PlyType t) {
  switch (t) {
    case PlyType::kI8:
    case PlyType::kU8: return 1;
    case PlyType::kI16:
    case PlyType::kU16: return 2;
    case PlyType::kI32:
    case PlyType::kU32:
    case PlyType::kF32: return 4;
    case PlyType::kF64: return 8;
  }
  return 1;
}

bool ply_is_float(PlyType t) {
  return t == PlyType::kF32 || t == PlyType::kF64;
}

// Where a vertex or face property goes.
enum class Slot { kNone, kX, kY, kZ, kNx, kNy, kNz, kRed, kGreen, kBlue, kIndices };

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::kF32;  // the item type, for lists
  bool is_list = false;
  PlyType count_type = PlyType::kU8;
  Slot slot = Slot::kNone;
};

struct PlyElement {
  std::string name;
  int64_t count = 0;
  int line = 0;
  std::vector<PlyProperty> props;
};

enum class PlyFormat { kAscii, kBinaryLe, kBinaryBe };

constexpr bool kHostBigEndian = __BYTE_ORDER__ == __ORDER_BIG_ENDIAN__;

template <class T>
T load(const uint8_t* p, bool big_endian) {
  uint8_t b[sizeof(T)];
  std::memcpy(b, p, sizeof(T));
  if (big_endian != kHostBigEndian) std::reverse(b, b + sizeof(T));
  T v;
  std::memcpy(&v, b, sizeof(T));
  return v;
}

template <class T>
void store_le(std::string& out, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  if (kHostBigEndian) std::reverse(b, b + sizeof(T));
  out.append(b, sizeof(T));
}

double load_ply(const uint8_t* p, PlyType t, bool be) {
  switch (t) {
    case PlyType::kI8: return load<int8_t>(p, be);
    case PlyType::kU8: return load<uint8_t>(p, be);
    case PlyType::kI16: return load<int16_t>(p, be);
    case PlyType::kU16: return load<uint16_t>(p, be);
    case PlyType::kI32: return load<int32_t>(p, be);
    case PlyType::kU32: return load<uint32_t>(p, be);
    case PlyType::kF32: return double(load<float>(p, be));
    case PlyType::kF64: return load<double>(p, be);
  }
  return 0;
}

// The body of an ASCII PLY: one record a line.
class PlyAsciiSource {
 public:
  PlyAsciiSource(const char* b, const char* e, int first_line, const std::string& name)
      : lines_(b, e, false, first_line), name_(name) {}

  Status check_count(const PlyElement&) { return Status(); }
  size_t reservable(const PlyElement& el) const {
    return std::min<size_t>(size_t(el.count), lines_.remaining() / 2);
  }
  Status begin_record(const PlyElement& el, int64_t i) {
    k_ = 0;
    if (lines_.next(tok_)) return Status();
    return line_error(
        name_, lines_.line(), StatusCode::kTruncated,
        fmt::format("expected {} {} of {}, found end of file", el.name, i + 1, el.count));
  }
  Status value(const PlyProperty& p, PlyType t, double& v) {
    if (k_ >= tok_.size())
      return line_error(
          name_, lines_.line(), StatusCode::kInvalidStream,
          fmt::format("expected a value for property '{}', found end of line", p.name));
    const std::string_view s = tok_[k_++];
    bool ok = false;
    if (ply_is_float(t)) {
      float f = 0;
      ok = parse_float(s, f);
      v = f;
    } else {
      int64_t n = 0;
      ok = parse_int(s, n);
      v = double(n);
    }
    if (!ok)
      return line_error(name_, lines_.line(), StatusCode::kInvalidStream,
                        fmt::format("bad number {} for property '{}'", quote(s), p.name));
    return Status();
  }
  Status check_list(const PlyProperty& p, int64_t n) {
    if (n <= int64_t(tok_.size() - k_)) return Status();
    return error(StatusCode::kInvalidStream,
                 fmt::format("list '{}' has {} items, the line only {} values", p.name, n,
                             tok_.size() - k_));
  }
  Status skip(PlyType, int64_t n) {
    k_ += size_t(n);
    return Status();
  }
  int64_t location() const { return lines_.line(); }
  Status error_at(int64_t loc, StatusCode code, const std::string& msg) const {
    return line_error(name_, int(loc), code, msg);
  }
  Status error(StatusCode code, const std::string& msg) const {
    return error_at(location(), code, msg);
  }

 private:
  Lines lines_;
  Tokens tok_;
  size_t k_ = 0;
  const std::string& name_;
};

// The body of a binary PLY.
class PlyBinarySource {
 public:
  PlyBinarySource(const uint8_t* base, const uint8_t* p, const uint8_t* e, bool big_endian,
                  const std::string& name)
      : base_(base), p_(p), end_(e), be_(big_endian), name_(name) {}

  // Each record needs its scalars and list counts: the counts must fit in the bytes left.
  Status check_count(const PlyElement& el) {
    size_t min_size = 0;
    for (const PlyProperty& p : el.props) min_size += ply_size(p.is_list ? p.count_type : p.type);
    min_size_ = min_size;
    value_start_ = p_;
    if (min_size == 0 || uint64_t(el.count) <= remaining() / min_size) return Status();
    return error(StatusCode::kTruncated,
                 fmt::format("{} {} records of at least {} bytes do not fit in the {} bytes left",
                             el.count, el.name, min_size, remaining()));
  }
  size_t reservable(const PlyElement& el) const {
    return min_size_ ? std::min<size_t>(size_t(el.count), remaining() / min_size_) : 0;
  }
  Status begin_record(const PlyElement& el, int64_t i) {
    record_ = p_;
    element_ = &el;
    index_ = i;
    return Status();
  }
  Status value(const PlyProperty& p, PlyType t, double& v) {
    const size_t n = ply_size(t);
    value_start_ = p_;
    if (remaining() < n)
      return error(StatusCode::kTruncated,
                   fmt::format("the file ends inside property '{}' of {} {} of {}", p.name,
                               element_->name, index_ + 1, element_->count));
    v = load_ply(p_, t, be_);
    p_ += n;
    return Status();
  }
  Status check_list(const PlyProperty& p, int64_t n) {
    if (uint64_t(n) <= remaining() / ply_size(p.type)) return Status();
    return error(StatusCode::kTruncated,
                 fmt::format("list '{}' of {} items runs past the end of the file", p.name, n));
  }
  Status skip(PlyType t, int64_t n) {
    p_ += size_t(n) * ply_size(t);  // check_list made sure it fits
    return Status();
  }
  int64_t location() const { return record_ - base_; }
  Status error_at(int64_t loc, StatusCode code, const std::string& msg) const {
    return byte_error(name_, size_t(loc), code, msg);
  }
  // At the start of the value last read (or of the element, for its count).
  Status error(StatusCode code, const std::string& msg) const {
    return byte_error(name_, size_t(value_start_ - base_), code, msg);
  }

 private:
  size_t remaining() const { return size_t(end_ - p_); }

  const uint8_t* base_;
  const uint8_t* p_;
  const uint8_t* end_;
  bool be_;
  const std::string& name_;
  const uint8_t* record_ = nullptr;
  const uint8_t* value_start_ = nullptr;
  const PlyElement* element_ = nullptr;
  int64_t index_ = 0;
  size_t min_size_ = 0;
};

template <class Source>
StatusOr<StaticMesh> read_ply_body(Source& src, const std::vector<PlyElement>& elements) {
  StaticMesh m;
  bool has_n = false, has_c = false;
  int64_t max_index = -1, max_index_loc = 0;
  std::vector<int32_t> polygon;
  for (const PlyElement& el : elements) {
    if (el.props.empty()) continue;  // records of nothing
    FAMC_TRY(src.check_count(el));
    const bool is_vertex = el.name == "vertex";
    if (is_vertex) {
      for (const PlyProperty& p : el.props) {
        has_n = has_n || p.slot == Slot::kNx;
        has_c = has_c || p.slot == Slot::kRed;
      }
      m.coords.reserve(src.reservable(el));
      if (has_n) m.normals.reserve(m.coords.capacity());
      if (has_c) m.colors.reserve(m.coords.capacity());
    } else if (el.name == "face") {
      m.faces.reserve(src.reservable(el));
    }
    for (int64_t i = 0; i < el.count; ++i) {
      FAMC_TRY(src.begin_record(el, i));
      Vec3f c{}, n{}, col{};
      for (const PlyProperty& p : el.props) {
        double v = 0;
        if (!p.is_list) {
          FAMC_TRY(src.value(p, p.type, v));
          const float f = float(v);
          if (p.slot != Slot::kNone && !std::isfinite(f))
            return src.error(StatusCode::kInvalidStream,
                             fmt::format("property '{}' is not finite", p.name));
          // Integer colours span their type: uchar 0..255, ushort 0..65535.
          const float scale = p.type == PlyType::kU8    ? 255.0f
                              : p.type == PlyType::kU16 ? 65535.0f
                                                        : 1;
          switch (p.slot) {
            case Slot::kX: c[0] = f; break;
            case Slot::kY: c[1] = f; break;
            case Slot::kZ: c[2] = f; break;
            case Slot::kNx: n[0] = f; break;
            case Slot::kNy: n[1] = f; break;
            case Slot::kNz: n[2] = f; break;
            case Slot::kRed: col[0] = f / scale; break;
            case Slot::kGreen: col[1] = f / scale; break;
            case Slot::kBlue: col[2] = f / scale; break;
            default: break;
          }
          continue;
        }
        FAMC_TRY(src.value(p, p.count_type, v));
        if (v < 0 || v != std::floor(v))
          return src.error(StatusCode::kInvalidStream,
                           fmt::format("list '{}' has a bad length {}", p.name, v));
        const int64_t count = int64_t(v);
        FAMC_TRY(src.check_list(p, count));
        if (p.slot != Slot::kIndices) {
          FAMC_TRY(src.skip(p.type, count));
          continue;
        }
        if (count < 3)
          return src.error(StatusCode::kInvalidStream,
                           fmt::format("a face with {} vertices (at least 3 needed)", count));
        polygon.clear();
        for (int64_t j = 0; j < count; ++j) {
          FAMC_TRY(src.value(p, p.type, v));
          if (v < 0 || v >= double(kMaxVertices) || v != std::floor(v))
            return src.error(StatusCode::kInvalidStream, fmt::format("bad vertex index {}", v));
          const int32_t index = int32_t(v);
          if (index > max_index) max_index = index, max_index_loc = src.location();
          polygon.push_back(index);
        }
        fan(polygon, m.faces);
      }
      if (is_vertex) {
        m.coords.push_back(c);
        if (has_n) m.normals.push_back(n);
        if (has_c) m.colors.push_back(col);
      }
    }
  }
  if (max_index >= int64_t(m.coords.size()))
    return src.error_at(max_index_loc, StatusCode::kInvalidStream,
                        fmt::format("vertex index {} is out of range: the file has {} vertices",
                                    max_index, m.coords.size()));
  return m;
}

StatusOr<StaticMesh> parse_ply(const uint8_t* data, size_t size, const std::string& name) {
  const char* b = reinterpret_cast<const char*>(data);
  const char* e = b + size;
  Lines lines(b, e, false);
  Tokens tok;
  auto err = [&](StatusCode code, const std::string& msg) {
    return line_error(name, lines.line(), code, msg);
  };
  if (!lines.next(tok) || tok.size() != 1 || tok[0] != "ply")
    return err(StatusCode::kInvalidStream, "not a PLY file (expected 'ply' on the first line)");
  std::vector<PlyElement> elements;
  std::optional<PlyFormat> format;
  bool ended = false;
  while (!ended && lines.next(tok)) {
    const std::string_view key = tok[0];
    if (key == "comment" || key == "obj_info") continue;
    if (key == "format") {
      if (tok.size() < 2) return err(StatusCode::kInvalidStream, "expected a format name");
      if (tok[1] == "ascii")
        format = PlyFormat::kAscii;
      else if (tok[1] == "binary_little_endian")
        format = PlyFormat::kBinaryLe;
      else if (tok[1] == "binary_big_endian")
        format = PlyFormat::kBinaryBe;
      else
        return err(StatusCode::kUnsupported, fmt::format("unknown PLY format {}", quote(tok[1])));
    } else if (key == "element") {
      PlyElement el;
      if (tok.size() != 3 || !parse_int(tok[2], el.count) || el.count < 0)
        return err(StatusCode::kInvalidStream, "expected 'element NAME COUNT'");
      el.name = std::string(tok[1]);
      el.line = lines.line();
      if ((el.name == "vertex" || el.name == "face") && el.count > kMaxVertices)
        return err(StatusCode::kUnsupported, fmt::format("{} {}s are too many", el.count, el.name));
      elements.push_back(std::move(el));
    } else if (key == "property") {
      if (elements.empty()) return err(StatusCode::kInvalidStream, "a property before any element");
      PlyProperty p;
      const bool list = tok.size() >= 2 && tok[1] == "list";
      if (tok.size() != (list ? 5u : 3u))
        return err(StatusCode::kInvalidStream,
                   list ? "expected 'property list COUNT_TYPE ITEM_TYPE NAME'"
                        : "expected 'property TYPE NAME'");
      p.is_list = list;
      if (list && !ply_type_from_name(tok[2], p.count_type))
        return err(StatusCode::kInvalidStream, fmt::format("unknown type {}", quote(tok[2])));
      if (!ply_type_from_name(tok[list ? 3 : 1], p.type))
        return err(StatusCode::kInvalidStream,
                   fmt::format("unknown type {}", quote(tok[list ? 3 : 1])));
      if (list && ply_is_float(p.count_type))
        return err(StatusCode::kInvalidStream, "a list length must have an integer type");
      p.name = std::string(tok.back());
      const std::string& el = elements.back().name;
      if (el == "vertex" && !list) {
        static constexpr std::pair<std::string_view, Slot> kSlots[] = {
            {"x", Slot::kX},     {"y", Slot::kY},         {"z", Slot::kZ},
            {"nx", Slot::kNx},   {"ny", Slot::kNy},       {"nz", Slot::kNz},
            {"red", Slot::kRed}, {"green", Slot::kGreen}, {"blue", Slot::kBlue}};
        for (const auto& [n, s] : kSlots)
          if (n == p.name) p.slot = s;
      } else if (el == "face" && list && (p.name == "vertex_indices" || p.name == "vertex_index")) {
        if (ply_is_float(p.type))
          return err(StatusCode::kInvalidStream, "vertex indices must have an integer type");
        p.slot = Slot::kIndices;
      }
      elements.back().props.push_back(std::move(p));
    } else if (key == "end_header") {
      ended = true;
    } else {
      return err(StatusCode::kInvalidStream, fmt::format("unknown header line {}", quote(key)));
    }
  }
  if (!ended) return err(StatusCode::kTruncated, "the header has no end_header");
  if (!format) return err(StatusCode::kInvalidStream, "the header has no format line");

  // The vertex element needs x y z; normals and colours come whole or not at all.
  const PlyElement* vertex = nullptr;
  for (const PlyElement& el : elements) {
    std::vector<int> seen(size_t(Slot::kIndices) + 1, 0);
    for (const PlyProperty& p : el.props) ++seen[size_t(p.slot)];
    auto line_err = [&](const std::string& msg) {
      return line_error(name, el.line, StatusCode::kInvalidStream, msg);
    };
    for (size_t s = size_t(Slot::kX); s <= size_t(Slot::kIndices); ++s)
      if (seen[s] > 1) return line_err(fmt::format("element '{}' repeats a property", el.name));
    if (el.name == "vertex") {
      if (vertex) return line_err("a second vertex element");
      vertex = &el;
      if (!seen[size_t(Slot::kX)] || !seen[size_t(Slot::kY)] || !seen[size_t(Slot::kZ)])
        return line_err("the vertex element needs properties x, y and z");
      if ((seen[size_t(Slot::kNx)] + seen[size_t(Slot::kNy)] + seen[size_t(Slot::kNz)]) % 3 != 0)
        return line_err("the vertex element has some but not all of nx, ny, nz");
      if ((seen[size_t(Slot::kRed)] + seen[size_t(Slot::kGreen)] + seen[size_t(Slot::kBlue)]) % 3 !=
          0)
        return line_err("the vertex element has some but not all of red, green, blue");
    } else if (el.name == "face" && !seen[size_t(Slot::kIndices)] && el.count > 0) {
      return line_err("the face element has no vertex_indices list");
    }
  }
  if (!vertex) return err(StatusCode::kInvalidStream, "the header has no vertex element");

  const char* body = lines.pos();
  if (*format == PlyFormat::kAscii) {
    PlyAsciiSource src(body, e, lines.line() + 1, name);
    return read_ply_body(src, elements);
  }
  PlyBinarySource src(data, reinterpret_cast<const uint8_t*>(body), data + size,
                      *format == PlyFormat::kBinaryBe, name);
  return read_ply_body(src, elements);
}

std::string format_ply(const StaticMesh& m) {
  const bool has_n = !m.normals.empty(), has_c = !m.colors.empty();
  std::string out = fmt::format(
      "ply\nformat binary_little_endian 1.0\ncomment famc static mesh\nelement vertex {}\n"
      "property float x\nproperty float y\nproperty float z\n",
      m.coords.size());
  if (has_n) out += "property float nx\nproperty float ny\nproperty float nz\n";
  // Float colours keep every value exactly; uchar would round them to 1/255.
  if (has_c) out += "property float red\nproperty float green\nproperty float blue\n";
  out += fmt::format("element face {}\nproperty list uchar int vertex_indices\nend_header\n",
                     m.faces.size());
  out.reserve(out.size() + m.coords.size() * 12 * (1 + has_n + has_c) + m.faces.size() * 13);
  for (size_t i = 0; i < m.coords.size(); ++i) {
    for (float f : m.coords[i]) store_le(out, f);
    if (has_n)
      for (float f : m.normals[i]) store_le(out, f);
    if (has_c)
      for (float f : m.colors[i]) store_le(out, f);
  }
  for (const Face& f : m.faces) {
    out += char(3);
    for (int32_t v : f) store_le(out, v);
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// VRML (the reader is vrml_reader.cc)

void put_vrml_vec3_list(std::string& out, const std::vector<Vec3f>& values) {
  for (const Vec3f& v : values) {
    out += "\t\t\t\t\t\t";
    put_vec3(out, v);
    out += ",\n";
  }
}

// The layout of the reference software's static meshes, with %.9g numbers instead of %f.
std::string format_vrml(const StaticMesh& m) {
  std::string out;
  out.reserve((m.coords.size() + m.normals.size() + m.colors.size()) * 48 + m.faces.size() * 32 +
              1024);
  out +=
      "#VRML V2.0 utf8\n"
      "# Produced by famc.\n"
      "\n"
      "Group {\n"
      "\tchildren [\n"
      "\t\tShape {\n"
      "\t\t\tappearance Appearance {\n"
      "\t\t\t\tmaterial Material {\n"
      "\t\t\t\t\tdiffuseColor 0.6 0.4 0.6\n"
      "\t\t\t\t\tambientIntensity 0.3333\n"
      "\t\t\t\t\tspecularColor 0.8 0.8 0.8\n"
      "\t\t\t\t\tshininess 0.411\n"
      "\t\t\t\t\ttransparency 0\n"
      "\t\t\t\t}\n"
      "\t\t\t}\n"
      "\t\t\tgeometry IndexedFaceSet {\n"
      "\t\t\t\tccw TRUE\n"
      "\t\t\t\tsolid FALSE\n"
      "\t\t\t\tconvex TRUE\n"
      "\t\t\t\tcolorPerVertex TRUE\n"
      "\t\t\t\tnormalPerVertex TRUE\n"
      "\t\t\t\tcoord DEF co Coordinate {\n"
      "\t\t\t\t\tpoint [\n";
  put_vrml_vec3_list(out, m.coords);
  out += "\t\t\t\t\t]\n\t\t\t\t}\n\t\t\t\tcoordIndex [ \n";
  for (const Face& f : m.faces) {
    out += "\t\t\t\t\t\t";
    for (int32_t v : f) {
      put_int(out, v);
      out += ", ";
    }
    out += "-1,\n";
  }
  out += "\t\t\t\t]\n";
  if (!m.normals.empty()) {
    out += "\t\t\t\tnormal DEF no Normal {\n\t\t\t\t\tvector [\n";
    put_vrml_vec3_list(out, m.normals);
    out += "\t\t\t\t\t]\n\t\t\t\t}\n";
  }
  if (!m.colors.empty()) {
    out += "\t\t\t\tcolor DEF cl Color {\n\t\t\t\t\tcolor [\n";
    put_vrml_vec3_list(out, m.colors);
    out += "\t\t\t\t\t]\n\t\t\t\t}\n";
  }
  out += "\t\t\t}\n\t\t}\n\t]\n}\n";
  return out;
}

// ---------------------------------------------------------------------------------------------
// Draco

StatusOr<StaticMesh> parse_draco(const uint8_t* data, size_t size, const std::string& name) {
  auto fail = [&](const std::string& msg) {
    return Status(StatusCode::kInvalidStream, fmt::format("{}: Draco: {}", name, msg));
  };
  // libdraco may throw (std::bad_alloc on hostile counts); nothing may escape this library.
  try {
    draco::DecoderBuffer buffer;
    buffer.Init(reinterpret_cast<const char*>(data), size);
    auto type = draco::Decoder::GetEncodedGeometryType(&buffer);
    if (!type.ok()) return fail(type.status().error_msg_string());
    draco::Decoder decoder;
    std::unique_ptr<draco::PointCloud> pc;
    const draco::Mesh* mesh = nullptr;
    if (type.value() == draco::TRIANGULAR_MESH) {
      auto decoded = decoder.DecodeMeshFromBuffer(&buffer);
      if (!decoded.ok()) return fail(decoded.status().error_msg_string());
      mesh = decoded.value().get();
      pc = std::move(decoded).value();
    } else if (type.value() == draco::POINT_CLOUD) {
      auto decoded = decoder.DecodePointCloudFromBuffer(&buffer);
      if (!decoded.ok()) return fail(decoded.status().error_msg_string());
      pc = std::move(decoded).value();
    } else {
      return fail("unknown geometry type");
    }
    if (pc->num_points() > uint32_t(kMaxVertices)) return fail("too many points");
    // Three numeric components at least (bool attributes would be read from arbitrary bytes).
    auto usable = [](const draco::PointAttribute* a) {
      return a && a->num_components() >= 3 && a->data_type() >= draco::DT_INT8 &&
             a->data_type() <= draco::DT_FLOAT64;
    };
    const draco::PointAttribute* pos = pc->GetNamedAttribute(draco::GeometryAttribute::POSITION);
    if (!usable(pos)) return fail("no numeric 3D POSITION attribute");
    const draco::PointAttribute* nrm = pc->GetNamedAttribute(draco::GeometryAttribute::NORMAL);
    const draco::PointAttribute* col = pc->GetNamedAttribute(draco::GeometryAttribute::COLOR);
    if (!usable(nrm)) nrm = nullptr;
    if (!usable(col)) col = nullptr;

    // One StaticMesh vertex a Draco point (a point is one combination of attribute values).
    StaticMesh m;
    const uint32_t n = pc->num_points();
    auto get = [&](const draco::PointAttribute* a, std::vector<Vec3f>& out, const char* what,
                   float divisor) -> Status {
      out.resize(n);
      for (uint32_t i = 0; i < n; ++i) {
        if (!a->ConvertValue<float>(a->mapped_index(draco::PointIndex(i)), 3, out[i].data()))
          return fail(fmt::format("cannot read the {} of point {}", what, i));
        for (float& f : out[i]) {
          f /= divisor;
          if (!std::isfinite(f))
            return fail(fmt::format("the {} of point {} is not finite", what, i));
        }
      }
      return Status();
    };
    FAMC_TRY(get(pos, m.coords, "position", 1.0f));
    if (nrm) FAMC_TRY(get(nrm, m.normals, "normal", 1.0f));
    if (col) {
      // Unnormalised integer colours: 0..255 for uint8 (normalised ones convert to 0..1).
      const bool raw_u8 = col->data_type() == draco::DT_UINT8 && !col->normalized();
      FAMC_TRY(get(col, m.colors, "colour", raw_u8 ? 255.0f : 1.0f));
    }
    if (mesh) {
      m.faces.resize(mesh->num_faces());
      for (uint32_t f = 0; f < mesh->num_faces(); ++f) {
        const draco::Mesh::Face& face = mesh->face(draco::FaceIndex(f));
        for (int k = 0; k < 3; ++k) {
          const uint32_t v = face[k].value();
          if (v >= n) return fail(fmt::format("face {} has the bad point index {}", f, v));
          m.faces[f][k] = int32_t(v);
        }
      }
    }
    return m;
  } catch (const std::exception& ex) {
    return fail(ex.what());
  }
}

StatusOr<std::vector<uint8_t>> encode_draco(const StaticMesh& m) {
  try {
    draco::Mesh mesh;
    const uint32_t n = uint32_t(m.coords.size());
    mesh.set_num_points(n);
    auto add = [&](draco::GeometryAttribute::Type type, const std::vector<Vec3f>& values) {
      draco::GeometryAttribute ga;
      ga.Init(type, nullptr, 3, draco::DT_FLOAT32, false, sizeof(Vec3f), 0);
      const int id = mesh.AddAttribute(ga, true, n);
      draco::PointAttribute* a = mesh.attribute(id);
      for (uint32_t i = 0; i < n; ++i)
        a->SetAttributeValue(draco::AttributeValueIndex(i), values[i].data());
    };
    add(draco::GeometryAttribute::POSITION, m.coords);
    if (!m.normals.empty()) add(draco::GeometryAttribute::NORMAL, m.normals);
    if (!m.colors.empty()) add(draco::GeometryAttribute::COLOR, m.colors);
    mesh.SetNumFaces(m.faces.size());
    for (size_t f = 0; f < m.faces.size(); ++f)
      mesh.SetFace(draco::FaceIndex(uint32_t(f)), {draco::PointIndex(uint32_t(m.faces[f][0])),
                                                   draco::PointIndex(uint32_t(m.faces[f][1])),
                                                   draco::PointIndex(uint32_t(m.faces[f][2]))});
    // No quantisation: floats are stored as they are. Sequential coding keeps the vertex and
    // face order (edgebreaker would reorder both and drop degenerate faces).
    draco::Encoder encoder;
    draco::EncoderBuffer buffer;
    draco::Status st;
    if (m.faces.empty()) {
      encoder.SetEncodingMethod(draco::POINT_CLOUD_SEQUENTIAL_ENCODING);
      st = encoder.EncodePointCloudToBuffer(mesh, &buffer);
    } else {
      encoder.SetEncodingMethod(draco::MESH_SEQUENTIAL_ENCODING);
      st = encoder.EncodeMeshToBuffer(mesh, &buffer);
    }
    if (!st.ok())
      return Status(StatusCode::kInvalidArgument,
                    "Draco cannot encode the mesh: " + st.error_msg_string());
    const auto* p = reinterpret_cast<const uint8_t*>(buffer.data());
    return std::vector<uint8_t>(p, p + buffer.size());
  } catch (const std::exception& ex) {
    return Status(StatusCode::kInvalidArgument, std::string("Draco: ") + ex.what());
  }
}

const char* format_name(MeshFormat f) {
  switch (f) {
    case MeshFormat::kVrml: return "VRML";
    case MeshFormat::kOff: return "OFF";
    case MeshFormat::kObj: return "OBJ";
    case MeshFormat::kPly: return "PLY";
    case MeshFormat::kDraco: return "Draco";
  }
  return "?";
}

}  // namespace

StatusOr<MeshFormat> mesh_format_from_path(const std::string& path) {
  const size_t dot = path.find_last_of("./");
  std::string ext;
  if (dot != std::string::npos && path[dot] == '.') ext = path.substr(dot + 1);
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  if (ext == "wrl") return MeshFormat::kVrml;
  if (ext == "off") return MeshFormat::kOff;
  if (ext == "obj") return MeshFormat::kObj;
  if (ext == "ply") return MeshFormat::kPly;
  if (ext == "drc") return MeshFormat::kDraco;
  return Status(StatusCode::kUnsupported,
                path + ": unknown mesh format (expected .wrl, .off, .obj, .ply or .drc)");
}

StatusOr<StaticMesh> parse_static_mesh(MeshFormat format, const uint8_t* data, size_t size,
                                       const std::string& name) {
  const char* b = reinterpret_cast<const char*>(data);
  switch (format) {
    case MeshFormat::kVrml: return parse_vrml_static_mesh(std::string_view(b, size), name);
    case MeshFormat::kOff: return parse_off(b, b + size, name);
    case MeshFormat::kObj: return parse_obj(b, b + size, name);
    case MeshFormat::kPly: return parse_ply(data, size, name);
    case MeshFormat::kDraco: return parse_draco(data, size, name);
  }
  return Status(StatusCode::kUnsupported, name + ": unknown mesh format");
}

StatusOr<std::vector<uint8_t>> encode_static_mesh(MeshFormat format, const StaticMesh& mesh) {
  FAMC_TRY(validate_static_mesh(mesh));
  if (format != MeshFormat::kVrml) FAMC_TRY(check_per_vertex(mesh, format_name(format)));
  switch (format) {
    case MeshFormat::kVrml: return to_bytes(format_vrml(mesh));
    case MeshFormat::kOff: return to_bytes(format_off(mesh));
    case MeshFormat::kObj: return to_bytes(format_obj(mesh));
    case MeshFormat::kPly: return to_bytes(format_ply(mesh));
    case MeshFormat::kDraco: return encode_draco(mesh);
  }
  return Status(StatusCode::kUnsupported, "unknown mesh format");
}

StatusOr<StaticMesh> read_static_mesh(const std::string& path) {
  FAMC_ASSIGN_OR_RETURN(const MeshFormat format, mesh_format_from_path(path));
  FAMC_ASSIGN_OR_RETURN(const std::vector<uint8_t> bytes, read_file(path));
  return parse_static_mesh(format, bytes.data(), bytes.size(), path);
}

Status write_static_mesh(const std::string& path, const StaticMesh& mesh) {
  FAMC_ASSIGN_OR_RETURN(const MeshFormat format, mesh_format_from_path(path));
  auto bytes = encode_static_mesh(format, mesh);
  if (!bytes.ok()) return Status(bytes.status().code(), path + ": " + bytes.status().message());
  return write_file_atomic(path, bytes.value());
}

}  // namespace famc
