#include "codec/mesh/gltf_writer.h"

#include <fmt/format.h>

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <iterator>
#include <limits>

#include "codec/decoder/parallel.h"
#include "codec/io/base64.h"
#include "codec/io/file_io.h"
#include "codec/io/temporary_file.h"

namespace famc {

namespace {

constexpr int kFloat = 5126;        // componentType FLOAT
constexpr int kUnsignedInt = 5125;  // componentType UNSIGNED_INT
constexpr int kArrayBuffer = 34962;
constexpr int kElementArrayBuffer = 34963;

std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      out += fmt::format("\\u{:04x}", static_cast<unsigned>(c));
    } else {
      out += c;
    }
  }
  return out + "\"";
}

// A float in JSON as the double it converts to exactly, so that a reader comparing the
// declared min/max with the float data finds them equal.
std::string json_float(float f) {
  return fmt::format("{}", static_cast<double>(f));
}

// The float delta d with base + d == key in float arithmetic, the nearest to key - base when
// there is none: the rounded difference, or one of its few neighbours, is it when it exists.
float exact_delta(float base, float key) {
  const float d0 = static_cast<float>(static_cast<double>(key) - static_cast<double>(base));
  if (base + d0 == key) return d0;
  float up = d0, down = d0;
  for (int step = 0; step < 4; ++step) {
    up = std::nextafter(up, std::numeric_limits<float>::infinity());
    if (base + up == key) return up;
    down = std::nextafter(down, -std::numeric_limits<float>::infinity());
    if (base + down == key) return down;
  }
  return d0;
}

void unit(float* n) {
  const double len = std::sqrt(double(n[0]) * n[0] + double(n[1]) * n[1] + double(n[2]) * n[2]);
  if (!(len > 0) || !std::isfinite(len)) {
    n[0] = n[1] = 0;
    n[2] = 1;
    return;
  }
  for (int k = 0; k < 3; ++k) n[k] = static_cast<float>(n[k] / len);
}

// The binary buffer and the JSON arrays that describe it, built together.
class Builder {
 public:
  // One bufferView per accessor, tightly packed (no byteStride needed), 4-byte aligned since
  // every component is 4 bytes.
  size_t add_vec3(const std::vector<float>& v, bool min_max, bool vertex_attribute) {
    return add(v.data(), v.size() * 4, v.size() / 3, "VEC3", kFloat,
               vertex_attribute ? kArrayBuffer : 0, min_max ? bounds(v.data(), v.size(), 3) : "");
  }
  size_t add_scalars(const std::vector<float>& v, bool min_max) {
    return add(v.data(), v.size() * 4, v.size(), "SCALAR", kFloat, 0,
               min_max ? bounds(v.data(), v.size(), 1) : "");
  }
  size_t add_indices(const std::vector<uint32_t>& v) {
    return add(v.data(), v.size() * 4, v.size(), "SCALAR", kUnsignedInt, kElementArrayBuffer, "");
  }

  // An accessor of `count` vectors already in the buffer at `offset`.
  size_t describe_vec3(size_t offset, size_t count, const std::string& min_max) {
    return describe(offset, count * 12, count, "VEC3", kFloat, kArrayBuffer, min_max);
  }
  static std::string bounds_text(const std::vector<float>& lo, const std::vector<float>& hi) {
    auto list = [](const std::vector<float>& x) {
      std::string s = "[";
      for (size_t k = 0; k < x.size(); ++k) s += (k ? "," : "") + json_float(x[k]);
      return s + "]";
    };
    return fmt::format(",\"min\":{},\"max\":{}", list(lo), list(hi));
  }

  // The buffer's length: `bin`, and the region kept outside it (`outside` bytes at
  // `outside_at`: the morph targets made in place in the animation's frames).
  size_t size() const { return bin.size() + outside; }
  std::vector<uint8_t> bin;
  size_t outside = 0, outside_at = 0;
  std::string views, accessors;

 private:
  static std::string bounds(const float* v, size_t size, size_t width) {
    std::vector<float> lo(width, std::numeric_limits<float>::infinity()),
        hi(width, -std::numeric_limits<float>::infinity());
    for (size_t i = 0; i < size; ++i) {
      lo[i % width] = std::min(lo[i % width], v[i]);
      hi[i % width] = std::max(hi[i % width], v[i]);
    }
    return bounds_text(lo, hi);
  }

