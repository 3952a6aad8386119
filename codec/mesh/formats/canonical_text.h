// The canonical decoded text (../shared/conformance/README.md): "frames F vertices V", F x V
// lines "x y z", then optionally "normals F count N" (also read: "normals F N") and F x N
// lines; this project adds "colors F count C" and F x C lines. Coordinates only, no keys:
// read with uniform keys and a duration of F seconds. Written with %.9g, so every float reads
// back exactly.
#pragma once

#include <string>
#include <vector>

#include "codec/mesh/animation.h"
#include "codec/status.h"

namespace famc::formats {

// `mesh` (named `mesh_name` in errors) has the text's V vertices, N normals and C colours.
StatusOr<Animation> parse_canonical_text(const char* b, const char* e, const std::string& name,
                                         const StaticMesh& mesh, const std::string& mesh_name);
std::string format_canonical_text(const Animation& a);

}  // namespace famc::formats
