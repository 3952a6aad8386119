#include "conformance/manifest.h"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <set>

#include <pugixml.hpp>

#include "codec/encoder/named_options.h"
#include "codec/io/file_io.h"

namespace famc::conformance {

const char* case_type_name(CaseType type) {
  switch (type) {
    case CaseType::kDecode: return "decode";
    case CaseType::kInvalid: return "invalid";
    case CaseType::kEncode: return "encode";
  }
  return "?";
}

std::string expand_variables(const std::string& text) {
  std::string out;
  size_t i = 0;
  while (i < text.size()) {
    if (text.compare(i, 2, "${") == 0) {
      const size_t end = text.find('}', i + 2);
      if (end != std::string::npos) {
        std::string inner = text.substr(i + 2, end - i - 2);
        std::string fallback;
        const size_t dash = inner.find(":-");
        if (dash != std::string::npos) {
          fallback = inner.substr(dash + 2);
          inner.resize(dash);
        }
        const char* value = std::getenv(inner.c_str());
        out += (value && *value) ? std::string(value) : fallback;
        i = end + 1;
        continue;
      }
    }
    out += text[i++];
  }
  return out;
}

std::string resolve_path(const std::string& dir, const std::string& path) {
  if (path.empty()) return path;
  std::filesystem::path p(path);
  if (!p.is_absolute() && !dir.empty()) p = std::filesystem::path(dir) / p;
  std::string out = p.lexically_normal().string();
  if (out.size() > 1 && out.back() == '/') out.pop_back();
  return out;
}

std::string directory_of(const std::string& path) {
  const size_t slash = path.rfind('/');
  if (slash == std::string::npos) return ".";
  if (slash == 0) return "/";
  return path.substr(0, slash);
}

namespace {

class Parser {
 public:
  Parser(const std::string& xml, const std::string& path) : xml_(xml), path_(path) {}

  int line_of(const pugi::xml_node& n) const {
    const ptrdiff_t off = n.offset_debug();
    if (off < 0) return 0;
    return 1 + static_cast<int>(std::count(xml_.begin(), xml_.begin() + off, '\n'));
  }
  Status error(const pugi::xml_node& n, const std::string& what) const {
    return Status(StatusCode::kInvalidArgument,
                  path_ + ":" + std::to_string(line_of(n)) + ": " + what);
  }
  // Every attribute of `n` must be in `allowed`.
  Status check_attributes(const pugi::xml_node& n, std::initializer_list<const char*> allowed) {
    for (const pugi::xml_attribute& a : n.attributes()) {
      bool ok = false;
      for (const char* name : allowed) ok = ok || std::string(name) == a.name();
      if (!ok)
        return error(n, std::string("unknown attribute '") + a.name() + "' on <" + n.name() + ">");
    }
    return Status();
  }
  Status number(const pugi::xml_node& n, const char* attr, double& out) {
    const pugi::xml_attribute a = n.attribute(attr);
    if (!a) return Status();
    const std::string s = a.value();
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    if (s.empty() || *end || !(v >= 0))
      return error(n, std::string(attr) + "=\"" + s + "\" is not a non-negative number");
    out = v;
    return Status();
  }
  Status integer(const pugi::xml_node& n, const char* attr, int64_t lo, int64_t hi, int64_t& out) {
    const pugi::xml_attribute a = n.attribute(attr);
    if (!a) return Status();
    const std::string s = a.value();
    char* end = nullptr;
    const long long v = std::strtoll(s.c_str(), &end, 10);
    if (s.empty() || *end || v < lo || v > hi)
      return error(n, std::string(attr) + "=\"" + s + "\" is not an integer in [" +
                          std::to_string(lo) + ", " + std::to_string(hi) + "]");
    out = v;
    return Status();
  }
  Status boolean(const pugi::xml_node& n, const char* attr, bool& out) {
    const pugi::xml_attribute a = n.attribute(attr);
    if (!a) return Status();
    const std::string s = a.value();
    if (s == "true" || s == "1")
      out = true;
    else if (s == "false" || s == "0")
      out = false;
    else
      return error(n, std::string(attr) + "=\"" + s + "\" is not true or false");
    return Status();
  }
  std::string path_attr(const pugi::xml_node& n) const {
    return resolve_path(base_, expand_variables(n.attribute("path").value()));
  }

