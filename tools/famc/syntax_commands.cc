// famc info, trace, rewrite: the syntax-level commands.

#include <fmt/format.h>

#include <sys/stat.h>

#include <cstdio>
#include <optional>

#include "codec/famc_stream.h"
#include "codec/io/file_io.h"
#include "codec/mesh/mesh_io.h"
#include "codec/trace/famc_trace.h"
#include "codec/trace/trace_tsv.h"
#include "tools/famc/commands.h"
#include "tools/famc/limit_options.h"

namespace famc::cli {

namespace {

const char* transform_name(int t) {
  static const char* kNames[] = {"lifting", "DCT", "LD", "lifting+LD", "DCT+LD"};
  return t >= 0 && t <= 4 ? kNames[t] : "?";
}

const char* normal_pred_name(int p) {
  static const char* kNames[] = {"delta", "skinning", "tangent skinning", "per normal"};
  return p >= 0 && p <= 3 ? kNames[p] : "?";
}

std::string layers_text(const syntax::ScalableResiduals& u) {
  if (u.nbits == 0) return "no data";
  return fmt::format("nbits {}, {} of {} layers coded", u.nbits, u.NLayers, u.NMaxLayers);
}

}  // namespace

std::string stream_summary(const std::string& name, const std::vector<uint8_t>& bytes, Status& st) {
  std::string out;
  std::string body;
  size_t segments = 0, frames = 0;
  StreamState state;
  st = parse_stream(
      bytes.data(), bytes.size(), [&](AnimationSegment& s, size_t index, size_t offset) {
        ++segments;
        frames += s.numberOfFrames - 1;
        std::string attrs;
        for (auto [on, label] : {std::pair<int, const char*>{s.isCoordAnimated, "coord"},
                                 {s.isNormalAnimated, "normal"},
                                 {s.isColorAnimated, "color"}})
          if (on) attrs += (attrs.empty() ? "" : ", ") + std::string(label);
        body += fmt::format(
            "segment {} at byte {}: {} bytes, transform {} ({}), {} coded frames, animated: {}\n",
            index, offset, s.animationSegmentSize, static_cast<int>(s.transformType),
            transform_name(s.transformType), s.numberOfFrames - 1,
            attrs.empty() ? "nothing" : attrs);
        if (!s.timeFrame.empty())
          body += fmt::format("  key times {} .. {} ms\n", s.timeFrame.front(), s.timeFrame.back());
        if (s.isCoordAnimated)
          body += fmt::format(
              "  motion model: {} cluster(s), affine transforms {}, weights {} bits in [{}, {}]\n",
              s.partition.numberOfClusters, layers_text(s.affineTransforms), s.weights.nbits,
              s.weights.minw, s.weights.maxw);
        if (s.isNormalAnimated)
          body += fmt::format("  normal predictor: {} ({})\n", static_cast<int>(s.maskPred),
                              normal_pred_name(s.maskPred));
        if (s.transformType <= 1) {
          if (s.isCoordAnimated)
            body += "  coordResiduals: " + layers_text(s.coordResiduals) + "\n";
          if (s.isNormalAnimated)
            body += "  normalResiduals: " + layers_text(s.normalResiduals) + "\n";
          if (s.isColorAnimated)
            body += "  colorResiduals: " + layers_text(s.colorResiduals) + "\n";
        } else {
          const auto& ld = s.LD;
          const char* how = !ld.newLayeredDecompositionNeeded  ? "reused from the previous segment"
                            : ld.layeredDecompositionIsEncoded ? "transmitted"
                                                               : "derived from connectivity";
          body += fmt::format("  LD: {} decomposed layer(s) ({}), {} coded",
                              ld.numberOfDecomposedLayers, how, ld.numberOfEncodedLayers);
          if (s.isCoordAnimated) body += fmt::format(", coord step {}", ld.coordsQuantizationStep);
          if (s.isNormalAnimated)
            body += fmt::format(", normal step {}", ld.normalsQuantizationStep);
          if (s.isColorAnimated) body += fmt::format(", color step {}", ld.colorsQuantizationStep);
          int types[3] = {0, 0, 0};
          for (const auto& f : ld.frame)
            if (f.frameType < 3) ++types[f.frameType];
          body += fmt::format("; frames I {} P {} B {}\n", types[0], types[1], types[2]);
        }
        auto z = measure_segment(s, state);
        if (z.ok()) {
          std::string parts;
          auto part = [&](const char* label, size_t n) {
            if (n) parts += fmt::format("{}{} {}", parts.empty() ? "" : ", ", label, n);
          };
          part("header", z->header);
          part("global motion", z->global_motion);
          part("partition", z->partition);
          part("affine transforms", z->affine_transforms);
          part("weights", z->weights);
          part("normal predictors", z->normal_predictors);
          part("residual headers", z->residual_headers);
          part("residual layers", z->residual_layers);
          part("lifting+LD header", z->lift_ld);
          part("LD header", z->ld_header);
          part("LD frames", z->ld_frames);
          body += "  bytes: " + parts + "\n";
        }
        state.advance(s);
        return Status();
      });
  out += fmt::format("{}: {} bytes, {} segment(s), {} coded frame(s)\n", name, bytes.size(),
                     segments, frames);
  return out + body;
}

int cmd_info(const Command& c, int argc, char** argv) {
  Args a;
  int rc = 0;
  if (!parse_args(c, argc, argv, {}, a, rc)) return rc;
  if (a.positional.size() != 1) return usage_error(c, "expects one STREAM");
  auto bytes = read_file(a.positional[0]);
  if (!bytes.ok()) return report(bytes.status(), "info");
  Status st;
  const std::string text = stream_summary(a.positional[0], *bytes, st);
  std::fputs(text.c_str(), stdout);
  if (!st.ok()) return report(st, a.positional[0]);
  return 0;
}

// The static mesh a command uses: --static-mesh, else NAME.static.wrl beside NAME.famc
// when it exists. `required` makes a missing default an error.
std::string static_mesh_path(const Args& a, const std::string& stream) {
  std::string path = a.option("--static-mesh");
  if (!path.empty()) return path;
  std::string base = stream;
  if (base.size() > 5 && base.compare(base.size() - 5, 5, ".famc") == 0)
    base.resize(base.size() - 5);
  path = base + ".static.wrl";
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 ? path : std::string();
}

StatusOr<std::optional<StaticMesh>> find_static_mesh(const Args& a, const std::string& stream,
                                                     bool required) {
  const std::string path = static_mesh_path(a, stream);
  if (path.empty()) {
    if (required) {
      std::string base = stream;
      if (base.size() > 5 && base.compare(base.size() - 5, 5, ".famc") == 0)
        base.resize(base.size() - 5);
      return Status(StatusCode::kIoError,
                    base + ".static.wrl: no static mesh beside the stream (give --static-mesh)");
    }
    return std::optional<StaticMesh>();
  }
  auto mesh = read_static_mesh(path);
  if (!mesh.ok()) return mesh.status();
  return std::optional<StaticMesh>(std::move(*mesh));
}

int cmd_trace(const Command& c, int argc, char** argv) {
  Args a;
  int rc = 0;
  if (!parse_args(c, argc, argv, with_limit_options({"-o", "--static-mesh", "--level"}), a, rc))
    return rc;
  decoder::DecodeLimits limits;
  if (!parse_limit_options(c, a, limits, rc)) return rc;
  if (a.positional.size() != 1) return usage_error(c, "expects one STREAM");
  const std::string level_name = a.option("--level", "syntax");
  TraceLevel level;
  if (level_name == "syntax")
    level = TraceLevel::kSyntax;
  else if (level_name == "symbols")
    level = TraceLevel::kSymbols;
  else if (level_name == "values")
    level = TraceLevel::kValues;
  else if (level_name == "bins")
    level = TraceLevel::kBins;
  else
    return usage_error(c, "--level is syntax, symbols, values or bins, not '" + level_name + "'");
  auto bytes = read_file(a.positional[0]);
  if (!bytes.ok()) return report(bytes.status(), "trace");
  auto mesh = find_static_mesh(a, a.positional[0], level > TraceLevel::kSyntax);
  if (!mesh.ok()) return report(mesh.status(), "trace");
  TraceResult t = trace_stream(bytes->data(), bytes->size(), mesh->has_value() ? &**mesh : nullptr,
                               level, limits);
  if (t.unparsed_ld_buffers)
    std::fprintf(
        stderr,
        "famc trace: %zu LD frame buffer(s) left unparsed: their contents need the static mesh "
        "(--static-mesh, or NAME.static.wrl beside the stream)\n",
        t.unparsed_ld_buffers);
  const std::string out = a.option("-o");
  if (out.empty()) {
    // Standard output gets the trace up to the error: it shows where parsing stopped.
    std::fwrite(t.text.data(), 1, t.text.size(), stdout);
    std::fflush(stdout);
    if (!t.status.ok()) return report(t.status, a.positional[0]);
    return 0;
  }
  if (!t.status.ok()) return report(t.status, a.positional[0]);
  Status w = write_file_atomic(out, t.text);
  if (!w.ok()) return report(w, "trace");
  return 0;
}

int cmd_rewrite(const Command& c, int argc, char** argv) {
  Args a;
  int rc = 0;
  if (!parse_args(c, argc, argv, {}, a, rc)) return rc;
  if (a.positional.size() != 2) return usage_error(c, "expects IN and OUT");
  auto bytes = read_file(a.positional[0]);
  if (!bytes.ok()) return report(bytes.status(), "rewrite");
  auto stream = read_stream(bytes->data(), bytes->size());
  if (!stream.ok()) return report(stream.status(), a.positional[0]);
  std::vector<uint8_t> out;
  Status st = write_stream(*stream, out);
  if (!st.ok()) return report(st, "rewrite");
  st = write_file_atomic(a.positional[1], out);
  if (!st.ok()) return report(st, "rewrite");
  return 0;
}

}  // namespace famc::cli
