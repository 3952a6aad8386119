#include "codec/trace/famc_trace.h"

#include <algorithm>

#include "codec/famc_stream.h"
#include "codec/ld/ld_frame_buffer.h"
#include "codec/ld/ld_segment_layers.h"
#include "codec/trace/trace_tsv.h"

namespace famc {

namespace {

// Keeps every line with the offset it sorts by: an element's own, a mark's that of the
// element after it. Buffer lines are collected apart and merged in by offset.
class CollectingTrace : public syntax_rt::TraceSink {
 public:
  void element(size_t offset, std::string_view name, std::string_view value,
               std::string_view comment) override {
    add(offset, {TraceSpan::kBlock, 8 * offset, 8 * offset}, name, value, comment);
  }
  void element_bits(size_t begin_bit, size_t end_bit, std::string_view name, std::string_view value,
                    std::string_view comment) override {
    add(begin_bit / 8, {TraceSpan::kElement, begin_bit, end_bit}, name, value, comment);
  }
  void mark(std::string_view text) override {
    TsvTrace one;
    one.mark(text);
    entries_.push_back({SIZE_MAX, one.take(), {}});
  }
  struct Entry {
    size_t offset;
    std::string text;
    TraceSpan span;
  };
  std::vector<Entry>& entries() { return entries_; }

 private:
  void add(size_t offset, TraceSpan span, std::string_view name, std::string_view value,
           std::string_view comment) {
    TsvTrace one;
    one.element(offset, name, value, comment);
    for (size_t i = pending_marks_; i < entries_.size(); ++i) entries_[i].offset = offset;
    pending_marks_ = entries_.size() + 1;
    entries_.push_back({offset, one.take(), span});
  }
  std::vector<Entry> entries_;
  size_t pending_marks_ = 0;
};

// Passes everything on, and keeps where each element of the current segment starts, for the
// limit checks' messages.
class OffsetTee : public syntax_rt::TraceSink {
 public:
  explicit OffsetTee(syntax_rt::TraceSink& to) : to_(to) {}
  void element(size_t offset, std::string_view name, std::string_view value,
               std::string_view comment) override {
    offsets.emplace(std::string(name), offset);
    to_.element(offset, name, value, comment);
  }
  void element_bits(size_t begin_bit, size_t end_bit, std::string_view name, std::string_view value,
                    std::string_view comment) override {
    offsets.emplace(std::string(name), begin_bit / 8);
    to_.element_bits(begin_bit, end_bit, name, value, comment);
  }
  void mark(std::string_view text) override { to_.mark(text); }
  std::map<std::string, size_t> offsets;

 private:
  syntax_rt::TraceSink& to_;
};

}  // namespace

TraceResult trace_stream(const uint8_t* data, size_t size, const StaticMesh* mesh,
                         TraceLevel level) {
  return trace_stream(data, size, mesh, level, decoder::DecodeLimits());
}

TraceResult trace_stream(const uint8_t* data, size_t size, const StaticMesh* mesh, TraceLevel level,
                         const decoder::DecodeLimits& limits) {
  TraceResult result;
  if (mesh) {
    result.status = decoder::check_stream_limits(size, *mesh, limits);
    if (!result.status.ok()) return result;
  }
  if (level > TraceLevel::kSyntax && !mesh) {
    result.status = Status(
        StatusCode::kInvalidArgument,
        "tracing below the syntax level decodes the CABAC blocks, which needs the static mesh");
    return result;
  }
  CollectingTrace collected, buffers;
  OffsetTee main(collected);
  BlockTracer symbols(buffers, level);
  BlockTracer* block_tracer = level > TraceLevel::kSyntax ? &symbols : nullptr;
  SharedDecomposition previous;
  size_t frames_before = 0;
  std::vector<size_t> buffer_offsets;      // of this segment's LD frame buffers
  std::map<std::string, size_t> payloads;  // of this segment's other payloads
  result.status = parse_stream(
      data, size,
      [&](AnimationSegment& seg, size_t, size_t segment_offset) -> Status {
        if (mesh) {
          FAMC_TRY(decoder::check_segment_limits(
              seg, *mesh, frames_before, limits, [&](const std::string& element) {
                auto it = main.offsets.find(element);
                return it != main.offsets.end() ? it->second : segment_offset;
              }));
          frames_before += seg.numberOfFrames - 1;
        }
        const std::map<std::string, size_t> elements = std::move(main.offsets);
        main.offsets.clear();
        const std::vector<size_t> offsets = std::move(buffer_offsets);
        buffer_offsets.clear();
        const std::map<std::string, size_t> at = std::move(payloads);
        payloads.clear();
        if (block_tracer) {
          FAMC_TRY(trace_segment_blocks(seg, *mesh, at, *block_tracer));
          block_tracer->flush();
        }
        if (seg.transformType < 2) return Status();
        if (!mesh) {
          result.unparsed_ld_buffers += seg.LD.frame.size();
          return Status();
        }
        auto decomposition =
            ld_segment_decomposition(seg.LD, *mesh, previous, [&](const std::string& element) {
              auto it = elements.find(element);
              return it != elements.end() ? it->second : segment_offset;
            });
        if (!decomposition.ok()) return decomposition.status();
        previous = *decomposition;
        const std::vector<size_t> sizes = ld_layer_sizes(**decomposition);
        if (offsets.size() != seg.LD.frame.size())
          return Status(StatusCode::kInvalidStream, "internal: LD frame buffers not located");
        for (size_t j = 0; j < seg.LD.frame.size(); ++j) {
          auto c = parse_ld_frame_buffer(
              seg.LD.frame[j], offsets[j], sizes, seg.LD.numberOfEncodedLayers,
              {seg.isCoordAnimated != 0, seg.isNormalAnimated != 0, seg.isColorAnimated != 0},
              &buffers, block_tracer);
          if (!c.ok()) return c.status();
          if (block_tracer) block_tracer->flush();
        }
        return Status();
      },
      &main,
      [&](const std::string& path, size_t at, size_t bytes) {
        result.payloads.push_back({path, at, bytes});
        if (path == "LD.frame.buffer")
          buffer_offsets.push_back(at);
        else
          payloads[path] = at;
      });
  auto& all = collected.entries();
  for (auto& e : buffers.entries()) all.push_back(std::move(e));
  std::stable_sort(all.begin(), all.end(),
                   [](const CollectingTrace::Entry& a, const CollectingTrace::Entry& b) {
                     return a.offset < b.offset;
                   });
  result.spans.reserve(all.size());
  for (const auto& e : all) {
    result.text += e.text;
    result.spans.push_back(e.span);
  }
  return result;
}

}  // namespace famc
