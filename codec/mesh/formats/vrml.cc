#include "codec/mesh/formats/vrml.h"

#include <fmt/format.h>

#include <cstring>
#include <vector>

#include "codec/mesh/formats/format_util.h"
#include "codec/mesh/formats/text_numbers.h"
#include "codec/mesh/formats/vrml_reader.h"

namespace famc::formats {

namespace {

static_assert(sizeof(Vec3f) == 3 * sizeof(float), "Vec3f lists are copied as float arrays");

void flatten(const std::vector<Vec3f>& v, std::vector<float>& out) {
  out.resize(v.size() * 3);
  if (!v.empty()) std::memcpy(out.data(), v.data(), v.size() * sizeof(Vec3f));
}

void put_vrml_vec3_list(std::string& out, const std::vector<Vec3f>& values) {
  for (const Vec3f& v : values) {
    out += "\t\t\t\t\t\t";
    put_vec3(out, v);
    out += ",\n";
  }
}

void append_interpolator(std::string& out, const char* indent, const char* def, const char* type,
                         const std::vector<float>& keys, const std::vector<float>& values) {
  out += fmt::format("{0}DEF {1} {2} {{\n{0}\tkey [\n", indent, def, type);
  for (float k : keys) {
    out += indent;
    out += "\t\t";
    put_float(out, k);
    out += '\n';
  }
  out += fmt::format("{0}\t]\n{0}\tkeyValue [\n", indent);
  // The reference's layout: one "x y z," a line.
  for (size_t i = 0; i + 2 < values.size(); i += 3) {
    out += indent;
    out += "\t\t";
    for (size_t k = 0; k < 3; ++k) {
      if (k > 0) out += ' ';
      put_float(out, values[i + k]);
    }
    out += ",\n";
  }
  out += fmt::format("{0}\t]\n{0}}}\n", indent);
}

}  // namespace

// The layout of the reference software's static meshes, with %.9g numbers instead of %f.
std::string format_vrml_mesh(const StaticMesh& m) {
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

StatusOr<Animation> parse_vrml_animation(std::string_view text, const std::string& name,
                                         const StaticMesh* given, const std::string& mesh_name) {
  Animation a;
  if (given) {
    a.mesh = *given;
  } else {
    FAMC_ASSIGN_OR_RETURN(a.mesh, parse_vrml_static_mesh(text, name));
  }
  const std::string& of = given ? mesh_name : std::string("the IndexedFaceSet");
  FAMC_ASSIGN_OR_RETURN(const VrmlAnimationNodes nodes, parse_vrml_animation_nodes(text, name));
  const VrmlInterpolator *coord = nullptr, *normal = nullptr, *color = nullptr;
  for (const VrmlInterpolator& n : nodes.interpolators) {
    const VrmlInterpolator*& slot = n.type == "CoordinateInterpolator" ? coord
                                    : n.type == "NormalInterpolator"   ? normal
                                                                       : color;
    if (slot)
      return line_error(name, n.line, StatusCode::kUnsupported,
                        fmt::format("a second {} (the first is at line {}): one animated mesh a "
                                    "file is supported",
                                    n.type, slot->line));
    slot = &n;
  }
  if (!coord)
    return Status(StatusCode::kInvalidStream,
                  name + ": no CoordinateInterpolator: a static mesh, not an animation");
  const std::vector<float>& keys = coord->keys;
  const int key_line = coord->key_line ? coord->key_line : coord->line;
  if (keys.empty())
    return line_error(name, key_line, StatusCode::kInvalidStream,
                      "the CoordinateInterpolator has no key");
  for (size_t f = 0; f < keys.size(); ++f) {
    if (keys[f] < 0 || keys[f] > 1)
      return line_error(name, key_line, StatusCode::kInvalidStream,
                        fmt::format("key {} ({}) is outside [0, 1]", f, keys[f]));
    if (f > 0 && keys[f] < keys[f - 1])
      return line_error(name, key_line, StatusCode::kInvalidStream,
                        fmt::format("key {} ({}) is below key {} ({}): keys never decrease", f,
                                    keys[f], f - 1, keys[f - 1]));
  }
  const size_t frames = keys.size();
  auto take = [&](const VrmlInterpolator& n, size_t count, const char* what, const char* per,
                  std::vector<float>& out) -> Status {
    if (&n != coord && n.keys != keys)
      return line_error(name, n.key_line ? n.key_line : n.line, StatusCode::kInvalidStream,
                        fmt::format("the {} keys ({}) differ from the CoordinateInterpolator's "
                                    "({}, line {}): one set of keys animates every attribute",
                                    n.type, n.keys.size(), frames, key_line));
    if (count == 0)
      return line_error(name, n.line, StatusCode::kInvalidStream,
                        fmt::format("a {}, but {} has no {} to animate", n.type, of, what));
    if (n.key_values.size() / count != frames || n.key_values.size() % count != 0)
      return line_error(
          name, n.key_value_line ? n.key_value_line : n.line, StatusCode::kInvalidStream,
          fmt::format("the {} keyValue holds {} {}, expected {} keys x {} {} of {} "
                      "= {}",
                      n.type, n.key_values.size(), what, frames, count, per, of, frames * count));
    flatten(n.key_values, out);
    return Status();
  };
  FAMC_TRY(take(*coord, a.mesh.coords.size(), "points", "vertices", a.coords));
  if (normal) FAMC_TRY(take(*normal, a.mesh.normals.size(), "normals", "normals", a.normals));
  if (color) FAMC_TRY(take(*color, a.mesh.colors.size(), "colours", "colours", a.colors));
  a.frames = frames;
  a.keys = keys;
  a.duration = nodes.cycle_interval;
  return a;
}

std::string format_vrml_animation(const Animation& a) {
  std::string out = format_vrml_mesh(a.mesh);
  // The interpolators go into the Group's children, after the Shape, as in the reference's
  // inputs; as top-level nodes should the static mesh writer's layout ever change.
  static constexpr std::string_view kGroupEnd = "\t]\n}\n";
  const bool inside = out.size() >= kGroupEnd.size() &&
                      out.compare(out.size() - kGroupEnd.size(), kGroupEnd.size(), kGroupEnd) == 0;
  if (inside) out.resize(out.size() - kGroupEnd.size());
  const char* indent = inside ? "\t\t" : "";
  append_interpolator(out, indent, "ci", "CoordinateInterpolator", a.keys, a.coords);
  if (!a.normals.empty())
    append_interpolator(out, indent, "ni", "NormalInterpolator", a.keys, a.normals);
  if (!a.colors.empty())
    append_interpolator(out, indent, "cli", "ColorInterpolator", a.keys, a.colors);
  // Shortest text that reads back as the same double.
  out += fmt::format("{0}DEF ts TimeSensor {{\n{0}\tcycleInterval {1}\n{0}\tloop TRUE\n{0}}}\n",
                     indent, a.duration);
  if (inside) out += kGroupEnd;
  // co, no and cl are the DEF names the static mesh writer gives Coordinate, Normal and Color.
  out +=
      "ROUTE ts.fraction_changed TO ci.set_fraction\n"
      "ROUTE ci.value_changed TO co.point\n";
  if (!a.normals.empty())
    out +=
        "ROUTE ts.fraction_changed TO ni.set_fraction\n"
        "ROUTE ni.value_changed TO no.vector\n";
  if (!a.colors.empty())
    out +=
        "ROUTE ts.fraction_changed TO cli.set_fraction\n"
        "ROUTE cli.value_changed TO cl.color\n";
  return out;
}

}  // namespace famc::formats
