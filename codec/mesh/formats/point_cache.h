// What the point cache formats (PC2, MDD) share: float32 frames in either byte order, and
// errors for files that end inside their header or frames.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "codec/mesh/static_mesh.h"
#include "codec/status.h"

namespace famc::formats {

inline constexpr size_t kAllFinite = static_cast<size_t>(-1);

// `count` float32 from `p` in one copy (swapped in place when the byte orders differ); returns
// the index of the first value that is not finite, or kAllFinite.
size_t load_floats(const uint8_t* p, size_t count, bool big_endian, float* out);
void store_floats(uint8_t* p, const float* v, size_t count, bool big_endian);

struct Field {
  size_t offset;
  size_t size;
  const char* name;
};

// The header field that a file of `size` bytes ends inside (ok when it holds them all).
Status truncated_header(const std::string& name, size_t size, const Field* fields, size_t count,
                        size_t header_size);

// The header's count `field` at `offset`: kInvalidStream unless > 0.
Status check_positive(const std::string& name, size_t offset, int32_t value, const char* field);
// numPoints at `offset`: kInvalidStream unless `mesh` (named `mesh_name`) has as many vertices.
Status check_points(const std::string& name, size_t offset, int32_t points, const StaticMesh& mesh,
                    const std::string& mesh_name);

// `frames` x `points` x 3 float32 from byte `at` to the end of the file, exactly; `what` names
// a frame in errors ("sample", "frame").
StatusOr<std::vector<float>> load_frames(const uint8_t* data, size_t size, size_t at, size_t frames,
                                         size_t points, bool big_endian, const std::string& name,
                                         const char* what);

}  // namespace famc::formats
