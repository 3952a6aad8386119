// PC2 point cache (3ds Max, Blender), little endian: "POINTCACHE2\0", version 1, numPoints,
// startFrame, sampleRate, numSamples, then the samples. Coordinates only: the static mesh comes
// from elsewhere. Read with uniform keys and duration = F * sampleRate (F when sampleRate is not
// > 0); written with startFrame 0 and sampleRate = duration / F.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "codec/mesh/animation.h"
#include "codec/status.h"

namespace famc::formats {

// `mesh` (named `mesh_name` in errors) has the cache's numPoints vertices.
StatusOr<Animation> parse_pc2(const uint8_t* d, size_t size, const std::string& name,
                              const StaticMesh& mesh, const std::string& mesh_name);
std::vector<uint8_t> format_pc2(const Animation& a);

}  // namespace famc::formats
