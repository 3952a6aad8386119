#include "codec/mesh/formats/point_cache.h"

#include <fmt/format.h>

#include <cmath>
#include <cstring>

#include "codec/mesh/formats/format_util.h"

namespace famc::formats {

size_t load_floats(const uint8_t* p, size_t count, bool big_endian, float* out) {
  if (count == 0) return kAllFinite;
  std::memcpy(out, p, count * 4);
  if (big_endian != kHostBigEndian) {
    for (size_t i = 0; i < count; ++i) {
      uint32_t u = 0;
      std::memcpy(&u, out + i, 4);
      u = __builtin_bswap32(u);
      std::memcpy(out + i, &u, 4);
    }
  }
  for (size_t i = 0; i < count; ++i)
    if (!std::isfinite(out[i])) return i;
  return kAllFinite;
}

void store_floats(uint8_t* p, const float* v, size_t count, bool big_endian) {
  if (count == 0) return;
  if (big_endian == kHostBigEndian) {
    std::memcpy(p, v, count * 4);
    return;
  }
  for (size_t i = 0; i < count; ++i) store(p + 4 * i, v[i], big_endian);
}

Status truncated_header(const std::string& name, size_t size, const Field* fields, size_t count,
                        size_t header_size) {
  for (size_t i = 0; i < count; ++i)
    if (fields[i].offset + fields[i].size > size)
      return byte_error(name, fields[i].offset, StatusCode::kTruncated,
                        fmt::format("{}: the file ends at byte {}, inside the {}-byte header",
                                    fields[i].name, size, header_size));
  return Status();
}

Status check_positive(const std::string& name, size_t offset, int32_t value, const char* field) {
  if (value > 0) return Status();
  return byte_error(name, offset, StatusCode::kInvalidStream,
                    fmt::format("{} {} must be > 0", field, value));
}

Status check_points(const std::string& name, size_t offset, int32_t points, const StaticMesh& mesh,
                    const std::string& mesh_name) {
  if (static_cast<size_t>(points) == mesh.coords.size()) return Status();
  return byte_error(
      name, offset, StatusCode::kInvalidStream,
      fmt::format("numPoints {}, but {} has {} vertices", points, mesh_name, mesh.coords.size()));
}

StatusOr<std::vector<float>> load_frames(const uint8_t* data, size_t size, size_t at, size_t frames,
                                         size_t points, bool big_endian, const std::string& name,
                                         const char* what) {
  const size_t per_frame = points * 12;  // points < 2^31: no overflow
  const size_t available = size - at;
  if (frames > available / per_frame) {
    const size_t complete = available / per_frame;
    return byte_error(name, size, StatusCode::kTruncated,
                      fmt::format("the file ends {} {} {} of {} ({} points, {} bytes a {} from "
                                  "byte {})",
                                  available % per_frame == 0 ? "before" : "inside", what,
                                  complete + 1, frames, points, per_frame, what, at));
  }
  const size_t end = at + frames * per_frame;
  if (end != size)
    return byte_error(name, end, StatusCode::kInvalidStream,
                      fmt::format("{} bytes after the last {}", size - end, what));
  std::vector<float> values(frames * points * 3);
  const size_t bad = load_floats(data + at, values.size(), big_endian, values.data());
  if (bad != kAllFinite)
    return byte_error(name, at + 4 * bad, StatusCode::kInvalidStream,
                      fmt::format("{} {} point {}: {} is not a finite coordinate", what,
                                  bad / (points * 3), bad / 3 % points, values[bad]));
  return values;
}

}  // namespace famc::formats
