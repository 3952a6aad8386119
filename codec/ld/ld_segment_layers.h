// The layered decomposition an LD segment uses: derived from the connectivity (LD_auto 0),
// rebuilt from the transmitted layer ids and simplification modes (LD_auto 1), or the
// previous segment's when the segment asks to keep it.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "codec/ld/layered_decomposition.h"
#include "codec/mesh/static_mesh.h"
#include "codec/status.h"
#include "codec/syntax/famc_syntax.h"

namespace famc {

using SharedDecomposition = std::shared_ptr<const LayeredDecomposition>;

StatusOr<SharedDecomposition> ld_segment_decomposition(const syntax::LDSegment& ld,
                                                       const StaticMesh& mesh,
                                                       const SharedDecomposition& previous);
// The same, each error put at its element ("LD.compressedPartitionBuffer at byte N: ..."):
// `offset_of` gives the byte offset of an element of the segment by its trace name.
StatusOr<SharedDecomposition> ld_segment_decomposition(
    const syntax::LDSegment& ld, const StaticMesh& mesh, const SharedDecomposition& previous,
    const std::function<size_t(const std::string&)>& offset_of);

// Vertices of each spatial layer, as the frame buffers code them.
std::vector<size_t> ld_layer_sizes(const LayeredDecomposition& d);

}  // namespace famc
