// The order of the coordinate residual vectors (IndexedFaceSet::ComputeVerticesTraversal of
// the reference): a breadth-first walk inside each cluster of the partition, started from
// each unvisited vertex in index order, over the directed face adjacency.
#pragma once

#include <cstdint>
#include <vector>

#include "codec/mesh/static_mesh.h"

namespace famc::decoder {

// Entry pos is the vertex of residual vector pos. A face (a, b, c) makes b a neighbour of
// a, c of b and a of c (and nothing else: the lists are directed), each list keeping its
// first-insertion order without repeats. A vertex counts as visited when it is queued.
// `labels` holds the cluster of every vertex; faces must index vertices below labels.size().
std::vector<int32_t> vertex_traversal(const std::vector<Face>& faces,
                                      const std::vector<int32_t>& labels);

}  // namespace famc::decoder