  size_t add(const void* data, size_t bytes, size_t count, const char* type, int component,
             int target, const std::string& min_max) {
    const size_t offset = size(), at = bin.size();
    bin.resize(at + bytes);
    if (bytes) std::memcpy(bin.data() + at, data, bytes);
    return describe(offset, bytes, count, type, component, target, min_max);
  }
  size_t describe(size_t offset, size_t bytes, size_t count, const char* type, int component,
                  int target, const std::string& min_max) {
    const size_t index = count_++;
    views +=
        fmt::format("{}{{\"buffer\":0,\"byteOffset\":{},\"byteLength\":{}{}}}", index ? "," : "",
                    offset, bytes, target ? fmt::format(",\"target\":{}", target) : "");
    accessors +=
        fmt::format("{}{{\"bufferView\":{},\"componentType\":{},\"count\":{},\"type\":\"{}\"{}}}",
                    index ? "," : "", index, component, count, type, min_max);
    return index;
  }

  size_t count_ = 0;
};

}  // namespace

bool is_gltf_path(const std::string& path) {
  const std::string ext = lower_extension(path);
  return ext == "gltf" || ext == "glb";
}

namespace {

// What the file holds besides the morph targets' bytes: the base mesh as glTF takes it
// (normals unit length, colours clamped), the keys, and which attributes the targets animate.
struct GltfShape {
  const StaticMesh* mesh = nullptr;
  size_t vertices = 0, frames = 0;
  std::vector<float> keys;
  double duration = 1;
  bool normals = false, animated_normals = false, colors = false, animated_colors = false;
  std::vector<float> base, base_normals, base_colors;
  size_t frame_bytes() const { return (1 + animated_normals + animated_colors) * vertices * 12; }
};

Status check_size(size_t frames, size_t v, size_t faces, bool normals, bool colors) {
  // Accessor counts, offsets and the GLB length are 32-bit; the weights are F x F floats.
  const double per_target = 3.0 * (1 + normals + colors);
  const double estimate =
      4.0 * (double(frames) * double(frames) + double(frames) * double(v) * per_target +
             double(v) * 9 + double(faces) * 3);
  if (estimate > double(std::numeric_limits<uint32_t>::max()) - 1e6)
    return Status(
        StatusCode::kInvalidArgument,
        fmt::format("{} frames of {} vertices are too large for a glTF buffer (4 GiB)", frames, v));
  return Status();
}

GltfShape shape_of(const StaticMesh& mesh, size_t frames, std::vector<float> keys, double duration,
                   bool animated_normals, bool animated_colors) {
  GltfShape s;
  s.mesh = &mesh;
  s.vertices = mesh.num_vertices();
  s.frames = frames;
  s.keys = std::move(keys);
  s.duration = duration;
  const size_t v = s.vertices;
  // glTF attributes are per vertex: normals and colours only when there is one per vertex.
  s.normals = mesh.normals.size() == v;
  s.animated_normals = s.normals && animated_normals;
  s.colors = mesh.colors.size() == v;
  s.animated_colors = s.colors && animated_colors;
  s.base.resize(v * 3);
  std::memcpy(s.base.data(), mesh.coords.data(), v * 3 * sizeof(float));
  if (s.normals) {
    s.base_normals.resize(v * 3);
    std::memcpy(s.base_normals.data(), mesh.normals.data(), v * 3 * sizeof(float));
    for (size_t i = 0; i < v; ++i) unit(&s.base_normals[i * 3]);
  }
  if (s.colors) {
    s.base_colors.resize(v * 3);
    std::memcpy(s.base_colors.data(), mesh.colors.data(), v * 3 * sizeof(float));
    // COLOR_0 floats must lie in [0, 1].
    for (float& x : s.base_colors) x = std::clamp(x, 0.0f, 1.0f);
  }
  return s;
}

// One frame's morph target (POSITION, then NORMAL, then COLOR_0 deltas, as animated) into
// `out` (frame_bytes()), and the bounds of its POSITION deltas.
void frame_deltas(const GltfShape& s, const float* key, const float* key_normals,
                  const float* key_colors, float* out, std::array<float, 3>& lo,
                  std::array<float, 3>& hi) {
  const size_t v = s.vertices, n = v * 3;
  const float* base = s.base.data();
  // The rounded difference first, in blocks the compiler vectorises; exact_delta only in a
  // block where it misses somewhere (rare). A block is made apart: `out` may be `key`.
  constexpr size_t kBlock = 1024;
  float block[kBlock];
  for (size_t at = 0; at < n; at += kBlock) {
    const size_t size = std::min(n - at, kBlock);
    const float *k = key + at, *b = base + at;
    unsigned missed = 0;
    for (size_t i = 0; i < size; ++i) {
      const float d = static_cast<float>(static_cast<double>(k[i]) - static_cast<double>(b[i]));
      block[i] = d;
      missed |= b[i] + d != k[i];
    }
    if (missed)
      for (size_t i = 0; i < size; ++i)
        if (b[i] + block[i] != k[i]) block[i] = exact_delta(b[i], k[i]);
    std::memcpy(out + at, block, size * sizeof(float));
  }
  // The bounds over 12 lanes (4 vertices: lane j holds component j % 3), then per component.
  float lo12[12], hi12[12];
  std::fill(lo12, lo12 + 12, std::numeric_limits<float>::infinity());
  std::fill(hi12, hi12 + 12, -std::numeric_limits<float>::infinity());
  size_t tail = 0;
  for (; tail + 12 <= n; tail += 12)
    for (size_t j = 0; j < 12; ++j) {
      lo12[j] = out[tail + j] < lo12[j] ? out[tail + j] : lo12[j];
      hi12[j] = out[tail + j] > hi12[j] ? out[tail + j] : hi12[j];
    }
  lo.fill(std::numeric_limits<float>::infinity());
  hi.fill(-std::numeric_limits<float>::infinity());
  for (size_t j = 0; j < 12; ++j) {
    lo[j % 3] = std::min(lo[j % 3], lo12[j]);
    hi[j % 3] = std::max(hi[j % 3], hi12[j]);
  }
  for (; tail < n; ++tail) {
    lo[tail % 3] = std::min(lo[tail % 3], out[tail]);
    hi[tail % 3] = std::max(hi[tail % 3], out[tail]);
  }
  out += n;
  if (s.animated_normals) {
    std::memcpy(out, key_normals, v * 3 * sizeof(float));
    for (size_t i = 0; i < v; ++i) unit(&out[i * 3]);
    for (size_t i = 0; i < v * 3; ++i) out[i] = exact_delta(s.base_normals[i], out[i]);
    out += v * 3;
  }
  if (s.animated_colors)
    for (size_t i = 0; i < v * 3; ++i)
      out[i] = exact_delta(s.base_colors[i], std::clamp(key_colors[i], 0.0f, 1.0f));
}

// A GLB file in the pieces it is written in: the header with the JSON chunk's, the JSON (padded
// with spaces), the BIN chunk's header, the buffer (padded with zeros); or, for .gltf, the JSON
// text alone. The morph targets' bytes are not in `bin`: they go at `frames_at` of the BIN
// chunk (`frames` when given, else written apart).
struct GltfParts {
  std::vector<uint8_t> head, bin_head, bin;
  std::string json;
  const uint8_t* frames = nullptr;
  size_t frames_bytes = 0, frames_at = 0;
  std::vector<uint8_t> owned_frames;  // where `frames` points when not into the animation
};

// The widest a float prints in the JSON (json_float: "-1.1754943508222875e-38" and the like).
constexpr size_t kWidestFloat = 24;

// The file's parts, given the bounds of every target's POSITION deltas (`lo`, `hi`), or with
// null bounds as wide as any could print (to size the JSON before the frames are known). A
// GLB's JSON chunk is padded with spaces to `json_room` bytes when that is larger, so that the
// frames can be written where they go before their bounds are known (see GlbWriter); `bin`
// is the buffer for .gltf (base64 in the JSON), which must hold the targets then.
StatusOr<GltfParts> assemble_gltf(const GltfShape& s, const GltfOptions& options,
                                  const std::vector<std::array<float, 3>>* lo,
                                  const std::vector<std::array<float, 3>>* hi, size_t json_room,
                                  const std::vector<uint8_t>* targets_for_text = nullptr) {
  const size_t v = s.vertices, frames = s.frames;
  Builder b;
  b.bin.reserve(v * 12 * (1 + s.normals + s.colors) + s.mesh->faces.size() * 12 +
                frames * (frames + 1) * 4 + 64);
  std::string attributes = fmt::format("\"POSITION\":{}", b.add_vec3(s.base, true, true));
  if (s.normals)
    attributes += fmt::format(",\"NORMAL\":{}", b.add_vec3(s.base_normals, false, true));
  if (s.colors)
    attributes += fmt::format(",\"COLOR_0\":{}", b.add_vec3(s.base_colors, false, true));
  std::string indices;
  if (!s.mesh->faces.empty()) {
    std::vector<uint32_t> idx;
    idx.reserve(s.mesh->faces.size() * 3);
    for (const Face& f : s.mesh->faces)
      for (const int32_t i : f) idx.push_back(static_cast<uint32_t>(i));
    indices = fmt::format(",\"indices\":{}", b.add_indices(idx));
  }

  // The morph targets, frame after frame and in each frame POSITION, NORMAL, COLOR_0.
  const size_t slot = v * 12, frame_bytes = s.frame_bytes();
  const size_t first = b.bin.size();
  if (targets_for_text) {
    b.bin.insert(b.bin.end(), targets_for_text->begin(), targets_for_text->end());
  } else {
    b.outside = frames * frame_bytes;
    b.outside_at = first;
  }
  const std::string widest = "," + std::string(kWidestFloat, '0');
  const std::string widest_bounds =
      fmt::format(",\"min\":[{0}{1}{1}],\"max\":[{0}{1}{1}]", widest.substr(1), widest);
  std::string targets, weights, names;
  for (size_t f = 0; f < frames; ++f) {
    size_t at = first + f * frame_bytes;
    const std::string bounds = lo ? Builder::bounds_text({(*lo)[f].begin(), (*lo)[f].end()},
                                                         {(*hi)[f].begin(), (*hi)[f].end()})
                                  : widest_bounds;
    std::string t = fmt::format("\"POSITION\":{}", b.describe_vec3(at, v, bounds));
    if (s.animated_normals) t += fmt::format(",\"NORMAL\":{}", b.describe_vec3(at += slot, v, ""));
    if (s.animated_colors) t += fmt::format(",\"COLOR_0\":{}", b.describe_vec3(at += slot, v, ""));
    targets += fmt::format("{}{{{}}}", f ? "," : "", t);
    weights += f ? ",0" : "0";
    names += fmt::format("{}\"key {}\"", f ? "," : "", f);
  }

  // Keyframe f: target f at weight 1. Times strictly increasing, as glTF requires.
  std::vector<float> times(frames);
  for (size_t f = 0; f < frames; ++f) {
    times[f] = static_cast<float>(static_cast<double>(s.keys[f]) * s.duration);
    if (f > 0 && !(times[f] > times[f - 1]))
      times[f] = std::nextafter(times[f - 1], std::numeric_limits<float>::infinity());
  }
  const size_t input = b.add_scalars(times, true);
  std::vector<float> w(frames * frames, 0.0f);
  for (size_t f = 0; f < frames; ++f) w[f * frames + f] = 1.0f;
  const size_t output = b.add_scalars(w, false);

  const std::string name = json_string(options.name);
  const size_t bin_size = b.size();
  std::string json = fmt::format(
      "{{\"asset\":{{\"version\":\"2.0\",\"generator\":\"famc\"}},\"scene\":0,"
      "\"scenes\":[{{\"nodes\":[0]}}],\"nodes\":[{{\"mesh\":0,\"name\":{}}}],"
      "\"meshes\":[{{\"name\":{},\"primitives\":[{{\"attributes\":{{{}}}{},\"mode\":{},"
      "\"targets\":[{}]}}],\"weights\":[{}],\"extras\":{{\"targetNames\":[{}]}}}}],"
      "\"animations\":[{{\"name\":{},\"channels\":[{{\"sampler\":0,\"target\":{{\"node\":0,"
      "\"path\":\"weights\"}}}}],\"samplers\":[{{\"input\":{},\"output\":{},"
      "\"interpolation\":\"{}\"}}]}}],\"accessors\":[{}],\"bufferViews\":[{}],"
      "\"buffers\":[{{\"byteLength\":{}",
      name, name, attributes, indices, s.mesh->faces.empty() ? 0 : 4, targets, weights, names, name,
      input, output, options.interpolation == GltfInterpolation::kStep ? "STEP" : "LINEAR",
      b.accessors, b.views, bin_size);

  GltfParts parts;
  if (!options.binary) {
    json += ",\"uri\":\"data:application/octet-stream;base64," + base64(b.bin) + "\"}]}\n";
    parts.json = std::move(json);
    return parts;
  }
  json += "}]}";
  // GLB: header, JSON chunk padded with spaces, BIN chunk padded with zeros (4-byte aligned).
  while (json.size() % 4 || json.size() < json_room) json += ' ';
  while (b.size() % 4) b.bin.push_back(0);
  const size_t total = 12 + 8 + json.size() + 8 + b.size();
  if (total > std::numeric_limits<uint32_t>::max())
    return Status(StatusCode::kInvalidArgument, "the animation is too large for a GLB file");
  auto u32 = [](std::vector<uint8_t>& out, size_t x) {
    for (int k = 0; k < 32; k += 8) out.push_back(static_cast<uint8_t>(x >> k));
  };
  u32(parts.head, 0x46546C67);  // "glTF"
  u32(parts.head, 2);
  u32(parts.head, total);
  u32(parts.head, json.size());
  u32(parts.head, 0x4E4F534A);  // "JSON"
  u32(parts.bin_head, b.size());
  u32(parts.bin_head, 0x004E4942);  // "BIN\0"
  parts.json = std::move(json);
  parts.bin = std::move(b.bin);
  parts.frames_bytes = b.outside;
  parts.frames_at = b.outside_at;
  return parts;
}

// The JSON room of a GLB: its JSON with the widest bounds.
StatusOr<size_t> json_room(const GltfShape& s, const GltfOptions& options) {
  FAMC_ASSIGN_OR_RETURN(GltfParts widest, assemble_gltf(s, options, nullptr, nullptr, 0));
  return widest.json.size();
}

// `in_place`: a.coords, which the morph targets may be made in (a GLB of coordinates alone:
// the frames' memory is reused, not a fresh buffer of the same size faulted in after the
// decoding).
StatusOr<GltfParts> build_gltf(const Animation& a, const GltfOptions& options,
                               std::vector<float>* in_place = nullptr) {
  FAMC_TRY(validate_animation(a));
  const size_t v = a.vertices(), frames = a.frames;
  const GltfShape s =
      shape_of(a.mesh, frames, a.keys, a.duration, !a.normals.empty(), !a.colors.empty());
  FAMC_TRY(check_size(frames, v, a.mesh.faces.size(), s.animated_normals, s.animated_colors));
  // The deltas made on the decoder's threads (each frame on its own: the same bytes on any
  // thread count), in place in a.coords where it may be reused.
  const size_t frame_bytes = s.frame_bytes();
  const bool outside = in_place && in_place->data() == a.coords.data() && options.binary &&
                       !s.animated_normals && !s.animated_colors;
  std::vector<uint8_t> targets;
  if (!outside) targets.resize(frames * frame_bytes);
  std::vector<std::array<float, 3>> lo(frames), hi(frames);
  decoder::parallel_for(
      frames, decoder::thread_count(options.threads), 1, [&](size_t f0, size_t f1) {
        for (size_t f = f0; f < f1; ++f) {
          float* out = outside ? in_place->data() + f * v * 3
                               : reinterpret_cast<float*>(targets.data() + f * frame_bytes);
          frame_deltas(s, a.frame_coords(f), s.animated_normals ? a.frame_normals(f) : nullptr,
                       s.animated_colors ? a.frame_colors(f) : nullptr, out, lo[f], hi[f]);
        }
      });
  size_t room = 0;
  if (options.binary) {
    FAMC_ASSIGN_OR_RETURN(room, json_room(s, options));
  }
  FAMC_ASSIGN_OR_RETURN(GltfParts parts, assemble_gltf(s, options, &lo, &hi, room,
                                                       options.binary ? nullptr : &targets));
  if (options.binary) {
    if (!outside) parts.owned_frames = std::move(targets);
    parts.frames =
        outside ? reinterpret_cast<const uint8_t*>(in_place->data()) : parts.owned_frames.data();
  }
  return parts;
}

// The file's pieces in order, the empty ones left out; the morph targets' piece has null
// data when they are written apart (GlbWriter).
std::vector<BytePiece> pieces_of(const GltfParts& p) {
  const BytePiece all[] = {{p.head.data(), p.head.size()},
                           {reinterpret_cast<const uint8_t*>(p.json.data()), p.json.size()},
                           {p.bin_head.data(), p.bin_head.size()},
                           {p.bin.data(), p.frames_at},
                           {p.frames, p.frames_bytes},
                           {p.bin.data() + p.frames_at, p.bin.size() - p.frames_at}};
  std::vector<BytePiece> out;
  for (const BytePiece& piece : all)
    if (piece.size > 0) out.push_back(piece);
  return out;
}

}  // namespace

