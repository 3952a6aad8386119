#include "codec/decoder/skinning_model.h"

#include <cmath>
#include <string>

#include "codec/coverage/coverage.h"
#include "codec/validate/rules.h"

namespace famc::decoder {

namespace {
// The smallest extent of a cluster along an axis (the reference's TOL, a double).
constexpr double kMinExtent = 0.00001;
}  // namespace

StatusOr<std::vector<ClusterRest>> cluster_rest(const std::vector<Vec3f>& centred0,
                                                const std::vector<int32_t>& labels, int clusters) {
  std::vector<std::vector<size_t>> members(static_cast<size_t>(clusters));
  for (size_t v = 0; v < labels.size(); ++v) members[static_cast<size_t>(labels[v])].push_back(v);
  std::vector<ClusterRest> out(static_cast<size_t>(clusters));
  for (size_t k = 0; k < members.size(); ++k) {
    const std::vector<size_t>& m = members[k];
    if (m.empty())
      return rule_error(rule::kPartitionEmptyCluster,
                        "cluster " + std::to_string(k) + " of " + std::to_string(clusters) +
                            " has no vertex: its control points are undefined");
    Vec3f c0 = {0.0f, 0.0f, 0.0f};
    for (size_t v : m)
      for (int c = 0; c < 3; ++c) c0[c] += centred0[v][c];
    for (int c = 0; c < 3; ++c) c0[c] /= static_cast<float>(m.size());
    float ext[3] = {0.0f, 0.0f, 0.0f};
    for (size_t v : m)
      for (int c = 0; c < 3; ++c) {
        const float d = std::fabs(c0[c] - centred0[v][c]);
        if (d > ext[c]) ext[c] = d;
      }
    float axis[3];
    for (int c = 0; c < 3; ++c) {
      // max(ext, TOL) compares in double and rounds the chosen value to float.
      const bool floor = !(static_cast<double>(ext[c]) > kMinExtent);
      if (floor) FAMC_COVER(kModelExtentFloor);
      const float e = floor ? static_cast<float>(kMinExtent) : ext[c];
      axis[c] = (c0[c] + e) - c0[c];
    }
    out[k] = {c0, axis[0], axis[1], axis[2]};
  }
  return out;
}

std::vector<Affine> transforms_from_points(const float* points,
                                           const std::vector<ClusterRest>& rest) {
  std::vector<Affine> out(rest.size());
  for (size_t k = 0; k < rest.size(); ++k) {
    const ClusterRest& r = rest[k];
    const float* p0 = points + (4 * k) * 3;
    const float* p1 = p0 + 3;
    const float* p2 = p0 + 6;
    const float* p3 = p0 + 9;
    float* m = out[k].m;
    for (int row = 0; row < 3; ++row) {
      const float a = (p1[row] - p0[row]) / r.dx;
      const float b = (p2[row] - p0[row]) / r.dy;
      const float c = (p3[row] - p0[row]) / r.dz;
      m[4 * row] = a;
      m[4 * row + 1] = b;
      m[4 * row + 2] = c;
      m[4 * row + 3] = p0[row] - a * r.c0[0] - b * r.c0[1] - c * r.c0[2];
    }
  }
  return out;
}

SkinningModel::SkinningModel(std::vector<int32_t> labels, int clusters, int frames)
    : labels_(std::move(labels)),
      clusters_(clusters),
      frames_(frames),
      weights_(labels_.size() * static_cast<size_t>(clusters), 0.0f),
      transforms_(static_cast<size_t>(frames) * static_cast<size_t>(clusters)) {
  for (size_t v = 0; v < labels_.size(); ++v) weights_[v * clusters_ + labels_[v]] = 1.0f;
}

void SkinningModel::set_transforms(int f, std::vector<Affine> t) {
  std::copy(t.begin(), t.end(), transforms_.begin() + static_cast<ptrdiff_t>(f - 1) * clusters_);
}

void SkinningModel::finish() {
  const size_t n = labels_.size();
  start_.assign(n + 1, 0);
  nz_k_.clear();
  nz_w_.clear();
  for (size_t v = 0; v < n; ++v) {
    for (int k = 0; k < clusters_; ++k) {
      const float w = weights_[v * clusters_ + k];
      if (w == 0.0f) continue;
      nz_k_.push_back(k);
      nz_w_.push_back(w);
    }
    start_[v + 1] = static_cast<uint32_t>(nz_k_.size());
  }
}

}  // namespace famc::decoder
