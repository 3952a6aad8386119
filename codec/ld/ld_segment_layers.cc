#include "codec/ld/ld_segment_layers.h"

#include <string>

#include "codec/entropy/ld_side_info_coder.h"

namespace famc {

StatusOr<SharedDecomposition> ld_segment_decomposition(const syntax::LDSegment& ld,
                                                       const StaticMesh& mesh,
                                                       const SharedDecomposition& previous) {
  if (!ld.newLayeredDecompositionNeeded) {
    if (!previous)
      return Status(StatusCode::kInvalidStream, "LD.mask: no earlier decomposition to reuse");
    return previous;
  }
  const int32_t layers = static_cast<int32_t>(ld.numberOfDecomposedLayers);
  if (!ld.layeredDecompositionIsEncoded || layers == 1) {
    auto d = decompose_from_connectivity(mesh, layers);
    if (!d.ok()) return Status(d.status().code(), "LD decomposition: " + d.status().message());
    return SharedDecomposition(std::make_shared<LayeredDecomposition>(std::move(*d)));
  }
  const auto& vb = ld.compressedPartitionBuffer;
  auto ids = cabac::decode_vertex_layers(vb.data(), vb.size(), layers, mesh.num_vertices());
  if (!ids.ok())
    return Status(ids.status().code(), "LD.compressedPartitionBuffer: " + ids.status().message());
  const auto& mb = ld.simplificationModeBuffer;
  auto modes = cabac::decode_simplification_modes(mb.data(), mb.size(), *ids, layers);
  if (!modes.ok())
    return Status(modes.status().code(),
                  "LD.simplificationModeBuffer: " + modes.status().message());
  auto d = decompose_from_transmitted(mesh, layers, *ids, *modes);
  if (!d.ok()) return Status(d.status().code(), "LD decomposition: " + d.status().message());
  return SharedDecomposition(std::make_shared<LayeredDecomposition>(std::move(*d)));
}

std::vector<size_t> ld_layer_sizes(const LayeredDecomposition& d) {
  std::vector<size_t> sizes;
  for (const LDLayer& l : d.layers) sizes.push_back(l.vertices.size());
  return sizes;
}

}  // namespace famc
