// Draco as a per-frame baseline for animated meshes: every frame's mesh compressed on its own
// by libdraco with quantised positions (connectivity coded again in each frame), then decoded
// and put back in the animation's vertex order, for rate-distortion comparisons (famc rd).
#pragma once

#include <cstddef>
#include <vector>

#include "codec/mesh/animation.h"
#include "codec/status.h"

namespace famc {

struct DracoFramesResult {
  size_t bytes = 0;           // summed over the frames
  std::vector<float> coords;  // decoded, F x V x 3, vertex v = the animation's vertex v
};

// Edgebreaker (Draco's default and best mesh coding) with `position_bits` bits (1..30) per
// coordinate; only positions and faces are coded. Edgebreaker reorders the vertices (and may
// merge equal ones): each vertex is matched to the decoded point nearest to it (max-norm), which
// is the one its position was quantised to, since every other grid point is at least half a
// quantisation step away. kInvalidArgument for an animation without faces or bad bits.
StatusOr<DracoFramesResult> draco_frames(const Animation& a, int position_bits);

}  // namespace famc
