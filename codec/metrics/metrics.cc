#include "codec/metrics/metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "codec/decoder/decoder.h"
#include "codec/decoder/parallel.h"
#include "codec/io/file_io.h"
#include "codec/mesh/animation_io.h"
#include "codec/mesh/mesh_io.h"

namespace famc::metrics {

namespace {

Status check_sizes(const float* a, const float* b, size_t frames, size_t vertices) {
  if (frames == 0 || vertices == 0)
    return Status(StatusCode::kInvalidArgument, "no frames or no vertices to compare");
  if (a == nullptr || b == nullptr)
    return Status(StatusCode::kInvalidArgument, "no coordinates to compare");
  return Status();
}

inline double dot(const double* u, const double* v) {
  return u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
}

inline void sub(const double* u, const double* v, double* out) {
  out[0] = u[0] - v[0];
  out[1] = u[1] - v[1];
  out[2] = u[2] - v[2];
}

inline double distance2(const double* p, const double* q) {
  double d[3];
  sub(p, q, d);
  return dot(d, d);
}

// Squared distance from p to the segment [a, b] (a point when a = b).
double point_segment_distance2(const double* p, const double* a, const double* b) {
  double ab[3], ap[3];
  sub(b, a, ab);
  sub(p, a, ap);
  const double len2 = dot(ab, ab);
  double t = len2 > 0 ? dot(ap, ab) / len2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  const double q[3] = {a[0] + t * ab[0], a[1] + t * ab[1], a[2] + t * ab[2]};
  return distance2(p, q);
}

// Squared distance from p to triangle t (9 values: a, b, c), after Ericson, "Real-Time
// Collision Detection" 5.1.5: the Voronoi region of p decides the nearest feature.
double point_triangle_distance2(const double* p, const double* t) {
  const double* a = t;
  const double* b = t + 3;
  const double* c = t + 6;
  double ab[3], ac[3], ap[3];
  sub(b, a, ab);
  sub(c, a, ac);
  const double n[3] = {ab[1] * ac[2] - ab[2] * ac[1], ab[2] * ac[0] - ab[0] * ac[2],
                       ab[0] * ac[1] - ab[1] * ac[0]};
  if (!(dot(n, n) > 0)) {
    // No area: the regions below divide by zero; the nearest point is on an edge.
    return std::min({point_segment_distance2(p, a, b), point_segment_distance2(p, b, c),
                     point_segment_distance2(p, c, a)});
  }
  sub(p, a, ap);
  const double d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return distance2(p, a);
  double bp[3];
  sub(p, b, bp);
  const double d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return distance2(p, b);
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double v = d1 / (d1 - d3);
    const double q[3] = {a[0] + v * ab[0], a[1] + v * ab[1], a[2] + v * ab[2]};
    return distance2(p, q);
  }
  double cp[3];
  sub(p, c, cp);
  const double d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return distance2(p, c);
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double w = d2 / (d2 - d6);
    const double q[3] = {a[0] + w * ac[0], a[1] + w * ac[1], a[2] + w * ac[2]};
    return distance2(p, q);
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    const double q[3] = {b[0] + w * (c[0] - b[0]), b[1] + w * (c[1] - b[1]),
                         b[2] + w * (c[2] - b[2])};
    return distance2(p, q);
  }
  const double denom = 1.0 / (va + vb + vc);
  const double v = vb * denom, w = vc * denom;
  const double q[3] = {a[0] + ab[0] * v + ac[0] * w, a[1] + ab[1] * v + ac[1] * w,
                       a[2] + ab[2] * v + ac[2] * w};
  return distance2(p, q);
}

// A bounding volume hierarchy over one frame's triangles (median split on the longest axis),
// for nearest-triangle queries.
class TriangleBvh {
 public:
  void build(const std::vector<Face>& faces, const float* coords) {
    const size_t t_count = faces.size();
    tri_.resize(t_count * 9);
    slot_.resize(t_count);
    order_.resize(t_count);
    centroid_.resize(t_count * 3);
    for (size_t t = 0; t < t_count; ++t) {
      order_[t] = static_cast<uint32_t>(t);
      for (int k = 0; k < 3; ++k) {
        double s = 0;
        for (int j = 0; j < 3; ++j) s += coords[size_t(faces[t][j]) * 3 + k];
        centroid_[t * 3 + k] = s;
      }
    }
    nodes_.clear();
    nodes_.reserve(2 * (t_count / kLeafSize + 1));
    build_node(faces, coords, 0, t_count);
    for (size_t i = 0; i < t_count; ++i) {
      slot_[order_[i]] = static_cast<uint32_t>(i);
      for (int j = 0; j < 3; ++j)
        for (int k = 0; k < 3; ++k)
          tri_[i * 9 + size_t(j) * 3 + k] = coords[size_t(faces[order_[i]][j]) * 3 + k];
    }
  }

