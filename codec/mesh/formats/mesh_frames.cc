#include "codec/mesh/formats/mesh_frames.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "codec/io/file_io.h"
#include "codec/mesh/formats/format_util.h"
#include "codec/mesh/mesh_io.h"

namespace famc::formats {

namespace {

void append_flat(const std::vector<Vec3f>& v, std::vector<float>& out) {
  const float* p = v.empty() ? nullptr : v.front().data();
  if (p) out.insert(out.end(), p, p + v.size() * 3);
}

bool same_bits(const std::vector<Vec3f>& a, const std::vector<Vec3f>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(Vec3f)) == 0);
}

// Normals or colours over the frames: animated when some frame's differ from the static mesh's.
struct FrameAttribute {
  const char* what;
  std::vector<float> values;
  std::string missing;  // the first frame without them
  std::string differs;  // the first frame whose values differ from the static mesh's

  Status add(const std::vector<Vec3f>& reference, const std::vector<Vec3f>& frame,
             const std::string& file, const std::string& reference_name) {
    if (reference.empty()) return Status();  // nothing to animate
    if (frame.empty()) {
      if (missing.empty()) missing = file;
      return Status();
    }
    if (frame.size() != reference.size())
      return Status(StatusCode::kInvalidStream,
                    fmt::format("{}: {} {}, but {} has {}", file, frame.size(), what,
                                reference_name, reference.size()));
    if (differs.empty() && !same_bits(frame, reference)) differs = file;
    append_flat(frame, values);
    return Status();
  }

  Status finish(std::vector<float>& out, const std::string& reference_name) {
    if (differs.empty()) return Status();  // constant: not animated
    if (!missing.empty())
      return Status(StatusCode::kInvalidStream,
                    fmt::format("{}: no {}, but those of {} differ from {}'s: animated {} are "
                                "needed in every frame",
                                missing, what, differs, reference_name, what));
    out = std::move(values);
    return Status();
  }
};

}  // namespace

bool has_conversion(const std::string& s) {
  for (size_t i = 0; i < s.size(); ++i) {
    if (s[i] != '%') continue;
    if (i + 1 < s.size() && s[i + 1] == '%') {
      ++i;
      continue;
    }
    return true;
  }
  return false;
}

StatusOr<char> pattern_conversion(const std::string& pattern) {
  auto bad = [&](const char* why) {
    return Status(StatusCode::kInvalidArgument, fmt::format("{}: {}", pattern, why));
  };
  int conversions = 0;
  char type = 'd';
  for (size_t i = 0; i < pattern.size(); ++i) {
    if (pattern[i] != '%') continue;
    if (i + 1 < pattern.size() && pattern[i + 1] == '%') {
      ++i;
      continue;
    }
    size_t j = i + 1;
    while (j < pattern.size() && std::strchr("-+ 0", pattern[j]) && pattern[j] != '\0') ++j;
    auto digits = [&]() {
      size_t n = 0;
      while (j < pattern.size() && std::isdigit(static_cast<unsigned char>(pattern[j]))) ++j, ++n;
      return n;
    };
    if (digits() > 2) return bad("a frame pattern's width has at most two digits");
    if (j < pattern.size() && pattern[j] == '.') {
      ++j;
      if (digits() > 2) return bad("a frame pattern's precision has at most two digits");
    }
    if (j >= pattern.size() || (pattern[j] != 'd' && pattern[j] != 'i' && pattern[j] != 'u'))
      return bad("only one %d-style conversion (d, i or u) is allowed in a frame pattern");
    type = pattern[j];
    ++conversions;
    i = j;
  }
  if (conversions != 1) return bad("a frame pattern holds exactly one %d conversion");
  if (!mesh_format_from_path(pattern).ok())
    return bad("a frame pattern ends in .off, .obj, .ply, .drc or .wrl");
  return type;
}

std::string pattern_path(const std::string& pattern, char type, size_t index) {
  // The pattern was checked by pattern_conversion: one integer conversion, short widths.
  char buf[4096];
  const int n = type == 'u'
                    ? std::snprintf(buf, sizeof buf, pattern.c_str(), static_cast<unsigned>(index))
                    : std::snprintf(buf, sizeof buf, pattern.c_str(), static_cast<int>(index));
  if (n < 0) return "";
  return std::string(buf, std::min(static_cast<size_t>(n), sizeof buf - 1));
}

