// Shared pieces of the fuzz targets: the static meshes they decode against, and the limits
// that keep one input within libFuzzer's memory budget.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "codec/decoder/limits.h"
#include "codec/mesh/static_mesh.h"

namespace famc::fuzz {

// Reads a static mesh once; aborts when it is missing (the target cannot run without it).
const StaticMesh& load_mesh(const std::string& path);

// Caps low enough that no single input can reach the 2 GB RSS limit (ASan included).
decoder::DecodeLimits fuzz_limits();

}  // namespace famc::fuzz
