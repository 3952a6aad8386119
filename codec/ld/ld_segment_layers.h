// How many vertices each spatial layer of an LD segment holds: what parsing its frame
// buffers needs. New decompositions come from the transmitted vertex-to-layer map
// (LD_auto 1) or from the connectivity (LD_auto 0); otherwise the previous segment's is kept.
#pragma once

#include <cstdint>
#include <vector>

#include "codec/mesh/static_mesh.h"
#include "codec/status.h"
#include "codec/syntax/famc_syntax.h"

namespace famc {

StatusOr<std::vector<size_t>> ld_layer_sizes(const syntax::LDSegment& ld, const StaticMesh& mesh,
                                             const std::vector<size_t>& previous);

}  // namespace famc
