#include "codec/mesh/animation.h"

#include <fmt/format.h>

#include <cmath>

namespace famc {

std::vector<float> uniform_keys(size_t frames) {
  std::vector<float> keys(frames, 0.0f);
  for (size_t f = 1; f < frames; ++f)
    keys[f] = static_cast<float>(static_cast<double>(f) / static_cast<double>(frames - 1));
  return keys;
}

namespace {
Status bad(const std::string& msg) {
  return Status(StatusCode::kInvalidArgument, msg);
}
}  // namespace

Status validate_animation_shape(const StaticMesh& mesh, size_t frames,
                                const std::vector<float>& keys, double duration) {
  FAMC_TRY(validate_static_mesh(mesh));
  if (frames == 0) return bad("the animation has no frame");
  if (mesh.num_vertices() == 0) return bad("the animation has no vertex");
  if (keys.size() != frames) return bad(fmt::format("{} keys for {} frames", keys.size(), frames));
  for (size_t f = 0; f < frames; ++f) {
    if (!(keys[f] >= 0 && keys[f] <= 1))
      return bad(fmt::format("key {} ({}) is outside [0, 1]", f, keys[f]));
    if (f > 0 && keys[f] < keys[f - 1])
      return bad(fmt::format("key {} ({}) is below key {} ({})", f, keys[f], f - 1, keys[f - 1]));
  }
  if (!(std::isfinite(duration) && duration > 0))
    return bad(fmt::format("duration {} is not > 0", duration));
  return Status();
}

Status validate_animation(const Animation& a) {
  FAMC_TRY(validate_animation_shape(a.mesh, a.frames, a.keys, a.duration));
  const size_t frames = a.frames, v = a.vertices();
  auto sized = [&](const std::vector<float>& values, size_t count, const char* what,
                   bool optional) {
    if (optional && values.empty()) return Status();
    if (count == 0) return bad(fmt::format("animated {}, but the static mesh has none", what));
    if (values.size() % (count * 3) != 0 || values.size() / (count * 3) != frames)
      return bad(fmt::format("{} animated {} values, expected {} frames x {} x 3", values.size(),
                             what, frames, count));
    for (size_t i = 0; i < values.size(); ++i)
      if (!std::isfinite(values[i]))
        return bad(
            fmt::format("frame {}: {} {} is not finite", i / (count * 3), what, i / 3 % count));
    return Status();
  };
  FAMC_TRY(sized(a.coords, v, "vertices", false));
  FAMC_TRY(sized(a.normals, a.mesh.normals.size(), "normals", true));
  FAMC_TRY(sized(a.colors, a.mesh.colors.size(), "colours", true));
  return Status();
}

}  // namespace famc
