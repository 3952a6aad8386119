// A small two-segment FAMC stream built with the generated writer, for the quick start
// and the writer's golden test. It exercises most of the syntax: a DCT segment with
// animated normals, per-normal predictors and two quality layers, then an LD segment
// whose decomposition is transmitted. Until the entropy coder lands, its CABAC payloads
// are placeholder bytes: the stream is valid at the syntax level, not decodable.
#pragma once

#include <cstdint>
#include <vector>

#include "codec/famc_stream.h"

namespace famc {

Stream make_demo_stream();
StatusOr<std::vector<uint8_t>> write_demo_stream();

}  // namespace famc
