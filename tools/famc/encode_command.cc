// famc encode: an animation in, NAME.famc and its static mesh NAME.static.wrl (or .drc) out.

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "codec/encoder/encoder.h"
#include "codec/encoder/segment_encoder.h"
#include "codec/io/file_io.h"
#include "codec/mesh/animation_io.h"
#include "codec/mesh/mesh_io.h"
#include "tools/famc/commands.h"

namespace famc::cli {

namespace {

bool parse_int(const std::string& s, int lo, int hi, int& out) {
  char* end = nullptr;
  const long v = std::strtol(s.c_str(), &end, 10);
  if (s.empty() || *end != '\0' || v < lo || v > hi) return false;
  out = static_cast<int>(v);
  return true;
}

bool parse_double(const std::string& s, double& out) {
  char* end = nullptr;
  out = std::strtod(s.c_str(), &end);
  return !s.empty() && *end == '\0' && std::isfinite(out);
}

StatusOr<std::vector<int32_t>> read_partition(const std::string& path) {
  FAMC_ASSIGN_OR_RETURN(std::vector<uint8_t> bytes, read_file(path));
  std::vector<int32_t> labels;
  std::string word;
  size_t line = 1;
  auto flush = [&]() -> Status {
    if (word.empty()) return Status();
    int k = 0;
    if (!parse_int(word, 0, 1 << 20, k))
      return Status(StatusCode::kInvalidArgument,
                    path + ":" + std::to_string(line) + ": '" + word + "' is not a cluster id");
    labels.push_back(k);
    word.clear();
    return Status();
  };
  for (uint8_t b : bytes) {
    if (b == '\n' || b == '\r' || b == ' ' || b == '\t') {
      FAMC_TRY(flush());
      if (b == '\n') ++line;
    } else {
      word.push_back(static_cast<char>(b));
    }
  }
  FAMC_TRY(flush());
  return labels;
}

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
  // The reference's numbers first, so that the named options can refine them.
  if (!a.option("--ref-args").empty()) {
    const Status st = encoder::apply_reference_args(a.option("--ref-args"), o);
    if (!st.ok()) return usage_error(c, st.message());
  }
  struct IntOption {
    const char* name;
    int lo, hi;
    int* target;
  };
  int ld_auto = o.ld_auto ? 1 : 0;
  const IntOption ints[] = {
      {"--segment-size", 1, 1 << 20, &o.segment_size},
      {"--q-affine", 1, 30, &o.q_affine},
      {"--q-coord", 1, 30, &o.q_coord},
      {"--q-normal", 1, 30, &o.q_normal},
      {"--q-color", 1, 30, &o.q_color},
      {"--ld-auto", 0, 1, &ld_auto},
      {"--ld-layers", 1, 16, &o.ld_layers},
      {"--ld-coded-layers", 1, 16, &o.ld_coded_layers},
      {"--ld-p", -1, 1 << 20, &o.ld_p},
      {"--ld-b", 0, 63, &o.ld_b},
      {"--snr-layers", 1, 255, &o.snr_layers},
      {"--snr-coded-layers", 1, 255, &o.snr_coded_layers},
      {"--normal-pred", 0, 3, &o.normal_pred},
      {"--threads", 0, 256, &o.threads},
  };
  for (const IntOption& i : ints) {
    const std::string v = a.option(i.name);
    if (!v.empty() && !parse_int(v, i.lo, i.hi, *i.target))
      return usage_error(c, std::string(i.name) + " takes an integer in [" + std::to_string(i.lo) +
                                ", " + std::to_string(i.hi) + "]");
  }
  o.ld_auto = ld_auto == 1;
  if (const std::string v = a.option("--ld-pred"); !v.empty()) {
    if (v == "auto")
      o.ld_pred = -1;
    else if (!parse_int(v, 0, 4, o.ld_pred))
      return usage_error(c, "--ld-pred is 0..4 or auto");
  }
  if (const std::string v = a.option("--transform"); !v.empty()) {
    const char* names[] = {"lift", "dct", "ld", "lift+ld", "dct+ld"};
    int t = -2;
    for (int i = 0; i < 5; ++i)
      if (v == names[i] || v == std::to_string(i)) t = i;
    if (v == "auto") t = -1;
    if (t == -2) return usage_error(c, "--transform is lift, dct, ld, lift+ld, dct+ld or auto");
    o.transform = t;
  }
  if (const std::string v = a.option("--clusters"); !v.empty()) {
    if (v == "auto")
      o.clusters = 0;
    else if (!parse_int(v, 1, 1 << 16, o.clusters))
      return usage_error(c, "--clusters is a count (1 or more) or auto");
    o.partition.clear();
  }
  if (const std::string v = a.option("--ratio-weights"); !v.empty()) {
    if (!parse_double(v, o.ratio_weights) || o.ratio_weights < 0 || o.ratio_weights > 1)
      return usage_error(c, "--ratio-weights is a fraction in [0, 1]");
  }
  bool relative_error = false;
  if (std::string v = a.option("--max-error"); !v.empty()) {
    if (v.back() == '%') {
      relative_error = true;
      v.pop_back();
    }
    if (!parse_double(v, o.max_error) || o.max_error <= 0)
      return usage_error(c, "--max-error is a positive number, or a percentage of the diagonal");
  }
  if (const std::string v = a.option("--target-bpvf"); !v.empty()) {
    if (!parse_double(v, o.target_bpvf) || o.target_bpvf <= 0)
      return usage_error(c, "--target-bpvf is a positive number of bits");
    if (o.max_error > 0) return usage_error(c, "give --max-error or --target-bpvf, not both");
  }

  auto anim = read_animation(a.positional[0], a.option("--static-mesh"));
  if (!anim.ok()) return report(anim.status(), a.positional[0]);
  if (const std::string p = a.option("--partition"); !p.empty()) {
    auto labels = read_partition(p);
    if (!labels.ok()) return report(labels.status(), p);
    o.partition = std::move(*labels);
  }
  if (relative_error) o.max_error *= encoder::bounding_box_diagonal(anim->mesh.coords) / 100.0;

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