StatusOr<std::vector<uint8_t>> encode_gltf(const Animation& a, const GltfOptions& options) {
  FAMC_ASSIGN_OR_RETURN(GltfParts parts, build_gltf(a, options));
  std::vector<uint8_t> out;
  for (const BytePiece& piece : pieces_of(parts))
    out.insert(out.end(), piece.data, piece.data + piece.size);
  return out;
}

namespace {

GltfOptions file_options(const std::string& path, GltfInterpolation interpolation) {
  GltfOptions o;
  o.binary = lower_extension(path) == "glb";
  o.interpolation = interpolation;
  // The node takes the file's stem as its name.
  const size_t slash = path.find_last_of('/');
  std::string stem = path.substr(slash == std::string::npos ? 0 : slash + 1);
  stem = stem.substr(0, stem.find_last_of('.'));
  if (!stem.empty()) o.name = stem;
  return o;
}

// `in_place`: see build_gltf.
Status write_gltf_file(const std::string& path, const Animation& a, GltfInterpolation interpolation,
                       std::vector<float>* in_place) {
  const GltfOptions o = file_options(path, interpolation);
  // Written in its pieces: the frames are not copied once more into one block.
  auto parts = build_gltf(a, o, in_place);
  if (!parts.ok()) return Status(parts.status().code(), path + ": " + parts.status().message());
  return write_file_atomic(path, pieces_of(*parts));
}

}  // namespace

