// Reads the static mesh of a VRML 2.0 file: the first IndexedFaceSet, as the MPEG reference
// software writes it (Coordinate point, Normal vector, Color color, coordIndex). Everything
// else (appearance, texCoord, interpolators after the IndexedFaceSet, ROUTEs) is skipped.
#pragma once

#include <string>
#include <string_view>

#include "codec/mesh/static_mesh.h"
#include "codec/status.h"

namespace famc {

// Parses VRML text held in memory; `name` (usually the path) prefixes every error message,
// which also gives the line, e.g. "mesh.wrl:12: expected 3 coordinates, found 2".
// Faces: coordIndex polygons separated by -1, fanned from their first vertex. A non-empty
// normalIndex/colorIndex (other than a copy of coordIndex) or per-face normals/colours are
// kUnsupported, since StaticMesh holds one normal and one colour per vertex.
StatusOr<StaticMesh> parse_vrml_static_mesh(std::string_view text, const std::string& name);

// Reads `path` and parses it with parse_vrml_static_mesh.
StatusOr<StaticMesh> read_vrml_static_mesh(const std::string& path);

}  // namespace famc
