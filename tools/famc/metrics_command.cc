// famc metrics: how far a decoded animation is from its original (codec/metrics/metrics.h).

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>
#include <vector>

#include "codec/io/file_io.h"
#include "codec/mesh/animation_io.h"
#include "codec/metrics/metrics.h"
#include "tools/famc/commands.h"
#include "tools/famc/json_text.h"

namespace famc::cli {

namespace {

std::string json_array(const std::vector<double>& values) {
  std::string out = "[";
  for (size_t i = 0; i < values.size(); ++i) out += (i ? ", " : "") + json_number(values[i]);
  return out + "]";
}

}  // namespace

int cmd_metrics(const Command& c, int argc, char** argv) {
  bool json = false, no_hausdorff = false, per_frame = false;
  std::vector<char*> rest;
  for (int i = 0; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--json")
      json = true;
    else if (a == "--no-hausdorff")
      no_hausdorff = true;
    else if (a == "--per-frame")
      per_frame = true;
    else
      rest.push_back(argv[i]);
  }
  Args a;
  int rc = 0;
  if (!parse_args(c, static_cast<int>(rest.size()), rest.data(),
                  {"--static-mesh", "--stream", "--threads"}, a, rc))
    return rc;
  if (a.positional.size() != 2) return usage_error(c, "expects ORIGINAL and DECODED");
  int threads = 0;
  if (const std::string v = a.option("--threads"); !v.empty()) {
    char* end = nullptr;
    const long n = std::strtol(v.c_str(), &end, 10);
    if (*end || n < 0 || n > 256) return usage_error(c, "--threads takes a count 0..256");
    threads = static_cast<int>(n);
  }
  const std::string& original_path = a.positional[0];
  const std::string& decoded_path = a.positional[1];
  const std::string mesh_path = a.option("--static-mesh");

  // The mesh given is for DECODED; ORIGINAL takes it only when it cannot be read alone (a
  // point cache with no mesh beside it), so that a .wrl keeps its own IndexedFaceSet.
  auto original = read_animation(original_path);
  if (!original.ok() && !mesh_path.empty()) original = read_animation(original_path, mesh_path);
  if (!original.ok()) return report(original.status(), original_path);
  // DECODED takes from ORIGINAL what it lacks: the mesh of a stream or of a point cache or
  // text with no static mesh given or beside it.
  auto decoded =
      metrics::read_decoded_animation(decoded_path, mesh_path, *original, original_path, threads);
  if (!decoded.ok()) return report(decoded.status(), decoded_path);

  auto errors = metrics::coordinate_errors(*original, *decoded);
  if (!errors.ok()) return report(errors.status(), "metrics");
  std::optional<metrics::HausdorffErrors> h;
  if (!no_hausdorff && !original->mesh.faces.empty()) {
    auto r = metrics::hausdorff(*original, *decoded, threads);
    if (!r.ok()) return report(r.status(), "metrics");
    h = std::move(*r);
  }
  std::string stream = a.option("--stream");
  if (stream.empty() && lower_extension(decoded_path) == "famc") stream = decoded_path;
  long long stream_bytes = -1;
  if (!stream.empty()) {
    auto bytes = read_file(stream);
    if (!bytes.ok()) return report(bytes.status(), stream);
    stream_bytes = static_cast<long long>(bytes->size());
  }
  const metrics::CoordinateErrors& e = *errors;
  const double bpvf =
      stream_bytes < 0 ? 0
                       : metrics::bits_per_vertex_frame(size_t(stream_bytes), e.vertices, e.frames);
  const double diag = e.diagonal > 0 ? e.diagonal : 1.0;

  if (json) {
    std::string out = "{\n";
    out += "  \"original\": " + json_string(original_path) + ",\n";
    out += "  \"decoded\": " + json_string(decoded_path) + ",\n";
    out += "  \"frames\": " + std::to_string(e.frames) + ",\n";
    out += "  \"vertices\": " + std::to_string(e.vertices) + ",\n";
    out += "  \"diagonal\": " + json_number(e.diagonal) + ",\n";
    out += "  \"max_abs_err\": " + json_number(e.max_abs) + ",\n";
    out += "  \"max_abs_err_relative\": " + json_number(e.max_abs_relative) + ",\n";
    out += "  \"max_abs_err_frame\": " + std::to_string(e.max_frame) + ",\n";
    out += "  \"max_abs_err_vertex\": " + std::to_string(e.max_vertex) + ",\n";
    out += "  \"rmse\": " + json_number(e.rmse) + ",\n";
    out += "  \"rmse_relative\": " + json_number(e.rmse_relative) + ",\n";
    out += "  \"kg\": " + json_number(e.kg) + ",\n";
    if (h) {
      out += "  \"hausdorff\": " + json_number(h->max) + ",\n";
      out += "  \"hausdorff_relative\": " + json_number(h->max / diag) + ",\n";
      out += "  \"hausdorff_frame\": " + std::to_string(h->max_frame) + ",\n";
      out += "  \"hausdorff_mean\": " + json_number(h->mean) + ",\n";
    }
    if (stream_bytes >= 0) {
      out += "  \"stream\": " + json_string(stream) + ",\n";
      out += "  \"stream_bytes\": " + std::to_string(stream_bytes) + ",\n";
      out += "  \"bpvf\": " + json_number(bpvf) + ",\n";
    }
    out += "  \"per_frame\": {\n";
    out += "    \"max_abs_err\": " + json_array(e.frame_max_abs) + ",\n";
    out += "    \"rmse\": " + json_array(e.frame_rmse);
    if (h) out += ",\n    \"hausdorff\": " + json_array(h->per_frame);
    out += "\n  }\n}\n";
    std::fputs(out.c_str(), stdout);
    return 0;
  }
  std::printf("%zu frames, %zu vertices, frame-0 bounding-box diagonal %.6g\n", e.frames,
              e.vertices, e.diagonal);
  std::printf("max_abs_err  %-12.9g %.4g%% of the diagonal (frame %zu, vertex %zu)\n", e.max_abs,
              100.0 * e.max_abs_relative, e.max_frame, e.max_vertex);
  std::printf("rmse         %-12.9g %.4g%% of the diagonal (root mean square vertex error)\n",
              e.rmse, 100.0 * e.rmse_relative);
  std::printf("kg           %-12.9g (Karni & Gotsman, percent)\n", e.kg);
  if (h)
    std::printf("hausdorff    %-12.6g %.4g%% of the diagonal (frame %zu; mean over frames %.6g)\n",
                h->max, 100.0 * h->max / diag, h->max_frame, h->mean);
  if (stream_bytes >= 0) std::printf("bpvf         %-12.6g (%lld bytes)\n", bpvf, stream_bytes);
  if (per_frame) {
    std::printf("\nframe\tmax_abs_err\trmse%s\n", h ? "\thausdorff" : "");
    for (size_t f = 0; f < e.frames; ++f) {
      std::printf("%zu\t%.6g\t%.6g", f, e.frame_max_abs[f], e.frame_rmse[f]);
      if (h) std::printf("\t%.6g", h->per_frame[f]);
      std::printf("\n");
    }
  }
  return 0;
}

}  // namespace famc::cli
