// The layered decomposition an LD segment uses: derived from the connectivity (LD_auto 0),
// rebuilt from the transmitted layer ids and simplification modes (LD_auto 1), or the
// previous segment's when the segment asks to keep it.
#pragma once

#include <cstdint>
#include <memory>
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

// Vertices of each spatial layer, as the frame buffers code them.
std::vector<size_t> ld_layer_sizes(const LayeredDecomposition& d);

}  // namespace famc
