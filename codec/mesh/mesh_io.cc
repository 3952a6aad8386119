#include "codec/mesh/mesh_io.h"

#include <fmt/format.h>

#include <string_view>

#include "codec/io/file_io.h"
#include "codec/mesh/formats/draco.h"
#include "codec/mesh/formats/format_util.h"
#include "codec/mesh/formats/obj.h"
#include "codec/mesh/formats/off.h"
#include "codec/mesh/formats/ply.h"
#include "codec/mesh/formats/vrml.h"
#include "codec/mesh/formats/vrml_reader.h"

namespace famc {

namespace {

// Formats keeping one attribute value a vertex need as many normals (colours) as vertices.
Status check_per_vertex(const StaticMesh& m, const char* format) {
  if (!m.normals.empty() && m.normals.size() != m.coords.size())
    return Status(StatusCode::kInvalidArgument,
                  fmt::format("{} holds one normal a vertex: the mesh has {} normals for {} "
                              "vertices",
                              format, m.normals.size(), m.coords.size()));
  if (!m.colors.empty() && m.colors.size() != m.coords.size())
    return Status(StatusCode::kInvalidArgument,
                  fmt::format("{} holds one colour a vertex: the mesh has {} colours for {} "
                              "vertices",
                              format, m.colors.size(), m.coords.size()));
  return Status();
}

const char* format_name(MeshFormat f) {
  switch (f) {
    case MeshFormat::kVrml: return "VRML";
    case MeshFormat::kOff: return "OFF";
    case MeshFormat::kObj: return "OBJ";
    case MeshFormat::kPly: return "PLY";
    case MeshFormat::kDraco: return "Draco";
  }
  return "?";
}

}  // namespace

StatusOr<MeshFormat> mesh_format_from_path(const std::string& path) {
  const std::string ext = lower_extension(path);
  if (ext == "wrl") return MeshFormat::kVrml;
  if (ext == "off") return MeshFormat::kOff;
  if (ext == "obj") return MeshFormat::kObj;
  if (ext == "ply") return MeshFormat::kPly;
  if (ext == "drc") return MeshFormat::kDraco;
  return Status(StatusCode::kUnsupported,
                path + ": unknown mesh format (expected .wrl, .off, .obj, .ply or .drc)");
}

StatusOr<StaticMesh> parse_static_mesh(MeshFormat format, const uint8_t* data, size_t size,
                                       const std::string& name) {
  const char* b = reinterpret_cast<const char*>(data);
  switch (format) {
    case MeshFormat::kVrml: return parse_vrml_static_mesh(std::string_view(b, size), name);
    case MeshFormat::kOff: return formats::parse_off(b, b + size, name);
    case MeshFormat::kObj: return formats::parse_obj(b, b + size, name);
    case MeshFormat::kPly: return formats::parse_ply(data, size, name);
    case MeshFormat::kDraco: return formats::parse_draco(data, size, name);
  }
  return Status(StatusCode::kUnsupported, name + ": unknown mesh format");
}

StatusOr<std::vector<uint8_t>> encode_static_mesh(MeshFormat format, const StaticMesh& mesh) {
  FAMC_TRY(validate_static_mesh(mesh));
  if (format != MeshFormat::kVrml) FAMC_TRY(check_per_vertex(mesh, format_name(format)));
  switch (format) {
    case MeshFormat::kVrml: return formats::to_bytes(formats::format_vrml_mesh(mesh));
    case MeshFormat::kOff: return formats::to_bytes(formats::format_off(mesh));
    case MeshFormat::kObj: return formats::to_bytes(formats::format_obj(mesh));
    case MeshFormat::kPly: return formats::to_bytes(formats::format_ply(mesh));
    case MeshFormat::kDraco: return formats::encode_draco(mesh);
  }
  return Status(StatusCode::kUnsupported, "unknown mesh format");
}

StatusOr<StaticMesh> read_static_mesh(const std::string& path) {
  FAMC_ASSIGN_OR_RETURN(const MeshFormat format, mesh_format_from_path(path));
  FAMC_ASSIGN_OR_RETURN(const FileBytes bytes, FileBytes::read(path));
  return parse_static_mesh(format, bytes.data(), bytes.size(), path);
}

Status write_static_mesh(const std::string& path, const StaticMesh& mesh) {
  FAMC_ASSIGN_OR_RETURN(const MeshFormat format, mesh_format_from_path(path));
  auto bytes = encode_static_mesh(format, mesh);
  if (!bytes.ok()) return Status(bytes.status().code(), path + ": " + bytes.status().message());
  return write_file_atomic(path, bytes.value());
}

}  // namespace famc
