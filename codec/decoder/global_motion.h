// Global motion: the barycentre trajectory. Frame 0's barycentre comes from the static mesh
// and is taken out of it (the skinning model works on the centred frame 0); frames 1..F come
// from the inverse DCT of the globalMotion unit and are added back after motion compensation.
#pragma once

#include <vector>

#include "codec/mesh/static_mesh.h"

namespace famc::decoder {

// Float sum in vertex order, then divided by the vertex count (the reference's order).
Vec3f barycentre(const std::vector<Vec3f>& coords);

// coords[v] - g0 for every vertex, in float.
std::vector<Vec3f> centred(const std::vector<Vec3f>& coords, const Vec3f& g0);

// g[f - 1] for f = 1..F from the unit's samples (dct_samples of one vector: [k * 3 + c]).
std::vector<Vec3f> trajectory_from_samples(const std::vector<float>& samples);

}  // namespace famc::decoder