  // The nine coordinates of triangle `t` (an index into the faces).
  const double* triangle(size_t t) const { return tri_.data() + size_t(slot_[t]) * 9; }

  // The smallest squared distance from p to a triangle, or `best` when none is nearer.
  double nearest2(const double* p, double best) const {
    uint32_t stack[128];
    int sp = 0;
    stack[sp++] = 0;
    while (sp > 0) {
      const uint32_t index = stack[--sp];
      const Node& node = nodes_[index];
      if (box_distance2(node, p) >= best) continue;
      if (node.count > 0) {
        for (uint32_t i = node.first; i < node.first + node.count; ++i)
          best = std::min(best, point_triangle_distance2(p, tri_.data() + size_t(i) * 9));
        continue;
      }
      const uint32_t left = index + 1, right = node.first;
      const double dl = box_distance2(nodes_[left], p), dr = box_distance2(nodes_[right], p);
      // The nearer child is popped first, so that `best` shrinks early.
      const bool left_first = dl <= dr;
      const uint32_t near_child = left_first ? left : right, far_child = left_first ? right : left;
      const double near_d = left_first ? dl : dr, far_d = left_first ? dr : dl;
      if (far_d < best) stack[sp++] = far_child;
      if (near_d < best) stack[sp++] = near_child;
    }
    return best;
  }

 private:
  static constexpr size_t kLeafSize = 4;

  struct Node {
    double lo[3], hi[3];
    uint32_t first = 0;  // leaf: first triangle (slot); inner: the right child (left = next)
    uint32_t count = 0;  // triangles of a leaf; 0 for an inner node
  };

  static double box_distance2(const Node& n, const double* p) {
    double d2 = 0;
    for (int k = 0; k < 3; ++k) {
      const double d = p[k] < n.lo[k] ? n.lo[k] - p[k] : (p[k] > n.hi[k] ? p[k] - n.hi[k] : 0.0);
      d2 += d * d;
    }
    return d2;
  }

  void build_node(const std::vector<Face>& faces, const float* coords, size_t begin, size_t end) {
    const size_t index = nodes_.size();
    nodes_.emplace_back();
    Node box;
    double clo[3], chi[3];
    for (int k = 0; k < 3; ++k) {
      box.lo[k] = clo[k] = std::numeric_limits<double>::infinity();
      box.hi[k] = chi[k] = -std::numeric_limits<double>::infinity();
    }
    for (size_t i = begin; i < end; ++i) {
      const uint32_t t = order_[i];
      for (int k = 0; k < 3; ++k) {
        for (int j = 0; j < 3; ++j) {
          const double v = coords[size_t(faces[t][j]) * 3 + k];
          box.lo[k] = std::min(box.lo[k], v);
          box.hi[k] = std::max(box.hi[k], v);
        }
        clo[k] = std::min(clo[k], centroid_[t * 3 + k]);
        chi[k] = std::max(chi[k], centroid_[t * 3 + k]);
      }
    }
    if (end - begin <= kLeafSize) {
      box.first = static_cast<uint32_t>(begin);
      box.count = static_cast<uint32_t>(end - begin);
      nodes_[index] = box;
      return;
    }
    int axis = 0;
    for (int k = 1; k < 3; ++k)
      if (chi[k] - clo[k] > chi[axis] - clo[axis]) axis = k;
    const size_t mid = begin + (end - begin) / 2;
    std::nth_element(order_.begin() + std::ptrdiff_t(begin), order_.begin() + std::ptrdiff_t(mid),
                     order_.begin() + std::ptrdiff_t(end), [&](uint32_t x, uint32_t y) {
                       return centroid_[x * 3 + size_t(axis)] < centroid_[y * 3 + size_t(axis)];
                     });
    build_node(faces, coords, begin, mid);
    box.first = static_cast<uint32_t>(nodes_.size());
    box.count = 0;
    build_node(faces, coords, mid, end);
    nodes_[index] = box;
  }

  std::vector<Node> nodes_;
  std::vector<uint32_t> order_;  // triangle indices in leaf order
  std::vector<uint32_t> slot_;   // triangle index -> position in order_
  std::vector<double> tri_;      // 9 coordinates per triangle, in leaf order
  std::vector<double> centroid_;
};

// Triangles around each vertex (compressed rows).
struct VertexTriangles {
  std::vector<uint32_t> start, triangles;

