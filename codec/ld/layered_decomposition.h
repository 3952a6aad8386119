// The layered decomposition (LD) of the FAMC LD modes (transformType 2, 3, 4): the mesh's
// vertices split into spatial layers by repeated patch-based decimation of the static mesh's
// connectivity, each vertex with the neighbours it is predicted from. It is normative: the
// decoder must rebuild it exactly as the reference software does (spec §4.4, ld3dmc/).
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "codec/mesh/static_mesh.h"
#include "codec/status.h"

namespace famc {

inline constexpr int kMaxDecomposedLayers = 16;

struct LDLayer {
  std::vector<int32_t> vertices;           // coding order
  std::vector<std::vector<int32_t>> from;  // per vertex, the vertices it is predicted from
  std::vector<Face> faces;                 // connectivity of the level of detail of layers 0..l
};

struct LayeredDecomposition {
  std::vector<int32_t> vertexLayer;  // per vertex, its layer, -1 if in none
  std::vector<LDLayer> layers;       // layers[0] = base layer
};

// LD_auto = 0: derived from the connectivity alone, with L layers (1..16).
// Vertices above the largest index the faces use belong to no layer (the reference sizes its
// connectivity by that index); unused vertices below it go last in the base layer.
StatusOr<LayeredDecomposition> decompose_from_connectivity(const StaticMesh& mesh, int L);

// LD_auto = 1, decoder side: `vertexLayer` holds the decoded layer id of every vertex
// (FAMCVertexInfoDecoder: mesh.num_vertices() ids in 0..L-1); `modesPerLayer` has L entries,
// entry l (l >= 1) the decoded simplification modes of layer l's vertices in increasing vertex
// index (FAMCSimplificationModeDecoder; cabac::decode_simplification_modes gives exactly this),
// entry 0 empty. The operations are replayed layer L-1 first, each layer's vertices in increasing
// index; layer 0 is the traversal of what remains (so its size is that of the decomposition, not
// the number of ids 0 when some vertices lie above the largest index the faces use).
StatusOr<LayeredDecomposition> decompose_from_transmitted(
    const StaticMesh& mesh, int L, const std::vector<int32_t>& vertexLayer,
    const std::vector<std::vector<int32_t>>& modesPerLayer);

// LD_auto = 1, encoder side: what the reference encoder transmits (each pass removes its patch
// centres in increasing vertex index), in the form decompose_from_transmitted takes; vertices
// outside every decimated layer get id 0.
struct TransmittedDecomposition {
  std::vector<int32_t> vertexLayer;
  std::vector<std::vector<int32_t>> modesPerLayer;
};
StatusOr<TransmittedDecomposition> derive_transmitted_decomposition(const StaticMesh& mesh, int L);

// LD_auto = 1, encoder side, patches of the encoder's choosing: each pass ranks the valid patch
// centres (3..6 faces in one fan) by `cost(v, ring)` (ties by index), keeps the cheapest
// `eligible` fraction of them, takes each of those in turn unless it shares a face with one
// taken before, and removes them in increasing index (the order the decoder replays), each
// by its first allowed collapse (the shortest mode code). `ring` is v's current 1-ring, the
// vertices it will be predicted from. Fewer vertices removed cost fewer runs in the
// transmitted layer ids.
using PatchCost = std::function<double(int32_t v, const std::vector<int32_t>& ring)>;
StatusOr<TransmittedDecomposition> choose_transmitted_decomposition(const StaticMesh& mesh, int L,
                                                                    const PatchCost& cost,
                                                                    double eligible = 1);

}  // namespace famc
