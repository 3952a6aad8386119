#include "codec/mesh/formats/canonical_text.h"

#include <fmt/format.h>

#include <algorithm>
#include <string_view>

#include "codec/io/float_text.h"
#include "codec/mesh/formats/format_util.h"
#include "codec/mesh/formats/text_numbers.h"

namespace famc::formats {

namespace {

Status read_text_vectors(Lines& in, Tokens& tok, const std::string& name, size_t frames,
                         size_t count, const char* what, std::vector<float>& out) {
  // At most one vector a 6 bytes ("0 0 0\n") of what is left: no allocation beyond the file.
  out.reserve(std::min(frames * count, in.remaining() / 6 + 1) * 3);
  for (size_t f = 0; f < frames; ++f) {
    for (size_t i = 0; i < count; ++i) {
      if (!in.next(tok))
        return line_error(name, in.line(), StatusCode::kTruncated,
                          fmt::format("expected {} {} of frame {} ({} frames x {}), found end of "
                                      "file",
                                      what, i, f, frames, count));
      if (tok.size() != 3)
        return line_error(name, in.line(), StatusCode::kInvalidStream,
                          fmt::format("expected 3 numbers ({} {} of frame {}), found {}", what, i,
                                      f, tok.size()));
      for (size_t k = 0; k < 3; ++k) {
        float v = 0;
        if (!parse_float(tok[k], v))
          return line_error(
              name, in.line(), StatusCode::kInvalidStream,
              fmt::format("bad number {} ({} {} of frame {})", quote(tok[k]), what, i, f));
        out.push_back(v);
      }
    }
  }
  return Status();
}

bool parse_count(std::string_view s, size_t& out) {
  return parse_int(s, out) && out <= kMaxCount;
}

}  // namespace

StatusOr<Animation> parse_canonical_text(const char* b, const char* e, const std::string& name,
                                         const StaticMesh& mesh, const std::string& mesh_name) {
  Lines in(b, e, false);
  Tokens tok;
  size_t frames = 0, vertices = 0;
  if (!in.next(tok))
    return line_error(name, 1, StatusCode::kTruncated,
                      "empty file: expected 'frames F vertices V'");
  if (tok.size() != 4 || tok[0] != "frames" || tok[2] != "vertices" ||
      !parse_count(tok[1], frames) || !parse_count(tok[3], vertices) || frames == 0)
    return line_error(name, in.line(), StatusCode::kInvalidStream,
                      "expected 'frames F vertices V' (F > 0)");
  if (vertices != mesh.coords.size())
    return line_error(
        name, in.line(), StatusCode::kInvalidStream,
        fmt::format("{} vertices, but {} has {}", vertices, mesh_name, mesh.coords.size()));
  Animation a;
  FAMC_TRY(read_text_vectors(in, tok, name, frames, vertices, "vertex", a.coords));
  // Then "normals F count N" (the decoder's; "normals F N" too) and this project's colours.
  while (in.next(tok)) {
    const std::string_view head = tok[0];
    const bool normals = head == "normals";
    if (!normals && head != "colors") {
      float number = 0;
      if (parse_float(head, number))
        return line_error(name, in.line(), StatusCode::kInvalidStream,
                          fmt::format("more coordinate lines than the {} frames x {} vertices "
                                      "of line 1",
                                      frames, vertices));
      return line_error(name, in.line(), StatusCode::kInvalidStream,
                        fmt::format("expected 'normals F count N', 'colors F count C' or the "
                                    "end of the file, found {}",
                                    quote(head)));
    }
    const char* what = normals ? "normal" : "colour";
    const size_t want = normals ? mesh.normals.size() : mesh.colors.size();
    std::vector<float>& out = normals ? a.normals : a.colors;
    size_t f = 0, count = 0;
    const bool with_count_word = tok.size() == 4 && tok[2] == "count";
    if (!(tok.size() == 3 || with_count_word) || !parse_count(tok[1], f) ||
        !parse_count(tok[with_count_word ? 3 : 2], count))
      return line_error(name, in.line(), StatusCode::kInvalidStream,
                        fmt::format("expected '{} F count N'", head));
    if (!out.empty())
      return line_error(name, in.line(), StatusCode::kInvalidStream,
                        fmt::format("a second {} section", head));
    if (f != frames)
      return line_error(name, in.line(), StatusCode::kInvalidStream,
                        fmt::format("{} frames of {}s, but line 1 has {} frames", f, what, frames));
    if (count != want || count == 0)
      return line_error(name, in.line(), StatusCode::kInvalidStream,
                        fmt::format("{} {}s a frame, but {} has {}", count, what, mesh_name, want));
    FAMC_TRY(read_text_vectors(in, tok, name, frames, count, what, out));
  }
  a.mesh = mesh;
  a.frames = frames;
  a.keys = uniform_keys(frames);
  a.duration = static_cast<double>(frames);
  return a;
}

std::string format_canonical_text(const Animation& a) {
  std::string out;
  out.reserve((a.coords.size() + a.normals.size() + a.colors.size()) * 14 + 128);
  out += fmt::format("frames {} vertices {}\n", a.frames, a.vertices());
  append_vectors_text(a.coords.data(), a.coords.size() / 3, out);
  if (!a.normals.empty()) {
    out += fmt::format("normals {} count {}\n", a.frames, a.mesh.normals.size());
    append_vectors_text(a.normals.data(), a.normals.size() / 3, out);
  }
  if (!a.colors.empty()) {
    out += fmt::format("colors {} count {}\n", a.frames, a.mesh.colors.size());
    append_vectors_text(a.colors.data(), a.colors.size() / 3, out);
  }
  return out;
}

}  // namespace famc::formats
