// The static mesh (frame 0): it travels outside the FAMC stream, and the decoder takes
// its vertex, normal and colour counts and its connectivity from it.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "codec/status.h"

namespace famc {

// Vertex indices are int32.
inline constexpr int64_t kMaxVertices = std::numeric_limits<int32_t>::max();

using Vec3f = std::array<float, 3>;
using Face = std::array<int32_t, 3>;  // vertex indices, counter-clockwise

struct StaticMesh {
  std::vector<Vec3f> coords;   // the "point" list; vertex index = position in it
  std::vector<Vec3f> normals;  // empty when the mesh has none
  std::vector<Vec3f> colors;   // empty when the mesh has none
  std::vector<Face> faces;     // triangles, in file order (polygons fanned from their first vertex)

  size_t num_vertices() const { return coords.size(); }
  size_t num_normals() const { return normals.size(); }
  size_t num_colors() const { return colors.size(); }
};

// Face indices within [0, vertices), every value finite (kInvalidArgument otherwise).
Status validate_static_mesh(const StaticMesh& mesh);

}  // namespace famc