Status write_gltf(const std::string& path, const Animation& a, GltfInterpolation interpolation) {
  return write_gltf_file(path, a, interpolation, nullptr);
}

Status write_gltf(const std::string& path, Animation&& a, GltfInterpolation interpolation) {
  return write_gltf_file(path, a, interpolation, &a.coords);
}

}  // namespace famc

namespace famc {

struct GlbWriter::State {
  std::string path;
  GltfOptions options;
  GltfShape shape;
  size_t room = 0;       // of the JSON chunk
  size_t frames_at = 0;  // file offset of the first morph target
  TemporaryFile file;
  std::vector<std::array<float, 3>> lo, hi;
  std::vector<char> written;    // per frame
  std::vector<uint8_t> buffer;  // a call's morph targets, reused

  Status put(size_t at, const uint8_t* data, size_t size) {
    while (size > 0) {
      const ssize_t n = ::pwrite(file.fd(), data, size, static_cast<off_t>(at));
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0)
        return Status(StatusCode::kIoError, path + ": cannot write: " + std::strerror(errno));
      data += n;
      at += static_cast<size_t>(n);
      size -= static_cast<size_t>(n);
    }
    return Status();
  }
};

GlbWriter::GlbWriter(std::unique_ptr<State> state) : state_(std::move(state)) {}
GlbWriter::~GlbWriter() = default;

