#include "codec/ld/base_traversal.h"

#include "codec/coverage/coverage.h"

namespace famc::ld {

std::vector<VertexContext> traverse_base_layer(const DecimationMesh& mesh) {
  const int32_t nv = mesh.num_vertices();
  const int32_t nf = mesh.num_faces();
  std::vector<uint8_t> face_queued(static_cast<size_t>(nf));
  std::vector<uint8_t> vertex_taken(static_cast<size_t>(nv));
  for (int32_t f = 0; f < nf; ++f) face_queued[f] = mesh.face_removed(f) ? 1 : 0;
  for (int32_t v = 0; v < nv; ++v) vertex_taken[v] = mesh.vertex_removed(v) ? 1 : 0;

  std::vector<int32_t> order;
  order.reserve(static_cast<size_t>(nv));
  // As for the patches, marking a face when it is queued (the reference marks it when it leaves
  // the queue) visits the faces in the same order.
  std::vector<int32_t> queue;
  std::vector<int32_t> neighbours;
  queue.reserve(static_cast<size_t>(nf));
  int32_t seed = 0;
  while (true) {
    while (seed < nf && face_queued[seed]) ++seed;
    if (seed == nf) break;
    queue.clear();
    queue.push_back(seed);
    face_queued[seed] = 1;
    for (size_t head = 0; head < queue.size(); ++head) {
      const int32_t f = queue[head];
      mesh.edge_neighbours(f, neighbours);
      for (int32_t g : neighbours) {
        if (!face_queued[g]) {
          face_queued[g] = 1;
          queue.push_back(g);
        }
      }
      for (int32_t v : mesh.face(f)) {
        if (!vertex_taken[v]) {
          vertex_taken[v] = 1;
          order.push_back(v);
        }
      }
    }
  }
  for (int32_t v = 0; v < nv; ++v) {
    if (vertex_taken[v]) continue;
    FAMC_COVER(kLdUnusedVertex);
    order.push_back(v);
  }

  std::vector<VertexContext> contexts(order.size());
  std::vector<uint8_t> coded(static_cast<size_t>(nv));
  std::vector<int32_t> ring;
  for (size_t k = 0; k < order.size(); ++k) {
    const int32_t v = order[k];
    contexts[k].vertex = v;
    mesh.one_ring(v, ring);
    for (int32_t w : ring) {
      if (coded[w]) contexts[k].from.push_back(w);
    }
    coded[v] = 1;
  }
  return contexts;
}

}  // namespace famc::ld
