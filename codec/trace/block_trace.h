// Trace lines below the syntax level: what the CABAC blocks decode to. Levels:
//   symbols  the CABAC-coded syntax elements and per-block counts (partition runs, level
//            parameters, significant and negative counts, predicted vectors, ...);
//   values   every decoded value as well;
//   bins     every bin as well, with the context it used and the engine state before it.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "codec/entropy/cabac_decoder.h"
#include "codec/famc_stream.h"
#include "codec/mesh/static_mesh.h"

namespace famc {

enum class TraceLevel { kSyntax, kSymbols, kValues, kBins };

// Emits a block's lines at the block's first byte (so that they follow its size line) and,
// at the bins level, one line per bin at the byte the bin's first bit lies in.
class BlockTracer : public cabac::BinObserver {
 public:
  BlockTracer(TraceSink& sink, TraceLevel level) : sink_(sink), level_(level) {}

  // Starts a block; the bins of the previous one go out after its symbols.
  void begin(const std::string& block, size_t offset);
  void flush();
  void symbol(const std::string& name, const std::string& value);
  template <class T>
  void values(const std::string& name, const std::vector<T>& v) {
    if (level_ < TraceLevel::kValues) return;
    std::string text;
    for (size_t i = 0; i < v.size(); ++i) {
      if (i) text += ' ';
      text += std::to_string(v[i]);
    }
    symbol(name, text);
  }
  TraceLevel level() const { return level_; }
  size_t offset() const { return offset_; }  // of the current block's first byte
  // The observer to give the block decoders (null below the bins level).
  cabac::BinObserver* observer() { return level_ >= TraceLevel::kBins ? this : nullptr; }

  void on_bin(cabac::BinKind kind, const cabac::Context* ctx, cabac::Context before, uint32_t range,
              uint32_t offset, size_t bits, int bin) override;
  void name_context(const cabac::Context* ctx, const char* name, int index) override;

 private:
  TraceSink& sink_;
  TraceLevel level_;
  std::string block_;
  size_t offset_ = 0;
  size_t bins_ = 0;
  std::map<const cabac::Context*, std::string> names_;
  struct Bin {
    size_t offset;
    std::string value, comment;
  };
  std::vector<Bin> pending_bins_;
};

// Decodes every length-prefixed CABAC block of a segment and reports it. `payloads` maps
// element paths ("partition.bytes") to stream offsets. The static mesh gives the counts.
Status trace_segment_blocks(const AnimationSegment& seg, const StaticMesh& mesh,
                            const std::map<std::string, size_t>& payloads, BlockTracer& tracer);

}  // namespace famc
