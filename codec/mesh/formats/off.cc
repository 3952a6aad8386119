#include "codec/mesh/formats/off.h"

#include <fmt/format.h>

#include <algorithm>
#include <cstdio>

#include "codec/mesh/formats/format_util.h"
#include "codec/mesh/formats/text_numbers.h"

namespace famc::formats {

namespace {

// %#.9g keeps the decimal point, so the reader does not take 1 and 0 for 0..255 values.
void put_color(std::string& out, const Vec3f& c) {
  for (int k = 0; k < 3; ++k) {
    char buf[48];
    const int n = std::snprintf(buf, sizeof buf, "%#.9g", static_cast<double>(c[k]));
    if (k > 0) out += ' ';
    out.append(buf, static_cast<size_t>(n));
  }
}

}  // namespace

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
      put_color(out, m.colors[i]);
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

}  // namespace famc::formats
