#include "codec/mesh/formats/mdd.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "codec/mesh/formats/format_util.h"
#include "codec/mesh/formats/point_cache.h"

namespace famc::formats {

namespace {

void keys_from_times(const std::vector<float>& t, Animation& a) {
  const size_t n = t.size();
  a.keys = uniform_keys(n);
  a.duration = static_cast<double>(n);
  if (n < 2) return;
  const double t0 = static_cast<double>(t[0]);
  const double span = static_cast<double>(t[n - 1]) - t0;
  if (!(span > 0) || !std::isfinite(span)) return;
  for (size_t f = 1; f < n; ++f)
    if (t[f] < t[f - 1]) return;
  // Evenly spaced times, to float precision, give the uniform keys exactly.
  const double tolerance = std::min(1e-6, 0.01 / static_cast<double>(n - 1));
  std::vector<float> keys(n);
  bool uniform = true;
  for (size_t f = 0; f < n; ++f) {
    keys[f] = std::min(1.0f, static_cast<float>((static_cast<double>(t[f]) - t0) / span));
    if (std::fabs(static_cast<double>(keys[f]) - static_cast<double>(a.keys[f])) > tolerance)
      uniform = false;
  }
  if (!uniform) a.keys = std::move(keys);
  a.duration = span * static_cast<double>(n) / static_cast<double>(n - 1);
}

}  // namespace

StatusOr<Animation> parse_mdd(const uint8_t* d, size_t size, const std::string& name,
                              const StaticMesh& mesh, const std::string& mesh_name) {
  static constexpr Field kFields[] = {{0, 4, "numFrames"}, {4, 4, "numPoints"}};
  FAMC_TRY(truncated_header(name, size, kFields, 2, 8));
  const int32_t frames = load<int32_t>(d, true);
  FAMC_TRY(check_positive(name, 0, frames, "numFrames"));
  const int32_t points = load<int32_t>(d + 4, true);
  FAMC_TRY(check_positive(name, 4, points, "numPoints"));
  FAMC_TRY(check_points(name, 4, points, mesh, mesh_name));
  const size_t n = static_cast<size_t>(frames);
  if (n > (size - 8) / 4)
    return byte_error(name, size, StatusCode::kTruncated,
                      fmt::format("the file ends inside the {} frame times (from byte 8)", n));
  std::vector<float> times(n);
  const size_t bad = load_floats(d + 8, n, true, times.data());
  if (bad != kAllFinite)
    return byte_error(name, 8 + 4 * bad, StatusCode::kInvalidStream,
                      fmt::format("the time of frame {} is not finite", bad));
  Animation a;
  FAMC_ASSIGN_OR_RETURN(a.coords, load_frames(d, size, 8 + 4 * n, n, static_cast<size_t>(points),
                                              true, name, "frame"));
  a.mesh = mesh;
  a.frames = n;
  keys_from_times(times, a);
  return a;
}

std::vector<uint8_t> format_mdd(const Animation& a) {
  const size_t n = a.frames;
  std::vector<uint8_t> out(8 + 4 * n + a.coords.size() * 4);
  store<uint32_t>(&out[0], static_cast<uint32_t>(n), true);
  store<uint32_t>(&out[4], static_cast<uint32_t>(a.vertices()), true);
  const bool uniform = a.keys == uniform_keys(n);
  const double step = a.duration / static_cast<double>(n);
  for (size_t f = 0; f < n; ++f) {
    const double t = uniform ? static_cast<double>(f) * step
                             : static_cast<double>(a.keys[f]) * step * static_cast<double>(n - 1);
    store<float>(&out[8 + 4 * f], static_cast<float>(t), true);
  }
  store_floats(&out[8 + 4 * n], a.coords.data(), a.coords.size(), true);
  return out;
}

}  // namespace famc::formats
