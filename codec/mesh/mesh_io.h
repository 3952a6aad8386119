// Reading and writing static meshes in the common interchange formats, chosen by extension
// (one reader and writer a format in codec/mesh/formats/):
//   .wrl  VRML 2.0 IndexedFaceSet (read: formats/vrml_reader.h; written in the reference style)
//   .off  OFF, NOFF, COFF, CNOFF (ASCII)
//   .obj  Wavefront OBJ: v (optionally "v x y z r g b"), vn, f with v, v/vt, v//vn, v/vt/vn and
//         negative indices; normals are kept only when there are as many vn as v
//   .ply  ASCII, binary_little_endian and binary_big_endian; vertex x y z [nx ny nz]
//         [red green blue], face list vertex_indices (or vertex_index); written binary LE
//   .drc  Draco, through libdraco; written with sequential connectivity and no quantisation,
//         so coordinates, normals and colours are kept bit-exactly, in vertex and face order
// Text formats are written with %.9g, which gives every float32 back exactly.
// Read errors name the file and the line (text) or byte offset (binary) and the cause.
// validate_static_mesh is declared with StaticMesh (static_mesh.h).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "codec/mesh/static_mesh.h"
#include "codec/status.h"

namespace famc {

enum class MeshFormat { kVrml, kOff, kObj, kPly, kDraco };

// From the extension (case-insensitive); kUnsupported for any other.
StatusOr<MeshFormat> mesh_format_from_path(const std::string& path);

StatusOr<StaticMesh> read_static_mesh(const std::string& path);

// Writes all of the file or nothing (temporary file, then rename). The mesh must be valid
// (validate_static_mesh); OFF, OBJ, PLY and Draco also need as many normals and colours as
// vertices, or none.
Status write_static_mesh(const std::string& path, const StaticMesh& mesh);

// The same on memory; `name` prefixes error messages.
StatusOr<StaticMesh> parse_static_mesh(MeshFormat format, const uint8_t* data, size_t size,
                                       const std::string& name);
StatusOr<std::vector<uint8_t>> encode_static_mesh(MeshFormat format, const StaticMesh& mesh);

}  // namespace famc
