#include "codec/mesh/meshopt_frames.h"

#include <fmt/format.h>
#include <meshoptimizer.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <new>
#include <string>

namespace famc {

namespace {

// One buffer view of vertex elements: `count` elements of `stride` bytes, coded and decoded
// again by the vertex codec.
struct View {
  size_t stride = 0, count = 0;
  std::vector<unsigned char> data;

  StatusOr<size_t> code_and_decode() {
    if (count == 0) return size_t{0};
    std::vector<unsigned char> coded(meshopt_encodeVertexBufferBound(count, stride));
    coded.resize(
        meshopt_encodeVertexBuffer(coded.data(), coded.size(), data.data(), count, stride));
    if (coded.empty()) return Status(StatusCode::kInvalidArgument, "meshopt: nothing coded");
    std::vector<unsigned char> decoded(data.size());
    if (meshopt_decodeVertexBuffer(decoded.data(), count, stride, coded.data(), coded.size()) != 0)
      return Status(StatusCode::kInvalidArgument, "meshopt cannot decode its own vertex stream");
    data = std::move(decoded);
    return coded.size();
  }
};

// Appends the three values of `v` as integers of `bytes` bytes each, padded to 4 components.
void put(std::vector<unsigned char>& out, const int64_t v[3], int bytes) {
  for (int k = 0; k < 4; ++k) {
    const int64_t x = k < 3 ? v[k] : 0;
    unsigned char b[4];
    if (bytes == 1) {
      const auto y = static_cast<int8_t>(x);
      std::memcpy(b, &y, 1);
    } else if (bytes == 2) {
      const auto y = static_cast<int16_t>(x);
      std::memcpy(b, &y, 2);
    } else {
      const auto y = static_cast<int32_t>(x);
      std::memcpy(b, &y, 4);
    }
    out.insert(out.end(), b, b + bytes);
  }
}

// Reads what put() wrote: signed (the deltas), or unsigned (the base).
int64_t get(const unsigned char* p, int bytes, bool is_signed = true) {
  if (!is_signed) {
    uint32_t y = 0;
    std::memcpy(&y, p, static_cast<size_t>(bytes));  // little-endian, as put() wrote it
    return y;
  }
  if (bytes == 1) {
    int8_t y;
    std::memcpy(&y, p, 1);
    return y;
  }
  if (bytes == 2) {
    int16_t y;
    std::memcpy(&y, p, 2);
    return y;
  }
  int32_t y;
  std::memcpy(&y, p, 4);
  return y;
}

}  // namespace

StatusOr<MeshoptFramesResult> meshopt_frames(const Animation& a, double max_error) {
  if (a.mesh.faces.empty())
    return Status(StatusCode::kInvalidArgument, "the meshopt baseline needs faces");
  if (!(max_error > 0))
    return Status(StatusCode::kInvalidArgument, "the meshopt baseline needs a max error > 0");
  const size_t V = a.vertices(), F = a.frames;
  try {
    // The grid over everything the frames and the static mesh hold.
    double lo[3], largest = 0;
    for (int k = 0; k < 3; ++k) lo[k] = std::numeric_limits<double>::infinity();
    auto extend = [&](const float* p) {
      for (int k = 0; k < 3; ++k) {
        lo[k] = std::min(lo[k], double(p[k]));
        largest = std::max(largest, std::fabs(double(p[k])));
      }
    };
    for (const Vec3f& p : a.mesh.coords) extend(p.data());
    for (size_t i = 0; i < F * V; ++i) extend(&a.coords[i * 3]);
    // Rounding the dequantised value to float costs up to half a float spacing.
    const double margin = std::ldexp(largest, -23);
    if (!(max_error > 2 * margin))
      return Status(StatusCode::kInvalidArgument,
                    fmt::format("meshopt: max error {} is below float precision", max_error));
    MeshoptFramesResult out;
    out.step = 2 * (max_error - margin);
    auto level = [&](float x, int k) {
      return static_cast<int64_t>(std::llround((double(x) - lo[k]) / out.step));
    };

    // gltfpack's vertex order: the triangles for the vertex cache, the vertices in first use.
    std::vector<unsigned int> indices;
    indices.reserve(a.mesh.faces.size() * 3);
    for (const Face& f : a.mesh.faces)
      for (int32_t v : f) indices.push_back(static_cast<unsigned int>(v));
    std::vector<unsigned int> optimised(indices.size()), remap(V);
    meshopt_optimizeVertexCache(optimised.data(), indices.data(), indices.size(), V);
    const size_t used =
        meshopt_optimizeVertexFetchRemap(remap.data(), optimised.data(), optimised.size(), V);
    // Vertices no face uses go last, in their order.
    size_t next = used;
    for (unsigned int& r : remap)
      if (r == ~0u) r = static_cast<unsigned int>(next++);
    std::vector<size_t> order(V);  // order[new position] = the animation's vertex
    for (size_t v = 0; v < V; ++v) order[remap[v]] = v;
    meshopt_remapIndexBuffer(optimised.data(), optimised.data(), optimised.size(), remap.data());
    std::vector<unsigned char> coded_indices(meshopt_encodeIndexBufferBound(optimised.size(), V));
    out.mesh_bytes += meshopt_encodeIndexBuffer(coded_indices.data(), coded_indices.size(),
                                                optimised.data(), optimised.size());

    // The base: the static mesh on the grid.
    std::vector<int64_t> base(V * 3);
    int64_t top = 0;
    for (size_t i = 0; i < V; ++i)
      for (int k = 0; k < 3; ++k) {
        base[i * 3 + k] = level(a.mesh.coords[order[i]][k], k);
        top = std::max(top, base[i * 3 + k]);
      }
    View base_view;
    const int base_bytes = top <= 65535 ? 2 : 4;
    base_view.stride = 4 * size_t(base_bytes);
    base_view.count = V;
    for (size_t i = 0; i < V; ++i) put(base_view.data, &base[i * 3], base_bytes);
    FAMC_ASSIGN_OR_RETURN(size_t base_coded, base_view.code_and_decode());
    out.mesh_bytes += base_coded;
    for (size_t i = 0; i < V; ++i)  // as decoded
      for (int k = 0; k < 3; ++k)
        base[i * 3 + k] =
            get(&base_view.data[i * base_view.stride + size_t(k * base_bytes)], base_bytes, false);

    // The targets: each frame's deltas at the narrowest width that holds them; one view a width.
    View views[3];  // 1, 2, 4 bytes a value
    std::vector<int> width_of(F);
    std::vector<int64_t> delta(V * 3);
    for (size_t f = 0; f < F; ++f) {
      const float* x = a.frame_coords(f);
      int64_t widest = 0;
      for (size_t i = 0; i < V; ++i)
        for (int k = 0; k < 3; ++k) {
          delta[i * 3 + k] = level(x[order[i] * 3 + size_t(k)], k) - base[i * 3 + k];
          widest = std::max(widest, std::abs(delta[i * 3 + k]));
        }
      const int w = widest <= 127 ? 0 : widest <= 32767 ? 1 : 2;
      width_of[f] = w;
      View& view = views[w];
      view.stride = size_t(4) << w;
      view.count += V;
      for (size_t i = 0; i < V; ++i) put(view.data, &delta[i * 3], 1 << w);
    }
    for (View& view : views) {
      FAMC_ASSIGN_OR_RETURN(size_t coded, view.code_and_decode());
      out.bytes += coded;
    }

    // The decoded frames, back in the animation's vertex order.
    out.coords.resize(F * V * 3);
    size_t at[3] = {0, 0, 0};  // elements read from each view
    for (size_t f = 0; f < F; ++f) {
      const int w = width_of[f], bytes = 1 << w;
      const View& view = views[w];
      for (size_t i = 0; i < V; ++i) {
        const unsigned char* p = &view.data[(at[w] + i) * view.stride];
        for (int k = 0; k < 3; ++k) {
          const int64_t n = base[i * 3 + k] + get(p + k * bytes, bytes);
          out.coords[(f * V + order[i]) * 3 + size_t(k)] =
              static_cast<float>(lo[k] + double(n) * out.step);
        }
      }
      at[w] += V;
    }
    return out;
  } catch (const std::bad_alloc&) {
    return Status(StatusCode::kInvalidArgument, "meshopt baseline: out of memory");
  }
}

}  // namespace famc
