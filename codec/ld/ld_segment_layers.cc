#include "codec/ld/ld_segment_layers.h"

#include <string>

#include "codec/entropy/ld_side_info_coder.h"

namespace famc {

StatusOr<std::vector<size_t>> ld_layer_sizes(const syntax::LDSegment& ld, const StaticMesh& mesh,
                                             const std::vector<size_t>& previous) {
  if (!ld.newLayeredDecompositionNeeded) {
    if (previous.empty())
      return Status(StatusCode::kInvalidStream, "LD.mask: no earlier decomposition to reuse");
    return previous;
  }
  const int32_t layers = static_cast<int32_t>(ld.numberOfDecomposedLayers);
  if (layers == 1) return std::vector<size_t>{mesh.num_vertices()};
  if (ld.layeredDecompositionIsEncoded) {
    auto vl = cabac::decode_vertex_layers(ld.compressedPartitionBuffer.data(), ld.compressedPartitionBuffer.size(),
                                          layers, mesh.num_vertices());
    if (!vl.ok()) return Status(vl.status().code(), "LD.compressedPartitionBuffer: " + vl.status().message());
    return cabac::layer_sizes(*vl, layers);
  }
  return Status(StatusCode::kUnsupported, "LD: the decomposition from connectivity with " +
                                              std::to_string(layers) + " layers is not available yet");
}

}  // namespace famc
