// The syntax layer on hostile bytes: the generated reader through parse_stream, with a trace
// sink that formats every element, then the canonical trace (no mesh, so LD buffers stay
// opaque) and the mesh-less validator.
#include <cstddef>
#include <cstdint>
#include <string>

#include "codec/famc_stream.h"
#include "codec/trace/famc_trace.h"
#include "codec/validate/validator.h"

namespace {

// Touches every string the reader hands over, so that a dangling view shows up under ASan.
class CountingSink : public famc::TraceSink {
 public:
  void element(size_t byte_offset, std::string_view name, std::string_view value,
               std::string_view comment) override {
    bytes += byte_offset + name.size() + value.size() + comment.size();
  }
  void mark(std::string_view text) override { bytes += text.size(); }
  size_t bytes = 0;
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  CountingSink sink;
  auto stream = famc::read_stream(data, size, &sink);
  if (stream.ok()) {
    // What parsed must write back to the same bytes.
    std::vector<uint8_t> again;
    if (famc::write_stream(*stream, again).ok() &&
        (again.size() != size || !std::equal(again.begin(), again.end(), data)))
      __builtin_trap();
  }
  famc::TraceResult t = famc::trace_stream(data, size, nullptr, famc::TraceLevel::kSyntax);
  famc::ValidationReport r = famc::validate_stream(data, size, nullptr);
  (void)t;
  (void)r;
  return 0;
}
