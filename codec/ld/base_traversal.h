// The base layer (layer 0) of the layered decomposition: the vertices left after the decimation
// passes, in the order of a face traversal of what remains (TraversalDecomposer).
#pragma once

#include <vector>

#include "codec/ld/connectivity.h"
#include "codec/ld/simplification.h"

namespace famc::ld {

// BFS over the faces (seed = smallest unvisited face; neighbours = faces sharing exactly two
// vertices, in increasing index); a face's new vertices are appended in face order when it is
// visited; the vertices no face reached follow in increasing index. Each vertex is predicted from
// the entries of its 1-ring that come before it.
std::vector<VertexContext> traverse_base_layer(const DecimationMesh& mesh);

}  // namespace famc::ld
