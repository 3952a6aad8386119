#include "codec/mesh/formats/vrml_reader.h"

#include <fmt/format.h>

#include <cstdint>
#include <vector>

#include "codec/io/file_io.h"
#include "codec/mesh/formats/format_util.h"
#include "codec/mesh/formats/text_numbers.h"

namespace famc {

namespace {

enum class Tok { kEnd, kWord, kString, kOpenBrace, kCloseBrace, kOpenBracket, kCloseBracket };

struct Token {
  Tok kind = Tok::kEnd;
  std::string_view text;
  int line = 0;
};

// Splits VRML text into words, strings and brackets. Commas are whitespace in VRML, and so is
// '\r': the reference reader turned the '\r' of CRLF files into an extra 0.0.
class Lexer {
 public:
  explicit Lexer(std::string_view text)
      : begin_(text.data()), p_(text.data()), end_(text.data() + text.size()) {}

  // kEnd at the end of the text, and after an unterminated string (then bad_string() is set).
  Token next() {
    skip_space();
    Token t;
    t.line = line_;
    if (p_ == end_) {
      // The end of the file is on its last line, not after its final line break.
      if (p_ > begin_ && (p_[-1] == '\n' || p_[-1] == '\r') && line_ > 1) --t.line;
      return t;
    }
    const char* start = p_;
    switch (*p_) {
      case '{':
        t.kind = Tok::kOpenBrace;
        ++p_;
        break;
      case '}':
        t.kind = Tok::kCloseBrace;
        ++p_;
        break;
      case '[':
        t.kind = Tok::kOpenBracket;
        ++p_;
        break;
      case ']':
        t.kind = Tok::kCloseBracket;
        ++p_;
        break;
      case '"': {
        ++p_;
        while (p_ < end_ && *p_ != '"') {
          if (*p_ == '\\' && p_ + 1 < end_) ++p_;
          if (*p_ == '\n') ++line_;
          ++p_;
        }
        if (p_ == end_) {
          bad_string_line_ = t.line;
          return Token{Tok::kEnd, {}, line_};
        }
        ++p_;
        t.kind = Tok::kString;
        break;
      }
      default:
        while (p_ < end_ && !is_delimiter(*p_)) ++p_;
        t.kind = Tok::kWord;
        break;
    }
    t.text = std::string_view(start, static_cast<size_t>(p_ - start));
    return t;
  }

  Token peek() const {
    Lexer copy = *this;
    return copy.next();
  }

  // The fast path of long index lists: an integer of at most 9 digits, signed or not,
  // followed by a delimiter or the end, read as next() and parse_int read it (with its
  // line); false, with nothing read but the space before, for anything else.
  bool next_int(int32_t& value, int& line) {
    skip_space();
    const char* q = p_;
    const bool negative = q < end_ && *q == '-';
    if (q < end_ && (*q == '-' || *q == '+')) ++q;
    const char* digits = q;
    int32_t v = 0;
    while (q < end_ && q - digits < 9 && static_cast<unsigned>(*q - '0') < 10)
      v = v * 10 + (*q++ - '0');
    if (q == digits || (q < end_ && !is_delimiter(*q))) return false;
    p_ = q;
    line = line_;
    value = negative ? -v : v;
    return true;
  }

  int bad_string_line() const { return bad_string_line_; }
  size_t remaining() const { return static_cast<size_t>(end_ - p_); }

 private:
  static bool is_delimiter(char c) {
    switch (c) {
      case ' ':
      case '\t':
      case '\n':
      case '\r':
      case ',':
      case '\f':
      case '\v':
      case '#':
      case '"':
      case '{':
      case '}':
      case '[':
      case ']': return true;
      default: return false;
    }
  }

  void skip_space() {
    while (p_ < end_) {
      const char c = *p_;
      if (c == '\n') {
        ++line_;
      } else if (c == '\r') {
        if (p_ + 1 == end_ || p_[1] != '\n') ++line_;  // a lone CR (old Mac) ends a line too
      } else if (c == '#') {
        while (p_ < end_ && *p_ != '\n' && *p_ != '\r') ++p_;
        continue;
      } else if (c != ' ' && c != '\t' && c != ',' && c != '\f' && c != '\v') {
        return;
      }
      ++p_;
    }
  }

