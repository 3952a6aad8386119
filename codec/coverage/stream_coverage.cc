#include "codec/coverage/stream_coverage.h"

#include "codec/coverage/coverage.h"
#include "codec/coverage/syntax_coverage.h"
#include "codec/decoder/decoded_output.h"
#include "codec/decoder/decoder.h"
#include "codec/famc_stream.h"

namespace famc::coverage {

StreamCoverage measure_stream(const uint8_t* data, size_t size, const StaticMesh* mesh,
                              const decoder::DecodeOptions& options) {
  StreamCoverage out;
  Recorder recorder;
  {
    Scope scope(&recorder);
    if (mesh) {
      // The decoder marks the syntax of every segment it parses, then its decoding.
      decoder::NullSink sink;
      auto r = decoder::decode_stream(data, size, *mesh, options, sink);
      out.decoded = true;
      if (!r.ok()) out.status = r.status();
    } else {
      StreamState state;
      out.status = parse_stream(data, size, [&](AnimationSegment& seg, size_t, size_t) {
        cover_segment(seg, state);
        return Status();
      });
    }
  }
  out.reached = recorder.reached();
  return out;
}

}  // namespace famc::coverage