StatusOr<std::unique_ptr<GlbWriter>> GlbWriter::open(const std::string& path,
                                                     const StaticMesh& mesh, size_t frames,
                                                     std::vector<float> keys, double duration,
                                                     GltfInterpolation interpolation, int threads) {
  auto fail = [&](const Status& st) { return Status(st.code(), path + ": " + st.message()); };
  // The animation's rules but for the frames, which are checked as they come.
  if (Status st = validate_animation_shape(mesh, frames, keys, duration); !st.ok()) return fail(st);
  auto st = std::make_unique<State>();
  st->path = path;
  st->options = file_options(path, interpolation);
  st->options.threads = threads;
  if (!st->options.binary)
    return fail(
        Status(StatusCode::kInvalidArgument, "a GLB is written as its frames come, not a .gltf"));
  st->shape = shape_of(mesh, frames, std::move(keys), duration, false, false);
  if (Status s = check_size(frames, mesh.num_vertices(), mesh.faces.size(), false, false); !s.ok())
    return fail(s);
  // Where the frames go: the parts before them do not depend on their bounds, and the JSON
  // with the widest bounds is the room the real one gets.
  FAMC_ASSIGN_OR_RETURN(GltfParts widest,
                        assemble_gltf(st->shape, st->options, nullptr, nullptr, 0));
  st->room = widest.json.size();
  st->frames_at =
      widest.head.size() + widest.json.size() + widest.bin_head.size() + widest.frames_at;
  FAMC_ASSIGN_OR_RETURN(st->file, TemporaryFile::create_beside(path));
  // The file's exact size, every byte of which is written: its blocks reserved up front.
  preallocate(st->file.fd(), widest.head.size() + widest.json.size() + widest.bin_head.size() +
                                 widest.bin.size() + widest.frames_bytes);
  st->lo.resize(frames);
  st->hi.resize(frames);
  st->written.assign(frames, 0);
  return std::unique_ptr<GlbWriter>(new GlbWriter(std::move(st)));
}

