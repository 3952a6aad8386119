#include "codec/mesh/animation_io.h"

#include <fmt/format.h>

#include <filesystem>
#include <optional>
#include <string_view>

#include "codec/io/file_io.h"
#include "codec/mesh/formats/canonical_text.h"
#include "codec/mesh/formats/format_util.h"
#include "codec/mesh/formats/mdd.h"
#include "codec/mesh/formats/mesh_frames.h"
#include "codec/mesh/formats/pc2.h"
#include "codec/mesh/formats/vrml.h"
#include "codec/mesh/gltf_writer.h"
#include "codec/mesh/mesh_io.h"

namespace famc {

namespace {

// STEM.static.EXT beside a point cache or text, or "".
std::string static_mesh_beside(const std::string& input) {
  const std::string stem = strip_extension(input);
  for (const char* ext : {"wrl", "obj", "off", "ply", "drc"}) {
    const std::string path = stem + ".static." + ext;
    if (is_regular_file(path)) return path;
  }
  return "";
}

StatusOr<Animation> parse_one(AnimationFormat format, const uint8_t* data, size_t size,
                              const std::string& name, const StaticMesh* mesh,
                              const std::string& mesh_name) {
  const char* b = reinterpret_cast<const char*>(data);
  if (format == AnimationFormat::kVrml)
    return formats::parse_vrml_animation(std::string_view(b, size), name, mesh, mesh_name);
  if (!mesh)
    return Status(StatusCode::kInvalidArgument,
                  fmt::format("{}: a {} holds no connectivity: the static mesh is needed", name,
                              animation_format_name(format)));
  switch (format) {
    case AnimationFormat::kPointCache2:
      return formats::parse_pc2(data, size, name, *mesh, mesh_name);
    case AnimationFormat::kMdd: return formats::parse_mdd(data, size, name, *mesh, mesh_name);
    case AnimationFormat::kCanonicalText:
      return formats::parse_canonical_text(b, b + size, name, *mesh, mesh_name);
    default: break;
  }
  return Status(StatusCode::kUnsupported, fmt::format("{}: {} is not a single-file format", name,
                                                      animation_format_name(format)));
}

}  // namespace

const char* animation_format_name(AnimationFormat format) {
  switch (format) {
    case AnimationFormat::kVrml: return "VRML animation";
    case AnimationFormat::kPointCache2: return "PC2 point cache";
    case AnimationFormat::kMdd: return "MDD point cache";
    case AnimationFormat::kCanonicalText: return "canonical text animation";
    case AnimationFormat::kMeshFolder: return "folder of mesh frames";
    case AnimationFormat::kMeshPattern: return "pattern of mesh frames";
  }
  return "?";
}

StatusOr<AnimationFormat> animation_format_from_path(const std::string& path) {
  std::error_code ec;
  if (!path.empty() && (path.back() == '/' || std::filesystem::is_directory(path, ec)))
    return AnimationFormat::kMeshFolder;
  if (formats::has_conversion(path)) {
    FAMC_TRY(formats::pattern_conversion(path).status());
    return AnimationFormat::kMeshPattern;
  }
  const std::string ext = lower_extension(path);
  if (ext == "wrl") return AnimationFormat::kVrml;
  if (ext == "pc2") return AnimationFormat::kPointCache2;
  if (ext == "mdd") return AnimationFormat::kMdd;
  if (ext == "txt") return AnimationFormat::kCanonicalText;
  return Status(StatusCode::kUnsupported,
                path +
                    ": unknown animation format (expected .wrl, .pc2, .mdd, .txt, a folder of mesh "
                    "files or a pattern such as frames/f%04d.off)");
}

StatusOr<Animation> parse_animation(AnimationFormat format, const uint8_t* data, size_t size,
                                    const std::string& name, const StaticMesh* static_mesh) {
  return parse_one(format, data, size, name, static_mesh, "the static mesh");
}

StatusOr<std::vector<uint8_t>> encode_animation(AnimationFormat format, const Animation& a) {
  FAMC_TRY(validate_animation(a));
  const bool point_cache =
      format == AnimationFormat::kPointCache2 || format == AnimationFormat::kMdd;
  if (point_cache) {
    if (!a.normals.empty() || !a.colors.empty())
      return Status(
          StatusCode::kInvalidArgument,
          fmt::format("a {} holds coordinates only: the animated {} would be lost "
                      "(write .wrl or .txt, or clear them)",
                      animation_format_name(format), a.normals.empty() ? "colours" : "normals"));
    if (a.frames > formats::kMaxCount || a.vertices() > formats::kMaxCount)
      return Status(StatusCode::kInvalidArgument, "too many frames or vertices for a point cache");
  }
  switch (format) {
    case AnimationFormat::kVrml: return formats::to_bytes(formats::format_vrml_animation(a));
    case AnimationFormat::kPointCache2: return formats::format_pc2(a);
    case AnimationFormat::kMdd: return formats::format_mdd(a);
    case AnimationFormat::kCanonicalText:
      return formats::to_bytes(formats::format_canonical_text(a));
    default: break;
  }
  return Status(StatusCode::kUnsupported,
                fmt::format("{} is not a single-file format", animation_format_name(format)));
}

StatusOr<Animation> read_animation(const std::string& input, const std::string& static_mesh) {
  return read_animation(input, static_mesh, nullptr, "");
}

StatusOr<Animation> read_animation(const std::string& input, const std::string& static_mesh,
                                   const StaticMesh* fallback, const std::string& fallback_name) {
  FAMC_ASSIGN_OR_RETURN(const AnimationFormat format, animation_format_from_path(input));
  if (format == AnimationFormat::kMeshFolder || format == AnimationFormat::kMeshPattern) {
    FAMC_ASSIGN_OR_RETURN(const std::vector<std::string> files,
                          format == AnimationFormat::kMeshFolder ? formats::folder_files(input)
                                                                 : formats::pattern_files(input));
    return formats::animation_from_frames(files, static_mesh);
  }
  std::string mesh_name = static_mesh;
  if (mesh_name.empty() && format != AnimationFormat::kVrml) {
    mesh_name = static_mesh_beside(input);
    if (mesh_name.empty() && fallback) {
      FAMC_ASSIGN_OR_RETURN(const std::vector<uint8_t> bytes, read_file(input));
      return parse_one(format, bytes.data(), bytes.size(), input, fallback, fallback_name);
    }
    if (mesh_name.empty())
      return Status(StatusCode::kInvalidArgument,
                    fmt::format("{}: a {} holds no connectivity: give the static mesh, or put it "
                                "beside as STEM.static.wrl (or .obj, .off, .ply, .drc)",
                                input, animation_format_name(format)));
  }
  std::optional<StaticMesh> mesh;
  if (!mesh_name.empty()) {
    FAMC_ASSIGN_OR_RETURN(mesh, read_static_mesh(mesh_name));
  }
  FAMC_ASSIGN_OR_RETURN(const std::vector<uint8_t> bytes, read_file(input));
  return parse_one(format, bytes.data(), bytes.size(), input, mesh ? &*mesh : nullptr, mesh_name);
}

Status write_animation(const std::string& path, const Animation& a) {
  if (is_gltf_path(path)) return write_gltf(path, a);  // output only: codec/mesh/gltf_writer.h
  FAMC_ASSIGN_OR_RETURN(const AnimationFormat format, animation_format_from_path(path));
  if (format == AnimationFormat::kMeshPattern) return formats::write_pattern(path, a);
  if (format == AnimationFormat::kMeshFolder)
    return Status(StatusCode::kInvalidArgument,
                  path + ": to write mesh frames, give a pattern such as DIR/f%04d.ply");
  auto bytes = encode_animation(format, a);
  if (!bytes.ok()) return Status(bytes.status().code(), path + ": " + bytes.status().message());
  return write_file_atomic(path, bytes.value());
}

}  // namespace famc
