// Draco, through libdraco. Read: meshes and point clouds with a numeric 3D POSITION and
// optionally NORMAL and COLOR (unnormalised uint8 colours as 0..255), one vertex a Draco
// point. Written with sequential connectivity and no quantisation, so coordinates, normals
// and colours are kept bit-exactly, in vertex and face order. Nothing libdraco throws escapes.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "codec/mesh/static_mesh.h"
#include "codec/status.h"

namespace famc::formats {

StatusOr<StaticMesh> parse_draco(const uint8_t* data, size_t size, const std::string& name);
StatusOr<std::vector<uint8_t>> encode_draco(const StaticMesh& m);

}  // namespace famc::formats
