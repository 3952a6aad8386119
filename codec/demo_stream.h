// A small two-segment FAMC stream built with the generated writer and the project's own
// entropy coders, for the quick start and the writer's golden test. It exercises most of
// the syntax: a DCT segment with animated normals, per-normal predictors, two clusters with
// animation weights and two quality layers, then an LD segment with two spatial layers whose
// decomposition is transmitted, I/P/B frames. Its static mesh is make_demo_mesh(). The
// residuals are pseudo-random: the stream is valid to the last bin, the animation it decodes
// to is not meant to look like anything.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "codec/famc_stream.h"
#include "codec/mesh/static_mesh.h"

namespace famc {

StaticMesh make_demo_mesh();
StatusOr<Stream> make_demo_stream();
StatusOr<std::vector<uint8_t>> write_demo_stream();

// Broken variants of the demo stream, each breaking one rule, for the validator's regression
// suite: the stream, the static mesh to check it with, and the rule and element it breaks.
struct InvalidDemoStream {
  std::string name;
  std::vector<uint8_t> bytes;
  bool mesh_without_normals = false;  // check against the demo mesh with its normals removed
  std::string rule, element;
  size_t byte_offset = 0;
};
StatusOr<std::vector<InvalidDemoStream>> make_invalid_demo_streams();

}  // namespace famc
