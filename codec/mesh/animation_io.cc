#include "codec/mesh/animation_io.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <optional>
#include <string_view>

#include "codec/io/file_io.h"
#include "codec/io/float_text.h"
#include "codec/mesh/gltf_writer.h"
#include "codec/mesh/mesh_io.h"
#include "codec/mesh/text_numbers.h"
#include "codec/mesh/vrml_reader.h"

namespace famc {

namespace {

static_assert(sizeof(Vec3f) == 3 * sizeof(float), "Vec3f lists are copied as float arrays");

constexpr size_t kMaxCount = static_cast<size_t>(std::numeric_limits<int32_t>::max());
constexpr size_t kNone = static_cast<size_t>(-1);

Status line_error(const std::string& name, int line, StatusCode code, const std::string& msg) {
  return Status(code, fmt::format("{}:{}: {}", name, line, msg));
}

Status byte_error(const std::string& name, size_t offset, StatusCode code, const std::string& msg) {
  return Status(code, fmt::format("{}: byte {}: {}", name, offset, msg));
}

Status io_error(const std::string& path, const char* what) {
  return Status(StatusCode::kIoError, path + ": " + what + ": " + std::strerror(errno));
}

std::string quote(std::string_view s) {
  constexpr size_t kMax = 40;
  if (s.size() > kMax) return fmt::format("'{}...'", s.substr(0, kMax));
  return fmt::format("'{}'", s);
}

std::string lower_extension(const std::string& path) {
  const size_t dot = path.find_last_of("./");
  std::string ext;
  if (dot != std::string::npos && path[dot] == '.') ext = path.substr(dot + 1);
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

bool is_regular_file(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

void flatten(const std::vector<Vec3f>& v, std::vector<float>& out) {
  out.resize(v.size() * 3);
  if (!v.empty()) std::memcpy(out.data(), v.data(), v.size() * sizeof(Vec3f));
}

void append_flat(const std::vector<Vec3f>& v, std::vector<float>& out) {
  const float* p = v.empty() ? nullptr : v.front().data();
  if (p) out.insert(out.end(), p, p + v.size() * 3);
}

bool same_bits(const std::vector<Vec3f>& a, const std::vector<Vec3f>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(Vec3f)) == 0);
}

// ---------------------------------------------------------------------------------------------
// Frame patterns: exactly one %d, %i or %u (flags "-+ 0", width and precision of at most two
// digits, so that a name stays short), and %% for a literal '%'.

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

// The conversion character of `pattern`, or why it is no frame pattern.
StatusOr<char> pattern_conversion(const std::string& pattern) {
  auto bad = [&](const char* why) {
    return Status(StatusCode::kInvalidArgument, fmt::format("'{}': {}", pattern, why));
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

// ---------------------------------------------------------------------------------------------
// Binary helpers

constexpr bool kHostLittleEndian = __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__;

uint32_t load_u32(const uint8_t* p, bool big_endian) {
  uint32_t v = 0;
  std::memcpy(&v, p, 4);
  return big_endian == kHostLittleEndian ? __builtin_bswap32(v) : v;
}

int32_t load_i32(const uint8_t* p, bool big_endian) {
  return static_cast<int32_t>(load_u32(p, big_endian));
}

float load_f32(const uint8_t* p, bool big_endian) {
  const uint32_t u = load_u32(p, big_endian);
  float f = 0;
  std::memcpy(&f, &u, 4);
  return f;
}

void store_u32(uint8_t* p, uint32_t v, bool big_endian) {
  if (big_endian == kHostLittleEndian) v = __builtin_bswap32(v);
  std::memcpy(p, &v, 4);
}

void store_f32(uint8_t* p, float f, bool big_endian) {
  uint32_t u = 0;
  std::memcpy(&u, &f, 4);
  store_u32(p, u, big_endian);
}

// `count` float32 from `p` in one copy (swapped in place when the byte orders differ); returns
// the index of the first value that is not finite, or kNone.
size_t load_floats(const uint8_t* p, size_t count, bool big_endian, float* out) {
  if (count == 0) return kNone;
  std::memcpy(out, p, count * 4);
  if (big_endian == kHostLittleEndian) {
    for (size_t i = 0; i < count; ++i) {
      uint32_t u = 0;
      std::memcpy(&u, out + i, 4);
      u = __builtin_bswap32(u);
      std::memcpy(out + i, &u, 4);
    }
  }
  for (size_t i = 0; i < count; ++i)
    if (!std::isfinite(out[i])) return i;
  return kNone;
}

void store_floats(uint8_t* p, const float* v, size_t count, bool big_endian) {
  if (count == 0) return;
  if (big_endian != kHostLittleEndian) {
    std::memcpy(p, v, count * 4);
    return;
  }
  for (size_t i = 0; i < count; ++i) store_f32(p + 4 * i, v[i], big_endian);
}

struct Field {
  size_t offset;
  size_t size;
  const char* name;
};

// The header field that a file of `size` bytes ends inside.
Status truncated_header(const std::string& name, size_t size, const Field* fields, size_t count,
                        size_t header_size) {
  for (size_t i = 0; i < count; ++i)
    if (fields[i].offset + fields[i].size > size)
      return byte_error(name, fields[i].offset, StatusCode::kTruncated,
                        fmt::format("{}: the file ends at byte {}, inside the {}-byte header",
                                    fields[i].name, size, header_size));
  return Status();
}

// `frames` x `points` x 3 float32 from byte `at` to the end of the file, exactly.
StatusOr<std::vector<float>> load_frames(const uint8_t* data, size_t size, size_t at, size_t frames,
                                         size_t points, bool big_endian, const std::string& name,
                                         const char* what) {
  const size_t per_frame = points * 12;  // points < 2^31: no overflow
  const size_t available = size - at;
  if (frames > available / per_frame) {
    const size_t complete = available / per_frame;
    return byte_error(name, size, StatusCode::kTruncated,
                      fmt::format("the file ends {} {} {} of {} ({} points, {} bytes a {} from "
                                  "byte {})",
                                  available % per_frame == 0 ? "before" : "inside", what,
                                  complete + 1, frames, points, per_frame, what, at));
  }
  const size_t end = at + frames * per_frame;
  if (end != size)
    return byte_error(name, end, StatusCode::kInvalidStream,
                      fmt::format("{} bytes after the last {}", size - end, what));
  std::vector<float> values(frames * points * 3);
  const size_t bad = load_floats(data + at, values.size(), big_endian, values.data());
  if (bad != kNone)
    return byte_error(name, at + 4 * bad, StatusCode::kInvalidStream,
                      fmt::format("{} {} point {}: {} is not a finite coordinate", what,
                                  bad / (points * 3), bad / 3 % points, values[bad]));
  return values;
}

// ---------------------------------------------------------------------------------------------
// PC2

constexpr char kPc2Magic[12] = {'P', 'O', 'I', 'N', 'T', 'C', 'A', 'C', 'H', 'E', '2', '\0'};
constexpr size_t kPc2Header = 32;

StatusOr<Animation> parse_pc2(const uint8_t* d, size_t size, const std::string& name,
                              const StaticMesh& mesh, const std::string& mesh_name) {
  if (size > 0 && std::memcmp(d, kPc2Magic, std::min<size_t>(size, 12)) != 0)
    return byte_error(name, 0, StatusCode::kInvalidStream,
                      "not a PC2 point cache: the file does not start with \"POINTCACHE2\\0\"");
  static constexpr Field kFields[] = {{0, 12, "the signature"}, {12, 4, "version"},
                                      {16, 4, "numPoints"},     {20, 4, "startFrame"},
                                      {24, 4, "sampleRate"},    {28, 4, "numSamples"}};
  FAMC_TRY(truncated_header(name, size, kFields, 6, kPc2Header));
  const int32_t version = load_i32(d + 12, false);
  if (version != 1)
    return byte_error(name, 12, StatusCode::kUnsupported,
                      fmt::format("PC2 version {} is not supported (1 is)", version));
  const int32_t points = load_i32(d + 16, false);
  if (points <= 0)
    return byte_error(name, 16, StatusCode::kInvalidStream,
                      fmt::format("numPoints {} must be > 0", points));
  const float sample_rate = load_f32(d + 24, false);
  const int32_t samples = load_i32(d + 28, false);
  if (samples <= 0)
    return byte_error(name, 28, StatusCode::kInvalidStream,
                      fmt::format("numSamples {} must be > 0", samples));
  if (static_cast<size_t>(points) != mesh.coords.size())
    return byte_error(
        name, 16, StatusCode::kInvalidStream,
        fmt::format("numPoints {}, but {} has {} vertices", points, mesh_name, mesh.coords.size()));
  Animation a;
  FAMC_ASSIGN_OR_RETURN(a.coords, load_frames(d, size, kPc2Header, static_cast<size_t>(samples),
                                              static_cast<size_t>(points), false, name, "sample"));
  a.mesh = mesh;
  a.frames = static_cast<size_t>(samples);
  a.keys = uniform_keys(a.frames);
  // sampleRate is the frame step between samples; one frame a second without a usable one.
  const bool rate_ok = std::isfinite(sample_rate) && sample_rate > 0;
  a.duration = static_cast<double>(a.frames) * (rate_ok ? static_cast<double>(sample_rate) : 1.0);
  return a;
}

std::vector<uint8_t> format_pc2(const Animation& a) {
  std::vector<uint8_t> out(kPc2Header + a.coords.size() * 4);
  std::memcpy(out.data(), kPc2Magic, 12);
  store_u32(&out[12], 1, false);
  store_u32(&out[16], static_cast<uint32_t>(a.vertices()), false);
  store_f32(&out[20], 0.0f, false);
  store_f32(&out[24], static_cast<float>(a.duration / static_cast<double>(a.frames)), false);
  store_u32(&out[28], static_cast<uint32_t>(a.frames), false);
  store_floats(&out[kPc2Header], a.coords.data(), a.coords.size(), false);
  return out;
}

// ---------------------------------------------------------------------------------------------
// MDD

void keys_from_times(const std::vector<float>& t, Animation& a) {
  const size_t n = t.size();
  a.keys = uniform_keys(n);
  a.duration = static_cast<double>(n);
  if (n < 2) return;
  const double t0 = static_cast<double>(t[0]);
  const double span = static_cast<double>(t[n - 1]) - t0;
  if (!(span > 0) || !std::isfinite(span)) return;
  for (size_t f = 1; f < n; ++f)
    if (t[f] < t[f - 1]) return;
  // Evenly spaced times, to float precision, give the uniform keys exactly.
  const double tolerance = std::min(1e-6, 0.01 / static_cast<double>(n - 1));
  std::vector<float> keys(n);
  bool uniform = true;
  for (size_t f = 0; f < n; ++f) {
    keys[f] = std::min(1.0f, static_cast<float>((static_cast<double>(t[f]) - t0) / span));
    if (std::fabs(static_cast<double>(keys[f]) - static_cast<double>(a.keys[f])) > tolerance)
      uniform = false;
  }
  if (!uniform) a.keys = std::move(keys);
  a.duration = span * static_cast<double>(n) / static_cast<double>(n - 1);
}

StatusOr<Animation> parse_mdd(const uint8_t* d, size_t size, const std::string& name,
                              const StaticMesh& mesh, const std::string& mesh_name) {
  static constexpr Field kFields[] = {{0, 4, "numFrames"}, {4, 4, "numPoints"}};
  FAMC_TRY(truncated_header(name, size, kFields, 2, 8));
  const int32_t frames = load_i32(d, true);
  if (frames <= 0)
    return byte_error(name, 0, StatusCode::kInvalidStream,
                      fmt::format("numFrames {} must be > 0", frames));
  const int32_t points = load_i32(d + 4, true);
  if (points <= 0)
    return byte_error(name, 4, StatusCode::kInvalidStream,
                      fmt::format("numPoints {} must be > 0", points));
  if (static_cast<size_t>(points) != mesh.coords.size())
    return byte_error(
        name, 4, StatusCode::kInvalidStream,
        fmt::format("numPoints {}, but {} has {} vertices", points, mesh_name, mesh.coords.size()));
  const size_t n = static_cast<size_t>(frames);
  if (n > (size - 8) / 4)
    return byte_error(name, size, StatusCode::kTruncated,
                      fmt::format("the file ends inside the {} frame times (from byte 8)", n));
  std::vector<float> times(n);
  const size_t bad = load_floats(d + 8, n, true, times.data());
  if (bad != kNone)
    return byte_error(name, 8 + 4 * bad, StatusCode::kInvalidStream,
                      fmt::format("the time of frame {} is not finite", bad));
  Animation a;
  FAMC_ASSIGN_OR_RETURN(a.coords, load_frames(d, size, 8 + 4 * n, n, static_cast<size_t>(points),
                                              true, name, "frame"));
  a.mesh = mesh;
  a.frames = n;
  keys_from_times(times, a);
  return a;
}

std::vector<uint8_t> format_mdd(const Animation& a) {
  const size_t n = a.frames;
  std::vector<uint8_t> out(8 + 4 * n + a.coords.size() * 4);
  store_u32(&out[0], static_cast<uint32_t>(n), true);
  store_u32(&out[4], static_cast<uint32_t>(a.vertices()), true);
  const bool uniform = a.keys == uniform_keys(n);
  const double step = a.duration / static_cast<double>(n);
  for (size_t f = 0; f < n; ++f) {
    const double t = uniform ? static_cast<double>(f) * step
                             : static_cast<double>(a.keys[f]) * step * static_cast<double>(n - 1);
    store_f32(&out[8 + 4 * f], static_cast<float>(t), true);
  }
  store_floats(&out[8 + 4 * n], a.coords.data(), a.coords.size(), true);
  return out;
}

// ---------------------------------------------------------------------------------------------
// Canonical text

// The lines holding a token, split at blanks ('\r' is one); the first kMax tokens are kept.
class TextLines {
 public:
  static constexpr size_t kMax = 5;

  TextLines(const char* begin, const char* end) : p_(begin), end_(end) {}

  bool next() {
    while (p_ < end_) {
      ++line_;
      const char* e = static_cast<const char*>(std::memchr(p_, '\n', size_t(end_ - p_)));
      if (!e) e = end_;
      count_ = 0;
      for (const char* q = p_; q < e;) {
        if (blank(*q)) {
          ++q;
          continue;
        }
        const char* w = q;
        while (q < e && !blank(*q)) ++q;
        if (count_ < kMax) tok_[count_] = std::string_view(w, size_t(q - w));
        ++count_;
      }
      p_ = e < end_ ? e + 1 : end_;
      if (count_ > 0) return true;
    }
    return false;
  }

  int line() const { return line_; }
  size_t count() const { return count_; }
  std::string_view tok(size_t i) const { return tok_[i]; }
  size_t remaining() const { return size_t(end_ - p_); }

 private:
  static bool blank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }

  const char* p_;
  const char* end_;
  int line_ = 0;
  size_t count_ = 0;
  std::string_view tok_[kMax];
};

Status read_text_vectors(TextLines& in, const std::string& name, size_t frames, size_t count,
                         const char* what, std::vector<float>& out) {
  // At most one vector a 6 bytes ("0 0 0\n") of what is left: no allocation beyond the file.
  out.reserve(std::min(frames * count, in.remaining() / 6 + 1) * 3);
  for (size_t f = 0; f < frames; ++f) {
    for (size_t i = 0; i < count; ++i) {
      if (!in.next())
        return line_error(name, in.line(), StatusCode::kTruncated,
                          fmt::format("expected {} {} of frame {} ({} frames x {}), found end of "
                                      "file",
                                      what, i, f, frames, count));
      if (in.count() != 3)
        return line_error(name, in.line(), StatusCode::kInvalidStream,
                          fmt::format("expected 3 numbers ({} {} of frame {}), found {}", what, i,
                                      f, in.count()));
      for (size_t k = 0; k < 3; ++k) {
        float v = 0;
        if (!mesh_text::parse_float(in.tok(k), v))
          return line_error(
              name, in.line(), StatusCode::kInvalidStream,
              fmt::format("bad number {} ({} {} of frame {})", quote(in.tok(k)), what, i, f));
        out.push_back(v);
      }
    }
  }
  return Status();
}

bool parse_count(std::string_view s, size_t& out) {
  return mesh_text::parse_int(s, out) && out <= kMaxCount;
}

StatusOr<Animation> parse_text(const char* b, const char* e, const std::string& name,
                               const StaticMesh& mesh, const std::string& mesh_name) {
  TextLines in(b, e);
  size_t frames = 0, vertices = 0;
  if (!in.next())
    return line_error(name, 1, StatusCode::kTruncated,
                      "empty file: expected 'frames F vertices V'");
  if (in.count() != 4 || in.tok(0) != "frames" || in.tok(2) != "vertices" ||
      !parse_count(in.tok(1), frames) || !parse_count(in.tok(3), vertices) || frames == 0)
    return line_error(name, in.line(), StatusCode::kInvalidStream,
                      "expected 'frames F vertices V' (F > 0)");
  if (vertices != mesh.coords.size())
    return line_error(
        name, in.line(), StatusCode::kInvalidStream,
        fmt::format("{} vertices, but {} has {}", vertices, mesh_name, mesh.coords.size()));
  Animation a;
  FAMC_TRY(read_text_vectors(in, name, frames, vertices, "vertex", a.coords));
  // Then "normals F count N" (the decoder's; "normals F N" too) and this project's colours.
  while (in.next()) {
    const std::string_view head = in.tok(0);
    const bool normals = head == "normals";
    if (!normals && head != "colors") {
      float number = 0;
      if (mesh_text::parse_float(head, number))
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
    const bool with_count_word = in.count() == 4 && in.tok(2) == "count";
    if (!(in.count() == 3 || with_count_word) || !parse_count(in.tok(1), f) ||
        !parse_count(in.tok(with_count_word ? 3 : 2), count))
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
    FAMC_TRY(read_text_vectors(in, name, frames, count, what, out));
  }
  a.mesh = mesh;
  a.frames = frames;
  a.keys = uniform_keys(frames);
  a.duration = static_cast<double>(frames);
  return a;
}

std::string format_text(const Animation& a) {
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

// ---------------------------------------------------------------------------------------------
// VRML

StatusOr<Animation> parse_vrml(std::string_view text, const std::string& name,
                               const StaticMesh* given, const std::string& mesh_name) {
  Animation a;
  if (given) {
    a.mesh = *given;
  } else {
    FAMC_ASSIGN_OR_RETURN(a.mesh, parse_vrml_static_mesh(text, name));
  }
  const std::string& of = given ? mesh_name : std::string("the IndexedFaceSet");
  FAMC_ASSIGN_OR_RETURN(const VrmlAnimationNodes nodes, parse_vrml_animation_nodes(text, name));
  const VrmlInterpolator *coord = nullptr, *normal = nullptr, *color = nullptr;
  for (const VrmlInterpolator& n : nodes.interpolators) {
    const VrmlInterpolator*& slot = n.type == "CoordinateInterpolator" ? coord
                                    : n.type == "NormalInterpolator"   ? normal
                                                                       : color;
    if (slot)
      return line_error(name, n.line, StatusCode::kUnsupported,
                        fmt::format("a second {} (the first is at line {}): one animated mesh a "
                                    "file is supported",
                                    n.type, slot->line));
    slot = &n;
  }
  if (!coord)
    return Status(StatusCode::kInvalidStream,
                  name + ": no CoordinateInterpolator: a static mesh, not an animation");
  const std::vector<float>& keys = coord->keys;
  const int key_line = coord->key_line ? coord->key_line : coord->line;
  if (keys.empty())
    return line_error(name, key_line, StatusCode::kInvalidStream,
                      "the CoordinateInterpolator has no key");
  for (size_t f = 0; f < keys.size(); ++f) {
    if (keys[f] < 0 || keys[f] > 1)
      return line_error(name, key_line, StatusCode::kInvalidStream,
                        fmt::format("key {} ({}) is outside [0, 1]", f, keys[f]));
    if (f > 0 && keys[f] < keys[f - 1])
      return line_error(name, key_line, StatusCode::kInvalidStream,
                        fmt::format("key {} ({}) is below key {} ({}): keys never decrease", f,
                                    keys[f], f - 1, keys[f - 1]));
  }
  const size_t frames = keys.size();
  auto take = [&](const VrmlInterpolator& n, size_t count, const char* what, const char* per,
                  std::vector<float>& out) -> Status {
    if (&n != coord && n.keys != keys)
      return line_error(name, n.key_line ? n.key_line : n.line, StatusCode::kInvalidStream,
                        fmt::format("the {} keys ({}) differ from the CoordinateInterpolator's "
                                    "({}, line {}): one set of keys animates every attribute",
                                    n.type, n.keys.size(), frames, key_line));
    if (count == 0)
      return line_error(name, n.line, StatusCode::kInvalidStream,
                        fmt::format("a {}, but {} has no {} to animate", n.type, of, what));
    if (n.key_values.size() / count != frames || n.key_values.size() % count != 0)
      return line_error(
          name, n.key_value_line ? n.key_value_line : n.line, StatusCode::kInvalidStream,
          fmt::format("the {} keyValue holds {} {}, expected {} keys x {} {} of {} "
                      "= {}",
                      n.type, n.key_values.size(), what, frames, count, per, of, frames * count));
    flatten(n.key_values, out);
    return Status();
  };
  FAMC_TRY(take(*coord, a.mesh.coords.size(), "points", "vertices", a.coords));
  if (normal) FAMC_TRY(take(*normal, a.mesh.normals.size(), "normals", "normals", a.normals));
  if (color) FAMC_TRY(take(*color, a.mesh.colors.size(), "colours", "colours", a.colors));
  a.frames = frames;
  a.keys = keys;
  a.duration = nodes.cycle_interval;
  return a;
}

void append_interpolator(std::string& out, const char* indent, const char* def, const char* type,
                         const std::vector<float>& keys, const std::vector<float>& values) {
  char buf[kFloatTextMax];
  out += fmt::format("{0}DEF {1} {2} {{\n{0}\tkey [\n", indent, def, type);
  for (float k : keys) {
    out += indent;
    out += "\t\t";
    out.append(buf, format_float_g9(k, buf));
    out += '\n';
  }
  out += fmt::format("{0}\t]\n{0}\tkeyValue [\n", indent);
  // The reference's layout: one "x y z," a line.
  for (size_t i = 0; i + 2 < values.size(); i += 3) {
    out += indent;
    out += "\t\t";
    for (size_t k = 0; k < 3; ++k) {
      if (k > 0) out += ' ';
      out.append(buf, format_float_g9(values[i + k], buf));
    }
    out += ",\n";
  }
  out += fmt::format("{0}\t]\n{0}}}\n", indent);
}

StatusOr<std::string> format_vrml(const Animation& a) {
  FAMC_ASSIGN_OR_RETURN(const std::vector<uint8_t> mesh_bytes,
                        encode_static_mesh(MeshFormat::kVrml, a.mesh));
  std::string out(mesh_bytes.begin(), mesh_bytes.end());
  // The interpolators go into the Group's children, after the Shape, as in the reference's
  // inputs; as top-level nodes should the static mesh writer's layout ever change.
  static constexpr std::string_view kGroupEnd = "\t]\n}\n";
  const bool inside = out.size() >= kGroupEnd.size() &&
                      out.compare(out.size() - kGroupEnd.size(), kGroupEnd.size(), kGroupEnd) == 0;
  if (inside) out.resize(out.size() - kGroupEnd.size());
  const char* indent = inside ? "\t\t" : "";
  append_interpolator(out, indent, "ci", "CoordinateInterpolator", a.keys, a.coords);
  if (!a.normals.empty())
    append_interpolator(out, indent, "ni", "NormalInterpolator", a.keys, a.normals);
  if (!a.colors.empty())
    append_interpolator(out, indent, "cli", "ColorInterpolator", a.keys, a.colors);
  // Shortest text that reads back as the same double.
  out += fmt::format("{0}DEF ts TimeSensor {{\n{0}\tcycleInterval {1}\n{0}\tloop TRUE\n{0}}}\n",
                     indent, a.duration);
  if (inside) out += kGroupEnd;
  // co, no and cl are the DEF names the static mesh writer gives Coordinate, Normal and Color.
  out +=
      "ROUTE ts.fraction_changed TO ci.set_fraction\n"
      "ROUTE ci.value_changed TO co.point\n";
  if (!a.normals.empty())
    out +=
        "ROUTE ts.fraction_changed TO ni.set_fraction\n"
        "ROUTE ni.value_changed TO no.vector\n";
  if (!a.colors.empty())
    out +=
        "ROUTE ts.fraction_changed TO cli.set_fraction\n"
        "ROUTE cli.value_changed TO cl.color\n";
  return out;
}

// ---------------------------------------------------------------------------------------------
// Mesh frames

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

// Temporary files beside their destinations, renamed onto them by commit(); whatever is not
// committed is removed.
class PendingFiles {
 public:
  PendingFiles() = default;
  PendingFiles(const PendingFiles&) = delete;
  PendingFiles& operator=(const PendingFiles&) = delete;
  ~PendingFiles() {
    for (const auto& f : files_) ::unlink(f.first.c_str());
  }

  Status add(const std::string& path, const std::vector<uint8_t>& bytes) {
    FAMC_ASSIGN_OR_RETURN(std::string tmp,
                          write_temporary_beside(path, bytes.data(), bytes.size()));
    files_.emplace_back(std::move(tmp), path);
    return Status();
  }

  Status commit() {
    for (size_t i = 0; i < files_.size(); ++i) {
      if (std::rename(files_[i].first.c_str(), files_[i].second.c_str()) == 0) continue;
      Status st = io_error(files_[i].second, "cannot rename the temporary file onto it");
      // All or nothing: take back the files already renamed.
      for (size_t j = 0; j < i; ++j) ::unlink(files_[j].second.c_str());
      files_.erase(files_.begin(), files_.begin() + static_cast<std::ptrdiff_t>(i));
      return st;
    }
    files_.clear();
    return Status();
  }

 private:
  std::vector<std::pair<std::string, std::string>> files_;  // temporary, final
};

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

// STEM.static.EXT beside a point cache or text, or "".
std::string static_mesh_beside(const std::string& input) {
  const size_t slash = input.find_last_of('/');
  const size_t dot = input.find_last_of('.');
  const std::string stem = dot != std::string::npos && (slash == std::string::npos || dot > slash)
                               ? input.substr(0, dot)
                               : input;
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
    return parse_vrml(std::string_view(b, size), name, mesh, mesh_name);
  if (!mesh)
    return Status(StatusCode::kInvalidArgument,
                  fmt::format("{}: a {} holds no connectivity: the static mesh is needed", name,
                              animation_format_name(format)));
  switch (format) {
    case AnimationFormat::kPointCache2: return parse_pc2(data, size, name, *mesh, mesh_name);
    case AnimationFormat::kMdd: return parse_mdd(data, size, name, *mesh, mesh_name);
    case AnimationFormat::kCanonicalText: return parse_text(b, b + size, name, *mesh, mesh_name);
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
  if (has_conversion(path)) {
    FAMC_TRY(pattern_conversion(path).status());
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
    if (a.frames > kMaxCount || a.vertices() > kMaxCount)
      return Status(StatusCode::kInvalidArgument, "too many frames or vertices for a point cache");
  }
  switch (format) {
    case AnimationFormat::kVrml: {
      FAMC_ASSIGN_OR_RETURN(const std::string text, format_vrml(a));
      return std::vector<uint8_t>(text.begin(), text.end());
    }
    case AnimationFormat::kPointCache2: return format_pc2(a);
    case AnimationFormat::kMdd: return format_mdd(a);
    case AnimationFormat::kCanonicalText: {
      const std::string text = format_text(a);
      return std::vector<uint8_t>(text.begin(), text.end());
    }
    default: break;
  }
  return Status(StatusCode::kUnsupported,
                fmt::format("{} is not a single-file format", animation_format_name(format)));
}

StatusOr<Animation> read_animation(const std::string& input, const std::string& static_mesh) {
  FAMC_ASSIGN_OR_RETURN(const AnimationFormat format, animation_format_from_path(input));
  if (format == AnimationFormat::kMeshFolder || format == AnimationFormat::kMeshPattern) {
    FAMC_ASSIGN_OR_RETURN(
        const std::vector<std::string> files,
        format == AnimationFormat::kMeshFolder ? folder_files(input) : pattern_files(input));
    return animation_from_frames(files, static_mesh);
  }
  std::string mesh_name = static_mesh;
  if (mesh_name.empty() && format != AnimationFormat::kVrml) {
    mesh_name = static_mesh_beside(input);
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
  if (format == AnimationFormat::kMeshPattern) return write_pattern(path, a);
  if (format == AnimationFormat::kMeshFolder)
    return Status(StatusCode::kInvalidArgument,
                  path + ": to write mesh frames, give a pattern such as DIR/f%04d.ply");
  auto bytes = encode_animation(format, a);
  if (!bytes.ok()) return Status(bytes.status().code(), path + ": " + bytes.status().message());
  return write_file_atomic(path, bytes.value());
}

}  // namespace famc
