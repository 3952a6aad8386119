// Animation weights for the FAMC skinning model (spec §2.2 d, §2.7), encoder side: per-vertex
// least-squares blends of the DECODED cluster transforms, explicit only for the `ratio` share
// of vertices they help most (the reference encoder's ratioWeights), quantised so that the
// decoder's float dequantisation gives back exactly the weights this code evaluated.
//
// x0c and y as in motion_segmentation.h: centred static positions, and float frame-major
// targets y[(f * V + v) * 3 + c] = x_f(v)[c] - g_f[c] for segment frames f = 1..F at f - 1.
#pragma once

#include <cstdint>
#include <vector>

#include "codec/decoder/skinning_model.h"
#include "codec/entropy/weights_coder.h"
#include "codec/mesh/static_mesh.h"
#include "codec/status.h"

namespace famc::encoder {

// Per cluster: itself, then every other cluster that shares a mesh edge with it, increasing
// id (the list the weights block codes and the decoder rebuilds).
StatusOr<std::vector<std::vector<int32_t>>> cluster_adjacency(const std::vector<Face>& faces,
                                                              const std::vector<int32_t>& labels,
                                                              int clusters);

enum class WeightConstraint {
  kFree,      // unconstrained least squares
  kSumToOne,  // least squares with sum_k w_k = 1 (affine blend)
  kAuto,      // both, keep the one whose quantised weights predict better
};

struct WeightOptions {
  int nbits = 16;      // 1..31: q in [0, 2^(nbits-1)]
  double ratio = 0.0;  // at most floor(ratio * V) vertices get explicit weights
  WeightConstraint constraint = WeightConstraint::kAuto;
  // Ridge towards the partition weights (1 on the own cluster), relative to the mean
  // diagonal of the vertex's Gram matrix: keeps near-collinear blends from exploding, which
  // would widen [minw, maxw] and coarsen every quantised weight.
  double regularization = 1e-4;
  // > 0: a vertex also needs its estimated residual saving to pay for its weights. Bits per
  // vertex as in choose_cluster_count, 3F max(0, 0.5 log2(2 pi e sigma^2 / step^2)) with
  // sigma^2 its mean squared prediction error per coordinate, against nbits per weight (the
  // bit-planes cost about that at worst). 0 keeps the plain ratio selection.
  double residual_step = 0.0;
};

struct AnimationWeights {
  cabac::DecodedWeights coded;  // filter, adjacency, q: the input of cabac::encode_weights
  int nbits = 16;
  float minw = 0.0f, maxw = 1.0f;  // 0 and 1 when no vertex has explicit weights
  // V x K, [v * K + k]: the weights as the decoder dequantises and sets them (partition
  // weights for the vertices with filter 0).
  std::vector<float> weights;
  bool sum_to_one = false;  // which fit was kept
  size_t explicit_vertices = 0;
  // sum over vertices and frames of |prediction - y|^2, the prediction evaluated exactly as
  // the decoder does (SkinningModel::predict, float): with the partition weights, and with
  // `weights`.
  double partition_error = 0.0;
  double error = 0.0;
};

// `model` supplies the labels, K, F and the decoded transforms (set_transforms done for
// every frame; its weights are ignored). `adjacency` as cluster_adjacency gives it.
StatusOr<AnimationWeights> compute_animation_weights(
    const decoder::SkinningModel& model, const std::vector<Vec3f>& x0c, const float* y,
    const std::vector<std::vector<int32_t>>& adjacency, const WeightOptions& options = {});

// The same from the decoded transforms, transforms[(f - 1) * K + k] for f = 1..frames.
StatusOr<AnimationWeights> compute_animation_weights(
    const std::vector<decoder::Affine>& transforms, int frames, const std::vector<int32_t>& labels,
    int clusters, const std::vector<Vec3f>& x0c, const float* y,
    const std::vector<std::vector<int32_t>>& adjacency, const WeightOptions& options = {});

// Puts `w.weights` into `model` (same V and K) and calls finish(), as the decoder does.
Status apply_weights(const AnimationWeights& w, decoder::SkinningModel& model);

}  // namespace famc::encoder
