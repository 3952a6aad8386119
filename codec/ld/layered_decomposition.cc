#include "codec/ld/layered_decomposition.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "codec/coverage/coverage.h"
#include "codec/ld/base_traversal.h"
#include "codec/ld/connectivity.h"
#include "codec/ld/simplification.h"
#include "codec/validate/rules.h"

namespace famc {
namespace {

using ld::DecimationMesh;
using ld::VertexContext;

// The checks of the arguments below are not checks a stream can fail: the table bounds the
// layer count (1..16), the side-information decoders give one id per vertex below L and one mode
// list per layer, each as long as its layer. What a stream can break is tagged with its rule.
Status check_layer_count(int L) {
  if (L < 1 || L > kMaxDecomposedLayers) {
    return Status(StatusCode::kInvalidStream, "layered decomposition: numberOfDecomposedLayers " +
                                                  std::to_string(L) + " is out of range [1, " +
                                                  std::to_string(kMaxDecomposedLayers) + "]");
  }
  return Status::ok_status();
}

// The number of vertices the reference's connectivity has: one more than the largest index the
// faces use (1 without faces).
StatusOr<int32_t> connectivity_size(const StaticMesh& mesh) {
  const int64_t nv = static_cast<int64_t>(mesh.num_vertices());
  if (nv == 0) {
    return Status(StatusCode::kInvalidArgument, "layered decomposition: the mesh has no vertices");
  }
  if (nv > INT32_MAX) {
    return Status(StatusCode::kUnsupported, "layered decomposition: too many vertices");
  }
  int32_t max_index = 0;
  for (size_t f = 0; f < mesh.faces.size(); ++f) {
    for (int32_t v : mesh.faces[f]) {
      if (v < 0 || v >= nv) {
        return Status(StatusCode::kInvalidArgument,
                      "layered decomposition: face " + std::to_string(f) + " names vertex " +
                          std::to_string(v) + ", outside [0, " + std::to_string(nv) + ")");
      }
      max_index = std::max(max_index, v);
    }
  }
  return max_index + 1;
}

// Runs the L-1 passes (pass k gives layer L-1-k), then the base traversal.
template <class Pass>
StatusOr<LayeredDecomposition> build(const StaticMesh& mesh, int L, int32_t conn_size,
                                     Pass&& pass) {
  DecimationMesh dm(mesh.faces, conn_size);
  if (static_cast<size_t>(conn_size) < mesh.num_vertices()) FAMC_COVER(kLdVertexPastFaces);
  LayeredDecomposition out;
  out.vertexLayer.assign(mesh.num_vertices(), -1);
  out.layers.resize(static_cast<size_t>(L));
  auto store = [&](int layer, std::vector<VertexContext>&& contexts) {
    LDLayer& dst = out.layers[layer];
    dst.vertices.reserve(contexts.size());
    dst.from.reserve(contexts.size());
    for (VertexContext& c : contexts) {
      out.vertexLayer[c.vertex] = layer;
      dst.vertices.push_back(c.vertex);
      dst.from.push_back(std::move(c.from));
    }
  };
  for (int k = 0; k + 1 < L; ++k) {
    const int layer = L - 1 - k;
    out.layers[layer].faces = dm.live_faces();
    FAMC_ASSIGN_OR_RETURN(std::vector<VertexContext> contexts, pass(k, dm));
    // Decoded coarse to fine: the last vertex removed is the first one restored.
    std::reverse(contexts.begin(), contexts.end());
    store(layer, std::move(contexts));
  }
  out.layers[0].faces = dm.live_faces();
  store(0, ld::traverse_base_layer(dm));
  return out;
}

}  // namespace

StatusOr<LayeredDecomposition> decompose_from_connectivity(const StaticMesh& mesh, int L) {
  FAMC_TRY(check_layer_count(L));
  FAMC_ASSIGN_OR_RETURN(const int32_t conn_size, connectivity_size(mesh));
  // The reference chooses the operations on one copy of the connectivity and replays them on
  // another; a failed operation changes nothing, so recording the 1-rings while choosing is the
  // same.
  return build(
      mesh, L, conn_size, [](int, DecimationMesh& dm) -> StatusOr<std::vector<VertexContext>> {
        std::vector<VertexContext> contexts;
        FAMC_TRY(ld::run_decimation_pass(dm, ld::PatchOrder::kTraversal, &contexts).status());
        return contexts;
      });
}

StatusOr<LayeredDecomposition> decompose_from_transmitted(
    const StaticMesh& mesh, int L, const std::vector<int32_t>& vertexLayer,
    const std::vector<std::vector<int32_t>>& modesPerLayer) {
  FAMC_TRY(check_layer_count(L));
  FAMC_ASSIGN_OR_RETURN(const int32_t conn_size, connectivity_size(mesh));
  if (vertexLayer.size() != mesh.num_vertices()) {
    return Status(StatusCode::kInvalidStream,
                  "layered decomposition: " + std::to_string(vertexLayer.size()) +
                      " vertex layer ids for " + std::to_string(mesh.num_vertices()) + " vertices");
  }
  if (modesPerLayer.size() != static_cast<size_t>(L)) {
    return Status(StatusCode::kInvalidStream,
                  "layered decomposition: " + std::to_string(modesPerLayer.size()) +
                      " simplification mode lists for " + std::to_string(L) + " layers");
  }
  // Pass k removes layer L-1-k, its vertices in increasing index.
  std::vector<std::vector<ld::SimplificationOp>> ops(static_cast<size_t>(L - 1));
  for (size_t v = 0; v < vertexLayer.size(); ++v) {
    const int32_t layer = vertexLayer[v];
    if (layer < 0 || layer >= L) {
      return Status(StatusCode::kInvalidStream,
                    "layered decomposition: vertex " + std::to_string(v) + " has layer id " +
                        std::to_string(layer) + ", outside [0, " + std::to_string(L - 1) + "]");
    }
    if (layer == 0) continue;
    if (static_cast<int64_t>(v) >= conn_size) {
      return rule_error(rule::kLdUnconnectedVertex,
                        "layered decomposition: vertex " + std::to_string(v) + " has layer id " +
                            std::to_string(layer) + " but no face uses it or a higher vertex");
    }
    ops[static_cast<size_t>(L - 1 - layer)].push_back({static_cast<int32_t>(v), -1});
  }
  for (int layer = 0; layer < L; ++layer) {
    const std::vector<int32_t>& modes = modesPerLayer[static_cast<size_t>(layer)];
    const size_t expected = layer == 0 ? 0 : ops[static_cast<size_t>(L - 1 - layer)].size();
    if (modes.size() != expected) {
      return Status(StatusCode::kInvalidStream,
                    "layered decomposition: layer " + std::to_string(layer) + " has " +
                        std::to_string(expected) + " simplified vertices but " +
                        std::to_string(modes.size()) + " simplification modes");
    }
    for (size_t i = 0; i < modes.size(); ++i) {
      ops[static_cast<size_t>(L - 1 - layer)][i].mode = modes[i];
    }
  }
  return build(mesh, L, conn_size, [&ops](int k, DecimationMesh& dm) {
    return ld::replay_operations(dm, ops[static_cast<size_t>(k)]);
  });
}

namespace {

// What both ways of making a transmitted decomposition start from: the arguments checked, the
// connectivity to decimate, and every vertex in the base layer with no modes yet.
struct TransmittedStart {
  DecimationMesh dm;
  TransmittedDecomposition out;
};
StatusOr<TransmittedStart> start_transmitted(const StaticMesh& mesh, int L) {
  FAMC_TRY(check_layer_count(L));
  FAMC_ASSIGN_OR_RETURN(const int32_t conn_size, connectivity_size(mesh));
  TransmittedStart t{DecimationMesh(mesh.faces, conn_size), {}};
  t.out.vertexLayer.assign(mesh.num_vertices(), 0);
  t.out.modesPerLayer.resize(static_cast<size_t>(L));
  return t;
}

}  // namespace

StatusOr<TransmittedDecomposition> derive_transmitted_decomposition(const StaticMesh& mesh, int L) {
  FAMC_ASSIGN_OR_RETURN(TransmittedStart start, start_transmitted(mesh, L));
  DecimationMesh& dm = start.dm;
  TransmittedDecomposition& out = start.out;
  for (int k = 0; k + 1 < L; ++k) {
    const int layer = L - 1 - k;
    FAMC_ASSIGN_OR_RETURN(const std::vector<ld::SimplificationOp> ops,
                          ld::run_decimation_pass(dm, ld::PatchOrder::kVertexIndex, nullptr));
    for (const ld::SimplificationOp& op : ops) {
      out.vertexLayer[op.vertex] = layer;
      out.modesPerLayer[static_cast<size_t>(layer)].push_back(op.mode);
    }
  }
  return std::move(out);
}

StatusOr<TransmittedDecomposition> choose_transmitted_decomposition(const StaticMesh& mesh, int L,
                                                                    const PatchCost& cost,
                                                                    double eligible) {
  if (!(eligible > 0 && eligible <= 1))
    return Status(StatusCode::kInvalidArgument,
                  "layered decomposition: the eligible fraction must be in (0, 1]");
  FAMC_ASSIGN_OR_RETURN(TransmittedStart start, start_transmitted(mesh, L));
  DecimationMesh& dm = start.dm;
  TransmittedDecomposition& out = start.out;
  std::vector<int32_t> ring;
  std::vector<std::pair<double, int32_t>> candidates;
  std::vector<uint8_t> face_taken;
  std::vector<int32_t> centres;
  for (int k = 0; k + 1 < L; ++k) {
    const int layer = L - 1 - k;
    candidates.clear();
    for (int32_t v = 0; v < dm.num_vertices(); ++v) {
      if (dm.vertex_removed(v) || dm.degree(v) < 3 || dm.degree(v) > 6) continue;
      if (!dm.one_ring(v, ring)) continue;
      candidates.emplace_back(cost(v, ring), v);
    }
    std::sort(candidates.begin(), candidates.end());
    candidates.resize(
        static_cast<size_t>(std::ceil(eligible * static_cast<double>(candidates.size()))));
    face_taken.assign(static_cast<size_t>(dm.num_faces()), 0);
    centres.clear();
    for (const auto& [c, v] : candidates) {
      const std::vector<int32_t>& faces = dm.incident_faces(v);
      bool free = true;
      for (size_t i = 0; free && i < faces.size(); ++i) free = !face_taken[faces[i]];
      if (!free) continue;
      for (int32_t f : faces) face_taken[f] = 1;
      centres.push_back(v);
    }
    // The decoder replays a layer in increasing vertex index: the modes are chosen in that
    // order, each on the connectivity the ones before it left.
    std::sort(centres.begin(), centres.end());
    for (int32_t v : centres) {
      dm.one_ring(v, ring);
      // The first collapse allowed: the modes' code (UEG2, one adaptive context) is shortest
      // for small values; the regular retriangulations only where no collapse is allowed.
      int32_t mode = -1;
      for (int32_t m = 0; mode < 0 && m < static_cast<int32_t>(ring.size()); ++m)
        if (dm.collapse_cost(v, ring, m) >= 0) mode = m;
      if (mode < 0) mode = ld::choose_mode(dm, v, ring);
      if (mode < 0) continue;
      FAMC_ASSIGN_OR_RETURN(const bool applied, dm.simplify(v, mode, ring));
      // A failed operation changes nothing: the vertex stays for a later pass.
      if (!applied) continue;
      out.vertexLayer[v] = layer;
      out.modesPerLayer[static_cast<size_t>(layer)].push_back(mode);
    }
  }
  return std::move(out);
}

}  // namespace famc
