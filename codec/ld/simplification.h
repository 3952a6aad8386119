// One decimation pass of the layered decomposition: independent patches (a vertex with its
// incident faces) are chosen by a traversal of the mesh, and each patch centre is removed by the
// cheapest simplification mode. The removed vertices form one layer.
#pragma once

#include <cstdint>
#include <vector>

#include "codec/ld/connectivity.h"
#include "codec/status.h"

namespace famc::ld {

struct SimplificationOp {
  int32_t vertex = -1;
  int32_t mode = -1;
};

// A coded vertex and the vertices it is predicted from.
struct VertexContext {
  int32_t vertex = -1;
  std::vector<int32_t> from;
};

// The patch centres of one pass, in traversal order: BFS over the vertices (seed = smallest
// unvisited vertex, neighbours in 1-ring order); a vertex is a centre when it and its faces are
// untouched by earlier patches, it has 3..6 faces and they make one fan.
std::vector<int32_t> select_patches(const DecimationMesh& mesh);

// The cheapest mode for removing v now (first minimum over modes 0..valence-1, then 6 and 7 for
// valence 6), -1 when there is none.
// `ring` is mesh.one_ring(v).
int32_t choose_mode(const DecimationMesh& mesh, int32_t v, const std::vector<int32_t>& ring);

enum class PatchOrder {
  kTraversal,    // LD_auto = 0 (SimplificationOperationsFactory::produce)
  kVertexIndex,  // LD_auto = 1 (produceOrderedByVertexIndex), the order the decoder rebuilds
};

// Selects the patches, then removes each centre in `order` with the mode chosen at that moment
// (a neighbour's collapse changes the degrees it is priced on). Returns the applied operations;
// with `contexts`, also each removed vertex with its 1-ring just before its removal, in removal
// order.
StatusOr<std::vector<SimplificationOp>> run_decimation_pass(DecimationMesh& mesh, PatchOrder order,
                                                            std::vector<VertexContext>* contexts);

// Applies given operations in order (the decoder side of LD_auto = 1); an operation that cannot
// be applied is an invalid stream. Returns each removed vertex with its 1-ring before removal.
StatusOr<std::vector<VertexContext>> replay_operations(DecimationMesh& mesh,
                                                       const std::vector<SimplificationOp>& ops);

}  // namespace famc::ld
