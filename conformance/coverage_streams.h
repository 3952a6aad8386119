// The hand-built streams of the coverage suite (streams/coverage): the cases an encoder has no
// reason to write (bounds of every field, empty units, init values 0 and 127, 31 bit-planes,
// static coordinates, spliced segments, B frames with one reference twice, ...), made with
// the generated writer and the project's CABAC encoders. Their residuals are pseudo-random:
// each stream is valid to the last bin and decodes to a defined animation that is not meant
// to look like anything. The encoder-made part of the suite comes from
// conformance/suites/make_famc_coverage_suite.py.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "codec/mesh/static_mesh.h"
#include "codec/status.h"

namespace famc::conformance {

struct MadeStream {
  std::string name;     // file stem
  std::string purpose;  // one line: what it is in the suite for
  std::vector<uint8_t> bytes;
  StaticMesh mesh;
};

// Every hand-built stream, each checked with validate_stream against its mesh.
StatusOr<std::vector<MadeStream>> make_coverage_streams();

}  // namespace famc::conformance
