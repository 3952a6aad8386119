// Synthetic animated meshes for the encoder's regression suite (streams/encoded), its tests
// and its speed benchmarks: small (under a hundred vertices) unless a size is asked for,
// deterministic (the connectivity is built from integers, the motion is a closed-form
// function of the frame index, computed in double and rounded to float once) and covering
// what the encoder must handle: closed and open surfaces, global motion, skinning-like
// bending, twisting, and optionally animated normals (one per vertex, from the deforming
// surface) and animated colours (one per vertex).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "codec/mesh/animation.h"
#include "codec/status.h"

namespace famc {

struct SyntheticShape {
  const char* name;
  const char* description;
  bool closed;  // no boundary edge
};

// blob, flag, tube, twist; then cloth, waves, jelly, noise, which deform without any skeleton
// (for the residual coding's benchmarks).
const std::vector<SyntheticShape>& synthetic_shapes();

// The largest --vertices, and the most coordinate values (vertex-frames x 3) an animation
// may hold (1 GiB of floats).
inline constexpr size_t kMaxSyntheticVertices = 4000000;
inline constexpr size_t kMaxSyntheticValues = size_t{1} << 28;

struct SyntheticOptions {
  size_t frames = 12;  // F >= 2 keys
  // About this many vertices: the shape's grid refined alike in both directions (0: the
  // small default of synthetic_shapes()).
  size_t vertices = 0;
  bool normals = false;  // animated vertex normals (area-weighted face normals, unit length)
  bool colors = false;   // animated vertex colours in [0, 1]
};

// kInvalidArgument for an unknown shape or fewer than 2 frames. The keys are uniform and
// the duration F seconds (one frame a second, as the reference's conversions).
StatusOr<Animation> synthetic_animation(const std::string& shape, const SyntheticOptions& options);

// Edges used by exactly one face (an edge is an unordered vertex pair).
size_t boundary_edge_count(const std::vector<Face>& faces);

}  // namespace famc
