#include "codec/mesh/formats/obj.h"

#include <fmt/format.h>

#include "codec/mesh/formats/format_util.h"
#include "codec/mesh/formats/text_numbers.h"

namespace famc::formats {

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

}  // namespace famc::formats
