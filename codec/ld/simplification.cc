#include "codec/ld/simplification.h"

#include <algorithm>
#include <string>

#include "codec/validate/rules.h"

namespace famc::ld {

std::vector<int32_t> select_patches(const DecimationMesh& mesh) {
  const int32_t nv = mesh.num_vertices();
  std::vector<uint8_t> face_taken(static_cast<size_t>(mesh.num_faces()));
  std::vector<uint8_t> centre_taken(static_cast<size_t>(nv));
  std::vector<uint8_t> queued(static_cast<size_t>(nv));
  for (int32_t f = 0; f < mesh.num_faces(); ++f) face_taken[f] = mesh.face_removed(f) ? 1 : 0;
  for (int32_t v = 0; v < nv; ++v) {
    centre_taken[v] = queued[v] = mesh.vertex_removed(v) ? 1 : 0;
  }

  // The reference marks a vertex when it leaves the queue and may queue it twice; its later
  // visits change nothing, so marking on entry gives the same order with a bounded queue.
  std::vector<int32_t> patches;
  std::vector<int32_t> queue;
  std::vector<int32_t> ring;
  queue.reserve(static_cast<size_t>(nv));
  int32_t seed = 0;
  while (true) {
    while (seed < nv && queued[seed]) ++seed;
    if (seed == nv) break;
    queue.clear();
    queue.push_back(seed);
    queued[seed] = 1;
    for (size_t head = 0; head < queue.size(); ++head) {
      const int32_t v = queue[head];
      const std::vector<int32_t>& faces = mesh.incident_faces(v);
      bool untouched = !centre_taken[v];
      for (size_t i = 0; untouched && i < faces.size(); ++i) untouched = !face_taken[faces[i]];
      const bool fan = mesh.one_ring(v, ring);
      const int32_t degree = mesh.degree(v);
      if (untouched && degree >= 3 && degree <= 6 && fan) {
        centre_taken[v] = 1;
        for (int32_t f : faces) face_taken[f] = 1;
        patches.push_back(v);
      }
      for (int32_t w : ring) {
        if (!queued[w]) {
          queued[w] = 1;
          queue.push_back(w);
        }
      }
    }
  }
  return patches;
}

int32_t choose_mode(const DecimationMesh& mesh, int32_t v, const std::vector<int32_t>& ring) {
  int32_t mode = -1;
  int32_t best = -1;
  auto consider = [&](int32_t candidate, int32_t cost) {
    if (cost >= 0 && (best < 0 || cost < best)) {
      best = cost;
      mode = candidate;
    }
  };
  const int32_t valence = static_cast<int32_t>(ring.size());
  for (int32_t k = 0; k < valence; ++k) consider(k, mesh.collapse_cost(v, ring, k));
  if (valence == 6) {
    consider(kRegularOntoRing1, mesh.regular_cost(v, ring, kRegularOntoRing1));
    consider(kRegularOntoRing0, mesh.regular_cost(v, ring, kRegularOntoRing0));
  }
  return mode;
}

StatusOr<std::vector<SimplificationOp>> run_decimation_pass(DecimationMesh& mesh, PatchOrder order,
                                                            std::vector<VertexContext>* contexts) {
  std::vector<int32_t> patches = select_patches(mesh);
  if (order == PatchOrder::kVertexIndex) std::sort(patches.begin(), patches.end());
  std::vector<SimplificationOp> ops;
  ops.reserve(patches.size());
  std::vector<int32_t> ring;
  for (int32_t v : patches) {
    mesh.one_ring(v, ring);
    const int32_t mode = choose_mode(mesh, v, ring);
    if (mode < 0) continue;
    FAMC_ASSIGN_OR_RETURN(const bool applied, mesh.simplify(v, mode, ring));
    // A failed operation changes nothing; the reference leaves it out of the layer.
    if (!applied) continue;
    ops.push_back({v, mode});
    if (contexts) contexts->push_back({v, ring});
  }
  return ops;
}

StatusOr<std::vector<VertexContext>> replay_operations(DecimationMesh& mesh,
                                                       const std::vector<SimplificationOp>& ops) {
  std::vector<VertexContext> contexts;
  contexts.reserve(ops.size());
  for (const SimplificationOp& op : ops) {
    // Not a check a stream can fail: each vertex is simplified once, in its own layer's pass,
    // and decompose_from_transmitted has checked it is in the connectivity.
    if (op.vertex < 0 || op.vertex >= mesh.num_vertices() || mesh.vertex_removed(op.vertex)) {
      return Status(StatusCode::kInvalidStream,
                    "layered decomposition: vertex " + std::to_string(op.vertex) +
                        " cannot be simplified: it is not in the connectivity (any more)");
    }
    VertexContext context{op.vertex, {}};
    mesh.one_ring(op.vertex, context.from);
    FAMC_ASSIGN_OR_RETURN(const bool applied, mesh.simplify(op.vertex, op.mode, context.from));
    if (!applied) {
      return rule_error(rule::kLdSimplificationInapplicable,
                        "layered decomposition: simplification mode " + std::to_string(op.mode) +
                            " cannot be applied to vertex " + std::to_string(op.vertex) +
                            " (valence " + std::to_string(context.from.size()) + ")");
    }
    contexts.push_back(std::move(context));
  }
  return contexts;
}

}  // namespace famc::ld
