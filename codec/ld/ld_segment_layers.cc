#include "codec/ld/ld_segment_layers.h"

#include <string>

#include "codec/entropy/ld_side_info_coder.h"
#include "codec/validate/rules.h"

namespace famc {

namespace {

// Puts an error at `element`: its byte is that of `size_field`'s payload if given (the payload
// follows its 4-byte size), else the element's own.
using Locate = std::function<Status(const char* element, const char* size_field, const Status&)>;

Status prefixed(const char* what, const Status& st) {
  return Status(st.code(), std::string(what) + st.message());
}

StatusOr<SharedDecomposition> decompose(const syntax::LDSegment& ld, const StaticMesh& mesh,
                                        const SharedDecomposition& previous, const Locate& locate) {
  if (!ld.newLayeredDecompositionNeeded) {
    // The reader applies the table's check LDSegment.1 first; a caller of its own may not.
    if (!previous)
      return locate("LD.mask", nullptr,
                    Status(StatusCode::kInvalidStream,
                           "no earlier decomposition to reuse" + rule_tag("LDSegment.1")));
    return previous;
  }
  const int32_t layers = static_cast<int32_t>(ld.numberOfDecomposedLayers);
  if (!ld.layeredDecompositionIsEncoded) {
    auto d = decompose_from_connectivity(mesh, layers);
    if (!d.ok()) return locate("LD.mask", nullptr, prefixed("LD decomposition: ", d.status()));
    return SharedDecomposition(std::make_shared<LayeredDecomposition>(std::move(*d)));
  }
  // A transmitted decomposition of one layer is rejected here (ld.transmitted-layers).
  const auto& vb = ld.compressedPartitionBuffer;
  auto ids = cabac::decode_vertex_layers(vb.data(), vb.size(), layers, mesh.num_vertices());
  if (!ids.ok())
    return locate("LD.compressedPartitionBuffer", "LD.compressedPartitionBufferSize", ids.status());
  const auto& mb = ld.simplificationModeBuffer;
  auto modes = cabac::decode_simplification_modes(mb.data(), mb.size(), *ids, layers);
  if (!modes.ok())
    return locate("LD.simplificationModeBuffer", "LD.simplificationModeBufferSize", modes.status());
  auto d = decompose_from_transmitted(mesh, layers, *ids, *modes);
  if (!d.ok()) return locate("LD.mask", nullptr, prefixed("LD decomposition: ", d.status()));
  return SharedDecomposition(std::make_shared<LayeredDecomposition>(std::move(*d)));
}

}  // namespace

StatusOr<SharedDecomposition> ld_segment_decomposition(const syntax::LDSegment& ld,
                                                       const StaticMesh& mesh,
                                                       const SharedDecomposition& previous) {
  return decompose(ld, mesh, previous, [](const char* element, const char*, const Status& st) {
    return Status(st.code(), std::string(element) + ": " + st.message());
  });
}

StatusOr<SharedDecomposition> ld_segment_decomposition(
    const syntax::LDSegment& ld, const StaticMesh& mesh, const SharedDecomposition& previous,
    const std::function<size_t(const std::string&)>& offset_of) {
  return decompose(ld, mesh, previous,
                   [&](const char* element, const char* size_field, const Status& st) {
                     const size_t at = size_field ? offset_of(size_field) + 4 : offset_of(element);
                     return Status(st.code(), std::string(element) + " at byte " +
                                                  std::to_string(at) + ": " + st.message());
                   });
}

std::vector<size_t> ld_layer_sizes(const LayeredDecomposition& d) {
  std::vector<size_t> sizes;
  for (const LDLayer& l : d.layers) sizes.push_back(l.vertices.size());
  return sizes;
}

}  // namespace famc
