// famc info, trace, rewrite: the syntax-level commands.

#include <fmt/format.h>

#include <cstdio>

#include "codec/famc_stream.h"
#include "codec/io/file_io.h"
#include "codec/trace_tsv.h"
#include "tools/famc/commands.h"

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
  st = parse_stream(bytes.data(), bytes.size(), [&](AnimationSegment& s, size_t index, size_t offset) {
    ++segments;
    frames += s.numberOfFrames - 1;
    std::string attrs;
    for (auto [on, label] : {std::pair<int, const char*>{s.isCoordAnimated, "coord"},
                             {s.isNormalAnimated, "normal"},
                             {s.isColorAnimated, "color"}})
      if (on) attrs += (attrs.empty() ? "" : ", ") + std::string(label);
    body += fmt::format("segment {} at byte {}: {} bytes, transform {} ({}), {} coded frames, animated: {}\n",
                        index, offset, s.animationSegmentSize, static_cast<int>(s.transformType),
                        transform_name(s.transformType), s.numberOfFrames - 1,
                        attrs.empty() ? "nothing" : attrs);
    if (!s.timeFrame.empty())
      body += fmt::format("  key times {} .. {} ms\n", s.timeFrame.front(), s.timeFrame.back());
    if (s.isCoordAnimated)
      body += fmt::format("  motion model: {} cluster(s), affine transforms {}, weights {} bits in [{}, {}]\n",
                          s.partition.numberOfClusters, layers_text(s.affineTransforms), s.weights.nbits,
                          s.weights.minw, s.weights.maxw);
    if (s.isNormalAnimated)
      body += fmt::format("  normal predictor: {} ({})\n", static_cast<int>(s.maskPred), normal_pred_name(s.maskPred));
    if (s.transformType <= 1) {
      if (s.isCoordAnimated) body += "  coordResiduals: " + layers_text(s.coordResiduals) + "\n";
      if (s.isNormalAnimated) body += "  normalResiduals: " + layers_text(s.normalResiduals) + "\n";
      if (s.isColorAnimated) body += "  colorResiduals: " + layers_text(s.colorResiduals) + "\n";
    } else {
      const auto& ld = s.LD;
      const char* how = !ld.newLayeredDecompositionNeeded ? "reused from the previous segment"
                        : ld.layeredDecompositionIsEncoded ? "transmitted"
                                                           : "derived from connectivity";
      body += fmt::format("  LD: {} decomposed layer(s) ({}), {} coded", ld.numberOfDecomposedLayers, how,
                          ld.numberOfEncodedLayers);
      if (s.isCoordAnimated) body += fmt::format(", coord step {}", ld.coordsQuantizationStep);
      if (s.isNormalAnimated) body += fmt::format(", normal step {}", ld.normalsQuantizationStep);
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
  out += fmt::format("{}: {} bytes, {} segment(s), {} coded frame(s)\n", name, bytes.size(), segments, frames);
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

int cmd_trace(const Command& c, int argc, char** argv) {
  Args a;
  int rc = 0;
  if (!parse_args(c, argc, argv, {"-o"}, a, rc)) return rc;
  if (a.positional.size() != 1) return usage_error(c, "expects one STREAM");
  auto bytes = read_file(a.positional[0]);
  if (!bytes.ok()) return report(bytes.status(), "trace");
  TsvTrace trace;
  Status st = parse_stream(bytes->data(), bytes->size(),
                           [](AnimationSegment&, size_t, size_t) { return Status(); }, &trace);
  const std::string out = a.option("-o");
  if (out.empty()) {
    // Standard output gets the trace up to the error: it shows where parsing stopped.
    std::fwrite(trace.text().data(), 1, trace.text().size(), stdout);
    std::fflush(stdout);
    if (!st.ok()) return report(st, a.positional[0]);
    return 0;
  }
  if (!st.ok()) return report(st, a.positional[0]);
  Status w = write_file_atomic(out, trace.text());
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