  Status parse_case(const pugi::xml_node& n, Case& c) {
    FAMC_TRY(check_attributes(n, {"name", "type", "timeout", "purpose", "reference-decoder"}));
    c.name = n.attribute("name").value();
    c.purpose = n.attribute("purpose").value();
    c.reference_decoder = n.attribute("reference-decoder").value();
    c.line = line_of(n);
    if (c.name.empty()) return error(n, "<case> needs a name");
    const std::string type = n.attribute("type").as_string("decode");
    if (type == "decode")
      c.type = CaseType::kDecode;
    else if (type == "invalid")
      c.type = CaseType::kInvalid;
    else if (type == "encode")
      c.type = CaseType::kEncode;
    else
      return error(n, "type=\"" + type + "\" is not decode, invalid or encode");
    FAMC_TRY(number(n, "timeout", c.timeout_seconds));
    std::set<std::string> seen;
    for (const pugi::xml_node& e : n.children()) {
      if (e.type() != pugi::node_element) continue;
      const std::string name = e.name();
      if (!seen.insert(name).second) return error(e, "<" + name + "> given twice");
      const bool encode = c.type == CaseType::kEncode;
      if (name == "stream") {
        // Encoder cases: the expected output's hash and, optionally, a copy of it.
        FAMC_TRY(check_attributes(e, {"path", "md5", "reference"}));
        if (!encode && !e.attribute("path")) return error(e, "<stream> needs a path");
        c.stream = path_attr(e);
        c.stream_md5 = e.attribute("md5").value();
        if (e.attribute("reference"))
          c.stream_reference =
              resolve_path(base_, expand_variables(e.attribute("reference").value()));
      } else if (name == "mesh") {  // encoder cases: the input's, for inputs without one
        FAMC_TRY(check_attributes(e, {"path"}));
        c.mesh = path_attr(e);
      } else if (name == "options" && !encode) {
        FAMC_TRY(
            check_attributes(e, {"snr-layers", "spatial-layers", "temporal-layers", "lenient"}));
        int64_t v = -1;
        FAMC_TRY(integer(e, "snr-layers", 0, 255, v));
        c.options.snr_layers = static_cast<int>(v);
        v = -1;
        FAMC_TRY(integer(e, "spatial-layers", 1, 16, v));
        c.options.spatial_layers = static_cast<int>(v);
        v = -1;
        FAMC_TRY(integer(e, "temporal-layers", 1, 16, v));
        c.options.temporal_layers = static_cast<int>(v);
        FAMC_TRY(boolean(e, "lenient", c.options.lenient));
      } else if (name == "decoded" && c.type != CaseType::kInvalid) {
        FAMC_TRY(check_attributes(e, {"path", "md5", "coord-tolerance", "coord-tolerance-bbox",
                                      "bbox-diag", "normal-tolerance", "color-tolerance"}));
        GeometryExpectation g;
        if (!e.attribute("path")) return error(e, "<decoded> needs a path");
        g.path = path_attr(e);
        g.md5 = e.attribute("md5").value();
        double v = -1;
        FAMC_TRY(number(e, "coord-tolerance", v));
        if (v >= 0) g.coord_tolerance = v;
        FAMC_TRY(number(e, "coord-tolerance-bbox", g.coord_tolerance_bbox));
        v = -1;
        FAMC_TRY(number(e, "bbox-diag", v));
        if (v >= 0) g.bbox_diag = v;
        FAMC_TRY(number(e, "normal-tolerance", g.normal_tolerance));
        FAMC_TRY(number(e, "color-tolerance", g.color_tolerance));
        c.decoded = g;
      } else if (name == "trace" && c.type != CaseType::kInvalid) {
        FAMC_TRY(check_attributes(e, {"path"}));
        if (!e.attribute("path")) return error(e, "<trace> needs a path");
        c.trace = path_attr(e);
      } else if (name == "roundtrip" && c.type != CaseType::kInvalid) {
        FAMC_TRY(check_attributes(e, {}));
        c.roundtrip = true;
      } else if (name == "error" && c.type == CaseType::kInvalid) {
        FAMC_TRY(check_attributes(e, {"contains", "offset", "code"}));
        ErrorExpectation x;
        x.contains = e.attribute("contains").value();
        FAMC_TRY(integer(e, "offset", 0, INT64_MAX, x.offset));
        x.code = e.attribute("code").value();
        c.error = x;
      } else if (name == "input" && encode) {
        FAMC_TRY(check_attributes(e, {"path"}));
        c.input = path_attr(e);
      } else if (name == "encoder-options" && encode) {
        // famc encode's options without the dashes; a partition is a file like the others.
        for (const pugi::xml_attribute& a : e.attributes()) {
          const std::string option = a.name();
          if (!encoder::is_named_option(option))
            return error(e, "unknown encoder option '" + option +
                                "' on <encoder-options> (famc encode's options, without --)");
          c.encoder_options.emplace_back(
              option, option == "partition" ? resolve_path(base_, expand_variables(a.value()))
                                            : std::string(a.value()));
        }
      } else {
        return error(e, "unexpected <" + name + "> in a " + type + " case");
      }
    }
    if (c.type != CaseType::kEncode && c.stream.empty())
      return error(n, "the case has no <stream>");
    if (c.type == CaseType::kEncode && c.input.empty()) return error(n, "the case has no <input>");
    if (c.type == CaseType::kInvalid && !c.error) c.error = ErrorExpectation{};
    return Status();
  }