  const char* begin_;
  const char* p_;
  const char* end_;
  int line_ = 1;
  int bad_string_line_ = 0;
};

using formats::parse_double;  // an SFTime
using formats::parse_float;
using formats::parse_int;
using formats::quote;

bool is_value_word(std::string_view w) {
  if (w.empty()) return false;
  const char c = w[0];
  return (c >= '0' && c <= '9') || c == '-' || c == '+' || c == '.' || w == "TRUE" || w == "FALSE";
}

std::string describe(const Token& t) {
  switch (t.kind) {
    case Tok::kEnd: return "end of file";
    case Tok::kString: return "a string";
    default: break;
  }
  return quote(t.text);
}

class Parser {
 public:
  Parser(std::string_view text, const std::string& name) : lex_(text), name_(name) {}

  StatusOr<StaticMesh> run() {
    while (true) {
      const Token t = lex_.next();
      if (t.kind == Tok::kEnd) {
        if (lex_.bad_string_line()) return unexpected(t, "");
        return error(t.line, StatusCode::kInvalidStream, "no IndexedFaceSet node in the file");
      }
      if (t.kind == Tok::kWord && t.text == "IndexedFaceSet" &&
          lex_.peek().kind == Tok::kOpenBrace) {
        lex_.next();
        FAMC_TRY(parse_indexed_face_set());
        return std::move(mesh_);
      }
    }
  }

  // Scans the whole text for the interpolators and the TimeSensor, at any depth.
  StatusOr<VrmlAnimationNodes> run_animation() {
    VrmlAnimationNodes nodes;
    std::string_view def_name;  // of the node that follows, when the previous words were DEF x
    while (true) {
      const Token t = lex_.next();
      if (t.kind == Tok::kEnd) {
        if (lex_.bad_string_line()) return unexpected(t, "");
        return nodes;
      }
      if (t.kind != Tok::kWord) {
        def_name = {};
        continue;
      }
      if (t.text == "DEF") {
        const Token n = lex_.next();
        if (n.kind != Tok::kWord) return unexpected(n, "a DEF name");
        def_name = n.text;
        continue;
      }
      const bool interpolator = t.text == "CoordinateInterpolator" ||
                                t.text == "NormalInterpolator" || t.text == "ColorInterpolator";
      if ((interpolator || t.text == "TimeSensor") && lex_.peek().kind == Tok::kOpenBrace) {
        lex_.next();
        if (interpolator) {
          VrmlInterpolator node;
          node.type = std::string(t.text);
          node.def_name = std::string(def_name);
          node.line = t.line;
          FAMC_TRY(parse_interpolator(node));
          nodes.interpolators.push_back(std::move(node));
        } else {
          double cycle = 1.0;
          FAMC_TRY(parse_time_sensor(cycle));
          if (nodes.time_sensor_line == 0) {
            nodes.time_sensor_line = t.line;
            nodes.cycle_interval = cycle;
          }
        }
      }
      def_name = {};
    }
  }

 private:
  Status parse_interpolator(VrmlInterpolator& node) {
    const char* what = node.type == "CoordinateInterpolator" ? "coordinates"
                       : node.type == "NormalInterpolator"   ? "normal components"
                                                             : "colour components";
    while (true) {
      const Token t = lex_.next();
      if (t.kind == Tok::kCloseBrace) return Status();
      if (t.kind != Tok::kWord) return unexpected(t, fmt::format("a {} field or '}}'", node.type));
      if (t.text == "key") {
        node.key_line = t.line;
        FAMC_TRY(parse_float_array(node.keys));
      } else if (t.text == "keyValue") {
        node.key_value_line = t.line;
        node.key_values.clear();
        FAMC_TRY(parse_vec3_array(what, node.key_values));
      } else {
        FAMC_TRY(skip_value());
      }
    }
  }

  Status parse_time_sensor(double& cycle_interval) {
    while (true) {
      const Token t = lex_.next();
      if (t.kind == Tok::kCloseBrace) return Status();
      if (t.kind != Tok::kWord) return unexpected(t, "a TimeSensor field or '}'");
      if (t.text == "cycleInterval") {
        const Token v = lex_.next();
        if (v.kind != Tok::kWord) return unexpected(v, "a number");
        if (!parse_double(v.text, cycle_interval) || !(cycle_interval > 0))
          return error(
              v.line, StatusCode::kInvalidStream,
              fmt::format("bad cycleInterval {}: a time in seconds > 0 is needed", describe(v)));
      } else {
        FAMC_TRY(skip_value());
      }
    }
  }

