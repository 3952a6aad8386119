// An animated mesh with constant connectivity, as the encoder takes it and the converters
// pass it around: the static mesh (frame 0: connectivity and first-frame attributes) and the
// F animation keys that follow it. Every key is coded (the reference codes the first key
// again as segment frame 1), so F is the number of decoded frames.
#pragma once

#include <cstddef>
#include <vector>

#include "codec/mesh/static_mesh.h"
#include "codec/status.h"

namespace famc {

struct Animation {
  StaticMesh mesh;
  size_t frames = 0;           // F
  std::vector<float> coords;   // F x V x 3
  std::vector<float> normals;  // F x N x 3 when the normals are animated, else empty
  std::vector<float> colors;   // F x C x 3 when the colours are animated, else empty
  std::vector<float> keys;     // F key fractions in [0, 1] (VRML interpolator keys)
  double duration = 1.0;       // seconds; the stream's timeFrame is (unsigned)(duration*1000*key)

  size_t vertices() const { return mesh.coords.size(); }
  const float* frame_coords(size_t f) const { return coords.data() + f * vertices() * 3; }
  const float* frame_normals(size_t f) const {
    return normals.data() + f * mesh.normals.size() * 3;
  }
  const float* frame_colors(size_t f) const { return colors.data() + f * mesh.colors.size() * 3; }
};

// Sizes consistent (F >= 1 keys, F x V coordinates, F x N normals and F x C colours or none),
// keys non-decreasing in [0, 1], duration > 0, every value finite, the mesh valid
// (kInvalidArgument otherwise).
Status validate_animation(const Animation& a);
// The same rules but for the frames' values: the mesh, frame count, keys and duration.
Status validate_animation_shape(const StaticMesh& mesh, size_t frames,
                                const std::vector<float>& keys, double duration);

// The keys of F evenly spaced frames: f / (F - 1), and {0} for F = 1.
std::vector<float> uniform_keys(size_t frames);

}  // namespace famc
