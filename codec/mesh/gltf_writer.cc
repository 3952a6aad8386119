#include "codec/mesh/gltf_writer.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <iterator>
#include <limits>

#include "codec/decoder/parallel.h"
#include "codec/io/base64.h"
#include "codec/io/file_io.h"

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

// A GLB file in the pieces it is written in: the header with the JSON chunk's, the JSON (padded
// with spaces), the BIN chunk's header, the buffer (padded with zeros); or, for .gltf, the JSON
// text alone.
// The file in pieces; `frames` (when not null): the morph targets' bytes, made in place in the
// animation, inside the BIN chunk at `frames_at` of `bin`.
struct GltfParts {
  std::vector<uint8_t> head, bin_head, bin;
  std::string json;
  const uint8_t* frames = nullptr;
  size_t frames_bytes = 0, frames_at = 0;
};

// `in_place`: a.coords, which the morph targets may be made in (a GLB of coordinates alone:
// the frames' memory is reused, not a fresh buffer of the same size faulted in after the
// decoding).
StatusOr<GltfParts> build_gltf(const Animation& a, const GltfOptions& options,
                               std::vector<float>* in_place = nullptr) {
  FAMC_TRY(validate_animation(a));
  const size_t v = a.vertices(), frames = a.frames;
  // glTF attributes are per vertex: normals and colours only when there is one per vertex.
  const bool normals = a.mesh.normals.size() == v;
  const bool animated_normals = normals && !a.normals.empty();
  const bool colors = a.mesh.colors.size() == v;
  const bool animated_colors = colors && !a.colors.empty();

  // Accessor counts, offsets and the GLB length are 32-bit; the weights are F x F floats.
  const double per_target = 3.0 * (1 + animated_normals + animated_colors);
  const double estimate =
      4.0 * (double(frames) * double(frames) + double(frames) * double(v) * per_target +
             double(v) * 9 + double(a.mesh.faces.size()) * 3);
  if (estimate > double(std::numeric_limits<uint32_t>::max()) - 1e6)
    return Status(
        StatusCode::kInvalidArgument,
        fmt::format("{} frames of {} vertices are too large for a glTF buffer (4 GiB)", frames, v));

  Builder b;
  b.bin.reserve(static_cast<size_t>(estimate));  // grown in place: no copies of the frames so far
  std::vector<float> base(v * 3), base_normals, base_colors;
  std::memcpy(base.data(), a.mesh.coords.data(), v * 3 * sizeof(float));
  std::string attributes = fmt::format("\"POSITION\":{}", b.add_vec3(base, true, true));
  if (normals) {
    base_normals.resize(v * 3);
    std::memcpy(base_normals.data(), a.mesh.normals.data(), v * 3 * sizeof(float));
    for (size_t i = 0; i < v; ++i) unit(&base_normals[i * 3]);
    attributes += fmt::format(",\"NORMAL\":{}", b.add_vec3(base_normals, false, true));
  }
  if (colors) {
    base_colors.resize(v * 3);
    std::memcpy(base_colors.data(), a.mesh.colors.data(), v * 3 * sizeof(float));
    // COLOR_0 floats must lie in [0, 1].
    for (float& x : base_colors) x = std::clamp(x, 0.0f, 1.0f);
    attributes += fmt::format(",\"COLOR_0\":{}", b.add_vec3(base_colors, false, true));
  }
  std::string indices;
  if (!a.mesh.faces.empty()) {
    std::vector<uint32_t> idx;
    idx.reserve(a.mesh.faces.size() * 3);
    for (const Face& f : a.mesh.faces)
      for (const int32_t i : f) idx.push_back(static_cast<uint32_t>(i));
    indices = fmt::format(",\"indices\":{}", b.add_indices(idx));
  }

  // The morph targets' deltas, frame after frame and in each frame POSITION, NORMAL, COLOR_0,
  // made in place in the buffer on the decoder's threads (each frame on its own: the same
  // bytes on any thread count), then described in that order.
  const size_t slot = v * 12, frame_bytes = (1 + animated_normals + animated_colors) * slot;
  const size_t first = b.bin.size();
  const bool outside = in_place && in_place->data() == a.coords.data() && options.binary &&
                       !animated_normals && !animated_colors;
  if (outside) {
    b.outside = frames * frame_bytes;
    b.outside_at = first;
  } else {
    b.bin.resize(first + frames * frame_bytes);
  }
  std::vector<std::array<float, 3>> lo(frames), hi(frames);
  decoder::parallel_for(
      frames, decoder::thread_count(options.threads), 1, [&](size_t f0, size_t f1) {
        for (size_t f = f0; f < f1; ++f) {
          float* out = outside ? in_place->data() + f * v * 3
                               : reinterpret_cast<float*>(b.bin.data() + first + f * frame_bytes);
          const float* key = a.frame_coords(f);
          lo[f].fill(std::numeric_limits<float>::infinity());
          hi[f].fill(-std::numeric_limits<float>::infinity());
          for (size_t i = 0; i < v * 3; ++i) {
            out[i] = exact_delta(base[i], key[i]);
            lo[f][i % 3] = std::min(lo[f][i % 3], out[i]);
            hi[f][i % 3] = std::max(hi[f][i % 3], out[i]);
          }
          out += v * 3;
          if (animated_normals) {
            std::memcpy(out, a.frame_normals(f), v * 3 * sizeof(float));
            for (size_t i = 0; i < v; ++i) unit(&out[i * 3]);
            for (size_t i = 0; i < v * 3; ++i) out[i] = exact_delta(base_normals[i], out[i]);
            out += v * 3;
          }
          if (animated_colors) {
            const float* key_colors = a.frame_colors(f);
            for (size_t i = 0; i < v * 3; ++i)
              out[i] = exact_delta(base_colors[i], std::clamp(key_colors[i], 0.0f, 1.0f));
          }
        }
      });
  std::string targets, weights, names;
  for (size_t f = 0; f < frames; ++f) {
    size_t at = first + f * frame_bytes;
    std::string t = fmt::format(
        "\"POSITION\":{}", b.describe_vec3(at, v,
                                           Builder::bounds_text({lo[f].begin(), lo[f].end()},
                                                                {hi[f].begin(), hi[f].end()})));
    if (animated_normals) t += fmt::format(",\"NORMAL\":{}", b.describe_vec3(at += slot, v, ""));
    if (animated_colors) t += fmt::format(",\"COLOR_0\":{}", b.describe_vec3(at += slot, v, ""));
    targets += fmt::format("{}{{{}}}", f ? "," : "", t);
    weights += f ? ",0" : "0";
    names += fmt::format("{}\"key {}\"", f ? "," : "", f);
  }

  // Keyframe f: target f at weight 1. Times strictly increasing, as glTF requires.
  std::vector<float> times(frames);
  for (size_t f = 0; f < frames; ++f) {
    times[f] = static_cast<float>(static_cast<double>(a.keys[f]) * a.duration);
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
      name, name, attributes, indices, a.mesh.faces.empty() ? 0 : 4, targets, weights, names, name,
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
  while (json.size() % 4) json += ' ';
  while (b.size() % 4) b.bin.push_back(0);
  const size_t total = 12 + 8 + json.size() + 8 + b.size();
  if (total > std::numeric_limits<uint32_t>::max())
    return Status(StatusCode::kInvalidArgument, "the animation is too large for a GLB file");
  auto u32 = [](std::vector<uint8_t>& out, size_t x) {
    for (int s = 0; s < 32; s += 8) out.push_back(static_cast<uint8_t>(x >> s));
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
  if (outside) {
    parts.frames = reinterpret_cast<const uint8_t*>(in_place->data());
    parts.frames_bytes = b.outside;
    parts.frames_at = b.outside_at;
  }
  return parts;
}

std::vector<BytePiece> pieces_of(const GltfParts& p) {
  std::vector<BytePiece> out = {{p.head.data(), p.head.size()},
                                {reinterpret_cast<const uint8_t*>(p.json.data()), p.json.size()},
                                {p.bin_head.data(), p.bin_head.size()}};
  if (!p.frames) {
    out.push_back({p.bin.data(), p.bin.size()});
    return out;
  }
  out.push_back({p.bin.data(), p.frames_at});
  out.push_back({p.frames, p.frames_bytes});
  out.push_back({p.bin.data() + p.frames_at, p.bin.size() - p.frames_at});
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

// `in_place`: see build_gltf.
Status write_gltf_file(const std::string& path, const Animation& a, GltfInterpolation interpolation,
                       std::vector<float>* in_place) {
  GltfOptions o;
  o.binary = lower_extension(path) == "glb";
  o.interpolation = interpolation;
  // The node takes the file's stem as its name.
  const size_t slash = path.find_last_of('/');
  std::string stem = path.substr(slash == std::string::npos ? 0 : slash + 1);
  stem = stem.substr(0, stem.find_last_of('.'));
  if (!stem.empty()) o.name = stem;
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