  // An MFFloat: `[ f, f, ... ]` or a single number.
  Status parse_float_array(std::vector<float>& out) {
    out.clear();
    Token t = lex_.next();
    const bool single = t.kind == Tok::kWord;
    if (!single && t.kind != Tok::kOpenBracket) return unexpected(t, "'['");
    while (true) {
      if (!single) t = lex_.next();
      if (t.kind == Tok::kCloseBracket) return Status();
      if (t.kind != Tok::kWord) return unexpected(t, "a number or ']'");
      float v = 0;
      if (!parse_float(t.text, v)) return bad_number(t);
      out.push_back(v);
      if (single) return Status();
    }
  }

  Status error(int line, StatusCode code, const std::string& msg) const {
    return formats::line_error(name_, line, code, msg);
  }

  Status unexpected(const Token& t, std::string_view expected) const {
    if (lex_.bad_string_line())
      return error(lex_.bad_string_line(), StatusCode::kTruncated, "unterminated string");
    const StatusCode code =
        t.kind == Tok::kEnd ? StatusCode::kTruncated : StatusCode::kInvalidStream;
    return error(t.line, code, fmt::format("expected {}, found {}", expected, describe(t)));
  }

  Status parse_indexed_face_set() {
    std::vector<int32_t> coord_index, normal_index, color_index;
    std::vector<int> coord_index_lines;
    int normal_index_line = 0, color_index_line = 0;
    int normal_per_vertex_false = 0, color_per_vertex_false = 0;  // line of a FALSE
    while (true) {
      const Token t = lex_.next();
      if (t.kind == Tok::kCloseBrace) break;
      if (t.kind != Tok::kWord) return unexpected(t, "an IndexedFaceSet field or '}'");
      const std::string_view f = t.text;
      if (f == "coord") {
        FAMC_TRY(parse_vec3_node("Coordinate", "point", "coordinates", mesh_.coords));
      } else if (f == "normal") {
        FAMC_TRY(parse_vec3_node("Normal", "vector", "normal components", mesh_.normals));
      } else if (f == "color") {
        FAMC_TRY(parse_vec3_node("Color", "color", "colour components", mesh_.colors));
      } else if (f == "coordIndex") {
        FAMC_TRY(parse_int_array(coord_index, &coord_index_lines));
      } else if (f == "normalIndex") {
        normal_index_line = t.line;
        FAMC_TRY(parse_int_array(normal_index, nullptr));
      } else if (f == "colorIndex") {
        color_index_line = t.line;
        FAMC_TRY(parse_int_array(color_index, nullptr));
      } else if (f == "normalPerVertex" || f == "colorPerVertex") {
        bool value = true;
        FAMC_TRY(parse_bool(value));
        (f == "normalPerVertex" ? normal_per_vertex_false : color_per_vertex_false) =
            value ? 0 : t.line;
      } else {
        FAMC_TRY(skip_value());
      }
    }
    // StaticMesh holds one normal and one colour per vertex, indexed like the coordinates.
    if (normal_per_vertex_false && !mesh_.normals.empty())
      return error(normal_per_vertex_false, StatusCode::kUnsupported,
                   "normalPerVertex FALSE (per-face normals) is not supported");
    if (color_per_vertex_false && !mesh_.colors.empty())
      return error(color_per_vertex_false, StatusCode::kUnsupported,
                   "colorPerVertex FALSE (per-face colours) is not supported");
    if (!normal_index.empty() && normal_index != coord_index)
      return error(normal_index_line, StatusCode::kUnsupported,
                   "a normalIndex other than coordIndex is not supported (one normal a vertex)");
    if (!color_index.empty() && color_index != coord_index)
      return error(color_index_line, StatusCode::kUnsupported,
                   "a colorIndex other than coordIndex is not supported (one colour a vertex)");
    return build_faces(coord_index, coord_index_lines);
  }

  // Polygons end at -1 (the last one may omit it) and are fanned from their first vertex.
  Status build_faces(const std::vector<int32_t>& index, const std::vector<int>& lines) {
    const int64_t num_points = static_cast<int64_t>(mesh_.coords.size());
    mesh_.faces.reserve(index.size() / 4);
    std::vector<int32_t> polygon;
    for (size_t i = 0; i <= index.size(); ++i) {
      const int32_t v = i < index.size() ? index[i] : -1;
      const int line = i < index.size() ? lines[i] : (lines.empty() ? 0 : lines.back());
      if (v >= 0) {
        if (v >= num_points)
          return error(line, StatusCode::kInvalidStream,
                       fmt::format("coordIndex {} is out of range: the Coordinate has {} points", v,
                                   num_points));
        polygon.push_back(v);
        continue;
      }
      if (v != -1)
        return error(line, StatusCode::kInvalidStream,
                     fmt::format("bad coordIndex {}: indices are >= 0, -1 ends a face", v));
      if (polygon.empty()) continue;
      if (polygon.size() < 3)
        return error(line, StatusCode::kInvalidStream,
                     fmt::format("a face with {} vertices (at least 3 needed)", polygon.size()));
      for (size_t k = 1; k + 1 < polygon.size(); ++k)
        mesh_.faces.push_back({polygon[0], polygon[k], polygon[k + 1]});
      polygon.clear();
    }
    return Status();
  }