  StatusOr<Suite> run() {
    pugi::xml_document doc;
    const pugi::xml_parse_result r = doc.load_buffer(
        xml_.data(), xml_.size(), pugi::parse_default | pugi::parse_ws_pcdata_single);
    if (!r) {
      const int line =
          1 + static_cast<int>(std::count(
                  xml_.begin(),
                  xml_.begin() + std::min<ptrdiff_t>(r.offset, static_cast<ptrdiff_t>(xml_.size())),
                  '\n'));
      return Status(StatusCode::kInvalidArgument,
                    path_ + ":" + std::to_string(line) + ": " + r.description());
    }
    const pugi::xml_node root = doc.document_element();
    if (std::string(root.name()) != "conformance-suite")
      return error(root, "the root element is <conformance-suite>");
    FAMC_TRY(check_attributes(root, {"name", "base", "timeout", "version"}));
    Suite s;
    s.path = path_;
    s.name = root.attribute("name").value();
    const std::string dir = directory_of(path_);
    s.base_dir = resolve_path(dir, expand_variables(root.attribute("base").as_string(".")));
    base_ = s.base_dir;
    FAMC_TRY(number(root, "timeout", s.timeout_seconds));
    std::set<std::string> names;
    for (const pugi::xml_node& n : root.children()) {
      if (n.type() != pugi::node_element) continue;
      if (std::string(n.name()) != "case")
        return error(n, std::string("unexpected <") + n.name() + "> (expected <case>)");
      Case c;
      FAMC_TRY(parse_case(n, c));
      if (!names.insert(c.name).second) return error(n, "case '" + c.name + "' given twice");
      s.cases.push_back(std::move(c));
    }
    return s;
  }

 private:
  const std::string& xml_;
  std::string path_;
  std::string base_;
};

}  // namespace

StatusOr<Suite> parse_suite(const std::string& xml, const std::string& path) {
  return Parser(xml, path).run();
}

StatusOr<Suite> load_suite(const std::string& path) {
  FAMC_ASSIGN_OR_RETURN(std::vector<uint8_t> bytes, read_file(path));
  return parse_suite(std::string(bytes.begin(), bytes.end()), path);
}

}  // namespace famc::conformance
