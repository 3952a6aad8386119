// famc synth: a synthetic animation (codec/mesh/synthetic_animation.h), written as any
// animation format famc encode reads.

#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "codec/mesh/animation_io.h"
#include "codec/mesh/mesh_io.h"
#include "codec/mesh/synthetic_animation.h"
#include "tools/famc/commands.h"

namespace famc::cli {

int cmd_synth(const Command& c, int argc, char** argv) {
  SyntheticOptions o;
  bool list = false;
  std::vector<char*> rest;
  for (int i = 0; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--normals")
      o.normals = true;
    else if (a == "--colors")
      o.colors = true;
    else if (a == "--list")
      list = true;
    else
      rest.push_back(argv[i]);
  }
  Args a;
  int rc = 0;
  if (!parse_args(c, static_cast<int>(rest.size()), rest.data(), {"-o", "--frames", "--vertices"},
                  a, rc))
    return rc;
  if (list) {
    for (const SyntheticShape& s : synthetic_shapes())
      std::printf("%-6s %s %s\n", s.name, s.closed ? "closed" : "open  ", s.description);
    return 0;
  }
  if (a.positional.size() != 1) return usage_error(c, "expects one shape NAME (--list lists them)");
  const std::string out = a.option("-o");
  if (out.empty()) return usage_error(c, "give -o OUT.wrl");
  if (const std::string f = a.option("--frames"); !f.empty()) {
    char* end = nullptr;
    const long n = std::strtol(f.c_str(), &end, 10);
    if (*end || n < 2 || n > 100000) return usage_error(c, "--frames takes a count 2..100000");
    o.frames = static_cast<size_t>(n);
  }
  if (const std::string v = a.option("--vertices"); !v.empty()) {
    char* end = nullptr;
    const long long n = std::strtoll(v.c_str(), &end, 10);
    if (*end || n < 1 || static_cast<unsigned long long>(n) > kMaxSyntheticVertices)
      return usage_error(c, "--vertices takes a count 1.." + std::to_string(kMaxSyntheticVertices));
    o.vertices = static_cast<size_t>(n);
  }
  auto anim = synthetic_animation(a.positional[0], o);
  if (!anim.ok()) return usage_error(c, anim.status().message());
  if (Status st = write_animation(out, *anim); !st.ok()) return report(st, out);
  // Point caches and text hold no connectivity: famc encode finds it as STEM.static.wrl.
  auto format = animation_format_from_path(out);
  if (format.ok() &&
      (*format == AnimationFormat::kPointCache2 || *format == AnimationFormat::kMdd ||
       *format == AnimationFormat::kCanonicalText)) {
    const std::string mesh = out.substr(0, out.rfind('.')) + ".static.wrl";
    if (Status st = write_static_mesh(mesh, anim->mesh); !st.ok()) return report(st, mesh);
  }
  std::printf("%s: %s, %zu vertices, %zu faces, %zu frames%s%s\n", out.c_str(),
              a.positional[0].c_str(), anim->vertices(), anim->mesh.faces.size(), anim->frames,
              o.normals ? ", animated normals" : "", o.colors ? ", animated colours" : "");
  return 0;
}

}  // namespace famc::cli