  // `coord [DEF name] Coordinate { point [...] }`, and likewise for normal and color.
  Status parse_vec3_node(std::string_view type, std::string_view field, const char* what,
                         std::vector<Vec3f>& out) {
    Token t = lex_.next();
    if (t.kind == Tok::kWord && t.text == "DEF") {
      const Token def_name = lex_.next();
      if (def_name.kind != Tok::kWord) return unexpected(def_name, "a DEF name");
      t = lex_.next();
    }
    if (t.kind == Tok::kWord && t.text == "NULL") return Status();
    if (t.kind == Tok::kWord && t.text == "USE")
      return error(t.line, StatusCode::kUnsupported,
                   fmt::format("USE is not supported for the {} node", type));
    if (t.kind != Tok::kWord || t.text != type)
      return unexpected(t, fmt::format("a {} node", type));
    t = lex_.next();
    if (t.kind != Tok::kOpenBrace) return unexpected(t, fmt::format("'{{' after {}", type));
    while (true) {
      t = lex_.next();
      if (t.kind == Tok::kCloseBrace) return Status();
      if (t.kind != Tok::kWord) return unexpected(t, fmt::format("a {} field or '}}'", type));
      if (t.text == field) {
        out.clear();
        FAMC_TRY(parse_vec3_array(what, out));
      } else {
        FAMC_TRY(skip_value());
      }
    }
  }

  // An MFVec3f: `[ x y z, x y z, ... ]`, or a single `x y z` without brackets.
  Status parse_vec3_array(const char* what, std::vector<Vec3f>& out) {
    Token t = lex_.next();
    if (t.kind == Tok::kWord) {
      Vec3f v{};
      for (int k = 0; k < 3; ++k) {
        if (k > 0) t = lex_.next();
        if (t.kind != Tok::kWord) return unexpected(t, "a number");
        if (!parse_float(t.text, v[k])) return bad_number(t);
      }
      out.push_back(v);
      return Status();
    }
    if (t.kind != Tok::kOpenBracket) return unexpected(t, "'['");
    // Room for the entries the rest of the text can hold at 8 characters a number (the
    // vector's doublings would copy it, and touch new pages each time).
    out.reserve(out.size() + lex_.remaining() / 24);
    Vec3f v{};
    int n = 0, entry_line = 0;
    // The first line holding a count of numbers that is not a multiple of 3 most likely holds
    // the error, in files written one entry a line as the reference does.
    int line = 0, on_line = 0, ragged_line = 0, ragged_count = 0;
    while (true) {
      t = lex_.next();
      if (t.kind == Tok::kCloseBracket) break;
      if (t.kind != Tok::kWord) return unexpected(t, "a number or ']'");
      if (t.line != line) {
        if (on_line % 3 != 0 && ragged_line == 0) ragged_line = line, ragged_count = on_line;
        line = t.line;
        on_line = 0;
      }
      ++on_line;
      if (!parse_float(t.text, v[n])) return bad_number(t);
      if (n == 0) entry_line = t.line;
      if (++n == 3) {
        out.push_back(v);
        n = 0;
      }
    }
    if (n == 0) return Status();
    if (on_line % 3 != 0 && ragged_line == 0) ragged_line = line, ragged_count = on_line;
    if (ragged_line == 0) ragged_line = entry_line, ragged_count = n;
    return error(ragged_line, StatusCode::kInvalidStream,
                 fmt::format("expected 3 {}, found {}", what, ragged_count));
  }

