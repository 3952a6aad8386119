// VRML 2.0 static meshes and animations (the parser is vrml_reader.h). An animation is the
// IndexedFaceSet (or a static mesh given instead), a CoordinateInterpolator (F keys, F x V
// points), optionally a NormalInterpolator (F x N) and a ColorInterpolator (F x C), all with
// the same keys, and the first TimeSensor's cycleInterval as the duration (default 1).
// Written in the layout of the reference software's files, with %.9g numbers.
#pragma once

#include <string>
#include <string_view>

#include "codec/mesh/animation.h"
#include "codec/status.h"

namespace famc::formats {

std::string format_vrml_mesh(const StaticMesh& m);

// `given` replaces the IndexedFaceSet when not null; `mesh_name` names it in errors.
StatusOr<Animation> parse_vrml_animation(std::string_view text, const std::string& name,
                                         const StaticMesh* given, const std::string& mesh_name);
// `a` is valid (validate_animation).
std::string format_vrml_animation(const Animation& a);

}  // namespace famc::formats
