#include "codec/mesh/static_mesh.h"

#include <fmt/format.h>

#include <cmath>

namespace famc {

Status validate_static_mesh(const StaticMesh& m) {
  if (m.coords.size() > size_t(kMaxVertices))
    return Status(StatusCode::kInvalidArgument, "too many vertices");
  const int64_t n = int64_t(m.coords.size());
  for (size_t f = 0; f < m.faces.size(); ++f)
    for (int32_t v : m.faces[f])
      if (v < 0 || v >= n)
        return Status(StatusCode::kInvalidArgument,
                      fmt::format("face {} has vertex index {}, out of range [0, {})", f, v, n));
  auto finite = [](const std::vector<Vec3f>& values, const char* what) {
    for (size_t i = 0; i < values.size(); ++i)
      for (float x : values[i])
        if (!std::isfinite(x))
          return Status(StatusCode::kInvalidArgument, fmt::format("{} {} is not finite", what, i));
    return Status();
  };
  FAMC_TRY(finite(m.coords, "vertex"));
  FAMC_TRY(finite(m.normals, "normal"));
  FAMC_TRY(finite(m.colors, "colour"));
  return Status();
}

}  // namespace famc
