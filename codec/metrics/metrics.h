// How far a decoded animation is from its original: coordinate errors (largest, RMSE), the
// Karni & Gotsman error, and per-frame surface distances (symmetric Hausdorff), with the
// definitions the reference figures use (../shared/data/reference/cases.tsv reproduces with
// these: horse_t1_q10 max 0.00362514, RMSE 0.000799741, KG 0.117438).
//
// Both animations have the same F frames and V vertices (vertex v of one is vertex v of the
// other); coordinates are frame-major (F x V x 3, as famc::Animation). Sums are in double.
//
//   max_abs   = max over f, v, axis of |a[f][v][k] - b[f][v][k]|
//   rmse      = sqrt( sum over f, v of |a[f][v] - b[f][v]|^2 / (V F) ): the root mean square
//               of the vertices' Euclidean errors (the reference figures' definition; the
//               mean over the 3VF single coordinates would be sqrt(3) times smaller)
//   kg        = 100 * ||A - B|| / ||A - E(A)||, Frobenius norms of the 3V x F matrices, E(A)
//               the per-frame centroid of the original repeated for every vertex (Karni &
//               Gotsman 2004); +inf when ||A - E(A)|| = 0 and A != B, 0 when A = B
//   diagonal  = of the bounding box of the original's frame 0; the relative figures divide
//               by it (they are 0 when it is 0)
//   hausdorff = per frame, the larger of the two one-sided vertex-to-surface distances: max
//               over the vertices of B of the distance to the nearest point of A's triangles,
//               and the other way round. Only vertices are taken as query points, so this is a
//               lower bound of the surfaces' true Hausdorff distance (which also looks at
//               points inside the triangles); it is exact for the vertex displacements a codec
//               makes, and is what the literature's vertex-based figures measure.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "codec/mesh/animation.h"
#include "codec/status.h"

namespace famc::metrics {

struct CoordinateErrors {
  size_t frames = 0, vertices = 0;
  double max_abs = 0;
  size_t max_frame = 0, max_vertex = 0;  // where the largest error is (the first such)
  double rmse = 0;
  double kg = 0;
  double diagonal = 0;
  double max_abs_relative = 0, rmse_relative = 0;
  std::vector<double> frame_max_abs, frame_rmse;  // per frame, same definitions
};

// kInvalidArgument when a size is 0 or a value is not finite.
StatusOr<CoordinateErrors> coordinate_errors(const float* original, const float* decoded,
                                             size_t frames, size_t vertices);
// Also checks that both have the same frames and vertices.
StatusOr<CoordinateErrors> coordinate_errors(const Animation& original, const Animation& decoded);

// The Karni & Gotsman error alone (percent), as defined above.
double kg_error(const float* original, const float* decoded, size_t frames, size_t vertices);

// Diagonal of the bounding box of `count` points (0 for none).
double bounding_box_diagonal(const float* points, size_t count);

// Distance from p to the nearest point of triangle (a, b, c), degenerate triangles included.
double point_triangle_distance(const double p[3], const double a[3], const double b[3],
                               const double c[3]);

struct HausdorffErrors {
  std::vector<double> per_frame;  // symmetric, as defined above
  double max = 0;
  size_t max_frame = 0;
  double mean = 0;  // of per_frame
};

// Per frame, with the triangles `faces` for both animations (the same connectivity). Each
// query starts from the triangles around the same vertex of the other surface, so it is near
// linear in V when the two surfaces are close; a bounding volume hierarchy per frame finds
// the rest. `threads` 0 = one per hardware thread; the result does not depend on it.
// kInvalidArgument when there are no faces or a face names a vertex out of range.
StatusOr<HausdorffErrors> hausdorff(const std::vector<Face>& faces, const float* original,
                                    const float* decoded, size_t frames, size_t vertices,
                                    int threads = 0);
StatusOr<HausdorffErrors> hausdorff(const Animation& original, const Animation& decoded,
                                    int threads = 0);

// Bits per vertex per frame of a stream of `bytes`: 8 * bytes / (V * F).
double bits_per_vertex_frame(size_t bytes, size_t vertices, size_t frames);

// Decodes a whole stream (all layers) against `mesh` into an Animation: the mesh, the decoded
// frames, uniform keys and a duration of F (the convention of animation_io.h).
StatusOr<Animation> decode_animation(const uint8_t* data, size_t size, const StaticMesh& mesh,
                                     int threads = 0);

// The decoded animation at `path`, to compare with `original` (read from `original_name`),
// which lends it what a decoded file lacks. A .famc stream is decoded in process against
// `static_mesh`, else NAME.static.wrl beside NAME.famc, else the original's mesh (the stream
// carries none, and the connectivity is the same). Any other file is read as an animation
// (animation_io.h); one without connectivity (a point cache or the canonical text) takes the
// original's mesh when no static mesh is given and none lies beside it.
StatusOr<Animation> read_decoded_animation(const std::string& path, const std::string& static_mesh,
                                           const Animation& original,
                                           const std::string& original_name, int threads = 0);

}  // namespace famc::metrics