Status GlbWriter::write_frames(size_t first, size_t count, const float* coords) {
  return write(first, count, coords, nullptr);
}

Status GlbWriter::write_frames_in_place(size_t first, size_t count, float* coords) {
  return write(first, count, coords, coords);
}

Status GlbWriter::write(size_t first, size_t count, const float* coords, float* in_place) {
  State& s = *state_;
  const size_t v = s.shape.vertices, frames = s.shape.frames;
  if (first > frames || count > frames - first)
    return Status(StatusCode::kInvalidArgument,
                  fmt::format("{}: frames {}..{} of {}", s.path, first, first + count, frames));
  for (size_t f = first; f < first + count; ++f)
    if (s.written[f])
      return Status(StatusCode::kInvalidArgument, fmt::format("{}: frame {} twice", s.path, f));
  // As validate_animation: every value finite (an exponent of all ones is not), the first
  // that is not looked for only when there is one.
  const size_t n = count * v * 3;
  uint32_t top = 0;
  for (size_t i = 0; i < n; ++i) {
    uint32_t bits;
    std::memcpy(&bits, &coords[i], 4);
    top |= (bits & 0x7f800000u) == 0x7f800000u;
  }
  for (size_t i = 0; i < n && top; ++i)
    if (!std::isfinite(coords[i]))
      return Status(StatusCode::kInvalidArgument,
                    fmt::format("{}: frame {}: vertices {} is not finite", s.path,
                                first + i / (v * 3), i / 3 % v));
  const size_t frame_bytes = s.shape.frame_bytes();
  if (!in_place) s.buffer.resize(count * frame_bytes);
  uint8_t* targets = in_place ? reinterpret_cast<uint8_t*>(in_place) : s.buffer.data();
  decoder::parallel_for(count, decoder::thread_count(s.options.threads), 1,
                        [&](size_t f0, size_t f1) {
                          for (size_t k = f0; k < f1; ++k)
                            frame_deltas(s.shape, coords + k * v * 3, nullptr, nullptr,
                                         reinterpret_cast<float*>(targets + k * frame_bytes),
                                         s.lo[first + k], s.hi[first + k]);
                        });
  FAMC_TRY(s.put(s.frames_at + first * frame_bytes, targets, count * frame_bytes));
  for (size_t f = first; f < first + count; ++f) s.written[f] = 1;
  return Status();
}

Status GlbWriter::finish() {
  State& s = *state_;
  for (size_t f = 0; f < s.shape.frames; ++f)
    if (!s.written[f])
      return Status(StatusCode::kInvalidArgument,
                    fmt::format("{}: frame {} was never written", s.path, f));
  FAMC_ASSIGN_OR_RETURN(GltfParts parts, assemble_gltf(s.shape, s.options, &s.lo, &s.hi, s.room));
  // Everything but the frames, around them.
  size_t at = 0;
  for (const BytePiece& piece : pieces_of(parts)) {
    if (piece.data == nullptr) {  // the frames, written already
      at += piece.size;
      continue;
    }
    FAMC_TRY(s.put(at, piece.data, piece.size));
    at += piece.size;
  }
  s.buffer = {};
  return s.file.commit(s.path);
}

}  // namespace famc
