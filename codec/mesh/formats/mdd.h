// MDD point cache, big endian: numFrames, numPoints, numFrames times, the frames. Coordinates
// only. Read with keys (t_f - t_0) / (t_last - t_0) and duration (t_last - t_0) * F / (F - 1)
// when the times increase (evenly spaced times give the keys f/(F-1) exactly), else uniform
// keys and duration F; written with t_f = f * duration / F for uniform keys (Blender's
// f / fps), else t_f = key_f * duration * (F - 1) / F.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "codec/mesh/animation.h"
#include "codec/status.h"

namespace famc::formats {

// `mesh` (named `mesh_name` in errors) has the cache's numPoints vertices.
StatusOr<Animation> parse_mdd(const uint8_t* d, size_t size, const std::string& name,
                              const StaticMesh& mesh, const std::string& mesh_name);
std::vector<uint8_t> format_mdd(const Animation& a);

}  // namespace famc::formats
