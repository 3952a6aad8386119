// A small two-segment FAMC stream built with the generated writer and the project's own
// entropy coders, for the quick start and the writer's golden test. It exercises most of
// the syntax: a DCT segment with animated normals, per-normal predictors, two clusters with
// animation weights and two quality layers, then an LD segment with two spatial layers whose
// decomposition is transmitted, I/P/B frames. Its static mesh is make_demo_mesh(). The
// residuals are pseudo-random: the stream is valid to the last bin, the animation it decodes
// to is not meant to look like anything.
#pragma once

#include <cstdint>
#include <vector>

#include "codec/famc_stream.h"
#include "codec/mesh/static_mesh.h"

namespace famc {

StaticMesh make_demo_mesh();
StatusOr<Stream> make_demo_stream();
StatusOr<std::vector<uint8_t>> write_demo_stream();

}  // namespace famc
