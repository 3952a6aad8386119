// The whole decoder on hostile streams against the demo's static mesh
// (streams/syntax/demo.static.wrl): decode_stream, then the symbol-level trace, which decodes
// every CABAC block and LD frame buffer on its own path.
#include <cstddef>
#include <cstdint>

#include "codec/decoder/decoder.h"
#include "codec/trace/famc_trace.h"
#include "tests/fuzz/fuzz_util.h"

#ifndef FAMC_FUZZ_MESH
#define FAMC_FUZZ_MESH FAMC_SOURCE_DIR "/streams/syntax/demo.static.wrl"
#endif

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const famc::StaticMesh& mesh = famc::fuzz::load_mesh(FAMC_FUZZ_MESH);
  famc::decoder::DecodeOptions opt;
  opt.threads = 1;
  opt.limits = famc::fuzz::fuzz_limits();
  opt.lenient = size > 0 && (data[size - 1] & 1);  // both modes, from the input itself
  famc::decoder::AnimationCollector frames;
  auto report = famc::decoder::decode_stream(data, size, mesh, opt, frames);
  (void)report;
  famc::TraceResult t =
      famc::trace_stream(data, size, &mesh, famc::TraceLevel::kSymbols, opt.limits);
  (void)t;
  return 0;
}
