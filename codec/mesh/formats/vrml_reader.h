// Reads the static mesh of a VRML 2.0 file: the first IndexedFaceSet, as the MPEG reference
// software writes it (Coordinate point, Normal vector, Color color, coordIndex). Everything
// else (appearance, texCoord, interpolators after the IndexedFaceSet, ROUTEs) is skipped.
#pragma once

#include <string>
#include <string_view>
#include <vector>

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

// The animation nodes of a VRML 2.0 file, wherever they are: every CoordinateInterpolator,
// NormalInterpolator and ColorInterpolator, and the first TimeSensor. ROUTEs are not followed.
struct VrmlInterpolator {
  std::string type;      // "CoordinateInterpolator", "NormalInterpolator" or "ColorInterpolator"
  std::string def_name;  // "" without DEF
  int line = 0;          // of the node's type name
  std::vector<float> keys;
  std::vector<Vec3f> key_values;
  int key_line = 0, key_value_line = 0;  // of the field names; 0 when the field is absent
};

struct VrmlAnimationNodes {
  std::vector<VrmlInterpolator> interpolators;  // in file order
  double cycle_interval = 1.0;                  // the first TimeSensor's (the VRML default: 1)
  int time_sensor_line = 0;                     // 0 without a TimeSensor
};

// Errors name `name` and the line, like parse_vrml_static_mesh. A cycleInterval must be > 0.
StatusOr<VrmlAnimationNodes> parse_vrml_animation_nodes(std::string_view text,
                                                        const std::string& name);

}  // namespace famc
