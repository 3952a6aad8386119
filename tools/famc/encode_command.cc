// famc encode: an animation in, NAME.famc and its static mesh NAME.static.wrl (or .drc) out.

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "codec/encoder/encoder.h"
#include "codec/encoder/named_options.h"
#include "codec/encoder/segment_encoder.h"
#include "codec/io/file_io.h"
#include "codec/mesh/animation_io.h"
#include "codec/mesh/mesh_io.h"
#include "tools/famc/commands.h"

namespace famc::cli {

namespace {

bool ends_with(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

}  // namespace

int cmd_encode(const Command& c, int argc, char** argv) {
  bool quiet = false;
  std::vector<char*> rest;
  for (int i = 0; i < argc; ++i) {
    if (std::string(argv[i]) == "--quiet")
      quiet = true;
    else
      rest.push_back(argv[i]);
  }
  Args a;
  int rc = 0;
  if (!parse_args(c, static_cast<int>(rest.size()), rest.data(),
                  {"-o",
                   "--static-mesh",
                   "--static-format",
                   "--segment-size",
                   "--transform",
                   "--clusters",
                   "--partition",
                   "--ratio-weights",
                   "--q-affine",
                   "--q-coord",
                   "--q-normal",
                   "--q-color",
                   "--ld-auto",
                   "--ld-layers",
                   "--ld-coded-layers",
                   "--ld-p",
                   "--ld-b",
                   "--ld-pred",
                   "--snr-layers",
                   "--snr-coded-layers",
                   "--normal-pred",
                   "--ref-args",
                   "--max-error",
                   "--target-bpvf",
                   "--threads",
                   "--reconstruction"},
                  a, rc))
    return rc;
  if (a.positional.size() != 1) return usage_error(c, "expects one INPUT animation");
  std::string out = a.option("-o");
  if (out.empty()) return usage_error(c, "give -o NAME.famc");
  if (!ends_with(out, ".famc")) out += ".famc";
  const std::string base = out.substr(0, out.size() - 5);
  const std::string static_format = a.option("--static-format", "wrl");
  if (static_format != "wrl" && static_format != "drc")
    return usage_error(c, "--static-format is wrl or drc");

  encoder::EncodeOptions o;
  // The library parses the encoder's options, as it does for the conformance harness; the
  // partition file is read after the animation (a missing file is not a usage error).
  std::vector<std::pair<std::string, std::string>> named;
  for (const auto& [flag, value] : a.options)
    if (flag != "--partition" && flag.size() > 2 && encoder::is_named_option(flag.substr(2)))
      named.emplace_back(flag.substr(2), value);
  auto parsed = encoder::apply_named_options(named, o, "--");
  if (!parsed.ok()) return usage_error(c, parsed.status().message());

  auto anim = read_animation(a.positional[0], a.option("--static-mesh"));
  if (!anim.ok()) return report(anim.status(), "encode");  // the message names the file
  if (const std::string p = a.option("--partition"); !p.empty()) {
    auto labels = encoder::read_partition(p);
    if (!labels.ok()) return report(labels.status(), p);
    o.partition = std::move(*labels);
  }
  encoder::resolve_relative_error(*parsed, anim->mesh.coords, o);

  const bool show = !quiet && ::isatty(2);
  if (show)
    o.progress = [](size_t done, size_t all) {
      std::fprintf(stderr, "\rfamc encode: %zu/%zu", done, all);
      if (done == all) std::fprintf(stderr, "\n");
    };
  const auto t0 = std::chrono::steady_clock::now();
  auto r = encoder::encode_animation(*anim, o);
  if (!r.ok()) return report(r.status(), a.positional[0]);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  // The static mesh first: a stream without it cannot be decoded.
  const std::string mesh_path = base + ".static." + static_format;
  if (Status st = write_static_mesh(mesh_path, anim->mesh); !st.ok()) return report(st, mesh_path);
  if (Status st = write_file_atomic(out, r->stream); !st.ok()) {
    std::remove(mesh_path.c_str());
    return report(st, out);
  }
  if (const std::string rec = a.option("--reconstruction"); !rec.empty()) {
    Animation decoded = *anim;
    decoded.coords = r->coords;
    decoded.normals = r->normals;
    decoded.colors = r->colors;
    if (Status st = write_animation(rec, decoded); !st.ok()) return report(st, rec);
  }
  const char* modes[] = {"lift", "dct", "ld", "lift+ld", "dct+ld"};
  const double vf = double(anim->vertices()) * double(anim->frames);
  std::printf("%s: %zu bytes, %.3f bpvf, max error %.6g, %s, %d cluster%s, %zu segment%s, %.2f s\n",
              out.c_str(), r->stream.size(), 8.0 * double(r->stream.size()) / vf, r->max_error,
              modes[r->transform], r->clusters, r->clusters == 1 ? "" : "s", r->segments,
              r->segments == 1 ? "" : "s", seconds);
  return 0;
}

}  // namespace famc::cli
