// famc-gen: turns a syntax table (XML, schema in syntax/README.md) into C++: one plain
// struct per structure and one visit body per structure, templated on the direction
// (syntax_rt::SyntaxReader, SyntaxWriter, SyntaxSizer, SyntaxCoverage), explicitly instantiated for
// the four.
//
//   famc-gen TABLE.xml OUT.h OUT.cc [--header-include NAME]
//
// A table that breaks a rule stops the build with "TABLE.xml:LINE: what".

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <pugixml.hpp>

namespace {

struct TableError : std::runtime_error {
  TableError(int at_line, const std::string& what) : std::runtime_error(what), line(at_line) {}
  int line;
};

// ------------------------------------------------------------------------ model

enum class Kind { kField, kPayload, kCabac, kMember, kCheck };

// An enumerated value of a field: coverage has a point for each ("values" in the table).
struct EnumValue {
  int64_t value = 0;
  std::string label;
};

struct Bits {
  std::string name, label, doc;
  int pos = 0, width = 0;
  std::optional<uint64_t> min, max;
  std::vector<EnumValue> values;
};

struct TypeInfo {
  std::string spec;     // as written: "u32", "u(5)", "ue(v)"
  std::string rt_type;  // FieldType enumerator
  std::string cpp;      // C++ storage type
  int bit_width = 0;    // 0 for Exp-Golomb
  bool is_signed = false, is_float = false, byte_aligned = false;
  bool big_endian = false;
  int64_t lo = 0, hi = 0;  // the type's value range (integers)
};

struct Item {
  Kind kind;
  int line = 0;
  std::string name, doc;
  // field
  TypeInfo type;
  std::string count;  // expression, or literal digits
  std::optional<int64_t> count_literal;
  std::optional<uint64_t> fixed;
  std::string min, max;  // expressions ("" = open)
  std::string dflt, cond, format;
  std::vector<EnumValue> values;
  bool extent = false;
  std::vector<Bits> bits;
  // payload
  std::string size;
  // member
  std::string struct_type, args, index = "i", mark;
  std::optional<std::string> trace;
  // check
  std::string rule, element, id;
};

struct Param {
  std::string name, doc;
};

struct Struct {
  std::string name, doc;
  std::string path;  // a root's member path in coverage point names ("" when not given)
  bool has_path = false;
  int line = 0;
  std::vector<Param> params;
  std::vector<Item> items;
  uint64_t min_bits = 0;
};

struct Table {
  std::string ns;
  bool big_endian = false;
  std::vector<Struct> structs;
  const Struct* find(const std::string& name) const {
    for (const Struct& s : structs)
      if (s.name == name) return &s;
    return nullptr;
  }
};

// ------------------------------------------------------------------------ parsing helpers

const std::set<std::string> kCppKeywords = {
    "alignas", "alignof",   "and",    "asm",      "auto",      "bool",     "break",    "case",
    "catch",   "char",      "class",  "const",    "constexpr", "continue", "default",  "delete",
    "do",      "double",    "else",   "enum",     "explicit",  "export",   "extern",   "false",
    "float",   "for",       "friend", "goto",     "if",        "inline",   "int",      "long",
    "mutable", "namespace", "new",    "noexcept", "not",       "nullptr",  "operator", "or",
    "private", "protected", "public", "register", "return",    "short",    "signed",   "sizeof",
    "static",  "struct",    "switch", "template", "this",      "throw",    "true",     "try",
    "typedef", "typename",  "union",  "unsigned", "using",     "virtual",  "void",     "volatile",
    "while",   "v",         "s"};

bool is_identifier(const std::string& s) {
  if (s.empty() || !(std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_')) return false;
  for (char c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_')) return false;
  return true;
}

std::optional<uint64_t> parse_u64(const std::string& s) {
  if (s.empty()) return std::nullopt;
  size_t i = 0;
  int base = 10;
  if (s.size() > 2 && s[0] == '0' && (s[1] == 'x' || s[1] == 'X')) {
    base = 16;
    i = 2;
  }
  uint64_t v = 0;
  for (; i < s.size(); ++i) {
    const char c = static_cast<char>(std::tolower(static_cast<unsigned char>(s[i])));
    int d;
    if (c >= '0' && c <= '9')
      d = c - '0';
    else if (base == 16 && c >= 'a' && c <= 'f')
      d = c - 'a' + 10;
    else
      return std::nullopt;
    if (v > (UINT64_MAX - static_cast<uint64_t>(d)) / static_cast<uint64_t>(base))
      return std::nullopt;
    v = v * static_cast<uint64_t>(base) + static_cast<uint64_t>(d);
  }
  return v;
}

std::optional<int64_t> parse_i64(const std::string& s) {
  if (!s.empty() && s[0] == '-') {
    auto u = parse_u64(s.substr(1));
    if (!u || *u > static_cast<uint64_t>(INT64_MAX) + 1) return std::nullopt;
    return static_cast<int64_t>(0 - *u);
  }
  auto u = parse_u64(s);
  if (!u || *u > static_cast<uint64_t>(INT64_MAX)) return std::nullopt;
  return static_cast<int64_t>(*u);
}

std::optional<TypeInfo> parse_type(const std::string& spec, bool table_big_endian) {
  TypeInfo t;
  t.spec = spec;
  std::string base = spec;
  t.big_endian = table_big_endian;
  if (base.size() > 2 && (base.compare(base.size() - 2, 2, "le") == 0 ||
                          base.compare(base.size() - 2, 2, "be") == 0)) {
    t.big_endian = base.compare(base.size() - 2, 2, "be") == 0;
    base = base.substr(0, base.size() - 2);
  }
  struct Fixed {
    const char* name;
    const char* rt;
    const char* cpp;
    int bits;
    bool is_signed, is_float;
    int64_t lo, hi;
  };
  static const Fixed kFixed[] = {
      {"u8", "kU8", "uint8_t", 8, false, false, 0, UINT8_MAX},
      {"i8", "kI8", "int8_t", 8, true, false, INT8_MIN, INT8_MAX},
      {"u16", "kU16", "uint16_t", 16, false, false, 0, UINT16_MAX},
      {"i16", "kI16", "int16_t", 16, true, false, INT16_MIN, INT16_MAX},
      {"u32", "kU32", "uint32_t", 32, false, false, 0, UINT32_MAX},
      {"i32", "kI32", "int32_t", 32, true, false, INT32_MIN, INT32_MAX},
      {"u64", "kU64", "uint64_t", 64, false, false, 0, INT64_MAX},
      {"i64", "kI64", "int64_t", 64, true, false, INT64_MIN, INT64_MAX},
      {"f32", "kF32", "float", 32, false, true, 0, 0},
      {"f64", "kF64", "double", 64, false, true, 0, 0},
  };
  for (const Fixed& f : kFixed) {
    if (base == f.name) {
      t.rt_type = f.rt;
      t.cpp = f.cpp;
      t.bit_width = f.bits;
      t.is_signed = f.is_signed;
      t.is_float = f.is_float;
      t.byte_aligned = true;
      t.lo = f.lo;
      t.hi = f.hi;
      return t;
    }
  }
  if (spec == "ue(v)" || spec == "se(v)") {
    t.rt_type = spec == "ue(v)" ? "kUe" : "kSe";
    t.cpp = spec == "ue(v)" ? "uint32_t" : "int32_t";
    t.is_signed = spec == "se(v)";
    t.lo = t.is_signed ? INT32_MIN : 0;
    t.hi = t.is_signed ? INT32_MAX : UINT32_MAX;
    return t;
  }
  if (spec.size() > 3 && spec.compare(0, 2, "u(") == 0 && spec.back() == ')') {
    auto n = parse_u64(spec.substr(2, spec.size() - 3));
    if (!n || *n < 1 || *n > 63) return std::nullopt;
    t.rt_type = "kBits";
    t.bit_width = static_cast<int>(*n);
    t.cpp = *n <= 8 ? "uint8_t" : *n <= 16 ? "uint16_t" : *n <= 32 ? "uint32_t" : "uint64_t";
    t.lo = 0;
    t.hi = (int64_t{1} << *n) - 1;
    return t;
  }
  return std::nullopt;
}

std::string cpp_string(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (c == '\n') {
      out += "\\n";
      continue;
    }
    out += c;
  }
  return out + "\"";
}

// ------------------------------------------------------------------------ loader

class Loader {
 public:
  explicit Loader(std::string text) : text_(std::move(text)) {
    for (size_t i = 0; i < text_.size(); ++i)
      if (text_[i] == '\n') newlines_.push_back(i);
  }

  Table load() {
    pugi::xml_document doc;
    pugi::xml_parse_result r =
        doc.load_buffer(text_.data(), text_.size(), pugi::parse_default | pugi::parse_comments);
    if (!r) throw TableError(line_of(r.offset), std::string("XML: ") + r.description());
    pugi::xml_node root = doc.child("syntax");
    if (!root) throw TableError(1, "the root element must be <syntax>");
    allow(root, {"namespace", "byte-order"});
    Table t;
    t.ns = root.attribute("namespace").as_string();
    if (t.ns.empty()) throw TableError(line(root), "<syntax> needs a namespace attribute");
    const std::string order = root.attribute("byte-order").as_string("little");
    if (order != "little" && order != "big")
      throw TableError(line(root), "byte-order must be 'little' or 'big', not '" + order + "'");
    t.big_endian = order == "big";
    for (pugi::xml_node n : root.children()) {
      if (n.type() != pugi::node_element) continue;
      if (std::string(n.name()) != "struct")
        throw TableError(line(n), std::string("unexpected <") + n.name() + "> in <syntax>");
      t.structs.push_back(load_struct(n, t));
    }
    if (t.structs.empty()) throw TableError(line(root), "the table defines no <struct>");
    return t;
  }

 private:
  int line_of(ptrdiff_t offset) const {
    auto it = std::lower_bound(newlines_.begin(), newlines_.end(), static_cast<size_t>(offset));
    return static_cast<int>(it - newlines_.begin()) + 1;
  }
  int line(const pugi::xml_node& n) const { return line_of(n.offset_debug()); }

  void allow(const pugi::xml_node& n, std::initializer_list<const char*> names) const {
    for (pugi::xml_attribute a : n.attributes()) {
      bool ok = false;
      for (const char* nm : names) ok = ok || std::string(nm) == a.name();
      if (!ok)
        throw TableError(line(n),
                         std::string("<") + n.name() + "> has no attribute '" + a.name() + "'");
    }
  }

  std::string need_name(const pugi::xml_node& n) const {
    std::string name = n.attribute("name").as_string();
    if (!is_identifier(name))
      throw TableError(line(n), std::string("<") + n.name() +
                                    "> needs a name that is an identifier, not '" + name + "'");
    if (kCppKeywords.count(name))
      throw TableError(line(n), "'" + name + "' is reserved in the generated code");
    return name;
  }

  // "0 1 2" or "0:I 1:P 2:B": every value inside [lo, hi], none twice.
  std::vector<EnumValue> load_values(const pugi::xml_node& n, const std::string& what, int64_t lo,
                                     int64_t hi) const {
    std::vector<EnumValue> out;
    std::stringstream ss(n.attribute("values").as_string());
    std::string word;
    while (ss >> word) {
      EnumValue e;
      const size_t colon = word.find(':');
      auto v = parse_i64(word.substr(0, colon));
      if (!v) throw TableError(line(n), what + ": values must be integers, not '" + word + "'");
      if (*v < lo || *v > hi)
        throw TableError(line(n), what + ": value " + std::to_string(*v) + " is outside [" +
                                      std::to_string(lo) + ", " + std::to_string(hi) + "]");
      for (const EnumValue& o : out)
        if (o.value == *v)
          throw TableError(line(n), what + ": value " + std::to_string(*v) + " is listed twice");
      e.value = *v;
      if (colon != std::string::npos) e.label = word.substr(colon + 1);
      out.push_back(e);
    }
    if (n.attribute("values") && out.empty())
      throw TableError(line(n), what + ": values lists nothing");
    return out;
  }

  Struct load_struct(const pugi::xml_node& n, const Table& t) {
    allow(n, {"name", "doc", "path"});
    Struct s;
    s.name = need_name(n);
    s.doc = n.attribute("doc").as_string();
    s.has_path = static_cast<bool>(n.attribute("path"));
    s.path = n.attribute("path").as_string();
    s.line = line(n);
    if (t.find(s.name)) throw TableError(s.line, "struct '" + s.name + "' is defined twice");
    std::set<std::string> names;
    auto add_name = [&](const std::string& nm, int ln) {
      if (!names.insert(nm).second)
        throw TableError(ln, "'" + nm + "' is defined twice in struct " + s.name);
    };
    int checks = 0;
    for (pugi::xml_node c : n.children()) {
      if (c.type() != pugi::node_element) continue;
      const std::string tag = c.name();
      if (tag == "param") {
        allow(c, {"name", "doc"});
        if (!s.items.empty())
          throw TableError(line(c), "<param> must come before the elements of struct " + s.name);
        Param p{need_name(c), c.attribute("doc").as_string()};
        add_name(p.name, line(c));
        s.params.push_back(p);
        continue;
      }
      Item it;
      it.line = line(c);
      it.doc = c.attribute("doc").as_string();
      it.cond = c.attribute("cond").as_string();
      if (tag == "field") {
        allow(c, {"name", "type", "count", "fixed", "min", "max", "default", "cond", "format",
                  "extent", "values", "doc"});
        it.kind = Kind::kField;
        it.name = need_name(c);
        auto ty = parse_type(c.attribute("type").as_string(), t.big_endian);
        if (!ty)
          throw TableError(it.line, "field '" + it.name + "' has unknown type '" +
                                        c.attribute("type").as_string() + "'");
        it.type = *ty;
        it.count = c.attribute("count").as_string();
        if (!it.count.empty()) {
          if (auto lit = parse_i64(it.count)) {
            if (*lit < 1 || *lit > 4096)
              throw TableError(it.line, "field '" + it.name + "': a literal count must be 1..4096");
            it.count_literal = *lit;
          }
        }
        if (c.attribute("fixed")) {
          it.fixed = parse_u64(c.attribute("fixed").as_string());
          if (!it.fixed || it.type.is_float)
            throw TableError(it.line, "field '" + it.name +
                                          "': fixed needs an integer type and an integer value");
          if (*it.fixed > static_cast<uint64_t>(it.type.hi))
            throw TableError(it.line, "field '" + it.name + "': fixed value " +
                                          c.attribute("fixed").as_string() + " does not fit in " +
                                          it.type.spec);
        }
        it.min = c.attribute("min").as_string();
        it.max = c.attribute("max").as_string();
        it.dflt = c.attribute("default").as_string();
        it.format = c.attribute("format").as_string("dec");
        if (it.format != "dec" && it.format != "hex2" && it.format != "hex4" && it.format != "hex8")
          throw TableError(it.line,
                           "field '" + it.name + "': format must be dec, hex2, hex4 or hex8");
        const std::string extent = c.attribute("extent").as_string();
        if (!extent.empty() && extent != "struct")
          throw TableError(it.line, "field '" + it.name + "': extent must be 'struct'");
        it.extent = !extent.empty();
        if (it.extent &&
            (it.type.is_float || it.type.is_signed || it.type.bit_width == 0 || !it.count.empty()))
          throw TableError(it.line, "field '" + it.name +
                                        "': an extent must be a single fixed-width unsigned field");
        if ((it.type.is_float) && (!it.min.empty() || !it.max.empty()))
          throw TableError(it.line, "field '" + it.name + "': min/max are for integer fields");
        if (!it.dflt.empty() && it.cond.empty())
          throw TableError(
              it.line, "field '" + it.name + "': a default only applies to a field with a cond");
        for (pugi::xml_node b : c.children()) {
          if (b.type() != pugi::node_element) continue;
          if (std::string(b.name()) != "bits")
            throw TableError(line(b), std::string("unexpected <") + b.name() + "> in <field>");
          allow(b, {"name", "pos", "width", "min", "max", "label", "values", "doc"});
          Bits bits;
          bits.name = need_name(b);
          add_name(bits.name, line(b));
          auto pos = parse_u64(b.attribute("pos").as_string());
          auto width = parse_u64(b.attribute("width").as_string());
          if (!pos || !width || *width < 1 ||
              *pos + *width > static_cast<uint64_t>(it.type.bit_width))
            throw TableError(line(b), "bits '" + bits.name + "' need pos and width inside the " +
                                          std::to_string(it.type.bit_width) + "-bit field");
          bits.pos = static_cast<int>(*pos);
          bits.width = static_cast<int>(*width);
          bits.label = b.attribute("label") ? b.attribute("label").as_string() : bits.name;
          bits.doc = b.attribute("doc").as_string();
          if (b.attribute("min")) bits.min = parse_u64(b.attribute("min").as_string());
          if (b.attribute("max")) bits.max = parse_u64(b.attribute("max").as_string());
          if ((b.attribute("min") && !bits.min) || (b.attribute("max") && !bits.max))
            throw TableError(line(b), "bits '" + bits.name + "': min and max must be literals");
          const uint64_t top = bits.width >= 64 ? UINT64_MAX : (uint64_t{1} << bits.width) - 1;
          if ((bits.min && *bits.min > top) || (bits.max && *bits.max > top) ||
              (bits.min && bits.max && *bits.min > *bits.max))
            throw TableError(line(b), "bits '" + bits.name + "': min/max outside 0.." +
                                          std::to_string(top) + " or min above max");
          bits.values = load_values(
              b, "bits '" + bits.name + "'", static_cast<int64_t>(bits.min.value_or(0)),
              static_cast<int64_t>(bits.max.value_or(std::min<uint64_t>(top, INT64_MAX))));
          for (const Bits& o : it.bits)
            if (bits.pos < o.pos + o.width && o.pos < bits.pos + bits.width)
              throw TableError(line(b), "bits '" + bits.name + "' overlap bits '" + o.name + "'");
          it.bits.push_back(bits);
        }
        if (c.attribute("values")) {
          if (it.type.is_float || !it.count.empty() || it.fixed || !it.bits.empty())
            throw TableError(it.line,
                             "field '" + it.name + "': values are for a single integer field");
          const auto lit_min = parse_i64(it.min), lit_max = parse_i64(it.max);
          if ((!it.min.empty() && !lit_min) || (!it.max.empty() && !lit_max))
            throw TableError(it.line,
                             "field '" + it.name + "': values need literal min and max bounds");
          it.values = load_values(c, "field '" + it.name + "'", lit_min.value_or(it.type.lo),
                                  lit_max.value_or(it.type.hi));
        }
        if (!it.bits.empty()) {
          if (it.type.is_float || it.type.is_signed || it.type.bit_width == 0 ||
              !it.count.empty() || it.fixed || !it.min.empty() || !it.max.empty() || it.extent)
            throw TableError(
                it.line,
                "packed field '" + it.name +
                    "' must be a single unsigned fixed-width field without ranges of its own");
        }
        add_name(it.name, it.line);  // packed fields too: their descriptors share the namespace
      } else if (tag == "payload" || tag == "cabac") {
        allow(c, tag == "payload"
                     ? std::initializer_list<const char*>{"name", "size", "cond", "doc"}
                     : std::initializer_list<const char*>{"name", "cond", "args", "doc"});
        it.kind = tag == "payload" ? Kind::kPayload : Kind::kCabac;
        it.name = need_name(c);
        add_name(it.name, it.line);
        it.size = c.attribute("size").as_string();
        it.args = c.attribute("args").as_string();
        if (it.kind == Kind::kPayload && it.size.empty())
          throw TableError(it.line, "payload '" + it.name + "' needs a size");
      } else if (tag == "member") {
        allow(c, {"name", "type", "count", "index", "cond", "args", "trace", "mark", "doc"});
        it.kind = Kind::kMember;
        it.name = need_name(c);
        add_name(it.name, it.line);
        it.struct_type = c.attribute("type").as_string();
        if (!t.find(it.struct_type))
          throw TableError(it.line, "member '" + it.name + "': struct '" + it.struct_type +
                                        "' is not defined earlier in the table");
        it.count = c.attribute("count").as_string();
        it.index = c.attribute("index").as_string("i");
        if (!is_identifier(it.index) || kCppKeywords.count(it.index))
          throw TableError(it.line, "member '" + it.name + "': index must be an identifier");
        if (!it.count.empty() && names.count(it.index))
          throw TableError(it.line, "member '" + it.name + "': index '" + it.index +
                                        "' hides an element or parameter");
        it.args = c.attribute("args").as_string();
        if (c.attribute("trace")) it.trace = c.attribute("trace").as_string();
        it.mark = c.attribute("mark").as_string();
      } else if (tag == "check") {
        allow(c, {"cond", "rule", "element", "id"});
        it.kind = Kind::kCheck;
        it.rule = c.attribute("rule").as_string();
        it.element = c.attribute("element").as_string();
        it.id = c.attribute("id").as_string();
        if (it.cond.empty() || it.rule.empty())
          throw TableError(it.line, "<check> needs cond and rule");
        ++checks;
        if (it.id.empty()) it.id = s.name + "." + std::to_string(checks);
      } else {
        throw TableError(it.line, "unexpected <" + tag + "> in struct " + s.name);
      }
      s.items.push_back(it);
    }
    int extents = 0;
    for (const Item& it : s.items) extents += it.extent;
    if (extents > 1)
      throw TableError(s.line, "struct " + s.name + " has more than one extent field");
    return s;
  }

  std::string text_;
  std::vector<size_t> newlines_;
};

// ------------------------------------------------------------------------ expressions

// What a name in an expression can refer to at one point of a struct.
struct Scope {
  const Table* table;
  const Struct* st;
  size_t upto;                       // items [0, upto) have been visited
  std::vector<std::string> indices;  // loop indices in scope
};

struct Resolved {
  std::string cpp;
  bool integer = true;
};

// Resolves a dotted name; throws a message (without line) when it is not valid here.
Resolved resolve(const Scope& sc, const std::string& dotted) {
  std::vector<std::string> parts;
  std::stringstream ss(dotted);
  std::string p;
  while (std::getline(ss, p, '.')) parts.push_back(p);
  if (parts.size() == 1) {
    for (const std::string& ix : sc.indices)
      if (ix == parts[0]) return {"static_cast<int64_t>(" + ix + ")"};
    for (const Param& pr : sc.st->params)
      if (pr.name == parts[0]) return {"p_" + pr.name};
  }
  const Struct* st = sc.st;
  size_t upto = sc.upto;
  std::string cpp = "s";
  for (size_t k = 0; k < parts.size(); ++k) {
    const std::string& name = parts[k];
    const bool last = k + 1 == parts.size();
    bool found = false;
    for (size_t i = 0; i < upto && !found; ++i) {
      const Item& it = st->items[i];
      if (it.kind == Kind::kField && !it.bits.empty()) {
        for (const Bits& b : it.bits)
          if (b.name == name) {
            if (!last)
              throw std::runtime_error("'" + dotted + "': bits '" + name + "' have no members");
            cpp += "." + name;
            found = true;
          }
        continue;
      }
      if (it.name != name) continue;
      found = true;
      if (it.kind == Kind::kField) {
        if (!last)
          throw std::runtime_error("'" + dotted + "': field '" + name + "' has no members");
        if (!it.count.empty()) throw std::runtime_error("'" + dotted + "' is an array");
        if (it.type.is_float) throw std::runtime_error("'" + dotted + "' is a float");
        cpp += "." + name;
      } else if (it.kind == Kind::kMember) {
        if (last) throw std::runtime_error("'" + dotted + "' is a struct, not a value");
        if (!it.count.empty())
          throw std::runtime_error("'" + dotted + "' goes through an array of structs");
        cpp += "." + name;
        st = sc.table->find(it.struct_type);
        upto = st->items.size();
      } else {
        throw std::runtime_error("'" + dotted + "' is a payload, not a value");
      }
    }
    if (!found)
      throw std::runtime_error("'" + dotted +
                               "' is not an earlier element, a parameter or an index of struct " +
                               sc.st->name);
  }
  return {"static_cast<int64_t>(" + cpp + ")"};
}

struct Translated {
  std::string cpp;
  std::vector<std::pair<std::string, std::string>> names;  // (name as written, cpp)
};

Translated translate(const Scope& sc, const std::string& expr, int line, const std::string& what) {
  Translated out;
  size_t i = 0;
  int depth = 0;
  bool expect_operand = true;
  // Per open parenthesis: is it a min()/max() call, and how many commas has it seen.
  std::vector<std::pair<bool, int>> parens;
  bool next_paren_is_call = false;
  auto fail = [&](const std::string& m) {
    throw TableError(line, what + ": " + m + " in '" + expr + "'");
  };
  while (i < expr.size()) {
    const char c = expr[i];
    if (std::isspace(static_cast<unsigned char>(c))) {
      ++i;
      continue;
    }
    if (std::isdigit(static_cast<unsigned char>(c))) {
      size_t j = i;
      while (j < expr.size() && std::isalnum(static_cast<unsigned char>(expr[j]))) ++j;
      auto v = parse_u64(expr.substr(i, j - i));
      if (!v || *v > static_cast<uint64_t>(INT64_MAX))
        fail("bad number '" + expr.substr(i, j - i) + "'");
      if (!expect_operand) fail("a number where an operator belongs");
      out.cpp += "INT64_C(" + std::to_string(*v) + ")";
      i = j;
      expect_operand = false;
      continue;
    }
    if (std::isalpha(static_cast<unsigned char>(c)) || c == '_') {
      size_t j = i;
      while (j < expr.size() && (std::isalnum(static_cast<unsigned char>(expr[j])) ||
                                 expr[j] == '_' || expr[j] == '.'))
        ++j;
      const std::string word = expr.substr(i, j - i);
      i = j;
      if (word == "and" || word == "or") {
        if (expect_operand) fail("'" + word + "' needs a left operand");
        out.cpp += word == "and" ? " && " : " || ";
        expect_operand = true;
        continue;
      }
      if (word == "not") {
        if (!expect_operand) fail("'not' where an operator belongs");
        out.cpp += "!";
        continue;
      }
      if (word == "min" || word == "max") {
        size_t k = i;
        while (k < expr.size() && std::isspace(static_cast<unsigned char>(expr[k]))) ++k;
        if (k >= expr.size() || expr[k] != '(') fail("'" + word + "' must be called");
        if (!expect_operand) fail("a call where an operator belongs");
        out.cpp += word == "min" ? "::famc::syntax_rt::min_of" : "::famc::syntax_rt::max_of";
        next_paren_is_call = true;
        continue;  // the '(' comes next
      }
      if (!expect_operand) fail("a name where an operator belongs");
      try {
        Resolved r = resolve(sc, word);
        out.cpp += r.cpp;
        out.names.emplace_back(word, r.cpp);
      } catch (const std::runtime_error& e) {
        fail(e.what());
      }
      expect_operand = false;
      continue;
    }
    static const char* kOps[] = {"<<", ">>", "<=", ">=", "==", "!=", "&&", "||", "+",
                                 "-",  "*",  "/",  "%",  "<",  ">",  "&",  "|",  "^",
                                 "!",  "~",  "(",  ")",  ",",  "?",  ":"};
    bool matched = false;
    for (const char* op : kOps) {
      const size_t n = std::char_traits<char>::length(op);
      if (expr.compare(i, n, op) != 0) continue;
      const std::string o = op;
      if (o == "(") {
        ++depth;
        parens.push_back({next_paren_is_call, 0});
        next_paren_is_call = false;
        expect_operand = true;
      } else if (o == ")") {
        if (--depth < 0 || expect_operand) fail("unbalanced ')'");
        if (parens.back().first && parens.back().second != 1)
          fail("min() and max() take two arguments");
        parens.pop_back();
        expect_operand = false;
      } else if (o == ",") {
        if (parens.empty() || !parens.back().first || expect_operand)
          fail("',' outside a min() or max() call");
        ++parens.back().second;
        expect_operand = true;
      } else if (o == "!" || o == "~") {
        if (!expect_operand) fail("'" + o + "' where an operator belongs");
      } else if (o == "-" && expect_operand) {
        // unary minus
      } else {
        if (expect_operand) fail("'" + o + "' needs a left operand");
        expect_operand = true;
      }
      out.cpp += o == "," ? ", " : o;
      i += n;
      matched = true;
      break;
    }
    if (!matched) fail(std::string("unexpected character '") + c + "'");
  }
  if (depth != 0) fail("unbalanced '('");
  if (expect_operand) fail("incomplete expression");
  return out;
}

// Splits an argument list at top-level commas.
std::vector<std::string> split_args(const std::string& s) {
  std::vector<std::string> out;
  if (s.find_first_not_of(" \t\n") == std::string::npos) return out;
  int depth = 0;
  std::string cur;
  for (char c : s) {
    if (c == '(') ++depth;
    if (c == ')') --depth;
    if (c == ',' && depth == 0) {
      out.push_back(cur);
      cur.clear();
      continue;
    }
    cur += c;
  }
  out.push_back(cur);
  return out;
}

// ------------------------------------------------------------------------ constant folding

// Evaluates a table expression whose names are all bound to constants (the literal arguments
// a member passes down); nullopt when it depends on anything else. Coverage uses it to leave
// out the points a literal argument rules out (a residual unit never has inline layers).
class ConstEval {
 public:
  ConstEval(const std::string& e, const std::map<std::string, int64_t>& bound)
      : e_(e), bound_(bound) {}

  std::optional<int64_t> run() {
    auto v = ternary();
    skip();
    if (pos_ != e_.size()) return std::nullopt;
    return v;
  }

 private:
  void skip() {
    while (pos_ < e_.size() && std::isspace(static_cast<unsigned char>(e_[pos_]))) ++pos_;
  }
  bool eat(const char* op) {
    skip();
    const size_t n = std::char_traits<char>::length(op);
    if (e_.compare(pos_, n, op) != 0) return false;
    // "<" must not take the first half of "<<" or "<=", nor "!" of "!=".
    const std::string o = op;
    if ((o == "<" || o == ">") && pos_ + 1 < e_.size() &&
        (e_[pos_ + 1] == '=' || e_[pos_ + 1] == op[0]))
      return false;
    if (o == "!" && pos_ + 1 < e_.size() && e_[pos_ + 1] == '=') return false;
    pos_ += n;
    return true;
  }
  bool eat_word(const char* w) {
    skip();
    const size_t n = std::char_traits<char>::length(w);
    if (e_.compare(pos_, n, w) != 0) return false;
    if (pos_ + n < e_.size() &&
        (std::isalnum(static_cast<unsigned char>(e_[pos_ + n])) || e_[pos_ + n] == '_'))
      return false;
    pos_ += n;
    return true;
  }
  using V = std::optional<int64_t>;
  static V both(V a, V b, int64_t (*f)(int64_t, int64_t)) {
    if (!a || !b) return std::nullopt;
    return f(*a, *b);
  }
  V ternary() {
    V c = logic_or();
    if (!eat("?")) return c;
    V a = ternary();
    if (!eat(":")) return std::nullopt;
    V b = ternary();
    if (!c) return std::nullopt;
    return *c ? a : b;
  }
  V logic_or() {
    V a = logic_and();
    while (eat("||") || eat_word("or")) {
      V b = logic_and();
      if ((a && *a) || (b && *b))
        a = 1;
      else if (a && b)
        a = 0;
      else
        a = std::nullopt;
    }
    return a;
  }
  V logic_and() {
    V a = compare();
    while (eat("&&") || eat_word("and")) {
      V b = compare();
      if ((a && !*a) || (b && !*b))
        a = 0;
      else if (a && b)
        a = 1;
      else
        a = std::nullopt;
    }
    return a;
  }
  V compare() {
    V a = sum();
    for (;;) {
      if (eat("=="))
        a = both(a, sum(), [](int64_t x, int64_t y) -> int64_t { return x == y; });
      else if (eat("!="))
        a = both(a, sum(), [](int64_t x, int64_t y) -> int64_t { return x != y; });
      else if (eat("<="))
        a = both(a, sum(), [](int64_t x, int64_t y) -> int64_t { return x <= y; });
      else if (eat(">="))
        a = both(a, sum(), [](int64_t x, int64_t y) -> int64_t { return x >= y; });
      else if (eat("<"))
        a = both(a, sum(), [](int64_t x, int64_t y) -> int64_t { return x < y; });
      else if (eat(">"))
        a = both(a, sum(), [](int64_t x, int64_t y) -> int64_t { return x > y; });
      else
        return a;
    }
  }
  V sum() {
    V a = product();
    for (;;) {
      if (eat("+"))
        a = both(a, product(), [](int64_t x, int64_t y) { return x + y; });
      else if (eat("-"))
        a = both(a, product(), [](int64_t x, int64_t y) { return x - y; });
      else
        return a;
    }
  }
  V product() {
    V a = unary();
    for (;;) {
      if (eat("*")) {
        a = both(a, unary(), [](int64_t x, int64_t y) { return x * y; });
      } else if (eat("/") || eat("%")) {
        const bool div = e_[pos_ - 1] == '/';
        V b = unary();
        if (!a || !b || *b == 0)
          a = std::nullopt;
        else
          a = div ? *a / *b : *a % *b;
      } else {
        return a;
      }
    }
  }
  V unary() {
    if (eat("!") || eat_word("not")) {
      V a = unary();
      return a ? V(!*a) : std::nullopt;
    }
    if (eat("-")) {
      V a = unary();
      return a ? V(-*a) : std::nullopt;
    }
    return primary();
  }
  V primary() {
    skip();
    if (eat("(")) {
      V a = ternary();
      return eat(")") ? a : std::nullopt;
    }
    const bool is_min = eat_word("min");
    if (is_min || eat_word("max")) {
      if (!eat("(")) return std::nullopt;
      V a = ternary();
      if (!eat(",")) return std::nullopt;
      V b = ternary();
      if (!eat(")")) return std::nullopt;
      if (is_min && ((a && *a <= 0 && !b) || (b && *b <= 0 && !a))) {
        // min(x, 0) of a count is 0 whatever x is: counts are never negative.
        return a ? a : b;
      }
      if (!a || !b) return std::nullopt;
      return is_min ? std::min(*a, *b) : std::max(*a, *b);
    }
    size_t j = pos_;
    while (j < e_.size() &&
           (std::isalnum(static_cast<unsigned char>(e_[j])) || e_[j] == '_' || e_[j] == '.'))
      ++j;
    if (j == pos_) return std::nullopt;
    const std::string word = e_.substr(pos_, j - pos_);
    pos_ = j;
    if (std::isdigit(static_cast<unsigned char>(word[0]))) {
      auto v = parse_i64(word);
      return v ? V(*v) : std::nullopt;
    }
    auto it = bound_.find(word);
    return it == bound_.end() ? std::nullopt : V(it->second);
  }

  const std::string& e_;
  const std::map<std::string, int64_t>& bound_;
  size_t pos_ = 0;
};

// ------------------------------------------------------------------------ emitter

struct Piece {
  std::string name;
  std::string index;  // C++ expression, "" for none
};

class Emitter {
 public:
  explicit Emitter(const Table& t) : t_(t) {}

  void run(std::string& header, std::string& source, const std::string& header_include) {
    for (const Struct& s : t_.structs) const_cast<Struct&>(s).min_bits = min_bits(s);
    emit_header(header);
    emit_source(source, header_include);
  }

 private:
  uint64_t min_bits(const Struct& s) const {
    uint64_t bits = 0;
    for (const Item& it : s.items) {
      if (!it.cond.empty()) continue;
      if (it.kind == Kind::kField) {
        const uint64_t one = it.type.bit_width ? static_cast<uint64_t>(it.type.bit_width) : 1;
        bits += it.count.empty()   ? one
                : it.count_literal ? one * static_cast<uint64_t>(*it.count_literal)
                                   : 0;
      } else if (it.kind == Kind::kMember && it.count.empty()) {
        bits += t_.find(it.struct_type)->min_bits;
      }
    }
    return bits;
  }

  std::string ns_open() const { return "namespace " + t_.ns + " {\n"; }

  static std::string bits_cpp(int width) {
    return width <= 8    ? "uint8_t"
           : width <= 16 ? "uint16_t"
           : width <= 32 ? "uint32_t"
                         : "uint64_t";
  }

  std::string params_decl(const Struct& s) const {
    std::string p;
    for (const Param& pr : s.params) p += ", int64_t p_" + pr.name;
    return p;
  }

  // Coverage: the first item of `s` with item i's cond (the branch is named after it).
  static size_t cond_leader(const Struct& s, size_t i) {
    for (size_t k = 0; k < i; ++k)
      if (s.items[k].kind != Kind::kCheck && s.items[k].cond == s.items[i].cond) return k;
    return i;
  }

  struct PointText {
    std::string id, description, element;
  };

  // The value points of one integer element: each enumerated value, or the declared bounds
  // and the inside of the range.
  static void value_points(const std::string& at, const std::string& element,
                           const std::vector<EnumValue>& values, bool one_bit,
                           const std::string& min, const std::string& max, int64_t type_lo,
                           int64_t type_hi, std::vector<PointText>& out) {
    if (!values.empty() || one_bit) {
      std::vector<EnumValue> list = values;
      if (list.empty())
        for (int64_t v = min.empty() ? 0 : *parse_i64(min);
             v <= (max.empty() ? 1 : *parse_i64(max)); ++v)
          list.push_back({v, ""});
      for (const EnumValue& e : list)
        out.push_back(
            {at + "=" + std::to_string(e.value),
             at + " is " + std::to_string(e.value) + (e.label.empty() ? "" : " (" + e.label + ")"),
             element});
      return;
    }
    if (min.empty() && max.empty()) return;
    if (!min.empty()) out.push_back({at + "=min", at + " at its min " + min, element});
    if (!max.empty()) out.push_back({at + "=max", at + " at its max " + max, element});
    const auto lo = min.empty() ? std::optional<int64_t>(type_lo) : parse_i64(min);
    const auto hi = max.empty() ? std::optional<int64_t>(type_hi) : parse_i64(max);
    if (lo && hi && *hi - *lo < 2) return;  // no value strictly inside
    const std::string lo_text = min.empty() ? std::to_string(type_lo) : min;
    const std::string hi_text = max.empty() ? std::to_string(type_hi) : max;
    out.push_back(
        {at + ".between", at + " strictly between " + lo_text + " and " + hi_text, element});
  }

  // Every syntax coverage point of struct `s` reached at member path `prefix`.
  // `bound`: the parameters that the members on the way gave literal arguments.
  void expand_points(const Struct& s, const std::string& prefix,
                     const std::map<std::string, int64_t>& bound,
                     std::vector<PointText>& out) const {
    auto at = [&](const std::string& name) { return prefix.empty() ? name : prefix + "." + name; };
    auto fold = [&](const std::string& e) { return ConstEval(e, bound).run(); };
    for (size_t i = 0; i < s.items.size(); ++i) {
      const Item& it = s.items[i];
      if (it.kind == Kind::kCheck) continue;
      const std::string element = s.name + "." + it.name;
      const std::optional<int64_t> cond_value =
          it.cond.empty() ? std::optional<int64_t>(1) : fold(it.cond);
      if (cond_value && !*cond_value) continue;  // never present here
      if (!cond_value && cond_leader(s, i) == i) {
        std::string names = it.name;
        for (size_t k = i + 1; k < s.items.size(); ++k)
          if (s.items[k].kind != Kind::kCheck && s.items[k].cond == it.cond)
            names += ", " + s.items[k].name;
        const bool plain = it.cond.find(' ') == std::string::npos;
        out.push_back(
            {at(it.name) + ".present", at(names) + " present (" + it.cond + ")", element});
        out.push_back({at(it.name) + ".absent",
                       at(names) + " absent (not " + (plain ? it.cond : "(" + it.cond + ")") + ")",
                       element});
      }
      if (it.kind == Kind::kField) {
        if (!it.bits.empty()) {
          for (const Bits& b : it.bits) {
            const int64_t top = b.width >= 63 ? INT64_MAX : (int64_t{1} << b.width) - 1;
            value_points(at(b.name), element + "." + b.name, b.values, b.width == 1,
                         b.min ? std::to_string(*b.min) : "", b.max ? std::to_string(*b.max) : "",
                         0, top, out);
          }
        } else if (it.count.empty()) {
          if (!it.fixed && !it.type.is_float)
            value_points(at(it.name), element, it.values, false, it.min, it.max, it.type.lo,
                         it.type.hi, out);
        } else if (!it.count_literal) {
          out.push_back(
              {at(it.name) + ".empty", at(it.name) + " empty (" + it.count + " = 0)", element});
          out.push_back({at(it.name) + ".nonempty", at(it.name) + " not empty", element});
        }
      } else if (it.kind == Kind::kMember) {
        const std::optional<int64_t> count =
            it.count.empty() ? std::optional<int64_t>(1) : fold(it.count);
        if (count && *count <= 0) continue;  // never any element here
        if (!count) {
          out.push_back(
              {at(it.name) + ".empty", at(it.name) + " empty (" + it.count + " = 0)", element});
          out.push_back({at(it.name) + ".nonempty", at(it.name) + " not empty", element});
        }
        const Struct& target = *t_.find(it.struct_type);
        std::map<std::string, int64_t> args;
        const std::vector<std::string> given = split_args(it.args);
        for (size_t k = 0; k < given.size() && k < target.params.size(); ++k)
          if (auto v = fold(given[k])) args[target.params[k].name] = *v;
        expand_points(target, at(it.name), args, out);
      }
    }
  }

  // Structs no member refers to: where coverage starts, with the member path it names them by
  // (the table's `path`; "" for the only root without one, else the struct's name).
  std::vector<std::pair<const Struct*, std::string>> roots() const {
    std::vector<const Struct*> found;
    for (const Struct& s : t_.structs) {
      bool used = false;
      for (const Struct& o : t_.structs)
        for (const Item& it : o.items)
          used = used || (it.kind == Kind::kMember && it.struct_type == s.name);
      if (!used) found.push_back(&s);
    }
    size_t unnamed = 0;
    for (const Struct* s : found) unnamed += !s->has_path;
    std::vector<std::pair<const Struct*, std::string>> out;
    for (const Struct* s : found)
      out.push_back({s, s->has_path ? s->path : unnamed == 1 ? "" : s->name});
    return out;
  }

  std::vector<PointText> coverage_points() const {
    std::vector<PointText> out;
    for (const auto& [s, prefix] : roots()) expand_points(*s, prefix, {}, out);
    std::set<std::string> ids;
    for (const PointText& p : out)
      if (!ids.insert(p.id).second)
        throw TableError(
            1, "two coverage points are named '" + p.id + "': give the roots distinct paths");
    return out;
  }

  void emit_header(std::string& o) const {
    o += "// Generated by famc-gen from the syntax table. Do not edit.\n#pragma once\n\n";
    o += "#include <array>\n#include <cstdint>\n#include <vector>\n\n";
    o += "#include \"codec/status.h\"\n#include \"codec/syntax/descriptors.h\"\n\n";
    o += ns_open() + "\nusing ::famc::syntax_rt::Bytes;\n\n";
    for (const Struct& s : t_.structs) {
      if (!s.doc.empty()) o += "// " + s.doc + "\n";
      o += "struct " + s.name + " {\n";
      for (const Item& it : s.items) {
        if (it.kind == Kind::kCheck) continue;
        if (!it.doc.empty() && it.bits.empty()) o += "  // " + it.doc + "\n";
        if (it.kind == Kind::kField) {
          if (!it.bits.empty()) {
            o += "  // " + it.name + " (" + it.type.spec + "), packed:\n";
            for (const Bits& b : it.bits) {
              o += fmt::format("  {} {}{{}};  // bits {}..{}{}\n", bits_cpp(b.width), b.name, b.pos,
                               b.pos + b.width - 1, b.doc.empty() ? "" : ": " + b.doc);
            }
          } else if (it.count.empty()) {
            o += "  " + it.type.cpp + " " + it.name +
                 (it.fixed ? fmt::format("{{{}u}}", *it.fixed) : "{}") + ";\n";
          } else if (it.count_literal) {
            o += fmt::format("  std::array<{}, {}> {}{{}};\n", it.type.cpp, *it.count_literal,
                             it.name);
          } else {
            o += "  std::vector<" + it.type.cpp + "> " + it.name + ";  // " + it.count + "\n";
          }
        } else if (it.kind == Kind::kPayload || it.kind == Kind::kCabac) {
          o += "  Bytes " + it.name + ";" +
               (it.kind == Kind::kPayload ? "  // " + it.size + " bytes"
                                          : "  // length found by decoding") +
               "\n";
        } else if (it.kind == Kind::kMember) {
          if (it.count.empty())
            o += "  " + it.struct_type + " " + it.name + ";\n";
          else
            o += "  std::vector<" + it.struct_type + "> " + it.name + ";  // " + it.count + "\n";
        }
      }
      o += "};\n";
      o += fmt::format("// The fewest bits an encoded {} can take (unconditional elements).\n",
                       s.name);
      o += fmt::format("inline constexpr uint64_t kMinBits_{} = {};\n\n", s.name, s.min_bits);
    }
    o += "// Syntax coverage points (famc coverage), named as syntax_rt::SyntaxCoverage reports "
         "them;\n"
         "// the root structs and the member path their points start at.\n";
    o += "extern const ::famc::syntax_rt::CoveragePointDesc kSyntaxCoveragePoints[];\n";
    o += "extern const size_t kSyntaxCoveragePointCount;\n";
    for (const auto& [st, prefix] : roots())
      o += "inline constexpr const char kCoverageRoot_" + st->name + "[] = " + cpp_string(prefix) +
           ";\n";
    o += "\n";
    o += "// The table's semantic rules (<check>), each with its rule id.\n";
    o += "extern const ::famc::syntax_rt::CheckDesc kTableChecks[];\n";
    o += "extern const size_t kTableCheckCount;\n\n";
    o += "// One body per structure; instantiated for SyntaxReader, SyntaxWriter, SyntaxSizer and "
         "SyntaxCoverage.\n";
    for (const Struct& s : t_.structs)
      o += "template <class V>\n::famc::Status visit(V& v, " + s.name + "& s" + params_decl(s) +
           ");\n";
    o += "\n}  // namespace " + t_.ns + "\n";
  }

  std::string bounds_of(const Struct& s, size_t i, const Item& it) const {
    if (it.min.empty() && it.max.empty()) return "::famc::syntax_rt::Bounds{0, 0, false}";
    Scope sc{&t_, &s, i, {}};
    auto side = [&](const std::string& e, int64_t type_limit, const char* which) {
      if (e.empty()) return "INT64_C(" + std::to_string(type_limit) + ")";
      if (auto lit = parse_i64(e)) {
        if (*lit < it.type.lo || *lit > it.type.hi)
          throw TableError(it.line, "field '" + it.name + "': " + which + " " + e +
                                        " is outside the type's range");
        return "INT64_C(" + std::to_string(*lit) + ")";
      }
      return translate(sc, e, it.line, "field '" + it.name + "' " + which).cpp;
    };
    std::string lo = side(it.min, it.type.lo, "min");
    std::string hi = side(it.max, it.type.hi, "max");
    if (it.type.lo == INT64_MIN && it.min.empty()) lo = "INT64_MIN";
    return "::famc::syntax_rt::Bounds{" + lo + ", " + hi + ", true}";
  }

  std::vector<Piece> trace_pieces(const Struct& s, size_t i, const Item& it) const {
    std::vector<Piece> out;
    Scope sc{&t_, &s, i, {}};
    if (!it.count.empty()) sc.indices.push_back(it.index);
    if (!it.trace) {
      out.push_back({it.name, it.count.empty() ? "" : "static_cast<int64_t>(" + it.index + ")"});
      return out;
    }
    if (it.trace->empty()) return out;
    std::stringstream ss(*it.trace);
    std::string part;
    while (std::getline(ss, part, '.')) {
      Piece p;
      const size_t b = part.find('[');
      p.name = part.substr(0, b);
      if (!is_identifier(p.name))
        throw TableError(it.line, "member '" + it.name + "': bad trace path '" + *it.trace + "'");
      if (b != std::string::npos) {
        if (part.back() != ']')
          throw TableError(it.line, "member '" + it.name + "': bad trace path '" + *it.trace + "'");
        p.index = translate(sc, part.substr(b + 1, part.size() - b - 2), it.line,
                            "member '" + it.name + "' trace")
                      .cpp;
      }
      out.push_back(p);
    }
    return out;
  }

  std::string field_desc(const Struct& s, const Item& it) const {
    const std::string id = "kF_" + s.name + "_" + it.name;
    std::string o;
    std::string bits_ref = "nullptr";
    if (!it.bits.empty()) {
      bits_ref = "kB_" + s.name + "_" + it.name;
      o += "constexpr ::famc::syntax_rt::BitFieldDesc " + bits_ref + "[] = {\n";
      for (const Bits& b : it.bits)
        o += fmt::format("    {{{}, {}, {}, {}, {}, {}u, {}u}},\n", cpp_string(b.name),
                         cpp_string(b.label), b.pos, b.width, (b.min || b.max) ? "true" : "false",
                         b.min.value_or(0),
                         b.max.value_or(b.width >= 64 ? UINT64_MAX : (uint64_t{1} << b.width) - 1));
      o += "};\n";
    }
    const char* fmt_enum = it.format == "hex2"   ? "kHex2"
                           : it.format == "hex4" ? "kHex4"
                           : it.format == "hex8" ? "kHex8"
                                                 : "kDecimal";
    auto expr_text = [](const std::string& e) {
      return (e.empty() || parse_i64(e)) ? std::string("nullptr") : cpp_string(e);
    };
    o += fmt::format(
        "constexpr ::famc::syntax_rt::FieldDesc {} = {{{}, ::famc::syntax_rt::FieldType::{}, "
        "::famc::syntax_rt::Endian::{}, {}, ::famc::syntax_rt::ValueFormat::{}, {}, {}u, {}, {}, "
        "{}, {}}};\n",
        id, cpp_string(it.name), it.type.rt_type, it.type.big_endian ? "kBig" : "kLittle",
        it.type.bit_width, fmt_enum, it.fixed ? "true" : "false", it.fixed.value_or(0),
        expr_text(it.min), expr_text(it.max), bits_ref, it.bits.size());
    return o;
  }

  void emit_body(std::string& o, const Struct& s) const {
    o += "template <class V>\n::famc::Status visit(V& v, " + s.name + "& s" + params_decl(s) +
         ") {\n";
    for (const Param& p : s.params) o += "  (void)p_" + p.name + ";\n";
    bool has_extent = false;
    for (const Item& it : s.items) has_extent = has_extent || it.extent;
    if (has_extent) o += "  const size_t famc_start_bit = v.bit_pos();\n";
    std::string last_field;
    for (size_t i = 0; i < s.items.size(); ++i) {
      const Item& it = s.items[i];
      Scope sc{&t_, &s, i, {}};
      std::string cond;
      if (!it.cond.empty())
        cond = translate(sc, it.cond, it.line,
                         it.kind == Kind::kCheck ? "check" : "'" + it.name + "' cond")
                   .cpp;
      std::string body, reset;
      switch (it.kind) {
        case Kind::kField: {
          const std::string d = "kF_" + s.name + "_" + it.name;
          if (!it.bits.empty()) {
            std::string init;
            for (const Bits& b : it.bits)
              init += (init.empty() ? "" : ", ") + std::string("static_cast<uint64_t>(s.") +
                      b.name + ")";
            body += fmt::format("    uint64_t famc_parts[{}] = {{{}}};\n", it.bits.size(), init);
            body += "    FAMC_VISIT_TRY(v.packed(" + d + ", famc_parts));\n";
            body += "    if constexpr (V::kReads) {\n";
            for (size_t k = 0; k < it.bits.size(); ++k)
              body += fmt::format("      s.{} = static_cast<{}>(famc_parts[{}]);\n",
                                  it.bits[k].name, bits_cpp(it.bits[k].width), k);
            body += "    }\n";
            for (const Bits& b : it.bits) reset += "    s." + b.name + " = 0;\n";
          } else if (it.count.empty()) {
            body += "    FAMC_VISIT_TRY(v.scalar(" + d + ", s." + it.name + ", " +
                    bounds_of(s, i, it) + "));\n";
            if (it.extent)
              body += "    FAMC_VISIT_TRY(v.begin_extent(" + d + ", s." + it.name +
                      ", famc_start_bit));\n";
            std::string dv = "0";
            if (it.fixed) dv = std::to_string(*it.fixed) + "u";
            if (!it.dflt.empty())
              dv = translate(sc, it.dflt, it.line, "field '" + it.name + "' default").cpp;
            reset += "    s." + it.name + " = static_cast<" + it.type.cpp + ">(" + dv + ");\n";
          } else if (it.count_literal) {
            body += "    FAMC_VISIT_TRY(v.array(" + d + ", s." + it.name + ", " +
                    bounds_of(s, i, it) + "));\n";
            reset += "    s." + it.name + " = {};\n";
          } else {
            const std::string n =
                translate(sc, it.count, it.line, "field '" + it.name + "' count").cpp;
            body += "    FAMC_VISIT_TRY(v.array(" + d + ", s." + it.name + ", " + n + ", " +
                    bounds_of(s, i, it) + "));\n";
            reset += "    s." + it.name + ".clear();\n";
          }
          last_field = it.bits.empty() ? it.name : it.name;
          break;
        }
        case Kind::kPayload:
        case Kind::kCabac: {
          const std::string d = "kP_" + s.name + "_" + it.name;
          if (it.kind == Kind::kPayload) {
            const Translated n = translate(sc, it.size, it.line, "payload '" + it.name + "' size");
            // A size that is one of this struct's own fields can be filled by the sizer.
            for (size_t k = 0; k < i; ++k)
              if (s.items[k].kind == Kind::kField && s.items[k].bits.empty() &&
                  s.items[k].name == it.size && s.items[k].count.empty() &&
                  s.items[k].type.bit_width > 0)
                body += "    if constexpr (V::kMayFixSizes) {\n      if (v.fixes_sizes()) s." +
                        it.size + " = static_cast<" + s.items[k].type.cpp + ">(s." + it.name +
                        ".size());\n    }\n";
            body += "    FAMC_VISIT_TRY(v.payload(" + d + ", s." + it.name + ", " + n.cpp + "));\n";
          } else {
            std::string args;
            for (const std::string& a : split_args(it.args))
              args += (args.empty() ? "" : ", ") +
                      translate(sc, a, it.line, "cabac '" + it.name + "' args").cpp;
            body +=
                "    FAMC_VISIT_TRY(v.unsized(" + d + ", s." + it.name + ", {" + args + "}));\n";
          }
          reset += "    s." + it.name + ".clear();\n";
          last_field = it.name;
          break;
        }
        case Kind::kMember: {
          const Struct* target = t_.find(it.struct_type);
          Scope asc = sc;
          if (!it.count.empty()) asc.indices.push_back(it.index);
          const std::vector<std::string> args = split_args(it.args);
          if (args.size() != target->params.size())
            throw TableError(
                it.line, fmt::format("member '{}': struct {} takes {} argument(s), {} given",
                                     it.name, target->name, target->params.size(), args.size()));
          std::string call_args;
          for (const std::string& a : args)
            call_args += ", " + translate(asc, a, it.line, "member '" + it.name + "' args").cpp;
          const std::vector<Piece> pieces = trace_pieces(s, i, it);
          std::string enter, leave;
          for (const Piece& p : pieces) {
            enter +=
                "v.enter(" + cpp_string(p.name) + (p.index.empty() ? "" : ", " + p.index) + "); ";
            leave += "v.leave(); ";
          }
          const std::string indent = it.count.empty() ? "    " : "      ";
          std::string elem =
              "s." + it.name + (it.count.empty() ? "" : "[static_cast<size_t>(" + it.index + ")]");
          std::string step;
          if (!it.mark.empty()) {
            std::string text, margs;
            size_t p = 0;
            while (p < it.mark.size()) {
              const size_t b = it.mark.find('{', p);
              if (b == std::string::npos) {
                text += it.mark.substr(p);
                break;
              }
              const size_t e = it.mark.find('}', b);
              if (e == std::string::npos)
                throw TableError(it.line, "member '" + it.name + "': unclosed '{' in mark");
              text += it.mark.substr(p, b - p) + "{}";
              margs += ", " + translate(asc, it.mark.substr(b + 1, e - b - 1), it.line,
                                        "member '" + it.name + "' mark")
                                  .cpp;
              p = e + 1;
            }
            step += indent + "if (V::kReads && v.tracing()) v.mark(fmt::format(" +
                    cpp_string(text) + margs + "));\n";
          }
          if (!enter.empty()) step += indent + enter + "\n";
          step +=
              indent + "if constexpr (V::kCovers) v.enter_member(" + cpp_string(it.name) + ");\n";
          step += indent + "FAMC_VISIT_TRY(visit(v, " + elem + call_args + "));\n";
          step += indent + "if constexpr (V::kCovers) v.leave_member();\n";
          if (!leave.empty()) step += indent + leave + "\n";
          if (it.count.empty()) {
            body += step;
            reset += "    s." + it.name + " = {};\n";
          } else {
            const std::string n =
                translate(sc, it.count, it.line, "member '" + it.name + "' count").cpp;
            body += "    const int64_t famc_n = " + n + ";\n";
            body += "    FAMC_VISIT_TRY(v.elements(" + cpp_string(it.name) + ", s." + it.name +
                    ", famc_n, kMinBits_" + target->name + "));\n";
            body += "    for (int64_t " + it.index + " = 0; " + it.index + " < famc_n; ++" +
                    it.index + ") {\n" + step + "    }\n";
            reset += "    s." + it.name + ".clear();\n";
          }
          break;
        }
        case Kind::kCheck: {
          const Translated t = translate(sc, it.cond, it.line, "check");
          std::string values;
          std::set<std::string> seen;
          for (const auto& [nm, cpp] : t.names)
            if (seen.insert(nm).second)
              values += (values.empty() ? "" : ", ") + std::string("{") + cpp_string(nm) + ", " +
                        cpp + "}";
          // Only the reader and the writer enforce rules: the sizer and the coverage walker
          // compile no check.
          o += "  if constexpr (V::kChecksRules) {\n    if (!(" + t.cpp +
               ")) FAMC_VISIT_TRY(v.check_failed(kC_" + s.name + "_" + std::to_string(i) + ", {" +
               values + "}));\n  }\n";
          continue;
        }
      }
      if (cond.empty()) {
        o += "  {\n" + body + "  }\n";
      } else if (cond_leader(s, i) == i) {
        // Coverage names each cond's two ways after the first element it guards.
        const std::string branch = "    if constexpr (V::kCovers) v.branch(" + cpp_string(it.name);
        o += "  if (" + cond + ") {\n" + branch + ", true);\n" + body + "  } else {\n" + branch +
             ", false);\n    if (V::kReads || (V::kMayFixSizes && v.fixes_sizes())) {\n" + reset +
             "    }\n  }\n";
      } else {
        // Absent elements take their defaults when read, and when the sizer fixes a struct up
        // for writing, so that expressions over them see what a reader would.
        o += "  if (" + cond + ") {\n" + body +
             "  } else if (V::kReads || (V::kMayFixSizes && v.fixes_sizes())) {\n" + reset +
             "  }\n";
      }
    }
    for (const Item& it : s.items)
      if (it.extent)
        o += "  FAMC_VISIT_TRY(v.end_extent(kF_" + s.name + "_" + it.name + ", s." + it.name +
             ", famc_start_bit));\n";
    o += "  return ::famc::Status();\n}\n\n";
  }

  void emit_source(std::string& o, const std::string& header_include) const {
    o += "// Generated by famc-gen from the syntax table. Do not edit.\n";
    o += "#include \"" + header_include +
         "\"\n\n#include <fmt/format.h>\n\n#include \"codec/syntax/visitors.h\"\n\n";
    o += ns_open() + "\nnamespace {\n\n";
    for (const Struct& s : t_.structs) {
      for (size_t i = 0; i < s.items.size(); ++i) {
        const Item& it = s.items[i];
        if (it.kind == Kind::kField) o += field_desc(s, it);
        if (it.kind == Kind::kPayload || it.kind == Kind::kCabac)
          o += fmt::format("constexpr ::famc::syntax_rt::PayloadDesc kP_{}_{} = {{{}, {}}};\n",
                           s.name, it.name, cpp_string(it.name),
                           cpp_string(it.kind == Kind::kCabac ? it.name + ".cabac_bytes" : ""));
        if (it.kind == Kind::kCheck) {
          std::string element = it.element;
          if (element.empty())
            for (size_t k = i; k-- > 0;)
              if (s.items[k].kind == Kind::kField || s.items[k].kind == Kind::kPayload) {
                element = s.items[k].name;
                break;
              }
          o += fmt::format("constexpr ::famc::syntax_rt::CheckDesc kC_{}_{} = {{{}, {}, {}}};\n",
                           s.name, i, cpp_string(element), cpp_string(it.rule), cpp_string(it.id));
        }
      }
    }
    o += "\n}  // namespace\n\n";
    // Every semantic rule of the table, for the validator's list of rule ids.
    o += "const ::famc::syntax_rt::CheckDesc kTableChecks[] = {\n";
    size_t checks = 0;
    for (const Struct& s : t_.structs)
      for (size_t i = 0; i < s.items.size(); ++i)
        if (s.items[i].kind == Kind::kCheck) {
          o += fmt::format("    kC_{}_{},\n", s.name, i);
          ++checks;
        }
    if (checks == 0) o += "    {\"\", \"\", \"\"},\n";
    o += "};\nconst size_t kTableCheckCount = " + std::to_string(checks) + ";\n\n";
    const std::vector<PointText> points = coverage_points();
    o += "const ::famc::syntax_rt::CoveragePointDesc kSyntaxCoveragePoints[] = {\n";
    for (const PointText& p : points)
      o += "    {" + cpp_string(p.id) + ", " + cpp_string(p.description) + ", " +
           cpp_string(p.element) + "},\n";
    if (points.empty()) o += "    {\"\", \"\", \"\"},\n";
    o += "};\nconst size_t kSyntaxCoveragePointCount = " + std::to_string(points.size()) + ";\n\n";
    for (const Struct& s : t_.structs) emit_body(o, s);
    o += "// Explicit instantiations: the three directions, and coverage.\n";
    for (const char* v : {"SyntaxReader", "SyntaxWriter", "SyntaxSizer", "SyntaxCoverage"})
      for (const Struct& s : t_.structs) {
        std::string p;
        for (size_t k = 0; k < s.params.size(); ++k) p += ", int64_t";
        o += fmt::format(
            "template ::famc::Status visit<::famc::syntax_rt::{}>(::famc::syntax_rt::{}&, "
            "{}&{});\n",
            v, v, s.name, p);
      }
    o += "\n}  // namespace " + t_.ns + "\n";
  }

  const Table& t_;
};

bool write_if_changed(const std::string& path, const std::string& text) {
  {
    std::ifstream in(path, std::ios::binary);
    if (in) {
      std::stringstream ss;
      ss << in.rdbuf();
      if (ss.str() == text) return true;
    }
  }
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    out << text;
    if (!out) return false;
  }
  return std::rename(tmp.c_str(), path.c_str()) == 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::string header_include;
  std::vector<std::string> pos;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--header-include" && i + 1 < argc)
      header_include = argv[++i];
    else
      pos.push_back(a);
  }
  if (pos.size() != 3) {
    std::fprintf(stderr, "usage: famc-gen TABLE.xml OUT.h OUT.cc [--header-include NAME]\n");
    return 2;
  }
  if (header_include.empty()) {
    const size_t slash = pos[1].find_last_of('/');
    header_include = slash == std::string::npos ? pos[1] : pos[1].substr(slash + 1);
  }
  std::ifstream in(pos[0], std::ios::binary);
  if (!in) {
    std::fprintf(stderr, "%s: cannot read the table\n", pos[0].c_str());
    return 1;
  }
  std::stringstream ss;
  ss << in.rdbuf();
  try {
    Loader loader(ss.str());
    Table t = loader.load();
    std::string header, source;
    Emitter(t).run(header, source, header_include);
    if (!write_if_changed(pos[1], header) || !write_if_changed(pos[2], source)) {
      std::fprintf(stderr, "famc-gen: cannot write %s / %s\n", pos[1].c_str(), pos[2].c_str());
      return 1;
    }
  } catch (const TableError& e) {
    std::fprintf(stderr, "%s:%d: error: %s\n", pos[0].c_str(), e.line, e.what());
    return 1;
  }
  return 0;
}
