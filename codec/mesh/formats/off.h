// OFF, NOFF, COFF, CNOFF (ASCII; [ST][C][N]OFF with texture coordinates ignored). Colours
// are read as 0..255 when written as integers, else 0..1; written as floats with a decimal
// point, alpha 1.
#pragma once

#include <string>

#include "codec/mesh/static_mesh.h"
#include "codec/status.h"

namespace famc::formats {

StatusOr<StaticMesh> parse_off(const char* b, const char* e, const std::string& name);
std::string format_off(const StaticMesh& m);

}  // namespace famc::formats
