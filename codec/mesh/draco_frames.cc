#include "codec/mesh/draco_frames.h"

#include <draco/compression/decode.h>
#include <draco/compression/encode.h>
#include <draco/core/decoder_buffer.h>
#include <draco/core/encoder_buffer.h>
#include <draco/mesh/mesh.h>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <exception>
#include <limits>
#include <unordered_map>

namespace famc {

namespace {

// Decoded points bucketed on a grid of the quantisation step, for the nearest-point matching.
class PointGrid {
 public:
  PointGrid(const std::vector<float>& points, const float* lo, double cell)
      : points_(points), cell_(cell) {
    for (int k = 0; k < 3; ++k) lo_[k] = lo[k];
    for (size_t i = 0; i < points.size() / 3; ++i)
      cells_[key(&points[i * 3], 0, 0, 0)].push_back(i);
  }

  // The point nearest to p in the max norm: among the 27 cells around p, else all of them.
  size_t nearest(const float* p) const {
    size_t best = kNone;
    double best_d = std::numeric_limits<double>::infinity();
    auto consider = [&](size_t i) {
      double d = 0;
      for (int k = 0; k < 3; ++k) d = std::max(d, std::fabs(double(points_[i * 3 + k]) - p[k]));
      if (d < best_d) best_d = d, best = i;
    };
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          auto it = cells_.find(key(p, dx, dy, dz));
          if (it != cells_.end())
            for (size_t i : it->second) consider(i);
        }
    if (best == kNone)
      for (size_t i = 0; i < points_.size() / 3; ++i) consider(i);
    return best;
  }

  static constexpr size_t kNone = static_cast<size_t>(-1);

 private:
  uint64_t key(const float* p, int dx, int dy, int dz) const {
    const int d[3] = {dx, dy, dz};
    uint64_t h = 0;
    for (int k = 0; k < 3; ++k) {
      const auto c = static_cast<int64_t>(std::floor((double(p[k]) - lo_[k]) / cell_)) + d[k];
      h = h * 0x9E3779B97F4A7C15ull + static_cast<uint64_t>(c & 0x1FFFFF);
    }
    return h;
  }

  const std::vector<float>& points_;
  double cell_;
  double lo_[3] = {0, 0, 0};
  std::unordered_map<uint64_t, std::vector<size_t>> cells_;
};

}  // namespace

StatusOr<DracoFramesResult> draco_frames(const Animation& a, int position_bits) {
  if (position_bits < 1 || position_bits > 30)
    return Status(StatusCode::kInvalidArgument,
                  fmt::format("Draco position bits {} outside 1..30", position_bits));
  if (a.mesh.faces.empty())
    return Status(StatusCode::kInvalidArgument, "the Draco baseline needs faces");
  const size_t v = a.vertices();
  DracoFramesResult out;
  out.coords.resize(a.frames * v * 3);
  // libdraco may throw (std::bad_alloc); nothing may escape this library.
  try {
    for (size_t f = 0; f < a.frames; ++f) {
      const float* x = a.frame_coords(f);
      draco::Mesh mesh;
      mesh.set_num_points(static_cast<uint32_t>(v));
      draco::GeometryAttribute ga;
      ga.Init(draco::GeometryAttribute::POSITION, nullptr, 3, draco::DT_FLOAT32, false,
              3 * sizeof(float), 0);
      draco::PointAttribute* pos = mesh.attribute(mesh.AddAttribute(ga, true, uint32_t(v)));
      for (uint32_t i = 0; i < v; ++i)
        pos->SetAttributeValue(draco::AttributeValueIndex(i), x + size_t(i) * 3);
      mesh.SetNumFaces(a.mesh.faces.size());
      for (size_t t = 0; t < a.mesh.faces.size(); ++t) {
        const Face& face = a.mesh.faces[t];
        mesh.SetFace(draco::FaceIndex(uint32_t(t)),
                     {draco::PointIndex(uint32_t(face[0])), draco::PointIndex(uint32_t(face[1])),
                      draco::PointIndex(uint32_t(face[2]))});
      }
      draco::Encoder encoder;
      encoder.SetAttributeQuantization(draco::GeometryAttribute::POSITION, position_bits);
      encoder.SetEncodingMethod(draco::MESH_EDGEBREAKER_ENCODING);
      draco::EncoderBuffer buffer;
      const draco::Status st = encoder.EncodeMeshToBuffer(mesh, &buffer);
      if (!st.ok())
        return Status(
            StatusCode::kInvalidArgument,
            fmt::format("frame {}: Draco cannot encode it: {}", f, st.error_msg_string()));
      out.bytes += buffer.size();

      draco::DecoderBuffer in;
      in.Init(buffer.data(), buffer.size());
      draco::Decoder decoder;
      auto decoded = decoder.DecodeMeshFromBuffer(&in);
      if (!decoded.ok())
        return Status(StatusCode::kInvalidArgument,
                      fmt::format("frame {}: Draco cannot decode its own output: {}", f,
                                  decoded.status().error_msg_string()));
      const draco::Mesh& m = *decoded.value();
      const draco::PointAttribute* dp = m.GetNamedAttribute(draco::GeometryAttribute::POSITION);
      if (!dp || m.num_points() == 0)
        return Status(StatusCode::kInvalidArgument, fmt::format("frame {}: no positions", f));
      std::vector<float> points(size_t(m.num_points()) * 3);
      for (uint32_t i = 0; i < m.num_points(); ++i)
        dp->ConvertValue<float>(dp->mapped_index(draco::PointIndex(i)), 3, &points[size_t(i) * 3]);

      // The quantisation step: Draco spreads 2^bits - 1 steps over the largest extent.
      float lo[3], hi[3];
      for (int k = 0; k < 3; ++k) lo[k] = hi[k] = x[k];
      for (size_t i = 0; i < v; ++i)
        for (int k = 0; k < 3; ++k)
          lo[k] = std::min(lo[k], x[i * 3 + k]), hi[k] = std::max(hi[k], x[i * 3 + k]);
      const double range =
          std::max({double(hi[0]) - lo[0], double(hi[1]) - lo[1], double(hi[2]) - lo[2], 1e-30});
      const double step = range / (std::ldexp(1.0, position_bits) - 1);
      const PointGrid grid(points, lo, step);
      float* dst = out.coords.data() + f * v * 3;
      for (size_t i = 0; i < v; ++i) {
        const size_t j = grid.nearest(x + i * 3);
        for (int k = 0; k < 3; ++k) dst[i * 3 + k] = points[j * 3 + k];
      }
    }
  } catch (const std::exception& ex) {
    return Status(StatusCode::kInvalidArgument, std::string("Draco: ") + ex.what());
  }
  return out;
}

}  // namespace famc
