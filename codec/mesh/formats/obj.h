// Wavefront OBJ: v (optionally "v x y z r g b"), vn, f with v, v/vt, v//vn, v/vt/vn and
// negative indices; normals are kept only when there are as many vn as v. Everything else
// (vt, o, g, s, usemtl, mtllib, l, p, ...) is not part of the static mesh.
#pragma once

#include <string>

#include "codec/mesh/static_mesh.h"
#include "codec/status.h"

namespace famc::formats {

StatusOr<StaticMesh> parse_obj(const char* b, const char* e, const std::string& name);
std::string format_obj(const StaticMesh& m);

}  // namespace famc::formats