  VertexTriangles(const std::vector<Face>& faces, size_t vertices) : start(vertices + 1, 0) {
    for (const Face& f : faces)
      for (int32_t v : f) ++start[size_t(v) + 1];
    for (size_t v = 0; v < vertices; ++v) start[v + 1] += start[v];
    triangles.resize(start[vertices]);
    std::vector<uint32_t> fill(start.begin(), start.end() - 1);
    for (size_t t = 0; t < faces.size(); ++t)
      for (int32_t v : faces[t]) triangles[fill[size_t(v)]++] = static_cast<uint32_t>(t);
  }
};

// Max over the vertices of `query` (those some triangle uses) of the distance to `surface`.
double one_sided(const VertexTriangles& around, const float* query, const TriangleBvh& surface,
                 size_t vertices) {
  double worst2 = 0;
  for (size_t v = 0; v < vertices; ++v) {
    if (around.start[v] == around.start[v + 1]) continue;
    const double p[3] = {query[v * 3], query[v * 3 + 1], query[v * 3 + 2]};
    // The same vertex's triangles on the other surface bound the distance: a close
    // reconstruction then prunes almost the whole hierarchy.
    double best2 = std::numeric_limits<double>::infinity();
    for (uint32_t i = around.start[v]; i < around.start[v + 1]; ++i)
      best2 = std::min(best2, point_triangle_distance2(p, surface.triangle(around.triangles[i])));
    if (best2 > worst2) best2 = surface.nearest2(p, best2);
    worst2 = std::max(worst2, best2);
  }
  return std::sqrt(worst2);
}

}  // namespace

double bounding_box_diagonal(const float* points, size_t count) {
  if (count == 0) return 0;
  double lo[3], hi[3];
  for (int k = 0; k < 3; ++k) lo[k] = hi[k] = points[k];
  for (size_t i = 1; i < count; ++i)
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], double(points[i * 3 + k]));
      hi[k] = std::max(hi[k], double(points[i * 3 + k]));
    }
  const double d[3] = {hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]};
  return std::sqrt(dot(d, d));
}

double kg_error(const float* original, const float* decoded, size_t frames, size_t vertices) {
  double diff2 = 0, spread2 = 0;
  for (size_t f = 0; f < frames; ++f) {
    const float* a = original + f * vertices * 3;
    const float* b = decoded + f * vertices * 3;
    double centroid[3] = {0, 0, 0};
    for (size_t v = 0; v < vertices; ++v)
      for (int k = 0; k < 3; ++k) centroid[k] += a[v * 3 + k];
    for (double& c : centroid) c /= double(vertices);
    for (size_t i = 0; i < vertices * 3; ++i) {
      const double d = double(a[i]) - double(b[i]);
      const double s = double(a[i]) - centroid[i % 3];
      diff2 += d * d;
      spread2 += s * s;
    }
  }
  if (diff2 == 0) return 0;
  if (spread2 == 0) return std::numeric_limits<double>::infinity();
  return 100.0 * std::sqrt(diff2 / spread2);
}

StatusOr<CoordinateErrors> coordinate_errors(const float* original, const float* decoded,
                                             size_t frames, size_t vertices) {
  FAMC_TRY(check_sizes(original, decoded, frames, vertices));
  CoordinateErrors e;
  e.frames = frames;
  e.vertices = vertices;
  e.frame_max_abs.resize(frames);
  e.frame_rmse.resize(frames);
  double sum2 = 0;
  for (size_t f = 0; f < frames; ++f) {
    double frame_max = 0, frame_sum2 = 0;
    for (size_t v = 0; v < vertices; ++v)
      for (int k = 0; k < 3; ++k) {
        const size_t i = (f * vertices + v) * 3 + size_t(k);
        if (!std::isfinite(original[i]) || !std::isfinite(decoded[i]))
          return Status(StatusCode::kInvalidArgument, "frame " + std::to_string(f) + " vertex " +
                                                          std::to_string(v) +
                                                          ": a coordinate is not finite");
        const double d = double(original[i]) - double(decoded[i]);
        frame_sum2 += d * d;
        if (std::fabs(d) > frame_max) frame_max = std::fabs(d);
        if (std::fabs(d) > e.max_abs) {
          e.max_abs = std::fabs(d);
          e.max_frame = f;
          e.max_vertex = v;
        }
      }
    e.frame_max_abs[f] = frame_max;
    e.frame_rmse[f] = std::sqrt(frame_sum2 / double(vertices));
    sum2 += frame_sum2;
  }
  e.rmse = std::sqrt(sum2 / (double(vertices) * double(frames)));
  e.kg = kg_error(original, decoded, frames, vertices);
  e.diagonal = bounding_box_diagonal(original, vertices);
  if (e.diagonal > 0) {
    e.max_abs_relative = e.max_abs / e.diagonal;
    e.rmse_relative = e.rmse / e.diagonal;
  }
  return e;
}

