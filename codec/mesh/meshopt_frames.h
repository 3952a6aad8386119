// meshoptimizer as a baseline for animated meshes: the animation as glTF morph targets, one a
// frame, compressed with EXT_meshopt_compression the way gltfpack -cc writes them (Debian's
// libmeshoptimizer), then decoded and put back in the animation's vertex order, for
// rate-distortion comparisons (famc rd).
#pragma once

#include <cstddef>
#include <vector>

#include "codec/mesh/animation.h"
#include "codec/status.h"

namespace famc {

struct MeshoptFramesResult {
  // The morph targets' buffer views as the vertex codec writes them: what the animation adds
  // to the static mesh (as a FAMC stream's bytes leave the static mesh out).
  size_t bytes = 0;
  // The static mesh the targets apply to, coded as gltfpack does (for the record): the index
  // buffer (meshopt_encodeIndexBuffer) and the quantised base positions.
  size_t mesh_bytes = 0;
  double step = 0;            // the position grid's spacing
  std::vector<float> coords;  // decoded, F x V x 3, vertex v = the animation's vertex v
};

// Every frame's positions on one grid of spacing 2 max_error (a little less, for the float
// rounding of the dequantisation) over the animation's bounding box, so that no coordinate is
// further than max_error from its input; the static mesh's positions on the same grid as the
// base (16-bit unsigned, or 32-bit where the grid needs more), and frame f as the target of
// its integer deltas from it: 8-bit where every delta of the frame fits, else 16-bit, else
// 32-bit (glTF holds no 32-bit deltas: a bound on what the codec would make of them),
// padded to 4 components as glTF aligns them. The vertices are first reordered for the vertex
// cache and fetch (meshopt_optimizeVertexCache, meshopt_optimizeVertexFetchRemap), as
// gltfpack does; the targets of one width share a buffer view, in frame order, coded by
// meshopt_encodeVertexBuffer. Positions take no filter (gltfpack filters normals, tangents
// and rotations; the exponential filter keeps a relative, not an absolute, error). The
// streams are decoded again (meshopt_decodeVertexBuffer) to give `coords`.
// kInvalidArgument for an animation without faces, or max_error <= 0.
StatusOr<MeshoptFramesResult> meshopt_frames(const Animation& a, double max_error);

}  // namespace famc
