// The parts the demo stream is built from (codec/demo_stream.cc), for the invalid-stream suite
// (codec/invalid_streams.cc), which builds variants of them: other meshes, cluster counts,
// attributes and transform types. Everything is made with the generated writer and the
// project's entropy coders. Not an interface of the library.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "codec/mesh/static_mesh.h"
#include "codec/status.h"
#include "codec/syntax/famc_syntax.h"

namespace famc::demo {

inline constexpr int kFrames = 4;  // coded frames per segment

// A deterministic pseudo-random sequence, so that the demo is the same on every machine.
class Lcg {
 public:
  uint32_t next() {
    state_ = state_ * 1664525u + 1013904223u;
    return state_ >> 8;
  }
  int32_t small(int range) { return static_cast<int32_t>(next() % (2 * range + 1)) - range; }

 private:
  uint32_t state_ = 12345;
};

syntax::CabacBlock block(std::vector<uint8_t> bytes);
// A coded residual matrix of `nbr` vectors and `len` coefficients, small pseudo-random values.
std::vector<uint8_t> residuals(Lcg& rng, int nbr, int len, int range);
// A ScalableResiduals header: max (scale, 2 scale, scale / 2), min 0, `layers` bands, all coded.
syntax::ScalableResiduals unit(uint8_t nbits, float scale, uint8_t layers);

struct SegmentSpec {
  uint8_t transform = 1;  // 0 lifting, 1 DCT (residual_segment); 2, 3, 4 (ld_segment)
  bool coords = true, normals = true, colors = false;
  uint8_t mask_pred = 3;  // per-normal predictors 0, 1, 2, 0, ...
  int clusters = 2;       // 2: upper and lower half; 3: and a band round the equator
  uint32_t first_time = 0;
};

// Transform 0 or 1, two quality layers: the demo's first segment with the default spec.
StatusOr<syntax::AnimationSegment> residual_segment(Lcg& rng, const StaticMesh& mesh,
                                                    const SegmentSpec& spec);

// What an LD frame buffer codes: `r`, 3 values per vertex of spatial layer `layer` of coded
// frame `frame`, for attribute 0 (coordinates) or 1 (normals). Called after the pseudo-random
// fill, to change it.
using LDResiduals =
    std::function<void(size_t frame, size_t layer, int attribute, std::vector<int32_t>& r)>;

// Transform 2, 3 or 4, two spatial layers, the decomposition transmitted, I P B P frames:
// the demo's second segment with spec {2, coords only, first_time 160}.
StatusOr<syntax::AnimationSegment> ld_segment(Lcg& rng, const StaticMesh& mesh,
                                              const SegmentSpec& spec,
                                              const LDResiduals& change = nullptr);

}  // namespace famc::demo
