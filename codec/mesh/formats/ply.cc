#include "codec/mesh/formats/ply.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <string_view>
#include <utility>
#include <vector>

#include "codec/mesh/formats/format_util.h"
#include "codec/mesh/formats/text_numbers.h"

namespace famc::formats {

namespace {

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

}  // namespace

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
    for (float f : m.coords[i]) append_le(out, f);
    if (has_n)
      for (float f : m.normals[i]) append_le(out, f);
    if (has_c)
      for (float f : m.colors[i]) append_le(out, f);
  }
  for (const Face& f : m.faces) {
    out += char(3);
    for (int32_t v : f) append_le(out, v);
  }
  return out;
}

}  // namespace famc::formats