  // An MFInt32: `[ i, i, ... ]` or a single integer.
  Status parse_int_array(std::vector<int32_t>& out, std::vector<int>* lines) {
    out.clear();
    if (lines) lines->clear();
    Token t = lex_.next();
    const bool single = t.kind == Tok::kWord;
    if (!single && t.kind != Tok::kOpenBracket) return unexpected(t, "'['");
    if (!single) {  // as parse_vec3_array: indices of 3 characters with their separator
      out.reserve(lex_.remaining() / 4);
      if (lines) lines->reserve(lex_.remaining() / 4);
    }
    while (true) {
      if (!single) {
        int32_t v = 0;
        int line = 0;
        if (lex_.next_int(v, line)) {
          out.push_back(v);
          if (lines) lines->push_back(line);
          continue;
        }
        t = lex_.next();
      }
      if (t.kind == Tok::kCloseBracket) return Status();
      if (t.kind != Tok::kWord) return unexpected(t, "an integer or ']'");
      int32_t v = 0;
      if (!parse_int(t.text, v))
        return error(t.line, StatusCode::kInvalidStream,
                     fmt::format("bad integer {}", describe(t)));
      out.push_back(v);
      if (lines) lines->push_back(t.line);
      if (single) return Status();
    }
  }

  Status parse_bool(bool& value) {
    const Token t = lex_.next();
    if (t.kind == Tok::kWord && (t.text == "TRUE" || t.text == "FALSE")) {
      value = t.text == "TRUE";
      return Status();
    }
    return unexpected(t, "TRUE or FALSE");
  }

  Status bad_number(const Token& t) const {
    return error(t.line, StatusCode::kInvalidStream, fmt::format("bad number {}", describe(t)));
  }

  // Skips a field value we do not use: a node, an MF list, or single values.
  Status skip_value() {
    Token t = lex_.peek();
    switch (t.kind) {
      case Tok::kOpenBracket: lex_.next(); return skip_nested(t);
      case Tok::kWord: break;
      case Tok::kString: break;
      default: return Status();  // '}' or ']' or the end: the caller reports it
    }
    if (t.text == "USE" || t.text == "DEF") {
      lex_.next();
      const Token def_name = lex_.next();
      if (def_name.kind != Tok::kWord) return unexpected(def_name, "a node name");
      if (t.text == "USE") return Status();
      t = lex_.peek();
    }
    if (t.kind == Tok::kWord && t.text == "NULL") {
      lex_.next();
      return Status();
    }
    if (t.kind == Tok::kWord && !is_value_word(t.text)) {
      // A node type name, when '{' follows; else the next field name (this one had no value).
      Lexer after = lex_;
      after.next();
      const Token brace = after.next();
      if (brace.kind != Tok::kOpenBrace) return Status();
      lex_ = after;
      return skip_nested(brace);
    }
    // Numbers, booleans and strings, up to the next field name or bracket.
    while (t.kind == Tok::kString || (t.kind == Tok::kWord && is_value_word(t.text))) {
      lex_.next();
      t = lex_.peek();
    }
    if (t.kind == Tok::kEnd && lex_.bad_string_line()) return unexpected(t, "");
    return Status();
  }

  // Skips to the bracket that closes `open` (already read), across nested brackets and braces.
  Status skip_nested(const Token& open) {
    int depth = 1;
    while (depth > 0) {
      const Token t = lex_.next();
      switch (t.kind) {
        case Tok::kOpenBrace:
        case Tok::kOpenBracket: ++depth; break;
        case Tok::kCloseBrace:
        case Tok::kCloseBracket: --depth; break;
        case Tok::kEnd:
          return unexpected(
              t, fmt::format("the '{}' closing the '{}' of line {}",
                             open.kind == Tok::kOpenBrace ? '}' : ']', open.text, open.line));
        default: break;
      }
    }
    return Status();
  }

  Lexer lex_;
  const std::string& name_;
  StaticMesh mesh_;
};

}  // namespace

StatusOr<StaticMesh> parse_vrml_static_mesh(std::string_view text, const std::string& name) {
  if (text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);
  if (text.substr(0, 10) == "#VRML V1.0")
    return Status(StatusCode::kUnsupported, name + ":1: VRML 1.0 is not supported (VRML 2.0 is)");
  return Parser(text, name).run();
}

StatusOr<VrmlAnimationNodes> parse_vrml_animation_nodes(std::string_view text,
                                                        const std::string& name) {
  if (text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);
  if (text.substr(0, 10) == "#VRML V1.0")
    return Status(StatusCode::kUnsupported, name + ":1: VRML 1.0 is not supported (VRML 2.0 is)");
  return Parser(text, name).run_animation();
}

StatusOr<StaticMesh> read_vrml_static_mesh(const std::string& path) {
  FAMC_ASSIGN_OR_RETURN(const std::vector<uint8_t> bytes, read_file(path));
  return parse_vrml_static_mesh(
      std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()), path);
}

}  // namespace famc
