#include "codec/decoder/decoder.h"

#include "codec/mesh/animation_io.h"

#include <memory>
#include <optional>
#include <string>
#include <utility>

#include "codec/coverage/coverage.h"
#include "codec/coverage/syntax_coverage.h"
#include "codec/decoder/parallel.h"
#include "codec/famc_stream.h"
#include "codec/ld/ld_reconstruction.h"
#include "codec/mesh/mesh_io.h"

namespace famc::decoder {

namespace {

// Records the byte offset of every element of the segment being parsed.
class OffsetRecorder : public syntax_rt::TraceSink {
 public:
  void element(size_t byte_offset, std::string_view name, std::string_view,
               std::string_view) override {
    current_.emplace(std::string(name), byte_offset);
  }
  void mark(std::string_view) override {}
  ElementOffsets take() { return std::exchange(current_, {}); }

 private:
  ElementOffsets current_;
};

struct ParsedSegment {
  syntax::AnimationSegment segment;
  size_t byte_offset = 0;
  ElementOffsets offsets;
  std::vector<size_t> ld_buffer_offsets;
};

void cover_stream(const std::vector<ParsedSegment>& parsed) {
  if (parsed.size() == 1)
    FAMC_COVER(kStreamOneSegment);
  else
    FAMC_COVER(kStreamSeveralSegments);
  for (size_t s = 1; s < parsed.size(); ++s) {
    const syntax::AnimationSegment& a = parsed[s - 1].segment;
    const syntax::AnimationSegment& b = parsed[s].segment;
    if (a.transformType != b.transformType) FAMC_COVER(kStreamTransformChange);
    if (a.numberOfFrames != b.numberOfFrames) FAMC_COVER(kStreamFramesDiffer);
    // Reuse across another transform: the last LD segment is not the one just before.
    if (b.transformType >= 2 && !b.LD.newLayeredDecompositionNeeded && a.transformType < 2)
      FAMC_COVER(kLdReusedAcross);
  }
}

Status run(const uint8_t* data, size_t size, const StaticMesh& mesh, const DecodeOptions& options,
           FrameSink& sink, DecodeReport& report) {
  FAMC_TRY(validate_static_mesh(mesh));  // faces inside the vertex list, finite values
  FAMC_TRY(check_stream_limits(size, mesh, options.limits));
  OffsetRecorder recorder;
  std::vector<ParsedSegment> parsed;
  std::vector<size_t> buffers;
  StreamState coverage_state;
  FAMC_TRY(parse_stream(
      data, size,
      [&](syntax::AnimationSegment& seg, size_t, size_t offset) {
        if (coverage::enabled()) coverage::cover_segment(seg, coverage_state);
        parsed.push_back({std::move(seg), offset, recorder.take(), std::exchange(buffers, {})});
        return Status();
      },
      &recorder,
      [&](const std::string& path, size_t at, size_t) {
        if (path == "LD.frame.buffer") buffers.push_back(at);
      }));
  StreamLayout layout;
  layout.segments = parsed.size();
  layout.vertices = mesh.num_vertices();
  layout.normals = mesh.num_normals();
  layout.colors = mesh.num_colors();
  for (const ParsedSegment& p : parsed) {
    // Before the sink sizes its output from the layout.
    FAMC_TRY(check_segment_limits(p.segment, mesh, layout.frames, options.limits,
                                  [&](const std::string& element) {
                                    auto it = p.offsets.find(element);
                                    return it != p.offsets.end() ? it->second : p.byte_offset;
                                  }));
    if (options.temporal_layers >= 0 && p.segment.transformType == 2) {
      for (int l : ld_temporal_levels(p.segment.LD)) layout.frames += l < options.temporal_layers;
      layout.normals_animated = layout.normals_animated || p.segment.isNormalAnimated;
      layout.colors_animated = layout.colors_animated || p.segment.isColorAnimated;
      continue;
    }
    layout.frames += p.segment.numberOfFrames - 1;
    layout.normals_animated = layout.normals_animated || p.segment.isNormalAnimated;
    layout.colors_animated = layout.colors_animated || p.segment.isColorAnimated;
  }
  FAMC_TRY(sink.begin(layout));
  if (coverage::enabled()) cover_stream(parsed);
  size_t first_frame = 0;
  SharedDecomposition decomposition;  // LD segments may keep the previous one
  // options.overlap_sink: the segment the sink has, its call's result, and the thread it runs
  // on, one for the whole stream (its memory reused from segment to segment). Declared last:
  // on an early return its destructor waits for the call before what the call uses goes.
  std::unique_ptr<DecodedSegment> in_sink;
  Status sink_status;
  std::optional<SerialWorker> sink_thread;
  auto sink_done = [&] {
    if (sink_thread) sink_thread->wait();
    return std::exchange(sink_status, Status());
  };
  for (size_t s = 0; s < parsed.size(); ++s) {
    Diagnostics diag(options.lenient, s);
    SegmentInput in{&parsed[s].segment,    s,
                    parsed[s].byte_offset, first_frame,
                    &parsed[s].offsets,    &parsed[s].ld_buffer_offsets,
                    &decomposition};
    FAMC_ASSIGN_OR_RETURN(DecodedSegment decoded, decode_segment(in, mesh, options, diag));
    for (Violation& v : diag.take()) report.violations.push_back(std::move(v));
    // The compressed segment is not needed any more.
    parsed[s].segment = syntax::AnimationSegment();
    first_frame += static_cast<size_t>(decoded.frames);
    ++report.segments;
    report.frames += static_cast<size_t>(decoded.frames);
    if (!options.overlap_sink || s + 1 == parsed.size()) {
      FAMC_TRY(sink_done());
      FAMC_TRY(sink.take_segment(std::move(decoded)));
      continue;
    }
    FAMC_TRY(sink_done());
    in_sink = std::make_unique<DecodedSegment>(std::move(decoded));
    if (!sink_thread) sink_thread.emplace();
    sink_thread->submit([&sink, &sink_status, seg = in_sink.get(), recorder = coverage::active()] {
      coverage::Scope scope(recorder);
      sink_status = sink.segment(*seg);
      return true;
    });
  }
  FAMC_TRY(sink_done());
  return sink.finish();
}

}  // namespace

StatusOr<DecodeReport> decode_stream(const uint8_t* data, size_t size, const StaticMesh& mesh,
                                     const DecodeOptions& options, FrameSink& sink) {
  DecodeReport report;
  Status st = run(data, size, mesh, options, sink, report);
  if (!st.ok()) {
    sink.abort();
    return st;
  }
  return report;
}

Status AnimationCollector::begin(const StreamLayout& l) {
  layout = l;
  coords.clear();
  normals.clear();
  colors.clear();
  coords.reserve(l.frames * l.vertices * 3);
  return Status();
}

Status AnimationCollector::take_segment(DecodedSegment&& seg) {
  if (!coords.empty() || static_cast<size_t>(seg.frames) != layout.frames) return segment(seg);
  // The coordinates taken; the rest filled as segment() does.
  std::vector<float> taken = std::move(seg.coords);  // leaves seg.coords empty
  FAMC_TRY(segment(seg));
  coords = std::move(taken);
  return Status();
}

Status AnimationCollector::segment(const DecodedSegment& seg) {
  coords.insert(coords.end(), seg.coords.begin(), seg.coords.end());
  auto fill = [&](std::vector<float>& dst, const std::vector<float>& values,
                  const std::vector<Vec3f>* rest, size_t count) {
    if (!values.empty()) {
      dst.insert(dst.end(), values.begin(), values.end());
      return;
    }
    for (int f = 0; f < seg.frames; ++f)
      for (size_t i = 0; i < count; ++i)
        for (int c = 0; c < 3; ++c) dst.push_back(rest ? (*rest)[i][c] : 0.0f);
  };
  if (layout.normals_animated)
    fill(normals, seg.normal_values, mesh ? &mesh->normals : nullptr, seg.normals);
  if (layout.colors_animated)
    fill(colors, seg.color_values, mesh ? &mesh->colors : nullptr, seg.colors);
  return Status();
}

Animation AnimationCollector::take_animation(const StaticMesh& m) {
  Animation a;
  a.mesh = m;
  a.frames = layout.frames;
  a.coords = std::move(coords);
  a.normals = std::move(normals);
  a.colors = std::move(colors);
  a.keys = uniform_keys(a.frames);
  a.duration = static_cast<double>(a.frames);
  return a;
}

}  // namespace famc::decoder
