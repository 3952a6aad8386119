// An animation as a sequence of static mesh files (.off .obj .ply .drc .wrl, all of one
// kind): a folder of them, in byte order of name, or a pattern with one integer conversion
// ("frames/f%04d.off"), read from index 0 (or 1 when 0 is missing) up to the first missing
// index and written from index 0. Every file is a key (uniform keys, one frame a second); the
// first is the static mesh when none is given. Normals and colours are animated when the
// frames carry them and some frame's differ from the static mesh's; they are ignored when the
// static mesh has none.
#pragma once

#include <string>
#include <vector>

#include "codec/mesh/animation.h"
#include "codec/status.h"

namespace famc::formats {

// Whether `s` holds a '%' conversion ("%%" is a literal '%'): then it is meant as a pattern.
bool has_conversion(const std::string& s);

// The conversion character (d, i or u) of a frame pattern: exactly one %d, %i or %u (flags
// "-+ 0", width and precision of at most two digits), %% for a literal '%', and a mesh
// extension; kInvalidArgument saying why not otherwise.
StatusOr<char> pattern_conversion(const std::string& pattern);
// The path of frame `index`: `pattern`, checked by pattern_conversion, which gave `type`.
std::string pattern_path(const std::string& pattern, char type, size_t index);

// The mesh files of a folder, or of a pattern, in frame order.
StatusOr<std::vector<std::string>> folder_files(const std::string& dir);
StatusOr<std::vector<std::string>> pattern_files(const std::string& pattern);

// `static_mesh` (a mesh file, or "" for the first frame) gives the connectivity and the
// frame-0 attributes.
StatusOr<Animation> animation_from_frames(const std::vector<std::string>& files,
                                          const std::string& static_mesh);

// One mesh file a frame, all or none.
Status write_pattern(const std::string& pattern, const Animation& a);

}  // namespace famc::formats