StatusOr<std::vector<std::string>> folder_files(const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::directory_iterator it(dir, ec);
  if (ec) return Status(StatusCode::kIoError, dir + ": cannot list the folder: " + ec.message());
  std::vector<std::string> names;
  for (; it != fs::directory_iterator(); it.increment(ec)) {
    if (ec) break;
    const std::string file = it->path().filename().string();
    if (file.empty() || file[0] == '.' || !mesh_format_from_path(file).ok()) continue;
    std::error_code type_ec;
    if (it->is_regular_file(type_ec)) names.push_back(file);
  }
  if (ec) return Status(StatusCode::kIoError, dir + ": cannot list the folder: " + ec.message());
  if (names.empty())
    return Status(StatusCode::kInvalidStream,
                  dir + ": no mesh file (.off, .obj, .ply, .drc, .wrl) in the folder");
  std::sort(names.begin(), names.end());
  const std::string ext = lower_extension(names[0]);
  for (const std::string& n : names)
    if (lower_extension(n) != ext)
      return Status(StatusCode::kInvalidStream,
                    fmt::format("{}: the folder holds both .{} and .{} meshes ({} and {}): the "
                                "frames are all of one kind",
                                dir, ext, lower_extension(n), names[0], n));
  const std::string prefix = dir.back() == '/' ? dir : dir + "/";
  for (std::string& n : names) n = prefix + n;
  return names;
}

StatusOr<std::vector<std::string>> pattern_files(const std::string& pattern) {
  FAMC_ASSIGN_OR_RETURN(const char type, pattern_conversion(pattern));
  std::vector<std::string> files;
  const size_t first = is_regular_file(pattern_path(pattern, type, 0)) ? 0 : 1;
  for (size_t i = first; i <= kMaxCount; ++i) {
    std::string path = pattern_path(pattern, type, i);
    if (!is_regular_file(path)) break;
    files.push_back(std::move(path));
  }
  if (files.empty())
    return Status(StatusCode::kIoError,
                  fmt::format("{}: no frame file: neither {} nor {} exists", pattern,
                              pattern_path(pattern, type, 0), pattern_path(pattern, type, 1)));
  return files;
}

StatusOr<Animation> animation_from_frames(const std::vector<std::string>& files,
                                          const std::string& static_mesh) {
  Animation a;
  const std::string& reference_name = static_mesh.empty() ? files[0] : static_mesh;
  if (!static_mesh.empty()) {
    FAMC_ASSIGN_OR_RETURN(a.mesh, read_static_mesh(static_mesh));
  }
  FrameAttribute normals{"normals", {}, {}, {}}, colors{"colours", {}, {}, {}};
  for (size_t f = 0; f < files.size(); ++f) {
    FAMC_ASSIGN_OR_RETURN(const StaticMesh m, read_static_mesh(files[f]));
    if (f == 0 && static_mesh.empty()) a.mesh = m;
    const StaticMesh& ref = a.mesh;
    if (m.coords.size() != ref.coords.size())
      return Status(StatusCode::kInvalidStream,
                    fmt::format("{}: {} vertices, but {} has {}: every frame has the same "
                                "vertices",
                                files[f], m.coords.size(), reference_name, ref.coords.size()));
    if (m.faces != ref.faces) {
      size_t i = 0;
      while (i < m.faces.size() && i < ref.faces.size() && m.faces[i] == ref.faces[i]) ++i;
      return Status(StatusCode::kInvalidStream,
                    fmt::format("{}: the faces differ from those of {} ({} and {} triangles, "
                                "first difference at triangle {}): the connectivity is constant",
                                files[f], reference_name, m.faces.size(), ref.faces.size(), i));
    }
    if (f == 0) a.coords.reserve(files.size() * ref.coords.size() * 3);
    append_flat(m.coords, a.coords);
    FAMC_TRY(normals.add(ref.normals, m.normals, files[f], reference_name));
    FAMC_TRY(colors.add(ref.colors, m.colors, files[f], reference_name));
  }
  FAMC_TRY(normals.finish(a.normals, reference_name));
  FAMC_TRY(colors.finish(a.colors, reference_name));
  a.frames = files.size();
  a.keys = uniform_keys(a.frames);
  a.duration = static_cast<double>(a.frames);
  return a;
}

Status write_pattern(const std::string& pattern, const Animation& a) {
  FAMC_ASSIGN_OR_RETURN(const char type, pattern_conversion(pattern));
  FAMC_ASSIGN_OR_RETURN(const MeshFormat format, mesh_format_from_path(pattern));
  FAMC_TRY(validate_animation(a));
  StaticMesh frame = a.mesh;
  PendingFiles pending;
  for (size_t f = 0; f < a.frames; ++f) {
    auto take = [](const float* v, size_t count, std::vector<Vec3f>& out) {
      out.resize(count);
      if (count) std::memcpy(out.data(), v, count * sizeof(Vec3f));
    };
    take(a.frame_coords(f), a.vertices(), frame.coords);
    if (!a.normals.empty()) take(a.frame_normals(f), a.mesh.normals.size(), frame.normals);
    if (!a.colors.empty()) take(a.frame_colors(f), a.mesh.colors.size(), frame.colors);
    const std::string path = pattern_path(pattern, type, f);
    auto bytes = encode_static_mesh(format, frame);
    if (!bytes.ok()) return Status(bytes.status().code(), path + ": " + bytes.status().message());
    FAMC_TRY(pending.add(path, bytes.value()));
  }
  return pending.commit();
}

}  // namespace famc::formats
