// famc convert: an animation from one format to another (codec/mesh/animation_io.h), and to
// glTF 2.0 (codec/mesh/gltf_writer.h).

#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "codec/mesh/animation_io.h"
#include "codec/mesh/gltf_writer.h"
#include "codec/mesh/mesh_io.h"
#include "tools/famc/commands.h"

namespace famc::cli {

int cmd_convert(const Command& c, int argc, char** argv) {
  Args a;
  int rc = 0;
  if (!parse_args(c, argc, argv, {"--static-mesh", "--interpolation"}, a, rc)) return rc;
  if (a.positional.size() != 2) return usage_error(c, "expects IN and OUT");
  const std::string& in = a.positional[0];
  const std::string& out = a.positional[1];
  const std::string interp = a.option("--interpolation", "linear");
  if (interp != "linear" && interp != "step")
    return usage_error(c, "--interpolation is linear or step");

  // The output's form is checked before the input is read.
  std::optional<AnimationFormat> format;
  if (!is_gltf_path(out)) {
    auto f = animation_format_from_path(out);
    if (!f.ok()) return usage_error(c, f.status().message());
    if (*f == AnimationFormat::kMeshFolder)
      return usage_error(c, "OUT is a file or a pattern such as DIR/f%04d.ply, not a folder");
    format = *f;
  }

  auto anim = read_animation(in, a.option("--static-mesh"));
  if (!anim.ok()) return report(anim.status(), "convert");

  if (!format) {
    const auto i = interp == "step" ? GltfInterpolation::kStep : GltfInterpolation::kLinear;
    if (Status st = write_gltf(out, *anim, i); !st.ok()) return report(st, "convert");
    std::printf("%s: glTF 2.0, %zu vertices, %zu faces, %zu morph targets\n", out.c_str(),
                anim->vertices(), anim->mesh.faces.size(), anim->frames);
    return 0;
  }

  const bool point_cache =
      *format == AnimationFormat::kPointCache2 || *format == AnimationFormat::kMdd;
  if (point_cache && (!anim->normals.empty() || !anim->colors.empty())) {
    // A point cache holds coordinates only; the static mesh beside it keeps frame 0's.
    std::fprintf(stderr, "famc convert: %s holds coordinates only: animated %s dropped\n",
                 out.c_str(), anim->normals.empty() ? "colours" : "normals and colours");
    anim->normals.clear();
    anim->colors.clear();
  }
  if (Status st = write_animation(out, *anim); !st.ok()) return report(st, "convert");
  std::string mesh_note;
  if (point_cache || *format == AnimationFormat::kCanonicalText) {
    // Without connectivity the output could not be read back: STEM.static.wrl beside it, where
    // read_animation looks.
    const size_t slash = out.find_last_of('/'), dot = out.find_last_of('.');
    const std::string stem = dot != std::string::npos && (slash == std::string::npos || dot > slash)
                                 ? out.substr(0, dot)
                                 : out;
    const std::string mesh = stem + ".static.wrl";
    if (Status st = write_static_mesh(mesh, anim->mesh); !st.ok()) return report(st, "convert");
    mesh_note = ", static mesh " + mesh;
  }
  std::printf("%s: %s, %zu vertices, %zu faces, %zu frames%s\n", out.c_str(),
              animation_format_name(*format), anim->vertices(), anim->mesh.faces.size(),
              anim->frames, mesh_note.c_str());
  return 0;
}

}  // namespace famc::cli
