// The skinning model's affine transforms fitted for what the LD modes code. LD does not code
// the motion-compensated residual e_f = y_f - (A_k(f) x0c + t_k(f)) itself but what is left of
// it after prediction: with the linear predictor, e_f(v) less its reference frames' e at v,
// less the mean of that same difference over the vertices v is predicted from. The
// least-squares fit to the positions does not minimise that; this fit does (in the least
// squares sense, the residual of every other predictor follows closely), frame by frame in
// coding order, each frame against its references' fitted residuals. The predictor's
// neighbour means cancel any common translation, so a tiny share of the position fit pins it.
#pragma once

#include <cstdint>
#include <vector>

#include "codec/encoder/ld_encoder.h"
#include "codec/encoder/motion_segmentation.h"
#include "codec/ld/layered_decomposition.h"
#include "codec/status.h"

namespace famc::encoder {

// x0c, y, frames, labels and clusters as for fit_cluster_affines (motion_segmentation.h),
// y's frame f - 1 being LD display frame f - 1. `coded_layers` of `d` are coded; `order` is
// the coding order (ld_frame_refs). Returns fits[f * K + k] as fit_cluster_affines does, the
// same on any number of `threads`. `window` > 0: the display frames from it on (those a quick
// trial does not code) are fitted in plain least squares, not reweighted: about as costly to
// code, at a fraction of the work.
StatusOr<std::vector<AffineFit>> fit_affines_for_ld(
    const std::vector<Vec3f>& x0c, const float* y, int frames, const std::vector<int32_t>& labels,
    int clusters, const LayeredDecomposition& d, size_t coded_layers,
    const std::vector<LDFrameRef>& order, double robust_scale = 0, int threads = 1, int window = 0);

}  // namespace famc::encoder