namespace {

Status check_same_shape(const Animation& a, const Animation& b) {
  if (a.frames != b.frames || a.vertices() != b.vertices())
    return Status(StatusCode::kInvalidArgument,
                  "the animations differ in shape: " + std::to_string(a.frames) + " frames of " +
                      std::to_string(a.vertices()) + " vertices against " +
                      std::to_string(b.frames) + " frames of " + std::to_string(b.vertices()));
  const size_t n = a.frames * a.vertices() * 3;
  if (a.coords.size() != n || b.coords.size() != n)
    return Status(StatusCode::kInvalidArgument, "the coordinates do not fill the frames");
  return Status();
}

}  // namespace

StatusOr<CoordinateErrors> coordinate_errors(const Animation& original, const Animation& decoded) {
  FAMC_TRY(check_same_shape(original, decoded));
  return coordinate_errors(original.coords.data(), decoded.coords.data(), original.frames,
                           original.vertices());
}

double point_triangle_distance(const double p[3], const double a[3], const double b[3],
                               const double c[3]) {
  const double t[9] = {a[0], a[1], a[2], b[0], b[1], b[2], c[0], c[1], c[2]};
  return std::sqrt(point_triangle_distance2(p, t));
}

StatusOr<HausdorffErrors> hausdorff(const std::vector<Face>& faces, const float* original,
                                    const float* decoded, size_t frames, size_t vertices,
                                    int threads) {
  FAMC_TRY(check_sizes(original, decoded, frames, vertices));
  if (faces.empty())
    return Status(StatusCode::kInvalidArgument, "no triangles: the surface distance needs faces");
  for (size_t t = 0; t < faces.size(); ++t)
    for (int32_t v : faces[t])
      if (v < 0 || size_t(v) >= vertices)
        return Status(StatusCode::kInvalidArgument, "face " + std::to_string(t) + " names vertex " +
                                                        std::to_string(v) + " of " +
                                                        std::to_string(vertices));
  const VertexTriangles around(faces, vertices);
  HausdorffErrors h;
  h.per_frame.resize(frames);
  decoder::parallel_for(frames, decoder::thread_count(threads), 1, [&](size_t begin, size_t end) {
    TriangleBvh a_bvh, b_bvh;
    for (size_t f = begin; f < end; ++f) {
      const float* a = original + f * vertices * 3;
      const float* b = decoded + f * vertices * 3;
      a_bvh.build(faces, a);
      b_bvh.build(faces, b);
      h.per_frame[f] =
          std::max(one_sided(around, b, a_bvh, vertices), one_sided(around, a, b_bvh, vertices));
    }
  });
  double sum = 0;
  for (size_t f = 0; f < frames; ++f) {
    sum += h.per_frame[f];
    if (h.per_frame[f] > h.max) {
      h.max = h.per_frame[f];
      h.max_frame = f;
    }
  }
  h.mean = sum / double(frames);
  return h;
}

StatusOr<HausdorffErrors> hausdorff(const Animation& original, const Animation& decoded,
                                    int threads) {
  FAMC_TRY(check_same_shape(original, decoded));
  return hausdorff(original.mesh.faces, original.coords.data(), decoded.coords.data(),
                   original.frames, original.vertices(), threads);
}

double bits_per_vertex_frame(size_t bytes, size_t vertices, size_t frames) {
  if (vertices == 0 || frames == 0) return 0;
  return 8.0 * double(bytes) / (double(vertices) * double(frames));
}

StatusOr<Animation> decode_animation(const uint8_t* data, size_t size, const StaticMesh& mesh,
                                     int threads) {
  decoder::DecodeOptions options;
  options.threads = threads;
  decoder::AnimationCollector frames;
  frames.mesh = &mesh;
  auto report = decoder::decode_stream(data, size, mesh, options, frames);
  if (!report.ok()) return report.status();
  return frames.take_animation(mesh);
}

StatusOr<Animation> read_decoded_animation(const std::string& path, const std::string& static_mesh,
                                           const Animation& original,
                                           const std::string& original_name, int threads) {
  if (lower_extension(path) != "famc")
    return read_animation(path, static_mesh, &original.mesh, original_name);
  FAMC_ASSIGN_OR_RETURN(const std::vector<uint8_t> bytes, read_file(path));
  std::string mesh_path = static_mesh;
  if (mesh_path.empty() && is_regular_file(strip_extension(path) + ".static.wrl"))
    mesh_path = strip_extension(path) + ".static.wrl";
  if (mesh_path.empty())
    return decode_animation(bytes.data(), bytes.size(), original.mesh, threads);
  FAMC_ASSIGN_OR_RETURN(const StaticMesh mesh, read_static_mesh(mesh_path));
  return decode_animation(bytes.data(), bytes.size(), mesh, threads);
}

}  // namespace famc::metrics
