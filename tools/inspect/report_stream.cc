// The page's stream sections: the segments with their bytes per part, the canonical trace with
// every line's bits, the CABAC blocks' symbols, and famc validate's findings.

#include <string_view>

#include "codec/inspect/segment_costs.h"
#include "codec/metrics/metrics.h"
#include "codec/trace/famc_trace.h"
#include "codec/validate/validator.h"
#include "tools/inspect/report_parts.h"

namespace famc::inspect::detail {

namespace {

void write_unit(JsonWriter& j, const char* name, const syntax::ScalableResiduals& u) {
  j.begin_object().field("name", name).field("nbits", int{u.nbits});
  j.field("layers", int{u.NLayers}).field("maxLayers", int{u.NMaxLayers}).end_object();
}

// The parts of the stacked bar: measure_segment's, with the residual layers one by one and
// the LD frames by type. Keys, not labels: the page names them.
void write_parts(JsonWriter& j, const AnimationSegment& s, const SegmentSizes& z,
                 const std::vector<LDFrameCost>& frames) {
  j.key("parts").begin_array();
  auto part = [&](const std::string& key, size_t bytes) {
    if (bytes) j.begin_array().value(key).value(uint64_t{bytes}).end_array();
  };
  part("header", z.header);
  part("globalMotion", z.global_motion);
  part("partition", z.partition);
  part("affineTransforms", z.affine_transforms);
  part("weights", z.weights);
  part("normalPredictors", z.normal_predictors);
  part("residualHeaders", z.residual_headers);
  const std::vector<size_t> layers = residual_layer_bytes(s);
  for (size_t l = 0; l < layers.size(); ++l) part("residualLayer" + std::to_string(l), layers[l]);
  part("liftLD", z.lift_ld);
  part("ldHeader", z.ld_header);
  size_t by_type[3] = {0, 0, 0};
  for (const LDFrameCost& f : frames) by_type[f.type < 3 ? f.type : 0] += f.bytes;
  part("ldI", by_type[0]);
  part("ldP", by_type[1]);
  part("ldB", by_type[2]);
  j.end_array();
}

void write_ld(JsonWriter& j, const AnimationSegment& s, const std::vector<LDFrameCost>& frames,
              const Status& frames_status) {
  const syntax::LDSegment& ld = s.LD;
  j.key("ld").begin_object();
  j.field("decomposed", int64_t{ld.numberOfDecomposedLayers});
  j.field("encoded", int64_t{ld.numberOfEncodedLayers});
  j.field("decomposition", !ld.newLayeredDecompositionNeeded  ? "reused"
                           : ld.layeredDecompositionIsEncoded ? "transmitted"
                                                              : "derived");
  if (s.isCoordAnimated) j.field("coordStep", ld.coordsQuantizationStep);
  if (s.isNormalAnimated) j.field("normalStep", ld.normalsQuantizationStep);
  if (s.isColorAnimated) j.field("colorStep", ld.colorsQuantizationStep);
  if (!frames_status.ok()) j.field("framesError", frames_status.message());
  j.key("frames").begin_array();
  for (const LDFrameCost& f : frames) {
    j.begin_object().field("j", f.coding).field("display", f.display).field("type", f.type);
    j.field("ref0", f.ref0).field("ref1", f.ref1).field("level", f.temporal_level);
    j.key("pred").begin_array().value(f.coord_pred).value(f.normal_pred).value(f.color_pred);
    j.end_array().field("bytes", uint64_t{f.bytes}).end_object();
  }
  j.end_array().end_object();
}

void write_segment(JsonWriter& j, const AnimationSegment& s, size_t index, size_t offset,
                   size_t first_frame, const StreamState& state, const StaticMesh* mesh) {
  const size_t frames = s.numberOfFrames - 1;
  j.begin_object().field("index", uint64_t{index}).field("offset", uint64_t{offset});
  j.field("bytes", uint64_t{s.animationSegmentSize}).field("transform", int{s.transformType});
  j.field("frames", uint64_t{frames}).field("firstFrame", uint64_t{first_frame});
  j.key("times").begin_array();
  for (uint32_t t : s.timeFrame) j.value(uint64_t{t});
  j.end_array();
  j.key("attributes").begin_array();
  if (s.isCoordAnimated) j.value("coord");
  if (s.isNormalAnimated) j.value("normal");
  if (s.isColorAnimated) j.value("color");
  j.end_array();
  j.key("units").begin_array();
  if (s.isCoordAnimated) {
    write_unit(j, "globalMotion", s.globalMotion);
    write_unit(j, "affineTransforms", s.affineTransforms);
  }
  if (s.transformType <= 1) {
    if (s.isCoordAnimated) write_unit(j, "coordResiduals", s.coordResiduals);
    if (s.isNormalAnimated) write_unit(j, "normalResiduals", s.normalResiduals);
    if (s.isColorAnimated) write_unit(j, "colorResiduals", s.colorResiduals);
  }
  j.end_array();
  if (s.isCoordAnimated) {
    j.field("clusters", int64_t{s.partition.numberOfClusters});
    j.key("weights").begin_object().field("nbits", int{s.weights.nbits});
    j.field("min", double{s.weights.minw}).field("max", double{s.weights.maxw}).end_object();
  }
  if (s.isNormalAnimated) j.field("normalPred", int{s.maskPred});
  std::vector<LDFrameCost> ld_frames;
  if (s.transformType >= 2) {
    auto costs = ld_frame_costs(s.LD);
    if (costs.ok()) ld_frames = std::move(*costs);
    write_ld(j, s, ld_frames, costs.status());
  }
  auto z = measure_segment(s, state);
  if (z.ok()) write_parts(j, s, *z, ld_frames);
  if (mesh && frames > 0)
    j.field("bpvf",
            metrics::bits_per_vertex_frame(s.animationSegmentSize, mesh->num_vertices(), frames));
  j.end_object();
}

// "rule", "element", "offset", "message" of a violation.
void write_violation(JsonWriter& j, const StreamViolation& v) {
  j.begin_object().field("rule", v.rule).field("element", v.element);
  j.field("offset", uint64_t{v.byte_offset}).field("message", v.message).end_object();
}

std::vector<std::string_view> lines_of(const std::string& text) {
  std::vector<std::string_view> out;
  size_t at = 0;
  while (at < text.size()) {
    size_t end = text.find('\n', at);
    if (end == std::string::npos) end = text.size();
    out.emplace_back(text.data() + at, end - at);
    at = end + 1;
  }
  return out;
}

void write_trace(JsonWriter& j, const TraceResult& t) {
  j.key("trace").begin_object();
  j.key("lines").begin_array();
  for (std::string_view line : lines_of(t.text)) j.value(std::string(line));
  j.end_array();
  // Two numbers a line: the element's bits [begin, end), or -1 -1 for a '#' line.
  j.key("spans").begin_array();
  for (const TraceSpan& s : t.spans) {
    if (s.kind == TraceSpan::kMark)
      j.value(-1).value(-1);
    else
      j.value(uint64_t{s.begin_bit}).value(uint64_t{s.end_bit});
  }
  j.end_array();
  j.key("payloads").begin_array();
  for (const TracePayload& p : t.payloads)
    j.begin_array().value(uint64_t{p.offset}).value(uint64_t{p.size}).end_array();
  j.end_array();
  j.field("unparsedLdBuffers", uint64_t{t.unparsed_ld_buffers});
  j.field("ok", t.status.ok());
  if (!t.status.ok()) {
    j.key("error");
    write_violation(j, classify_error(t.status));
  }
  j.end_object();
}

// The lines below the syntax level, grouped by the CABAC block they describe (the byte it
// starts at). The page gets an index of the groups, [[offset, lines], ...], with its data and
// the lines, [[offset, [line, ...]], ...], in a script element it parses on the first
// expansion: on large streams they are many times the syntax.
void write_symbols(JsonWriter& j, const TraceResult& t, std::string& lines_json) {
  const std::vector<std::string_view> lines = lines_of(t.text);
  std::vector<std::pair<size_t, std::vector<std::string_view>>> groups;
  for (size_t i = 0; i < lines.size() && i < t.spans.size(); ++i) {
    if (t.spans[i].kind != TraceSpan::kBlock) continue;
    const size_t at = t.spans[i].begin_bit / 8;
    if (groups.empty() || groups.back().first != at) groups.push_back({at, {}});
    groups.back().second.push_back(lines[i]);
  }
  JsonWriter l;
  l.begin_array();
  j.key("symbols").begin_object().field("ok", t.status.ok());
  if (!t.status.ok()) j.field("error", t.status.message());
  j.key("groups").begin_array();
  for (const auto& [at, group] : groups) {
    j.begin_array().value(uint64_t{at}).value(uint64_t{group.size()}).end_array();
    l.begin_array().value(uint64_t{at}).begin_array();
    for (std::string_view line : group) l.value(std::string(line));
    l.end_array().end_array();
  }
  j.end_array().end_object();
  l.end_array();
  lines_json = l.take();
}

}  // namespace

void write_stream_sections(JsonWriter& j, const ReportInput& in, StreamFacts& facts,
                           std::string& symbols, ReportStats& stats) {
  const std::vector<uint8_t>& bytes = *in.stream;
  // The segments that parse, with their bytes per part.
  StreamState state;
  size_t first_frame = 0;
  j.key("segments").begin_array();
  facts.parse_status = parse_stream(
      bytes.data(), bytes.size(), [&](AnimationSegment& s, size_t index, size_t offset) {
        write_segment(j, s, index, offset, first_frame, state, in.mesh);
        first_frame += s.numberOfFrames - 1;
        facts.parsed_bytes = offset + s.animationSegmentSize;
        state.advance(s);
        facts.segments.push_back(std::move(s));
        return Status();
      });
  j.end_array();

  write_trace(j, trace_stream(bytes.data(), bytes.size(), in.mesh, TraceLevel::kSyntax, in.limits));
  if (in.symbols && in.mesh)
    write_symbols(
        j, trace_stream(bytes.data(), bytes.size(), in.mesh, TraceLevel::kSymbols, in.limits),
        symbols);
  else if (in.symbols)
    stats.notes.push_back("no symbols: decoding the CABAC blocks needs the static mesh");

  const ValidationReport v = validate_stream(bytes.data(), bytes.size(), in.mesh, in.limits);
  j.key("validation").begin_object().field("conforms", v.conforms());
  j.field("meshChecked", v.mesh_checked).field("segments", uint64_t{v.segments});
  j.key("violations").begin_array();
  for (const StreamViolation& x : v.violations) write_violation(j, x);
  j.end_array().end_object();
}

}  // namespace famc::inspect::detail
