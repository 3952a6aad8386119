// The skinning model of FAMC: K vertex clusters, one affine transform per cluster and frame
// (derived from four decoded control-point trajectories per cluster) and per-vertex animation
// weights. The motion-compensated prediction of a vertex is the weighted sum of its
// transformed centred frame-0 position, in float, clusters in increasing order.
#pragma once

#include <cstdint>
#include <vector>

#include "codec/mesh/static_mesh.h"
#include "codec/status.h"

namespace famc::decoder {

// Rows (a b c tx), (d e f ty), (g h i tz).
struct Affine {
  float m[12];
};

inline Vec3f apply_affine(const Affine& t, const Vec3f& p) {
  const float* m = t.m;
  return {m[0] * p[0] + m[1] * p[1] + m[2] * p[2] + m[3],
          m[4] * p[0] + m[5] * p[1] + m[6] * p[2] + m[7],
          m[8] * p[0] + m[9] * p[1] + m[10] * p[2] + m[11]};
}

inline Vec3f apply_linear(const Affine& t, const Vec3f& p) {
  const float* m = t.m;
  return {m[0] * p[0] + m[1] * p[1] + m[2] * p[2], m[4] * p[0] + m[5] * p[1] + m[6] * p[2],
          m[8] * p[0] + m[9] * p[1] + m[10] * p[2]};
}

// The rest pose of a cluster's control points: c0 = barycentre of its centred frame-0
// vertices; c1, c2, c3 = c0 moved along x, y, z by the largest deviation (at least 1e-5).
struct ClusterRest {
  Vec3f c0;
  float dx, dy, dz;  // (c0 + deviation) - c0, in float, as the transforms divide by them
};

// Fails when a cluster has no vertex (its barycentre is undefined).
StatusOr<std::vector<ClusterRest>> cluster_rest(const std::vector<Vec3f>& centred0,
                                                const std::vector<int32_t>& labels, int clusters);

// The transform of each cluster at one frame from its control points P0..P3 at that frame
// (`points[(4k + p) * 3 + c]`): A = [(P1-P0)/dx (P2-P0)/dy (P3-P0)/dz], t = P0 - A c0.
std::vector<Affine> transforms_from_points(const float* points,
                                           const std::vector<ClusterRest>& rest);

class SkinningModel {
 public:
  SkinningModel() = default;
  // Weights start from the partition: 1 on the vertex's own cluster, 0 elsewhere.
  SkinningModel(std::vector<int32_t> labels, int clusters, int frames);

  int clusters() const { return clusters_; }
  int frames() const { return frames_; }
  size_t vertices() const { return labels_.size(); }
  const std::vector<int32_t>& labels() const { return labels_; }

  void set_weight(size_t v, int k, float w) { weights_[v * clusters_ + k] = w; }
  float weight(size_t v, int k) const { return weights_[v * clusters_ + k]; }
  const std::vector<float>& weights() const { return weights_; }
  // Frame f in 1..F.
  void set_transforms(int f, std::vector<Affine> t);
  const Affine& transform(int f, int k) const {
    return transforms_[static_cast<size_t>(f - 1) * clusters_ + k];
  }
  // Call once the weights are final: indexes the non-zero weights of every vertex.
  void finish();

  // Sum over k of w[v][k] (A_k(f) p + t_k(f)); `linear` leaves the translations out.
  Vec3f predict(const Vec3f& p, size_t v, int f, bool linear = false) const {
    Vec3f acc = {0.0f, 0.0f, 0.0f};
    const Affine* t = &transforms_[static_cast<size_t>(f - 1) * clusters_];
    for (uint32_t i = start_[v]; i < start_[v + 1]; ++i) {
      const Vec3f q = linear ? apply_linear(t[nz_k_[i]], p) : apply_affine(t[nz_k_[i]], p);
      const float w = nz_w_[i];
      for (int c = 0; c < 3; ++c) acc[c] += q[c] * w;
    }
    return acc;
  }

 private:
  std::vector<int32_t> labels_;
  int clusters_ = 0;
  int frames_ = 0;
  std::vector<float> weights_;      // V x K
  std::vector<Affine> transforms_;  // F x K
  // Non-zero weights per vertex: a zero weight adds a signed zero to a sum that is never -0,
  // which changes nothing, so skipping them keeps the reference's result.
  std::vector<uint32_t> start_;
  std::vector<int32_t> nz_k_;
  std::vector<float> nz_w_;
};

}  // namespace famc::decoder
