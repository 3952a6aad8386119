// PLY: ascii, binary_little_endian and binary_big_endian; vertex x y z [nx ny nz]
// [red green blue] (integer colours span their type: uchar 0..255, ushort 0..65535), face
// list vertex_indices (or vertex_index); other elements and properties are skipped. Written
// binary little endian with float colours.
#pragma once

#include <cstdint>
#include <string>

#include "codec/mesh/static_mesh.h"
#include "codec/status.h"

namespace famc::formats {

StatusOr<StaticMesh> parse_ply(const uint8_t* data, size_t size, const std::string& name);
std::string format_ply(const StaticMesh& m);

}  // namespace famc::formats
